#pragma once
// What the preview shows, apart from where it shows it: the scene, the camera, the images the
// tree's and the solution's render servers send, which of them is on screen, the grader's
// comparison of the two, and the pixel inspector.
#include <chrono>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>
#include <optional>
#include <string>
#include <vector>

#include "canvas.hpp"
#include "grade_rule.hpp"
#include "orbit.hpp"
#include "render_process.hpp"
#include "views.hpp"

namespace rt::preview {

struct Inspection {
    bool active = false;
    int x = 0, y = 0;
    struct Column {
        std::string name;
        bool pending = true, ok = false;
        bool imageOnly = false;  // an image's pixel (the reference image): probe.color alone
        RtPixelProbe probe{};
        std::string error;
    };
    std::vector<Column> columns;
    std::string verdict;
};

// A scene file read on a thread of its own with the framework's loader (the mesh files and
// their BVHs), so that the window keeps drawing and answering while a big scene loads. Keeps
// what the window needs of it (its size, camera, bounds and background) and frees the rest.
// A load that is no longer wanted runs out on its own: the loader cannot be interrupted, and
// the window must not wait for it.
//
// With RT_PREVIEW_LOAD_GATE_FD=N in the environment, each load first reads a byte (or the end)
// from file descriptor N: a test holds a load at its start for as long as it likes.
class SceneLoad {
public:
    explicit SceneLoad(std::filesystem::path path);
    ~SceneLoad();
    SceneLoad(const SceneLoad&) = delete;
    SceneLoad& operator=(const SceneLoad&) = delete;

    struct Result {
        RtSceneInfo info{};
        Color background{0};
        std::string error;  // the loader's message ("file:line: what was expected"), or empty
    };
    const std::filesystem::path& path() const { return path_; }
    // The result once the load has finished, else nothing.
    std::optional<Result> result() const;
    Result wait() const;  // blocks until the load has finished
    double seconds() const;  // since the load began, or its length once done

private:
    struct Shared;
    std::filesystem::path path_;
    std::shared_ptr<Shared> shared_;
};

// How far a scene's load has come, for the panel: the window's own copy first, then each
// render server of the view.
struct LoadProgress {
    std::string scene;  // the file's stem
    double seconds = 0;
    struct Step {
        std::string what;
        bool done = false;
    };
    std::vector<Step> steps;
    double fraction() const;
};

class Session {
public:
    // solution and solutionDouble may be null (a handout has none); threads 0: all cores;
    // size 0: the scene's own.
    Session(RenderProcess& tree, RenderProcess* solution, RenderProcess* solutionDouble, GradeRule rule, int threads,
            int size);

    // Starts loading the scene (the window's own copy, for its size and camera, on a thread of
    // its own); update() hands it to the render servers once it is loaded. A scene that fails
    // to load leaves the open one as it was, and loadError() says why. keepCamera: keep the
    // user's camera if the file's is unchanged. A scene asked for while another loads replaces it.
    void open(const std::filesystem::path& scenePath, bool keepCamera = false);
    // The same, waiting for the load: throws std::runtime_error with the loader's message.
    void openNow(const std::filesystem::path& scenePath);
    // Takes a finished load: true when a load finished since the last call, either way.
    bool update();
    // The window's load is running, or a render server of the view still loads the scene.
    bool loading() const;
    bool loadPending() const { return load_ != nullptr; }  // the window's load is running
    LoadProgress loadProgress() const;
    // The last load's failure ("file:line: ..."), or empty; cleared by a load that works.
    const std::string& loadError() const { return loadError_; }
    // A scene is open (a first load may still be running, or may have failed).
    bool hasScene() const { return !scenePath_.empty(); }
    // The scene being loaded, else the open one.
    // The scene being loaded, else the open one, else the one that failed to load.
    std::filesystem::path shownPath() const { return load_ ? load_->path() : hasScene() ? scenePath_ : requested_; }
    const std::filesystem::path& scenePath() const { return scenePath_; }
    std::string sceneName() const { return scenePath_.stem().string(); }
    const RtSceneInfo& info() const { return info_; }
    int width() const { return width_; }
    int height() const { return height_; }

    // Selects a view; returns an empty string, or why the view is unavailable.
    std::string select(View view);
    std::string unavailable(View view) const;
    View view() const { return view_; }

    Orbit orbit;
    void resetCamera() { orbit = Orbit::fromScene(info_); }

    // Starts a frame at 1/scale of the image size with the current camera. The last frame's
    // image stays on screen (scaled) until the new rows replace it.
    void startFrame(Canvas& canvas, int scale);
    int scale() const { return scale_; }

    // Polls the render servers and uploads the rows they finished; true when anything changed.
    bool pump(Canvas& canvas);
    void waitFrame(Canvas& canvas);  // until every server of the frame is done or failed

    bool rendering() const;
    bool frameDone() const { return frameDone_; }
    bool frameFailed() const;
    std::string failure() const;  // the crash, hang or error report of the frame, if any
    double progress() const;      // rows done / rows, of the frame's servers together
    double frameSeconds() const;  // this frame's time so far, or its length once done
    double frameMrays() const;    // this frame's primary rays per second, once done (0 before)
    double renderSeconds() const;  // the servers' own time of the finished frame
    const Grading& grading() const { return grading_; }
    const GradeRule& gradeRule() const { return rule_; }

    void draw(Canvas& canvas, const Canvas::Area& area, int framebufferHeight) const;
    Image bareImage(Canvas& canvas) const;  // the view at 1:1, as ./rt render would write it

    // Asks the tree's and the solution's servers about the pixel (x, y) of the full-size image.
    void inspect(int x, int y);
    const Inspection& inspection() const { return inspection_; }
    void clearInspection() { inspection_ = Inspection{}; }
    bool inspectionChanged();  // once, after the answers came in

    std::string treeLabel() const { return tree_.label(); }
    bool hasSolution() const { return solution_ != nullptr; }
    std::string solutionName() const;  // "solution" or "solution in double"
    RenderProcess& treeProcess() { return tree_; }
    void restartTree();  // after the tree's module was rebuilt
    // The least time a frame of the tree may take before it is stopped as a hang; longer where
    // ten times the solution's time is longer.
    void setTimeLimit(double seconds) { timeLimit_ = seconds; }
    std::vector<pid_t> serverPids() const;  // of the render servers running now

private:
    struct Layer {
        RenderProcess* process = nullptr;
        Image image;
        Slot slot = Slot::Tree;
        bool done = false;
        bool shown = true;  // on the canvas; the float solution beside double is for the grading only
    };
    std::vector<Layer*> layersFor(View view);
    RenderProcess* solutionFor() const;
    RenderProcess* solutionFor(const std::filesystem::path& scene) const;
    void finishFrame();
    void computeGrading();
    void apply(const std::filesystem::path& scenePath, const SceneLoad::Result& loaded, bool keepCamera);

    RenderProcess& tree_;
    RenderProcess* solution_;
    RenderProcess* solutionDouble_;
    GradeRule rule_;
    int threads_, size_;
    Layer treeLayer_, solutionLayer_, floatLayer_;
    std::filesystem::path scenePath_;
    std::unique_ptr<SceneLoad> load_;
    std::filesystem::path requested_;  // the scene last asked for
    bool loadKeepsCamera_ = false;
    std::vector<RenderProcess*> preloaded_;  // servers given the first scene before the window had it
    std::string loadError_;
    RtSceneInfo info_{};
    Color background_{0};
    int width_ = 0, height_ = 0;
    std::optional<Image> reference_;
    std::string referenceWhy_;
    bool referenceUploaded_ = false;
    View view_ = View::Tree;
    std::vector<Layer*> active_;
    int scale_ = 1;
    bool frameDone_ = false, reported_ = false, inspectionChanged_ = false;
    std::chrono::steady_clock::time_point frameStart_;
    double frameSeconds_ = 0;
    double solutionFullSeconds_ = 0, timeLimit_ = 3;
    Grading grading_;
    Inspection inspection_;
};

}  // namespace rt::preview
