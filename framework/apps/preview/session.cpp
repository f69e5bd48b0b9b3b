#include "session.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "rt/files.hpp"  // format
#include "rt/image_io.hpp"
#include "rt/scene.hpp"
#include "scene_info.hpp"

namespace rt::preview {

namespace fs = std::filesystem;

namespace {

// The last frame's image, nearest-sampled to the new size: what the screen shows until the new
// frame's rows replace it.
Image rescaled(const Image& from, int width, int height)
{
    Image to(width, height);
    if (from.width() == 0 || from.height() == 0) return to;
    for (int y = 0; y < height; ++y) {
        const int sy = std::min(from.height() - 1, int(std::int64_t(y) * from.height() / height));
        for (int x = 0; x < width; ++x)
            to.setPixel(x, y, from.pixel(std::min(from.width() - 1, int(std::int64_t(x) * from.width() / width)), sy));
    }
    return to;
}

bool sameCamera(const RtCameraState& a, const RtCameraState& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

struct SceneLoad::Shared {
    mutable std::mutex mutex;
    std::condition_variable finished;
    bool done = false;
    Result result;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now(), end;
};

SceneLoad::SceneLoad(fs::path path) : path_(std::move(path)), shared_(std::make_shared<Shared>())
{
    int gate = -1;
    if (const char* fd = std::getenv("RT_PREVIEW_LOAD_GATE_FD"); fd && *fd) gate = std::atoi(fd);
    // The thread owns its share of the state: it may outlive this object (a scene asked for
    // meanwhile, or the window closing), and then nobody reads what it leaves.
    std::thread([shared = shared_, path = path_, gate] {
        if (gate >= 0) {
            char byte = 0;
            while (::read(gate, &byte, 1) < 0 && errno == EINTR) {
            }
        }
        Result result;
        try {
            const Scene scene = loadScene(path.string());
            describeLoadedScene(scene, &result.info);
            result.background = Color(scene.background);
        } catch (const std::exception& e) {
            result.error = e.what();
        }
        std::lock_guard<std::mutex> lock(shared->mutex);
        shared->result = std::move(result);
        shared->end = std::chrono::steady_clock::now();
        shared->done = true;
        shared->finished.notify_all();
    }).detach();
}

SceneLoad::~SceneLoad() = default;

std::optional<SceneLoad::Result> SceneLoad::result() const
{
    std::lock_guard<std::mutex> lock(shared_->mutex);
    if (!shared_->done) return std::nullopt;
    return shared_->result;
}

SceneLoad::Result SceneLoad::wait() const
{
    std::unique_lock<std::mutex> lock(shared_->mutex);
    shared_->finished.wait(lock, [&] { return shared_->done; });
    return shared_->result;
}

double SceneLoad::seconds() const
{
    std::lock_guard<std::mutex> lock(shared_->mutex);
    return std::chrono::duration<double>((shared_->done ? shared_->end : std::chrono::steady_clock::now()) - shared_->start).count();
}

double LoadProgress::fraction() const
{
    if (steps.empty()) return 0;
    long done = 0;
    for (const Step& s : steps) done += s.done ? 1 : 0;
    return double(done) / double(steps.size());
}

Session::Session(RenderProcess& tree, RenderProcess* solution, RenderProcess* solutionDouble, GradeRule rule,
                 int threads, int size) :
    tree_(tree), solution_(solution), solutionDouble_(solutionDouble), rule_(std::move(rule)), threads_(threads),
    size_(size)
{
    treeLayer_.process = &tree_;
    treeLayer_.slot = Slot::Tree;
    solutionLayer_.slot = Slot::Solution;
    floatLayer_.process = solution_;
    floatLayer_.shown = false;
}

RenderProcess* Session::solutionFor() const { return solutionFor(scenePath_); }

RenderProcess* Session::solutionFor(const fs::path& scene) const
{
    // The grader holds the precision scenes to the solution in double.
    if (solutionDouble_ && rule_.isStability(scene.stem().string())) return solutionDouble_;
    return solution_;
}

std::string Session::solutionName() const
{
    return solutionFor() && solutionFor() == solutionDouble_ ? "solution in double" : "solution";
}

void Session::open(const fs::path& scenePath, bool keepCamera)
{
    load_ = std::make_unique<SceneLoad>(scenePath);
    requested_ = scenePath;
    loadKeepsCamera_ = keepCamera;
    preloaded_.clear();
    if (hasScene()) return;
    // The first scene: the view's render servers load it beside the window's own load, on the
    // other cores. (Later scenes wait for the window's load: a scene that fails to load must
    // leave the servers with the scene on screen.)
    for (Layer* layer : layersFor(view_)) {
        RenderProcess* p = layer == &solutionLayer_ ? solutionFor(scenePath) : layer->process;
        if (!p || std::find(preloaded_.begin(), preloaded_.end(), p) != preloaded_.end()) continue;
        p->setScene(scenePath, scenePath.stem().string());
        p->preload();
        preloaded_.push_back(p);
    }
}

void Session::openNow(const fs::path& scenePath)
{
    const SceneLoad::Result loaded = SceneLoad(scenePath).wait();
    if (!loaded.error.empty()) throw std::runtime_error(loaded.error);
    load_.reset();
    preloaded_.clear();
    loadError_.clear();
    apply(scenePath, loaded, false);
}

bool Session::update()
{
    if (!load_) return false;
    const std::optional<SceneLoad::Result> loaded = load_->result();
    if (!loaded) return false;
    const std::unique_ptr<SceneLoad> load = std::move(load_);
    loadError_ = loaded->error;
    if (loadError_.empty()) apply(load->path(), *loaded, loadKeepsCamera_);
    return true;
}

bool Session::loading() const
{
    if (load_) return true;
    for (const Layer* layer : active_)
        if (layer->process->loadingScene()) return true;
    return false;
}

LoadProgress Session::loadProgress() const
{
    LoadProgress p;
    p.scene = shownPath().stem().string();
    if (load_) {
        p.seconds = load_->seconds();
        p.steps.push_back({"reading " + load_->path().filename().string() + " and its meshes", false});
        for (const RenderProcess* server : preloaded_)
            p.steps.push_back({"the render server of " + server->label(), server->sceneLoaded()});
        return p;
    }
    p.steps.push_back({"read " + scenePath_.filename().string(), true});
    for (const Layer* layer : active_) {
        p.steps.push_back({"the render server of " + layer->process->label(), !layer->process->loadingScene()});
        p.seconds = std::max(p.seconds, layer->process->seconds());
    }
    return p;
}

void Session::apply(const fs::path& scenePath, const SceneLoad::Result& loaded, bool keepCamera)
{
    // The window's own copy, through the framework: a scene that fails to load leaves the
    // open one untouched, and no tree code runs in the window.
    const RtSceneInfo previous = info_;
    const Orbit previousOrbit = orbit;
    const bool hadScene = !scenePath_.empty();
    scenePath_ = scenePath;
    info_ = loaded.info;
    background_ = loaded.background;
    width_ = size_ > 0 ? size_ : info_.width;
    height_ = size_ > 0 ? size_ : info_.height;
    resetCamera();
    if (keepCamera && hadScene && sameCamera(previous.camera, info_.camera)) orbit = previousOrbit;
    for (RenderProcess* p : {&tree_, solution_, solutionDouble_})
        if (p && std::find(preloaded_.begin(), preloaded_.end(), p) == preloaded_.end()) p->setScene(scenePath, sceneName());
    preloaded_.clear();
    solutionLayer_.process = solutionFor();
    solutionFullSeconds_ = 0;
    grading_ = Grading{};
    inspection_ = Inspection{};

    // The reference image: reference_images/NAME.png beside the scenes' folder.
    reference_.reset();
    referenceUploaded_ = false;
    const fs::path referencePath = scenePath.parent_path().parent_path() / "reference_images" / (sceneName() + ".png");
    if (!fs::exists(referencePath)) {
        referenceWhy_ = "no reference image " + referencePath.string() + " (./rt references makes them)";
    } else {
        try {
            reference_ = readImage(referencePath.string());
            referenceWhy_.clear();
        } catch (const std::exception& e) {
            referenceWhy_ = e.what();
        }
    }
    if (!unavailable(view_).empty()) view_ = View::Tree;
    treeLayer_.image = Image();
    solutionLayer_.image = Image();
    floatLayer_.image = Image();
    active_.clear();
}

void Session::restartTree()
{
    // The new module: the server restarts at the next frame and loads the scene again.
    tree_.setScene(scenePath_, sceneName());
    grading_ = Grading{};
}

std::string Session::unavailable(View view) const
{
    const ViewInfo& v = viewInfo(view);
    if (v.uses(Source::Solution) && !solutionFor()) return "there is no solution in this checkout to compare with";
    if (v.uses(Source::Reference) && !reference_) return referenceWhy_;
    return {};
}

std::string Session::select(View view)
{
    const std::string why = unavailable(view);
    if (why.empty()) view_ = view;
    return why;
}

std::vector<Session::Layer*> Session::layersFor(View view)
{
    switch (view) {
    case View::Tree: return {&treeLayer_};
    case View::Solution: return {&solutionLayer_};
    case View::Reference: return {};
    case View::DiffSolution:
        // The grader's allowance on the precision scenes needs the float solution too.
        if (solutionLayer_.process == solutionDouble_ && solution_) return {&treeLayer_, &solutionLayer_, &floatLayer_};
        return {&treeLayer_, &solutionLayer_};
    case View::DiffReference:
        // In the kit, a precision scene's grade needs the solution in double and in float, as the grader's does.
        if (solutionLayer_.process == solutionDouble_ && solution_) return {&treeLayer_, &solutionLayer_, &floatLayer_};
        return {&treeLayer_};
    }
    return {};
}

void Session::startFrame(Canvas& canvas, int scale)
{
    scale_ = std::max(1, scale);
    // primaryRay divides by width - 1 and height - 1: keep at least two pixels each way.
    const int w = std::max(2, width_ / scale_), h = std::max(2, height_ / scale_);
    const RtCameraState camera = orbit.state();
    active_ = layersFor(view_);
    active_.erase(std::remove_if(active_.begin(), active_.end(), [](Layer* l) { return !l->process; }), active_.end());
    // A tree that hangs is stopped after a few seconds, or after many times the solution's own
    // time where that is longer (a big mesh).
    tree_.setTimeLimit(std::max(timeLimit_, 10.0 * solutionFullSeconds_ / double(scale_ * scale_)));
    for (Layer* layer : active_) {
        if (layer->image.width() != w || layer->image.height() != h) {
            // A new size is a new texture: the rescaled image goes up whole now, marked stale.
            const bool fresh = layer->image.width() == 0;
            layer->image = rescaled(layer->image, w, h);
            if (layer->shown) canvas.upload(layer->slot, layer->image);
            if (layer->shown && fresh) canvas.forget(layer->slot);
        }
        if (layer->shown) canvas.markStale(layer->slot);
        layer->done = false;
        layer->process->startFrame(camera, w, h, threads_);
    }
    frameDone_ = false;
    reported_ = false;
    frameStart_ = std::chrono::steady_clock::now();
    frameSeconds_ = 0;
}

bool Session::rendering() const
{
    for (const Layer* layer : active_)
        if (layer->process->rendering()) return true;
    return false;
}

bool Session::frameFailed() const
{
    for (const Layer* layer : active_)
        if (layer->process->state() == RenderProcess::State::Failed) return true;
    return false;
}

std::string Session::failure() const
{
    std::string text;
    for (const Layer* layer : active_)
        if (layer->process->state() == RenderProcess::State::Failed) {
            if (!text.empty()) text += "\n";
            text += layer->process->failure();
        }
    return text;
}

double Session::progress() const
{
    long done = 0, total = 0;
    for (const Layer* layer : active_) {
        done += layer->done ? layer->image.height() : layer->process->rowsDone();
        total += layer->image.height();
    }
    return total > 0 ? double(done) / double(total) : 1.0;
}

double Session::frameSeconds() const
{
    if (!reported_) return std::chrono::duration<double>(std::chrono::steady_clock::now() - frameStart_).count();
    return frameSeconds_;
}

double Session::renderSeconds() const
{
    double s = 0;
    for (const Layer* layer : active_) s = std::max(s, layer->process->renderSeconds());
    return s;
}

double Session::frameMrays() const
{
    // Primary rays of every tree of the view, over the servers' time for them.
    double seconds = 0;
    for (const Layer* layer : active_) seconds += layer->process->renderSeconds();
    if (!frameDone_ || active_.empty() || seconds <= 0) return 0;
    const double rays = double(std::max(2, width_ / scale_)) * double(std::max(2, height_ / scale_)) * double(active_.size());
    return rays / seconds / 1e6;
}

bool Session::pump(Canvas& canvas)
{
    bool changed = false;
    if (reference_ && !referenceUploaded_) {
        canvas.upload(Slot::Reference, *reference_);
        referenceUploaded_ = true;
        changed = true;
    }
    for (RenderProcess* p : {&tree_, solution_, solutionDouble_})
        if (p && p->poll()) changed = true;
    for (Layer* layer : active_) {
        for (const auto& [begin, end] : layer->process->takeRows(layer->image)) {
            if (layer->shown) canvas.upload(layer->slot, layer->image, begin, end);
            changed = true;
        }
        if (!layer->done && layer->process->state() == RenderProcess::State::Done) layer->done = true;
    }
    if (!reported_ && !rendering()) {
        reported_ = true;
        changed = true;
        finishFrame();
    }
    // The inspector's answers.
    if (inspection_.active) {
        std::vector<RenderProcess*> order{&tree_};
        if (solutionFor()) order.push_back(solutionFor());
        bool pending = false;
        for (std::size_t i = 0; i < inspection_.columns.size() && i < order.size(); ++i) {
            Inspection::Column& c = inspection_.columns[i];
            if (c.pending)
                if (auto answer = order[i]->takeProbe()) {
                    c.pending = false;
                    c.ok = answer->ok;
                    c.probe = answer->probe;
                    c.error = answer->error;
                    changed = true;
                    inspectionChanged_ = true;
                }
            pending = pending || c.pending;
        }
        if (!pending && inspectionChanged_ && !inspection_.columns.empty() && inspection_.columns[0].ok) {
            const RtPixelProbe& a = inspection_.columns[0].probe;
            inspection_.verdict.clear();
            if (inspection_.columns.size() >= 2 && !inspection_.columns[1].imageOnly && inspection_.columns[1].ok) {
                const RtPixelProbe& b = inspection_.columns[1].probe;
                if (a.hit != b.hit || (a.hit && (a.kind != b.kind || a.index != b.index)))
                    inspection_.verdict = "the tree and the solution hit different objects here";
                else if (a.hit && a.t != b.t) {
                    char s[96];
                    std::snprintf(s, sizeof s, "same object, t differs by %.3g", a.t - b.t);
                    inspection_.verdict = s;
                } else
                    inspection_.verdict = "the tree and the solution agree here";
            }
            for (const Inspection::Column& c : inspection_.columns)
                if (c.imageOnly) {
                    // In 8-bit levels, as the PNGs hold them and the heat map shows them.
                    const auto level = [](float v) { return long(std::lround(std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f) * 255.0f)); };
                    long off = 0;
                    for (int k = 0; k < 3; ++k) off = std::max(off, std::labs(level(a.color[k]) - level(c.probe.color[k])));
                    if (!inspection_.verdict.empty()) inspection_.verdict += "; ";
                    inspection_.verdict += format("the tree's colour is %ld level%s from the %s's", off, off == 1 ? "" : "s",
                                                  c.name.c_str());
                }
        }
    }
    return changed;
}

void Session::finishFrame()
{
    frameSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - frameStart_).count();
    frameDone_ = !frameFailed() && std::all_of(active_.begin(), active_.end(), [](const Layer* l) { return l->done; });
    if (frameDone_ && scale_ == 1 && std::find(active_.begin(), active_.end(), &solutionLayer_) != active_.end())
        solutionFullSeconds_ = solutionLayer_.process->renderSeconds();
    if (frameDone_ && scale_ == 1 && viewInfo(view_).heatMap()) computeGrading();
}

void Session::computeGrading()
{
    grading_ = Grading{};
    if (!rule_.available()) return;
    const Image& image = treeLayer_.image;
    if (image.width() != width_ || image.height() != height_) return;
    const auto active = [&](const Layer& l) {
        return std::find(active_.begin(), active_.end(), &l) != active_.end() && l.image.width() == width_;
    };
    const bool withDouble = solutionLayer_.process == solutionDouble_ && active(solutionLayer_) && active(floatLayer_);
    const Image* floatSolution = withDouble ? &floatLayer_.image : nullptr;
    const Image* doubleTruth = withDouble ? &solutionLayer_.image : nullptr;
    const ViewInfo& view = viewInfo(view_);
    if (view.against == Source::Solution) {
        if (!active(solutionLayer_)) return;
        grading_ = rule_.grade(sceneName(), image, solutionLayer_.image, withDouble ? "the solution in double" : "the solution",
                               background_, floatSolution, doubleTruth);
    } else if (view.against == Source::Reference && reference_) {
        grading_ = rule_.grade(sceneName(), image, *reference_, "the reference image", background_, floatSolution, doubleTruth);
    }
    if (!grading_.valid) return;
    std::fprintf(stderr, "rt-preview: %s\n", gradingLine(sceneName(), grading_).c_str());
}

void Session::draw(Canvas& canvas, const Canvas::Area& area, int framebufferHeight) const
{
    const auto slot = [](Source s) { return s == Source::Tree ? Slot::Tree : s == Source::Solution ? Slot::Solution : Slot::Reference; };
    const ViewInfo& view = viewInfo(view_);
    if (view.against)
        canvas.draw(area, framebufferHeight, slot(view.image), true, slot(*view.against));
    else
        canvas.draw(area, framebufferHeight, slot(view.image));
}

Image Session::bareImage(Canvas& canvas) const
{
    return canvas.offscreen(width_, height_, [&](const Canvas::Area& area, int fbHeight) { draw(canvas, area, fbHeight); });
}

void Session::inspect(int x, int y)
{
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    const RtCameraState camera = orbit.state();
    inspection_ = Inspection{};
    inspection_.active = true;
    inspection_.x = x;
    inspection_.y = y;
    inspectionChanged_ = false;
    Inspection::Column tree;
    tree.name = "tree " + tree_.label();
    inspection_.columns.push_back(tree);
    tree_.probe(camera, width_, height_, x, y);
    if (RenderProcess* s = solutionFor()) {
        Inspection::Column solution;
        solution.name = solutionName();
        inspection_.columns.push_back(solution);
        s->probe(camera, width_, height_, x, y);
    }
    if (reference_ && reference_->width() == width_ && reference_->height() == height_) {
        // The reference image is of the scene's own camera: its pixel is this ray's only there.
        Inspection::Column reference;
        reference.name = "reference image";
        reference.pending = false;
        reference.ok = true;
        reference.imageOnly = true;
        const Color c = reference_->pixel(x, y);
        reference.probe.color[0] = c.r;
        reference.probe.color[1] = c.g;
        reference.probe.color[2] = c.b;
        inspection_.columns.push_back(reference);
    }
}

bool Session::inspectionChanged()
{
    bool pending = false;
    for (const auto& c : inspection_.columns) pending = pending || c.pending;
    if (pending || !inspectionChanged_) return false;
    inspectionChanged_ = false;
    return true;
}

std::vector<pid_t> Session::serverPids() const
{
    std::vector<pid_t> pids;
    const RenderProcess* processes[] = {&tree_, solution_, solutionDouble_};
    for (const RenderProcess* p : processes)
        if (p && p->pid() >= 0) pids.push_back(p->pid());
    return pids;
}

void Session::waitFrame(Canvas& canvas)
{
    for (Layer* layer : active_) layer->process->waitFrame();
    pump(canvas);
}

}  // namespace rt::preview
