#pragma once
// What the preview shows, apart from where it shows it: the scene as the tree and the solution
// each loaded it, the camera, the images being rendered, and which of them is on screen.
#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "canvas.hpp"
#include "orbit.hpp"
#include "render_job.hpp"
#include "tree_plugin.hpp"

namespace rt::preview {

enum class View { Tree, Solution, Reference, DiffSolution, DiffReference };
const char* viewName(View view);
std::optional<View> parseView(const std::string& name);

class Session {
public:
    // solution may be null (a handout has none); threads 0: all cores; size 0: the scene's own.
    Session(TreePlugin& tree, TreePlugin* solution, int threads, int size);
    ~Session();

    // Loads the scene into every tree. On failure throws std::runtime_error naming the file and
    // keeps the scene that was open. keepCamera: keep the user's camera if the file's is unchanged.
    void open(const std::filesystem::path& scenePath, bool keepCamera = false);
    void close();  // frees the scenes (before a tree is rebuilt)
    const std::filesystem::path& scenePath() const { return scenePath_; }
    std::string sceneName() const { return scenePath_.stem().string(); }
    const RtSceneInfo& info() const { return info_; }
    int width() const { return width_; }
    int height() const { return height_; }

    // Selects a view; returns an empty string, or why the view is unavailable.
    std::string select(View view);
    View view() const { return view_; }

    Orbit orbit;
    void resetCamera() { orbit = Orbit::fromScene(info_); }

    // Starts a frame at 1/scale of the image size with the current camera, starting from the
    // last frame's image (scaled) so that the screen never goes blank while bands arrive.
    void startFrame(Canvas& canvas, int scale);
    int scale() const { return scale_; }
    RenderJob& job() { return job_; }

    // Uploads the bands done since the last call; true when anything new is on the canvas.
    // When the frame has just finished, frameDone() is set until the next startFrame.
    bool pump(Canvas& canvas);
    bool frameDone() const { return frameDone_; }
    double lastFullFrameSeconds() const { return lastFullSeconds_; }
    double lastFullFrameMrays() const { return lastFullMrays_; }
    double lastFrameSeconds() const { return lastFrameSeconds_; }

    void draw(Canvas& canvas, int framebufferHeight) const;

    // Prints the ray, the object hit and t for the tree and the solution at pixel (x, y) of the
    // full-size image. Stops a coarse frame first, as the probe needs the full-size view.
    void inspect(Canvas& canvas, int x, int y);

    // The solution and the tree's labels, for the title.
    std::string treeLabel() const { return tree_.label(); }
    bool hasSolution() const { return solution_ != nullptr; }

private:
    struct Layer {
        TreePlugin* plugin = nullptr;
        void* scene = nullptr;
        Image image;
        Slot slot = Slot::Tree;
    };
    std::vector<Layer*> layersFor(View view);

    TreePlugin& tree_;
    TreePlugin* solution_;
    int threads_, size_;
    Layer treeLayer_, solutionLayer_;
    std::filesystem::path scenePath_;
    RtSceneInfo info_{};
    int width_ = 0, height_ = 0;
    std::optional<Image> reference_;
    std::string referenceWhy_;
    bool referenceUploaded_ = false;
    View view_ = View::Tree;
    RenderJob job_;
    std::vector<Layer*> active_;
    int scale_ = 1;
    bool frameDone_ = false, reported_ = false;
    std::chrono::steady_clock::time_point frameStart_;
    double lastFullSeconds_ = 0, lastFullMrays_ = 0, lastFrameSeconds_ = 0;
};

}  // namespace rt::preview
