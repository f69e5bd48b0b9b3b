#pragma once
// The preview without its window: what it shows, and the one place where what the person asked
// for, the scene's load, the tree's build and the render servers' rows change it. The window
// and --headless both drive one, a step at a time:
//   step(actions): apply the keys, mouse and buttons; take a finished load or build; look at
//                  the scene file; start the frame the frame policy calls for; take the rows.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "builder.hpp"
#include "canvas.hpp"
#include "frame_policy.hpp"
#include "interface.hpp"
#include "session.hpp"
#include "tree_plugin.hpp"

namespace rt::preview {

// The controls, as H prints them.
std::string controlsHelp();

class Controller {
public:
    using Clock = std::chrono::steady_clock;

    Controller(Session& session, TreePlugin& tree);

    Session& session() { return session_; }
    Canvas& canvas() { return *canvas_; }
    void setCanvas(Canvas& canvas) { canvas_ = &canvas; }
    const BuildState& build() const { return build_; }
    const std::vector<std::filesystem::path>& scenes() const { return scenes_; }
    // Work in progress that the window should draw often for (60 times a second). A scene that
    // only loads is drawn 10 times a second, as an idle window is: its timer needs no more, and
    // the loads need the cores.
    bool busy() const;

    void step(const Actions& a);

    // R: the build runs on its own thread while the old server keeps rendering; the new
    // module's server takes over when the build is done (finishBuild).
    void rebuild();

    // The frame is complete at full size (or has failed): a screenshot may be taken.
    bool settled() const;

private:
    void apply(const Actions& a, Clock::time_point now);
    void selectView(View v);
    void open(const std::filesystem::path& path, bool keepCamera);
    void loaded();  // a load has finished: its first frame, or its error
    void watchScene(Clock::time_point now);
    void nextScene(int step);
    void finishBuild();
    void frameFinished();
    void report();  // what the panel reports, also printed, once each

    Session& session_;
    TreePlugin& tree_;
    Canvas* canvas_ = nullptr;
    BuildState build_;
    Builder builder_;
    FramePolicy policy_;
    std::vector<std::filesystem::path> scenes_;
    std::filesystem::path watched_;  // the scene file last asked for: it loads again when it changes
    std::optional<std::filesystem::file_time_type> sceneTime_;
    Clock::time_point lastSceneCheck_ = Clock::now();
    std::string lastFailure_;
    bool firstFrameSaid_ = false, rebuildAgain_ = false;
};

}  // namespace rt::preview
