// rt-preview: the live preview. Renders a scene with a tree in a render server (a child process
// that runs the tree's code, row by row on every core through the same rt::render and
// rt::forEachBand as ./rt render), and shows it 1:1 in a GLFW window, beside the solution, the
// reference image or a heat map of their difference, with an interface drawn by Dear ImGui.
//
//   rt-preview [SCENE] [--tree starter|solution|PATH] [--view V] [--size N] [--threads N]
//   rt-preview SCENE --screenshot FILE.png [--headless]     render until complete, save the image, exit
//   rt-preview SCENE --screenshot-ui FILE.png [--headless]  the same with the interface
//   rt-preview --bench [SCENE...] [--frames N]               frame times, through OSMesa
//   rt-preview --bench-mesh N                                the same on a generated mesh of N triangles
//   rt-preview SCENE... --grade [--view diff|diff-reference]  each scene's grade, one line each, no window
//
// Exit status: 0 done, 1 bad command line, 2 bad scene, 3 screenshot not written,
// 4 the tree does not build or render, 5 no display, 6 a benchmark target not met.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <csignal>

#include <CLI/CLI.hpp>
#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>

#include "canvas.hpp"
#include "frame_policy.hpp"
#include "gl_context.hpp"
#include "imgui_gl.hpp"
#include "interface.hpp"
#include "preview.hpp"
#include "render_process.hpp"
#include "rt/image_io.hpp"
#include "rt/scene.hpp"
#include "session.hpp"
#include "tree_plugin.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace rt::preview {

namespace {

const char* const kHelp = R"(rt-preview controls
  H              this help
  N / P          next / previous scene of the scene's folder (the scene reloads by itself when its file changes)
  R              rebuild the tree and restart its render server
  1              the tree's image          2  the solution's image      3  the reference image
  4              heat map tree vs solution 5  heat map tree vs reference
                 (heat map: black = the same bytes, blue = within the grader's 0.02, red to white = over it)
  left drag      orbit about the scene     right or middle drag (or shift + left)  pan
  scroll         zoom                      C  back to the scene's camera
  click          inspect the pixel: the ray, the object hit and t, for the tree and the solution
  S              save a screenshot (preview-SCENE-N.png, and -window.png with the interface)
  Q / Esc        quit
)";

struct Options {
    std::vector<std::string> scenes;
    std::string tree;
    std::string screenshot, screenshotUi;
    std::string view = "tree";
    bool headless = false, bench = false, grade = false;
    int size = 0, threads = 0, frames = 30;
    long benchMesh = 0;
    double timeLimit = 3;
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

// The generated torus knot of about `triangles` triangles (scenes/meshes/make_mesh.py) and a
// scene that frames it, made in `dir` the first time (as the lab's benchmark makes them).
fs::path generatedMeshScene(const fs::path& sourceDir, const fs::path& dir, long triangles)
{
    fs::create_directories(dir);
    const std::string name = "knot_" + std::to_string(triangles);
    const fs::path obj = dir / (name + ".obj"), scene = dir / (name + ".json");
    if (!fs::exists(obj)) {
        std::fprintf(stderr, "rt-preview: generating %s ...\n", obj.c_str());
        const fs::path tmp = obj.string() + ".tmp";
        const std::string command = "python3 '" + (sourceDir / "scenes" / "meshes" / "make_mesh.py").string() + "' " +
                                    std::to_string(triangles) + " > '" + tmp.string() + "'";
        if (std::system(command.c_str()) != 0) {
            fs::remove(tmp);
            throw std::runtime_error("could not generate " + obj.string() + ": " + command + " failed");
        }
        fs::rename(tmp, obj);
    }
    std::ofstream(scene) << "{\"description\": \"A generated torus knot (scenes/meshes/make_mesh.py " << triangles << ")\",\n"
                            " \"image\": {\"width\": 512, \"height\": 512},\n"
                            " \"camera\": {\"eye\": [0, 0.6, 4.5], \"target\": [0, 0, 0], \"up\": [0, 1, 0], \"half_angle\": 25},\n"
                            " \"light\": {\"position\": [3, 4, 6]}, \"background\": [0.1, 0.1, 0.15],\n"
                            " \"meshes\": [{\"file\": \"" << obj.filename().string() << "\", \"color\": [0.8, 0.7, 0.4]}]}\n";
    return scene;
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

// Builds a tree on a thread of its own, so that the window keeps drawing its progress.
class Builder {
public:
    ~Builder()
    {
        if (thread_.joinable()) thread_.join();
    }
    bool running() const { return thread_.joinable(); }
    void start(TreePlugin& tree)
    {
        if (running()) return;
        done_ = false;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            progress_ = BuildProgress{};
            error_.clear();
        }
        thread_ = std::thread([this, &tree] {
            std::string error;
            try {
                tree.build([this](const std::string& line) {
                    std::lock_guard<std::mutex> lock(mutex_);
                    progress_.read(line);
                });
            } catch (const std::exception& e) {
                error = e.what();
            }
            std::lock_guard<std::mutex> lock(mutex_);
            error_ = error;
            done_ = true;
        });
    }
    // When the build has finished: true, with the error (empty when it built).
    bool finished(std::string& error)
    {
        if (!running() || !done_.load()) return false;
        thread_.join();
        std::lock_guard<std::mutex> lock(mutex_);
        error = error_;
        return true;
    }
    BuildProgress progress()
    {
        std::lock_guard<std::mutex> lock(mutex_);
        return progress_;
    }

private:
    std::thread thread_;
    std::atomic<bool> done_{false};
    std::mutex mutex_;
    BuildProgress progress_;
    std::string error_;
};

// The preview without its window: what it shows, and the one place where what the person asked
// for, the scene's load, the tree's build and the render servers' rows change it. The window
// and --headless both drive one, a step at a time:
//   step(actions): apply the keys, mouse and buttons; take a finished load or build; look at
//                  the scene file; start the frame the frame policy calls for; take the rows.
class Preview {
public:
    Preview(Session& session, TreePlugin& tree) : session_(session), tree_(tree)
    {
        watched_ = session_.shownPath();
        scenes_ = scenesBeside(watched_);
        sceneTime_ = modified(watched_);
        if (session_.hasScene()) policy_.changed();
    }

    Session& session() { return session_; }
    Canvas& canvas() { return *canvas_; }
    void setCanvas(Canvas& canvas) { canvas_ = &canvas; }
    const BuildState& build() const { return build_; }
    const std::vector<fs::path>& scenes() const { return scenes_; }
    // Work in progress that the window should draw often for (60 times a second). A scene that
    // only loads is drawn 10 times a second, as an idle window is: its timer needs no more, and
    // the loads need the cores.
    bool busy() const
    {
        return session_.rendering() || builder_.running() || policy_.pending() || session_.inspection().active;
    }

    void step(const Actions& a)
    {
        const auto now = Clock::now();
        apply(a, now);
        finishBuild();
        watchScene(now);
        if (session_.update()) loaded();
        // What to render: the frame policy's state alone decides, once there is a scene (the
        // open one stays live while the next one loads).
        if (session_.hasScene()) {
            const int scale = policy_.next(now, session_.rendering(), session_.scale(), session_.frameSeconds());
            if (scale > 0) session_.startFrame(*canvas_, scale);
        }
        const bool wasRendering = session_.rendering();
        session_.pump(*canvas_);
        if (wasRendering && !session_.rendering() && session_.frameDone()) frameFinished();
        report();
    }

    // R: the build runs on its own thread while the old server keeps rendering; the new
    // module's server takes over when the build is done (finishBuild).
    void rebuild()
    {
        if (builder_.running()) {
            // The sources may have changed after this build read them: build again after it.
            std::fprintf(stderr, "rt-preview: a build is running; the tree is built again after it\n");
            rebuildAgain_ = true;
            return;
        }
        std::fprintf(stderr, "rt-preview: rebuilding %s ...\n", tree_.label().c_str());
        builder_.start(tree_);
        build_.building = true;
    }

    // The frame is complete at full size (or has failed): a screenshot may be taken.
    bool settled() const
    {
        return session_.hasScene() && !session_.loading() && !builder_.running() && !policy_.pending() && !session_.rendering() &&
               session_.scale() == 1 && (session_.frameDone() || session_.frameFailed());
    }

private:
    void apply(const Actions& a, Clock::time_point now)
    {
        if (a.help) {
            std::fputs(kHelp, stdout);
            std::fflush(stdout);
        }
        if (a.view) selectView(*a.view);
        if (a.sceneStep != 0) nextScene(a.sceneStep);
        if (a.scene) open(*a.scene, false);
        if (a.rebuild) rebuild();
        if (!session_.hasScene()) return;  // no camera to move yet
        if (a.resetCamera) {
            session_.resetCamera();
            policy_.changed();
        }
        for (const Actions::Move& m : a.moves) {
            if (m.kind == Actions::Move::Orbit) session_.orbit.rotate(m.dx, m.dy, m.size);
            else if (m.kind == Actions::Move::Pan) session_.orbit.pan(m.dx, m.dy, m.size);
            else session_.orbit.zoom(m.dy);
        }
        if (!a.moves.empty()) policy_.moved(now);
        if (a.inspect) session_.inspect(a.inspect->first, a.inspect->second);
    }

    void selectView(View v)
    {
        const std::string why = session_.select(v);
        if (!why.empty()) {
            std::fprintf(stderr, "rt-preview: no %s view: %s\n", viewName(v), why.c_str());
            return;
        }
        if (session_.hasScene() && (v == View::DiffReference || v == View::Reference)) {
            const Orbit home = Orbit::fromScene(session_.info());
            if (session_.orbit.eye != home.eye || session_.orbit.look != home.look)
                std::fprintf(stderr, "rt-preview: the reference image is of the scene's own camera (C goes back to it)\n");
        }
        policy_.changed();
    }

    void open(const fs::path& path, bool keepCamera)
    {
        std::fprintf(stderr, "rt-preview: loading %s\n", path.string().c_str());
        session_.open(path, keepCamera);
        watched_ = path;
        sceneTime_ = modified(path);
    }

    // A load has finished: its first frame, or its error (the scene that was open stays).
    void loaded()
    {
        if (!session_.loadError().empty()) {
            std::fprintf(stderr, "rt-preview: %s\n", session_.loadError().c_str());
            return;
        }
        std::fprintf(stderr, "rt-preview: %s loaded\n", session_.sceneName().c_str());
        firstFrameSaid_ = false;
        policy_.changed();
    }

    void watchScene(Clock::time_point now)
    {
        if (now - lastSceneCheck_ < std::chrono::milliseconds(400) || session_.loadPending()) return;
        lastSceneCheck_ = now;
        const auto t = modified(watched_);
        if (!t || t == sceneTime_) return;
        std::fprintf(stderr, "rt-preview: %s changed, reloading\n", watched_.c_str());
        open(watched_, true);
    }

    void nextScene(int step)
    {
        if (scenes_.empty()) return;
        auto it = std::find(scenes_.begin(), scenes_.end(), session_.shownPath());
        long i = it == scenes_.end() ? 0 : long(it - scenes_.begin());
        const long n = long(scenes_.size());
        i = ((i + step) % n + n) % n;
        open(scenes_[std::size_t(i)], false);
    }

    void finishBuild()
    {
        if (builder_.running()) build_.progress = builder_.progress();
        std::string error;
        if (!builder_.finished(error)) return;
        build_.building = false;
        if (rebuildAgain_) {
            rebuildAgain_ = false;
            rebuild();
            return;
        }
        build_.setError(error);
        if (!error.empty()) {
            std::printf("rt-preview: %s\n(the tree that was loaded stays)\n", error.c_str());
            std::fflush(stdout);
            return;
        }
        std::fprintf(stderr, "rt-preview: %s built; its render server restarts\n", tree_.label().c_str());
        session_.treeProcess().setModule(tree_.modulePath());
        session_.restartTree();
        firstFrameSaid_ = false;
        policy_.changed();
    }

    void frameFinished()
    {
        policy_.finished(session_.scale(), session_.frameSeconds());
        if (session_.scale() == 1 && !firstFrameSaid_) {
            firstFrameSaid_ = true;
            std::fprintf(stderr, "rt-preview: %s, %s: a full frame in %.1f ms (%.1f Mrays/s)\n", session_.sceneName().c_str(),
                         viewTitle(session_.view()), session_.renderSeconds() * 1e3, session_.frameMrays());
        }
    }

    // What the panel reports, also printed, once each: a terminal (or a test) reads it there.
    void report()
    {
        const std::string failure = session_.frameFailed() ? session_.failure() : std::string();
        if (failure != lastFailure_) {
            lastFailure_ = failure;
            if (!failure.empty()) {
                std::printf("rt-preview: %s\n", failure.c_str());
                std::fflush(stdout);
            }
        }
        if (session_.inspectionChanged()) {
            std::printf("\n%s", Interface::inspectionText(session_).c_str());
            std::fflush(stdout);
        }
    }

    Session& session_;
    TreePlugin& tree_;
    Canvas* canvas_ = nullptr;
    BuildState build_;
    Builder builder_;
    FramePolicy policy_;
    std::vector<fs::path> scenes_;
    fs::path watched_;  // the scene file last asked for: it loads again when it changes
    std::optional<fs::file_time_type> sceneTime_;
    Clock::time_point lastSceneCheck_ = Clock::now();
    std::string lastFailure_;
    bool firstFrameSaid_ = false, rebuildAgain_ = false;
};

// The interface over the image, one ImGui frame, into the current framebuffer.
class Overlay {
public:
    Overlay()
    {
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGuiIO& io = ImGui::GetIO();
        io.IniFilename = nullptr;  // no imgui.ini in the student's folder
        ImGui::StyleColorsDark();
        renderer_ = std::make_unique<ImGuiRenderer>();
    }
    ~Overlay()
    {
        renderer_.reset();
        ImGui::DestroyContext();
    }
    Overlay(const Overlay&) = delete;
    Overlay& operator=(const Overlay&) = delete;

    // The image and the interface over it. Without a window, the mouse is nowhere.
    Actions draw(Preview& preview, int fbWidth, int fbHeight, bool headless)
    {
        Session& session = preview.session();
        int width = 0, height = 0;
        imageSize(session, width, height);
        area_ = Interface::imageArea(width, height, fbWidth, fbHeight, scale_);
        glViewport(0, 0, fbWidth, fbHeight);
        glClearColor(0.12f, 0.12f, 0.12f, 1.0f);
        glClear(GL_COLOR_BUFFER_BIT);
        if (session.hasScene()) session.draw(preview.canvas(), area_, fbHeight);
        ImGuiIO& io = ImGui::GetIO();
        if (headless || fixedMouse_) {
            io.DisplaySize = ImVec2(float(fbWidth), float(fbHeight));
            io.DeltaTime = 1.0f / 60.0f;
            io.MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
        }
        ImGui::NewFrame();
        const Actions actions = interface_.build(session, preview.build(), preview.scenes(), area_, scale_, fbWidth, fbHeight);
        ImGui::Render();
        renderer_->draw(ImGui::GetDrawData(), fbWidth, fbHeight);
        return actions;
    }

    const Canvas::Area& area() const { return area_; }
    double scale() const { return scale_; }
    // The image's size; before the first scene has loaded, the scenes' usual 512 x 512.
    static void imageSize(Session& session, int& width, int& height)
    {
        width = session.hasScene() ? session.width() : 512;
        height = session.hasScene() ? session.height() : 512;
    }
    // Screenshots of the interface: the same panel whatever the mouse does.
    void fixMouse(bool fixed) { fixedMouse_ = fixed; }

private:
    std::unique_ptr<ImGuiRenderer> renderer_;
    Interface interface_;
    Canvas::Area area_;
    double scale_ = 1;
    bool fixedMouse_ = false;
};

// The window: the preview on screen. Its loop, as in GLFW's examples:
//   poll the events (the callbacks only note what was asked for, in input_)
//   -> step the preview (apply it, start the frame the state calls for, take the rows)
//   -> draw the image and the panel (the panel's buttons are the next step's input) -> swap.
class Window {
public:
    Window(Preview& preview, const Options& options) : preview_(preview), options_(options), context_(windowWidth(preview), windowHeight(preview), "rt-preview")
    {
        GLFWwindow* w = context_.window();
        glfwSetWindowUserPointer(w, this);
        // Installed before ImGui's, which call these after their own.
        glfwSetKeyCallback(w, [](GLFWwindow* win, int key, int, int action, int) {
            if (action == GLFW_PRESS) self(win).onKey(key);
        });
        glfwSetMouseButtonCallback(w, [](GLFWwindow* win, int button, int action, int mods) {
            self(win).onButton(button, action, mods);
        });
        glfwSetCursorPosCallback(w, [](GLFWwindow* win, double x, double y) { self(win).onCursor(x, y); });
        glfwSetScrollCallback(w, [](GLFWwindow* win, double, double dy) { self(win).onScroll(dy); });
        canvas_ = std::make_unique<Canvas>();
        overlay_ = std::make_unique<Overlay>();
        ImGui_ImplGlfw_InitForOpenGL(w, true);
        overlay_->fixMouse(!options_.screenshotUi.empty());
        preview_.setCanvas(*canvas_);
        sized_ = preview_.session().hasScene();
    }
    ~Window()
    {
        ImGui_ImplGlfw_Shutdown();
        overlay_.reset();
        canvas_.reset();
    }

    // Runs until the window closes, or with a screenshot path, until the frame is complete
    // and saved. Returns the exit status.
    int run()
    {
        GLFWwindow* w = context_.window();
        const bool screenshotting = !options_.screenshot.empty() || !options_.screenshotUi.empty();
        if (!screenshotting) std::fputs("rt-preview: press H for the controls\n", stdout);
        int settledFrames = 0;
        while (!glfwWindowShouldClose(w)) {
            glfwWaitEventsTimeout(preview_.busy() ? 1.0 / 60 : 0.1);  // the servers need the cores more than the panel
            const Actions actions = std::exchange(input_, Actions{});
            preview_.step(actions);
            if (actions.quit) break;
            Session& session = preview_.session();
            if (screenshotting && !session.hasScene() && !session.loadPending()) return 2;  // the scene does not load
            if (!sized_ && session.hasScene()) {
                sized_ = true;
                fitToScene();
            }
            int fw = 0, fh = 0;
            glfwGetFramebufferSize(w, &fw, &fh);
            ImGui_ImplGlfw_NewFrame();
            input_.merge(overlay_->draw(preview_, fw, fh, false));
            if (actions.screenshot) screenshot(fw, fh);
            // A screenshot once the frame is complete, and the interface has had a few frames to settle.
            settledFrames = preview_.settled() ? settledFrames + 1 : 0;
            if (settledFrames >= 3 && screenshotting) return screenshotAndExit(fw, fh);
            glfwSwapBuffers(w);
        }
        return 0;
    }

private:
    static Window& self(GLFWwindow* w) { return *static_cast<Window*>(glfwGetWindowUserPointer(w)); }
    static void windowSize(Preview& p, int& width, int& height)
    {
        int w = 0, h = 0;
        Overlay::imageSize(p.session(), w, h);
        Interface::windowSize(w, h, width, height);
    }
    static int windowWidth(Preview& p)
    {
        int w = 0, h = 0;
        windowSize(p, w, h);
        return w;
    }
    static int windowHeight(Preview& p)
    {
        int w = 0, h = 0;
        windowSize(p, w, h);
        return h;
    }
    // The image 1:1 beside the panel, when a scene of another size has loaded.
    void fitToScene()
    {
        int w = 0, h = 0;
        windowSize(preview_, w, h);
        context_.resize(w, h);
    }

    int screenshotAndExit(int fw, int fh)
    {
        Session& session = preview_.session();
        if (!options_.screenshotUi.empty()) {
            glReadBuffer(GL_BACK);
            if (!save(options_.screenshotUi, Canvas::readBack(Canvas::Area{0, 0, fw, fh}, fh))) return 3;
        }
        if (!options_.screenshot.empty()) {
            if (!session.frameDone()) return 4;
            if (!save(options_.screenshot, session.bareImage(*canvas_))) return 3;
        }
        return session.frameDone() ? 0 : 4;
    }

    // S: the image as graded, and the window as drawn into the back buffer just now (reading
    // the front buffer gave black under Xvfb).
    void screenshot(int fw, int fh)
    {
        Session& session = preview_.session();
        // Named after the scene on screen, or, before the first has loaded, the one loading.
        const std::string name = session.hasScene() ? session.sceneName() : session.shownPath().stem().string();
        const std::string base = "preview-" + name + "-" + std::to_string(++shots_);
        glReadBuffer(GL_BACK);
        const Image window = Canvas::readBack(Canvas::Area{0, 0, fw, fh}, fh);
        if (session.hasScene()) save(base + ".png", session.bareImage(*canvas_));
        save(base + "-window.png", window);
    }

    void onKey(int key)
    {
        if (ImGui::GetIO().WantTextInput) return;
        switch (key) {
        case GLFW_KEY_H: input_.help = true; break;
        case GLFW_KEY_N: input_.sceneStep += 1; break;
        case GLFW_KEY_P: input_.sceneStep -= 1; break;
        case GLFW_KEY_R: input_.rebuild = true; break;
        case GLFW_KEY_1: case GLFW_KEY_2: case GLFW_KEY_3: case GLFW_KEY_4: case GLFW_KEY_5: {
            static const View views[] = {View::Tree, View::Solution, View::Reference, View::DiffSolution, View::DiffReference};
            input_.view = views[key - GLFW_KEY_1];
            break;
        }
        case GLFW_KEY_C: input_.resetCamera = true; break;
        case GLFW_KEY_S: input_.screenshot = true; break;
        case GLFW_KEY_Q: case GLFW_KEY_ESCAPE: input_.quit = true; break;
        default: break;
        }
    }

    // Window coordinates to the image's pixels.
    bool toPixel(double x, double y, int& px, int& py) const
    {
        const Canvas::Area& a = overlay_->area();
        int ww = 0, wh = 0, fw = 0, fh = 0;
        glfwGetWindowSize(context_.window(), &ww, &wh);
        glfwGetFramebufferSize(context_.window(), &fw, &fh);
        const double sx = ww > 0 ? double(fw) / ww : 1, sy = wh > 0 ? double(fh) / wh : 1;
        const double fx = x * sx - a.x, fy = y * sy - a.y;
        if (fx < 0 || fy < 0 || fx >= a.width || fy >= a.height) return false;
        px = int(std::floor(fx / overlay_->scale()));
        py = int(std::floor(fy / overlay_->scale()));
        return true;
    }

    void onButton(int button, int action, int mods)
    {
        double x = 0, y = 0;
        glfwGetCursorPos(context_.window(), &x, &y);
        if (action == GLFW_PRESS) {
            int px = 0, py = 0;
            if (!toPixel(x, y, px, py)) return;  // on the panel: ImGui's
            dragButton_ = (button == GLFW_MOUSE_BUTTON_LEFT && (mods & GLFW_MOD_SHIFT)) ? GLFW_MOUSE_BUTTON_RIGHT : button;
            pressX_ = lastX_ = x;
            pressY_ = lastY_ = y;
            dragged_ = false;
            return;
        }
        int px = 0, py = 0;
        if (action == GLFW_RELEASE && button == GLFW_MOUSE_BUTTON_LEFT && !dragged_ && dragButton_ == GLFW_MOUSE_BUTTON_LEFT &&
            toPixel(x, y, px, py))
            input_.inspect = std::pair{px, py};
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
        const int size = std::max(1, overlay_->area().height);
        input_.moves.push_back({dragButton_ == GLFW_MOUSE_BUTTON_LEFT ? Actions::Move::Orbit : Actions::Move::Pan, dx, dy, size});
    }

    void onScroll(double dy)
    {
        if (ImGui::GetIO().WantCaptureMouse) return;
        input_.moves.push_back({Actions::Move::Zoom, 0, dy, 0});
    }

    Preview& preview_;
    const Options& options_;
    WindowContext context_;
    std::unique_ptr<Canvas> canvas_;
    std::unique_ptr<Overlay> overlay_;
    Actions input_;  // asked for since the last step
    bool sized_ = false, dragged_ = false;
    int dragButton_ = -1, shots_ = 0;
    double pressX_ = 0, pressY_ = 0, lastX_ = 0, lastY_ = 0;
};

// --grade: each scene rendered at full size with its own camera, counted and graded as the heat
// map of the view counts it, one gradingRecord line each on stdout.
int runGrades(Session& session, Canvas& canvas, View view, const std::vector<fs::path>& scenes)
{
    int status = 0;
    for (const fs::path& path : scenes) {
        const std::string name = path.stem().string();
        try {
            session.openNow(path);
        } catch (const std::exception& e) {
            std::cerr << "rt-preview: " << e.what() << '\n';
            std::printf("rt-preview grade: scene=%s error=the scene does not load\n", name.c_str());
            status = std::max(status, 2);
            continue;
        }
        if (const std::string why = session.select(view); !why.empty()) {
            std::cerr << "rt-preview: no " << viewName(view) << " view of " << name << ": " << why << '\n';
            std::printf("rt-preview grade: scene=%s error=no %s view\n", name.c_str(), viewName(view));
            status = std::max(status, 4);
            continue;
        }
        session.startFrame(canvas, 1);
        session.waitFrame(canvas);
        const Grading& g = session.grading();
        if (!session.frameDone() || !g.valid) {
            if (!session.frameDone()) std::cerr << "rt-preview: " << session.failure() << '\n';
            std::printf("rt-preview grade: scene=%s error=%s\n", name.c_str(),
                        session.frameDone() ? "no count (the images differ in size)" : "the render failed");
            status = std::max(status, 4);
            continue;
        }
        std::printf("%s\n", gradingRecord(name, g).c_str());
        std::fflush(stdout);
    }
    return status;
}

int runHeadless(Preview& preview, const Options& options, const std::vector<fs::path>& benchScenes)
{
    Session& session = preview.session();
    int width = session.width(), height = session.height();
    if (!options.screenshotUi.empty()) Interface::windowSize(session.width(), session.height(), width, height);
    HeadlessContext context(width, height);
    Canvas canvas;
    preview.setCanvas(canvas);
    if (options.bench) return runBench(session, canvas, benchScenes, options.frames, context.renderer());
    if (options.grade) return runGrades(session, canvas, session.view(), benchScenes);
    preview.step({});  // the first frame
    session.waitFrame(canvas);
    preview.step({});
    if (!options.screenshotUi.empty()) {
        Overlay overlay;
        // The same few frames as the window draws before its screenshot: ImGui lays out a
        // window in its first frames.
        for (int k = 0; k < 4; ++k) {
            preview.step({});
            overlay.draw(preview, width, height, true);
        }
        if (!save(options.screenshotUi, Canvas::readBack(Canvas::Area{0, 0, width, height}, height))) return 3;
    }
    if (!options.screenshot.empty()) {
        if (!session.frameDone()) return 4;
        if (!save(options.screenshot, session.bareImage(canvas))) return 3;
    }
    return session.frameDone() ? 0 : 4;
}

}  // namespace
}  // namespace rt::preview

int main(int argc, char** argv)
{
    using namespace rt::preview;
    const fs::path sourceDir = RT_SOURCE_DIR;
    // The build folder is where this binary lives: the tree modules and the server are beside it.
    std::error_code ec;
    fs::path buildDir = fs::read_symlink("/proc/self/exe", ec).parent_path();
    if (ec) buildDir = fs::absolute(argv[0]).parent_path();
    const bool haveSolution = fs::exists(sourceDir / "solution" / "intersect.cpp");

    CLI::App app{"rt-preview: the live preview of a tree's raytracer, beside the solution"};
    Options options;
    options.tree = haveSolution ? "solution" : "starter";
    app.add_option("scene", options.scenes, "scene file (JSON); default scenes/one_sphere.json; with --bench, the scenes to time (default all)");
    app.add_option("--tree", options.tree, "starter, solution or the folder of a tree (default: solution, or starter in a handout)");
    app.add_option("--screenshot", options.screenshot, "render until complete, save the image as the window shows it (the bytes ./rt render writes) to this PNG, exit");
    app.add_option("--screenshot-ui", options.screenshotUi, "the same with the interface: the whole window, panel included");
    app.add_flag("--headless", options.headless, "draw off-screen through OSMesa, no window (needs --screenshot, --screenshot-ui or --bench)");
    app.add_option("--size", options.size, "override the scene's image size with SIZE x SIZE")->check(CLI::Range(2, 8192));
    app.add_option("--view", options.view, "tree, solution, reference, diff (tree vs solution) or diff-reference");
    app.add_option("-t,--threads", options.threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
    app.add_option("--time-limit", options.timeLimit, "seconds a frame of the tree may take before it is stopped as a hang (at least; default 3, or 10 x the solution's time)")
        ->check(CLI::Range(0.1, 3600.0));
    app.add_flag("--grade", options.grade,
                 "no window: render each scene given and print its count and grade as the view's heat map counts them, "
                 "one line each (--view diff, the default in the kit, or diff-reference, the default in a handout)");
    app.add_flag("--bench", options.bench, "print full and moving frame times of the scenes (OSMesa, no window needed)");
    app.add_option("--frames", options.frames, "full frames per scene in --bench")->check(CLI::Range(1, 10000));
    app.add_option("--bench-mesh", options.benchMesh,
                   "--bench on a generated torus knot of about N triangles (scenes/meshes/make_mesh.py; made once in the build folder)")
        ->check(CLI::Range(18L, long(rt::kMaxMeshTriangles)));
    CLI11_PARSE(app, argc, argv);
    std::signal(SIGPIPE, SIG_IGN);
    if (options.benchMesh > 0) options.bench = true;
    if (options.grade) {
        if (options.bench || !options.screenshot.empty() || !options.screenshotUi.empty()) {
            std::cerr << "rt-preview: --grade prints grades only: not with --bench or a screenshot\n";
            return 1;
        }
        options.headless = true;
        if (options.view == "tree") options.view = haveSolution ? "diff" : "diff-reference";
        if (options.view != "diff" && options.view != "diff-reference") {
            std::cerr << "rt-preview: --grade --view " << options.view << ": expected diff or diff-reference (a heat map)\n";
            return 1;
        }
    }

    const bool screenshotting = !options.screenshot.empty() || !options.screenshotUi.empty();
    if (options.headless && !screenshotting && !options.bench && !options.grade) {
        std::cerr << "rt-preview: --headless has no window to show: give --screenshot FILE.png (or --screenshot-ui, or --bench)\n";
        return 1;
    }
    if (!options.bench && !options.grade && options.scenes.size() > 1) {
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
    if (options.benchMesh > 0) {
        try {
            scenes.push_back(generatedMeshScene(sourceDir, buildDir / "preview-meshes", options.benchMesh));
        } catch (const std::exception& e) {
            std::cerr << "rt-preview: " << e.what() << '\n';
            return 2;
        }
    } else if (scenes.empty()) {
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

    // The trees: the window builds a student's tree itself, showing the progress; without a
    // window the build runs here, printing it.
    const bool windowBuilds = !options.headless && !options.bench;
    std::unique_ptr<TreePlugin> tree, solution, solutionDouble;
    const fs::path server = buildDir / "rt-preview-server";
    std::unique_ptr<RenderProcess> treeProcess, solutionProcess, doubleProcess;
    try {
        tree = std::make_unique<TreePlugin>(options.tree, buildDir, sourceDir);
        const bool folder = options.tree != "starter" && options.tree != "solution" && options.tree != "solution_double";
        if (!windowBuilds && (folder || tree->needsBuild()))
            tree->build([](const std::string& line) {
                BuildProgress p;
                p.read(line);
                if (p.total > 0) std::fprintf(stderr, "rt-preview: building the tree [%d/%d]\n", p.done, p.total);
            });
        treeProcess = std::make_unique<RenderProcess>(server, tree->label());
        if (!tree->needsBuild()) treeProcess->setModule(tree->modulePath());
        if (haveSolution) {
            solution = std::make_unique<TreePlugin>("solution", buildDir, sourceDir);
            solutionDouble = std::make_unique<TreePlugin>("solution_double", buildDir, sourceDir);
            for (TreePlugin* t : {solution.get(), solutionDouble.get()})
                if (t->needsBuild()) t->build();
            solutionProcess = std::make_unique<RenderProcess>(server, "the solution");
            solutionProcess->setModule(solution->modulePath());
            doubleProcess = std::make_unique<RenderProcess>(server, "the solution in double");
            doubleProcess->setModule(solutionDouble->modulePath());
        }
    } catch (const std::exception& e) {
        std::cerr << "rt-preview: " << e.what() << '\n';
        return 4;
    }

    GradeRule rule;
    try {
        rule = GradeRule::load(sourceDir);
    } catch (const std::exception& e) {
        std::cerr << "rt-preview: " << e.what() << " (no counts or grades in the heat maps)\n";
    }
    if (options.grade && !rule.available()) {
        std::cerr << "rt-preview: --grade: no image rule to grade by" << (rule.why().empty() ? "" : ": " + rule.why()) << '\n';
        return 1;
    }
    Session session(*treeProcess, solutionProcess.get(), doubleProcess.get(), std::move(rule), options.threads, options.size);
    session.setTimeLimit(options.timeLimit);
    // The window opens at once and loads the scene while it draws; without a window there is
    // nothing to keep drawing, so the load comes first.
    if (options.headless || options.bench) {
        try {
            session.openNow(scenes.front());
        } catch (const std::exception& e) {
            std::cerr << "rt-preview: " << e.what() << '\n';
            return 2;
        }
    } else {
        std::fprintf(stderr, "rt-preview: loading %s\n", scenes.front().string().c_str());
        session.open(scenes.front());
    }
    if (const std::string why = session.select(*view); !why.empty()) {
        std::cerr << "rt-preview: no " << options.view << " view: " << why << '\n';
        return 1;
    }

    try {
        Preview preview(session, *tree);
        if (options.headless || options.bench) return runHeadless(preview, options, scenes);
        Window window(preview, options);
        const bool folder = options.tree != "starter" && options.tree != "solution" && options.tree != "solution_double";
        if (folder || tree->needsBuild()) preview.rebuild();
        return window.run();
    } catch (const DisplayError& e) {
        std::cerr << "rt-preview: " << e.what() << '\n';
        return 5;
    } catch (const std::exception& e) {
        std::cerr << "rt-preview: " << e.what() << '\n';
        return 4;
    }
}
