#include "controller.hpp"

#include <algorithm>
#include <cstdio>

#include "orbit.hpp"
#include "scene_files.hpp"
#include "views.hpp"

namespace rt::preview {

namespace fs = std::filesystem;

std::string controlsHelp()
{
    return std::string("rt-preview controls\n"
                       "  H              this help\n"
                       "  N / P          next / previous scene of the scene's folder (the scene reloads by itself when its file changes)\n"
                       "  R              rebuild the tree and restart its render server\n") +
           viewHelp() +
           "                 (heat map: black = the same bytes, blue = within the grader's 0.02, red to white = over it)\n"
           "  left drag      orbit about the scene     right or middle drag (or shift + left)  pan\n"
           "  scroll         zoom                      C  back to the scene's camera\n"
           "  click          inspect the pixel: the ray, the object hit and t, for the tree and the solution\n"
           "  S              save a screenshot (preview-SCENE-N.png, and -window.png with the interface)\n"
           "  Q / Esc        quit\n";
}

Controller::Controller(Session& session, TreePlugin& tree) : session_(session), tree_(tree)
{
    watched_ = session_.shownPath();
    scenes_ = scenesBeside(watched_);
    sceneTime_ = modified(watched_);
    if (session_.hasScene()) policy_.changed();
}

bool Controller::busy() const
{
    return session_.rendering() || builder_.running() || policy_.pending() || session_.inspection().active;
}

void Controller::step(const Actions& a)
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

void Controller::rebuild()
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

bool Controller::settled() const
{
    return session_.hasScene() && !session_.loading() && !builder_.running() && !policy_.pending() && !session_.rendering() &&
           session_.scale() == 1 && (session_.frameDone() || session_.frameFailed());
}

void Controller::apply(const Actions& a, Clock::time_point now)
{
    if (a.help) {
        std::fputs(controlsHelp().c_str(), stdout);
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

void Controller::selectView(View v)
{
    const std::string why = session_.select(v);
    if (!why.empty()) {
        std::fprintf(stderr, "rt-preview: no %s view: %s\n", viewName(v), why.c_str());
        return;
    }
    if (session_.hasScene() && viewInfo(v).uses(Source::Reference)) {
        const Orbit home = Orbit::fromScene(session_.info());
        if (session_.orbit.eye != home.eye || session_.orbit.look != home.look)
            std::fprintf(stderr, "rt-preview: the reference image is of the scene's own camera (C goes back to it)\n");
    }
    policy_.changed();
}

void Controller::open(const fs::path& path, bool keepCamera)
{
    std::fprintf(stderr, "rt-preview: loading %s\n", path.string().c_str());
    session_.open(path, keepCamera);
    watched_ = path;
    sceneTime_ = modified(path);
}

// The scene that was open stays when the load failed.
void Controller::loaded()
{
    if (!session_.loadError().empty()) {
        std::fprintf(stderr, "rt-preview: %s\n", session_.loadError().c_str());
        return;
    }
    std::fprintf(stderr, "rt-preview: %s loaded\n", session_.sceneName().c_str());
    firstFrameSaid_ = false;
    policy_.changed();
}

void Controller::watchScene(Clock::time_point now)
{
    if (now - lastSceneCheck_ < std::chrono::milliseconds(400) || session_.loadPending()) return;
    lastSceneCheck_ = now;
    const auto t = modified(watched_);
    if (!t || t == sceneTime_) return;
    std::fprintf(stderr, "rt-preview: %s changed, reloading\n", watched_.c_str());
    open(watched_, true);
}

void Controller::nextScene(int step)
{
    if (scenes_.empty()) return;
    auto it = std::find(scenes_.begin(), scenes_.end(), session_.shownPath());
    long i = it == scenes_.end() ? 0 : long(it - scenes_.begin());
    const long n = long(scenes_.size());
    i = ((i + step) % n + n) % n;
    open(scenes_[std::size_t(i)], false);
}

void Controller::finishBuild()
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

void Controller::frameFinished()
{
    policy_.finished(session_.scale(), session_.frameSeconds());
    if (session_.scale() == 1 && !firstFrameSaid_) {
        firstFrameSaid_ = true;
        std::fprintf(stderr, "rt-preview: %s, %s: a full frame in %.1f ms (%.1f Mrays/s)\n", session_.sceneName().c_str(),
                     viewTitle(session_.view()), session_.renderSeconds() * 1e3, session_.frameMrays());
    }
}

// A terminal (or a test) reads there what the panel shows.
void Controller::report()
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

}  // namespace rt::preview
