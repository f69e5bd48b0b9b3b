// rt-preview: the live preview. Renders a scene with a tree, band by band on every core through
// the same rt::render and rt::forEachBand as ./rt render, and shows it 1:1 in a GLFW window, beside
// the solution, the reference image or a heat map of their difference.
//
//   rt-preview [SCENE] [--tree starter|solution|PATH] [--view V] [--size N] [--threads N]
//   rt-preview SCENE --screenshot FILE.png [--headless]    render until complete, save, exit
//   rt-preview --bench [SCENE...] [--frames N]              frame times, through OSMesa
//
// Exit status: 0 done, 1 bad command line, 2 bad scene, 3 screenshot not written,
// 4 the tree does not build or load, 5 no display, 6 a benchmark target not met.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <csignal>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "canvas.hpp"
#include "gl_context.hpp"
#include "preview.hpp"
#include "rt/image_io.hpp"
#include "rt/schedule.hpp"
#include "session.hpp"
#include "tree_plugin.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace rt::preview {

int nextCoarseScale(int scale, double lastMovingFrameSeconds)
{
    if (scale <= 0) return 4;  // a quarter of the size each way: 1/16 of the rays
    if (lastMovingFrameSeconds > 0.040 && scale < 16) return scale * 2;
    if (lastMovingFrameSeconds < 0.008 && scale > 4) return scale / 2;
    return scale;
}

namespace {

const char* const kHelp = R"(rt-preview controls
  H              this help
  N / P          next / previous scene of the scene's folder (the scene reloads by itself when its file changes)
  R              rebuild the tree and load it again, in place
  1              the tree's image          2  the solution's image      3  the reference image
  4              heat map tree vs solution 5  heat map tree vs reference
                 (heat map: black = the same 8-bit value, dark red = one level apart, yellow to white = far apart)
  left drag      orbit about the scene     right or middle drag (or shift + left)  pan
  scroll         zoom                      C  back to the scene's camera
  click          inspect the pixel: the ray, the object hit and t, for the tree and the solution
  S              save a screenshot (preview-SCENE-N.png in the current folder)
  Q / Esc        quit
)";

struct Options {
    std::vector<std::string> scenes;
    std::string tree;
    std::string screenshot;
    std::string view = "tree";
    bool headless = false, bench = false;
    int size = 0, threads = 0, frames = 30;
};

std::vector<fs::path> scenesBeside(const fs::path& scene)
{
    std::vector<fs::path> all;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(scene.parent_path().empty() ? "." : scene.parent_path(), ec))
        if (entry.path().extension() == ".json") all.push_back(entry.path());
    std::sort(all.begin(), all.end());
    return all;
}

std::optional<fs::file_time_type> modified(const fs::path& p)
{
    std::error_code ec;
    const auto t = fs::last_write_time(p, ec);
    if (ec) return std::nullopt;
    return t;
}

bool save(const std::string& path, const Image& image)
{
    try {
        writeImage(path, image);
        std::fprintf(stderr, "rt-preview: saved %s\n", path.c_str());
        return true;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rt-preview: %s\n", e.what());
        return false;
    }
}

// The window: the session on screen, and the mouse and keys that steer it.
class Window {
public:
    Window(Session& session, TreePlugin& tree, const Options& options) :
        session_(session), tree_(tree), options_(options),
        context_(session.width(), session.height(), "rt-preview"), canvas_()
    {
        GLFWwindow* w = context_.window();
        glfwSetWindowUserPointer(w, this);
        glfwSetKeyCallback(w, [](GLFWwindow* win, int key, int, int action, int) {
            if (action == GLFW_PRESS) self(win).onKey(key);
        });
        glfwSetMouseButtonCallback(w, [](GLFWwindow* win, int button, int action, int mods) {
            self(win).onButton(button, action, mods);
        });
        glfwSetCursorPosCallback(w, [](GLFWwindow* win, double x, double y) { self(win).onCursor(x, y); });
        glfwSetScrollCallback(w, [](GLFWwindow* win, double, double dy) { self(win).onScroll(dy); });
    }

    // Runs until the window closes, or with a screenshot path, until the first full frame is on
    // screen and saved. Returns the exit status.
    int run()
    {
        GLFWwindow* w = context_.window();
        sceneTime_ = modified(session_.scenePath());
        session_.startFrame(canvas_, 1);
        if (options_.screenshot.empty()) std::fputs("rt-preview: press H for the controls\n", stdout);
        auto lastSceneCheck = Clock::now();
        while (!glfwWindowShouldClose(w)) {
            glfwWaitEventsTimeout(session_.job().running() || moving_ ? 0.005 : 0.1);
            const auto now = Clock::now();
            finishRebuild();

            if (now - lastSceneCheck > std::chrono::milliseconds(400)) {
                lastSceneCheck = now;
                const auto t = modified(session_.scenePath());
                if (t && t != sceneTime_) {
                    sceneTime_ = t;
                    std::fprintf(stderr, "rt-preview: %s changed, reloading\n", session_.scenePath().c_str());
                    openScene(session_.scenePath(), true);
                }
            }

            // While the camera moves: one coarse frame at a time, each with the newest camera.
            if (cameraMoved_ && !(session_.job().running() && session_.scale() > 1)) {
                cameraMoved_ = false;
                session_.startFrame(canvas_, coarseScale_);
            }
            bool redraw = session_.pump(canvas_) || dirty_;
            if (session_.frameDone() && session_.scale() > 1 && !coarseTimed_) {
                coarseTimed_ = true;
                coarseScale_ = nextCoarseScale(coarseScale_, session_.lastFrameSeconds());
            }
            // Refine once the camera has rested for a moment.
            if (moving_ && !cameraMoved_ && !session_.job().running() && now - lastMove_ > std::chrono::milliseconds(150)) {
                moving_ = false;
                session_.startFrame(canvas_, 1);
            }
            if (redraw) {
                dirty_ = false;
                int fw = 0, fh = 0;
                glfwGetFramebufferSize(w, &fw, &fh);
                session_.draw(canvas_, fh);
                if (!options_.screenshot.empty() && session_.frameDone() && session_.scale() == 1) {
                    glReadBuffer(GL_BACK);
                    const bool ok = save(options_.screenshot, canvas_.readBack(session_.width(), session_.height(), fh));
                    glfwSwapBuffers(w);
                    return ok ? 0 : 3;
                }
                glfwSwapBuffers(w);
                updateTitle();
            }
            if (!options_.screenshot.empty() && session_.job().finished() && !session_.frameDone() &&
                !session_.job().error().empty())
                return 4;
        }
        return 0;
    }

private:
    static Window& self(GLFWwindow* w) { return *static_cast<Window*>(glfwGetWindowUserPointer(w)); }

    void updateTitle()
    {
        char title[512];
        std::snprintf(title, sizeof title, "%s | tree %s | %s | %s", session_.sceneName().c_str(),
                      session_.treeLabel().c_str(), viewName(session_.view()),
                      session_.lastFullFrameSeconds() > 0 ? "" : "rendering");
        std::string t = title;
        if (session_.lastFullFrameSeconds() > 0) {
            char timing[128];
            std::snprintf(timing, sizeof timing, "%.1f ms, %.1f Mrays/s", session_.lastFullFrameSeconds() * 1e3,
                          session_.lastFullFrameMrays());
            t += timing;
        }
        if (session_.scale() > 1) {
            char moving[64];
            std::snprintf(moving, sizeof moving, " (moving: 1/%d, %.0f ms a frame)", session_.scale(),
                          session_.lastFrameSeconds() * 1e3);
            t += moving;
        }
        if (rebuilding_.valid()) t += " | rebuilding the tree...";
        glfwSetWindowTitle(context_.window(), t.c_str());
    }

    void openScene(const fs::path& path, bool keepCamera)
    {
        try {
            session_.open(path, keepCamera);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "rt-preview: %s\n", e.what());
            // The old scene stays; its frame was cancelled only if loading got that far.
        }
        sceneTime_ = modified(session_.scenePath());
        context_.resize(session_.width(), session_.height());
        moving_ = cameraMoved_ = false;
        session_.startFrame(canvas_, 1);
        dirty_ = true;
    }

    void nextScene(int step)
    {
        const auto all = scenesBeside(session_.scenePath());
        if (all.empty()) return;
        auto it = std::find(all.begin(), all.end(), session_.scenePath());
        long i = it == all.end() ? 0 : long(it - all.begin());
        i = (i + step + long(all.size())) % long(all.size());
        std::fprintf(stderr, "rt-preview: %s\n", all[std::size_t(i)].c_str());
        openScene(all[std::size_t(i)], false);
    }

    // R: the build runs on its own thread while the old tree keeps rendering and the window
    // keeps answering; the new module is swapped in when the build is done (finishRebuild).
    void rebuild()
    {
        if (rebuilding_.valid()) {
            std::fprintf(stderr, "rt-preview: a rebuild is already running\n");
            return;
        }
        std::fprintf(stderr, "rt-preview: rebuilding %s ...\n", tree_.label().c_str());
        rebuilding_ = std::async(std::launch::async, [this]() -> std::string {
            try {
                tree_.build();
                return {};
            } catch (const std::exception& e) {
                return e.what();
            }
        });
        updateTitle();
    }

    void finishRebuild()
    {
        if (!rebuilding_.valid() || rebuilding_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
        const std::string error = rebuilding_.get();
        if (!error.empty()) {
            std::fprintf(stderr, "rt-preview: %s\n(the tree that was loaded stays)\n", error.c_str());
            updateTitle();
            return;
        }
        // The old module's scenes must go before the module does.
        const Orbit orbit = session_.orbit;
        const View view = session_.view();
        session_.close();
        try {
            tree_.load();
            std::fprintf(stderr, "rt-preview: %s rebuilt and loaded\n", tree_.label().c_str());
        } catch (const std::exception& e) {
            std::fprintf(stderr, "rt-preview: %s\n(the tree that was loaded stays)\n", e.what());
        }
        openScene(session_.scenePath(), false);
        session_.orbit = orbit;
        session_.select(view);
        session_.startFrame(canvas_, 1);
    }

    void onKey(int key)
    {
        switch (key) {
        case GLFW_KEY_H: std::fputs(kHelp, stdout); std::fflush(stdout); break;
        case GLFW_KEY_N: nextScene(1); break;
        case GLFW_KEY_P: nextScene(-1); break;
        case GLFW_KEY_R: rebuild(); break;
        case GLFW_KEY_1: case GLFW_KEY_2: case GLFW_KEY_3: case GLFW_KEY_4: case GLFW_KEY_5: {
            static const View views[] = {View::Tree, View::Solution, View::Reference, View::DiffSolution, View::DiffReference};
            const View v = views[key - GLFW_KEY_1];
            const std::string why = session_.select(v);
            if (!why.empty()) {
                std::fprintf(stderr, "rt-preview: no %s view: %s\n", viewName(v), why.c_str());
                break;
            }
            if (v == View::DiffReference || v == View::Reference) {
                const Orbit home = Orbit::fromScene(session_.info());
                if (session_.orbit.eye != home.eye || session_.orbit.look != home.look)
                    std::fprintf(stderr, "rt-preview: the reference image is of the scene's own camera (C goes back to it)\n");
            }
            session_.startFrame(canvas_, 1);
            dirty_ = true;
            break;
        }
        case GLFW_KEY_C:
            session_.resetCamera();
            session_.startFrame(canvas_, 1);
            break;
        case GLFW_KEY_S: {
            int fw = 0, fh = 0;
            glfwGetFramebufferSize(context_.window(), &fw, &fh);
            // What is on screen, drawn again into the back buffer and read there: reading the
            // front buffer gave black under Xvfb. The drawing is the same, so are the pixels.
            session_.pump(canvas_);
            session_.draw(canvas_, fh);
            glReadBuffer(GL_BACK);
            const std::string name = "preview-" + session_.sceneName() + "-" + std::to_string(++shots_) + ".png";
            save(name, canvas_.readBack(session_.width(), session_.height(), fh));
            glfwSwapBuffers(context_.window());
            break;
        }
        case GLFW_KEY_Q: case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(context_.window(), GLFW_TRUE); break;
        default: break;
        }
    }

    void onButton(int button, int action, int mods)
    {
        double x = 0, y = 0;
        glfwGetCursorPos(context_.window(), &x, &y);
        if (action == GLFW_PRESS) {
            dragButton_ = (button == GLFW_MOUSE_BUTTON_LEFT && (mods & GLFW_MOD_SHIFT)) ? GLFW_MOUSE_BUTTON_RIGHT : button;
            pressX_ = lastX_ = x;
            pressY_ = lastY_ = y;
            dragged_ = false;
            return;
        }
        if (action == GLFW_RELEASE && button == GLFW_MOUSE_BUTTON_LEFT && !dragged_ && dragButton_ == GLFW_MOUSE_BUTTON_LEFT)
            session_.inspect(canvas_, int(std::floor(x)), int(std::floor(y)));
        dragButton_ = -1;
    }

    void onCursor(double x, double y)
    {
        if (dragButton_ < 0) return;
        if (!dragged_ && std::hypot(x - pressX_, y - pressY_) < 3) return;  // a click may wobble
        dragged_ = true;
        const double dx = x - lastX_, dy = y - lastY_;
        lastX_ = x;
        lastY_ = y;
        if (dragButton_ == GLFW_MOUSE_BUTTON_LEFT)
            session_.orbit.rotate(dx, dy, session_.height());
        else
            session_.orbit.pan(dx, dy, session_.height());
        moved();
    }

    void onScroll(double dy)
    {
        session_.orbit.zoom(dy);
        moved();
    }

    void moved()
    {
        cameraMoved_ = moving_ = true;
        coarseTimed_ = false;
        lastMove_ = Clock::now();
    }

    Session& session_;
    TreePlugin& tree_;
    const Options& options_;
    WindowContext context_;
    Canvas canvas_;
    std::optional<fs::file_time_type> sceneTime_;
    std::future<std::string> rebuilding_;
    bool dirty_ = true, cameraMoved_ = false, moving_ = false, coarseTimed_ = false, dragged_ = false;
    int coarseScale_ = nextCoarseScale(0, 0), dragButton_ = -1, shots_ = 0;
    double pressX_ = 0, pressY_ = 0, lastX_ = 0, lastY_ = 0;
    Clock::time_point lastMove_;
};

int runHeadless(Session& session, const Options& options, const std::vector<fs::path>& benchScenes)
{
    HeadlessContext context(session.width(), session.height());
    Canvas canvas;
    if (options.bench) return runBench(session, canvas, benchScenes, options.frames, context.renderer());
    session.startFrame(canvas, 1);
    session.job().wait();
    session.pump(canvas);
    if (!session.frameDone()) return 4;
    session.draw(canvas, session.height());
    return save(options.screenshot, canvas.readBack(session.width(), session.height(), session.height())) ? 0 : 3;
}

// A tree's render() runs inside this process: when it crashes, say where the crash came from
// before the process dies, rather than leave a student with a bare "Segmentation fault".
// Only async-signal-safe calls here.
void onCrash(int signal)
{
    static const char message[] =
        "\nrt-preview: the process crashed while rendering (a fatal signal). The usual cause is the tree's own code:\n"
        "  reading outside an array, or dividing an integer by zero, in intersect.cpp or trace.cpp.\n"
        "  ./rt render SCENE --tree TREE renders the same scene outside the preview.\n";
    const ssize_t ignored = ::write(STDERR_FILENO, message, sizeof message - 1);
    static_cast<void>(ignored);
    std::signal(signal, SIG_DFL);
    std::raise(signal);
}

}  // namespace
}  // namespace rt::preview

int main(int argc, char** argv)
{
    using namespace rt::preview;
    const fs::path sourceDir = RT_SOURCE_DIR;
    // The build folder is where this binary lives: the tree modules are built beside it.
    std::error_code ec;
    fs::path buildDir = fs::read_symlink("/proc/self/exe", ec).parent_path();
    if (ec) buildDir = fs::absolute(argv[0]).parent_path();
    const bool haveSolution = fs::exists(sourceDir / "solution" / "intersect.cpp");

    CLI::App app{"rt-preview: the live preview of a tree's raytracer, beside the solution"};
    Options options;
    options.tree = haveSolution ? "solution" : "starter";
    app.add_option("scene", options.scenes, "scene file (JSON); default scenes/one_sphere.json; with --bench, the scenes to time (default all)");
    app.add_option("--tree", options.tree, "starter, solution or the folder of a tree (default: solution, or starter in a handout)");
    app.add_option("--screenshot", options.screenshot, "render until complete, save what the window shows to this PNG, exit");
    app.add_flag("--headless", options.headless, "draw off-screen through OSMesa, no window (needs --screenshot or --bench)");
    app.add_option("--size", options.size, "override the scene's image size with SIZE x SIZE")->check(CLI::Range(2, 8192));
    app.add_option("--view", options.view, "tree, solution, reference, diff (tree vs solution) or diff-reference");
    app.add_option("-t,--threads", options.threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
    app.add_flag("--bench", options.bench, "print full and moving frame times of the scenes (OSMesa, no window needed)");
    app.add_option("--frames", options.frames, "full frames per scene in --bench")->check(CLI::Range(1, 10000));
    CLI11_PARSE(app, argc, argv);
    for (int signal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL}) std::signal(signal, onCrash);

    if (options.headless && options.screenshot.empty() && !options.bench) {
        std::cerr << "rt-preview: --headless has no window to show: give --screenshot FILE.png (or --bench)\n";
        return 1;
    }
    if (!options.bench && options.scenes.size() > 1) {
        std::cerr << "rt-preview: one scene at a time (N and P switch scenes in the window)\n";
        return 1;
    }
    // Before building or loading anything: a window that cannot open should say so at once.
    if (!options.headless && !options.bench)
        if (const std::string why = missingDisplay(); !why.empty()) {
            std::cerr << "rt-preview: " << why << '\n';
            return 5;
        }
    const std::optional<View> view = parseView(options.view);
    if (!view) {
        std::cerr << "rt-preview: --view " << options.view << ": expected tree, solution, reference, diff or diff-reference\n";
        return 1;
    }
    std::vector<fs::path> scenes;
    for (const std::string& s : options.scenes) scenes.emplace_back(s);
    if (scenes.empty()) {
        if (options.bench)
            scenes = scenesBeside(sourceDir / "scenes" / "one_sphere.json");
        else
            scenes.push_back(sourceDir / "scenes" / "one_sphere.json");
    }
    for (const fs::path& s : scenes)
        if (!fs::is_regular_file(s)) {
            std::cerr << "rt-preview: " << s.string() << ": no such scene file\n";
            return 2;
        }

    std::unique_ptr<TreePlugin> tree, solution;
    try {
        tree = std::make_unique<TreePlugin>(options.tree, buildDir, sourceDir);
        if (haveSolution) solution = std::make_unique<TreePlugin>("solution", buildDir, sourceDir);
    } catch (const std::exception& e) {
        std::cerr << "rt-preview: " << e.what() << '\n';
        return 4;
    }

    Session session(*tree, solution.get(), options.threads, options.size);
    try {
        session.open(scenes.front());
    } catch (const std::exception& e) {
        std::cerr << "rt-preview: " << e.what() << '\n';
        return 2;
    }
    if (const std::string why = session.select(*view); !why.empty()) {
        std::cerr << "rt-preview: no " << options.view << " view: " << why << '\n';
        return 1;
    }

    try {
        if (options.headless || options.bench) return runHeadless(session, options, scenes);
        Window window(session, *tree, options);
        return window.run();
    } catch (const DisplayError& e) {
        std::cerr << "rt-preview: " << e.what() << '\n';
        return 5;
    } catch (const std::exception& e) {
        std::cerr << "rt-preview: " << e.what() << '\n';
        return 4;
    }
}
