#include "session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "rt/image_io.hpp"

namespace rt::preview {

namespace fs = std::filesystem;

const char* viewName(View view)
{
    switch (view) {
    case View::Tree: return "tree";
    case View::Solution: return "solution";
    case View::Reference: return "reference";
    case View::DiffSolution: return "diff";
    case View::DiffReference: return "diff-reference";
    }
    return "?";
}

std::optional<View> parseView(const std::string& name)
{
    for (View v : {View::Tree, View::Solution, View::Reference, View::DiffSolution, View::DiffReference})
        if (name == viewName(v)) return v;
    return std::nullopt;
}

namespace {

// The last frame's image, nearest-sampled to the new size: what the screen shows until the new
// frame's bands replace it.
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

Session::Session(TreePlugin& tree, TreePlugin* solution, int threads, int size) :
    tree_(tree), solution_(solution), threads_(threads), size_(size)
{
    treeLayer_.plugin = &tree_;
    treeLayer_.slot = Slot::Tree;
    solutionLayer_.plugin = solution_;
    solutionLayer_.slot = Slot::Solution;
}

Session::~Session() { close(); }

void Session::close()
{
    job_.cancel();
    active_.clear();
    for (Layer* layer : {&treeLayer_, &solutionLayer_})
        if (layer->scene) {
            layer->plugin->api().freeScene(layer->scene);
            layer->scene = nullptr;
        }
}

void Session::open(const fs::path& scenePath, bool keepCamera)
{
    // Load into every tree first: a scene that fails to load leaves the open one untouched.
    char error[1024] = "";
    void* treeScene = tree_.api().loadScene(scenePath.c_str(), error, sizeof error);
    if (!treeScene) throw std::runtime_error(error);
    void* solutionScene = nullptr;
    if (solution_) {
        solutionScene = solution_->api().loadScene(scenePath.c_str(), error, sizeof error);
        if (!solutionScene) {
            tree_.api().freeScene(treeScene);
            throw std::runtime_error(error);
        }
    }
    const RtSceneInfo previous = info_;
    const Orbit previousOrbit = orbit;
    const bool hadScene = treeLayer_.scene != nullptr;
    close();
    treeLayer_.scene = treeScene;
    solutionLayer_.scene = solutionScene;
    scenePath_ = scenePath;
    tree_.api().describeScene(treeScene, &info_);
    width_ = size_ > 0 ? size_ : info_.width;
    height_ = size_ > 0 ? size_ : info_.height;
    resetCamera();
    if (keepCamera && hadScene && sameCamera(previous.camera, info_.camera)) orbit = previousOrbit;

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
    if ((view_ == View::Reference || view_ == View::DiffReference) && !reference_) view_ = View::Tree;
    treeLayer_.image = Image();
    solutionLayer_.image = Image();
}

std::string Session::select(View view)
{
    if ((view == View::Solution || view == View::DiffSolution) && !solution_)
        return "there is no solution in this checkout to compare with";
    if ((view == View::Reference || view == View::DiffReference) && !reference_) return referenceWhy_;
    view_ = view;
    return {};
}

std::vector<Session::Layer*> Session::layersFor(View view)
{
    switch (view) {
    case View::Tree: return {&treeLayer_};
    case View::Solution: return {&solutionLayer_};
    case View::Reference: return {};
    case View::DiffSolution: return {&treeLayer_, &solutionLayer_};
    case View::DiffReference: return {&treeLayer_};
    }
    return {};
}

void Session::startFrame(Canvas& canvas, int scale)
{
    job_.cancel();
    scale_ = std::max(1, scale);
    // primaryRay divides by width - 1 and height - 1: keep at least two pixels each way.
    const int w = std::max(2, width_ / scale_), h = std::max(2, height_ / scale_);
    const RtCameraState camera = orbit.state();
    active_ = layersFor(view_);
    std::vector<RenderTarget> targets;
    // No scene (the reload after a rebuild failed): nothing to render until one loads.
    active_.erase(std::remove_if(active_.begin(), active_.end(), [](Layer* l) { return !l->scene; }), active_.end());
    for (Layer* layer : active_) {
        layer->plugin->api().setView(layer->scene, &camera, w, h);
        if (layer->image.width() != w || layer->image.height() != h) {
            // A new size is a new texture: the rescaled image goes up whole now, before the
            // workers write into it; after that only finished bands do.
            layer->image = rescaled(layer->image, w, h);
            canvas.upload(layer->slot, layer->image);
        }
        targets.push_back({&layer->plugin->api(), layer->scene, &layer->image});
    }
    frameDone_ = false;
    reported_ = false;
    frameStart_ = std::chrono::steady_clock::now();
    if (!targets.empty()) job_.start(std::move(targets), h, threads_);
}

bool Session::pump(Canvas& canvas)
{
    bool changed = false;
    if (reference_ && !referenceUploaded_) {
        canvas.upload(Slot::Reference, *reference_);
        referenceUploaded_ = true;
        changed = true;
    }
    const bool finished = job_.finished() || active_.empty();
    const auto bands = job_.takeDoneBands();
    for (Layer* layer : active_) {
        for (const auto& [begin, end] : bands) canvas.upload(layer->slot, layer->image, begin, end);
        changed = changed || !bands.empty();
    }
    if (finished && !reported_) {
        reported_ = true;
        changed = true;
        // A view with nothing to render (the reference image) is done at once.
        frameDone_ = active_.empty() || (!job_.cancelled() && job_.error().empty());
        lastFrameSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - frameStart_).count();
        if (!job_.error().empty()) std::fprintf(stderr, "rt-preview: rendering %s failed: %s\n", sceneName().c_str(), job_.error().c_str());
        if (frameDone_ && scale_ == 1 && !active_.empty()) {
            lastFullSeconds_ = job_.seconds();
            lastFullMrays_ = double(width_) * double(height_) * double(active_.size()) / job_.seconds() / 1e6;
        }
    }
    return changed;
}

void Session::draw(Canvas& canvas, int framebufferHeight) const
{
    switch (view_) {
    case View::Tree: canvas.draw(width_, height_, framebufferHeight, Slot::Tree); break;
    case View::Solution: canvas.draw(width_, height_, framebufferHeight, Slot::Solution); break;
    case View::Reference: canvas.draw(width_, height_, framebufferHeight, Slot::Reference); break;
    case View::DiffSolution: canvas.draw(width_, height_, framebufferHeight, Slot::Tree, true, Slot::Solution); break;
    case View::DiffReference: canvas.draw(width_, height_, framebufferHeight, Slot::Tree, true, Slot::Reference); break;
    }
}

namespace {

std::string vec(const double v[3])
{
    char s[96];
    std::snprintf(s, sizeof s, "(%.6g, %.6g, %.6g)", v[0], v[1], v[2]);
    return s;
}

std::string hitText(const RtPixelProbe& p)
{
    if (!p.hit) return "nothing (background)";
    static const char* kinds[] = {"sphere", "triangle", "mesh"};
    char s[96];
    if (p.kind == 2)
        std::snprintf(s, sizeof s, "mesh %d, triangle %d", p.index, p.triangle);
    else
        std::snprintf(s, sizeof s, "%s %d", kinds[std::clamp(p.kind, 0, 2)], p.index);
    return s;
}

std::string tText(const RtPixelProbe& p)
{
    if (!p.hit) return "-";
    char s[48];
    std::snprintf(s, sizeof s, "%.9g", p.t);
    return s;
}

std::string colorText(const RtPixelProbe& p)
{
    char s[96];
    auto level = [](float v) { return int(std::lround(std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f) * 255.0f)); };
    std::snprintf(s, sizeof s, "(%.4f, %.4f, %.4f) = %d %d %d", p.color[0], p.color[1], p.color[2], level(p.color[0]),
                  level(p.color[1]), level(p.color[2]));
    return s;
}

}  // namespace

void Session::inspect(Canvas& canvas, int x, int y)
{
    if (x < 0 || y < 0 || x >= width_ || y >= height_ || !treeLayer_.scene) return;
    if (scale_ != 1) startFrame(canvas, 1);  // the probe needs the full-size view
    const RtCameraState camera = orbit.state();
    struct Column {
        std::string name;
        RtPixelProbe probe{};
        std::string error;
    };
    std::vector<Column> columns;
    for (Layer* layer : {&treeLayer_, &solutionLayer_}) {
        if (!layer->plugin || !layer->scene) continue;
        // A view that did not render this tree left its scene at another size or camera.
        if (std::find(active_.begin(), active_.end(), layer) == active_.end())
            layer->plugin->api().setView(layer->scene, &camera, width_, height_);
        Column c;
        c.name = layer == &treeLayer_ ? "tree " + tree_.label() : "solution";
        char error[512] = "";
        if (layer->plugin->api().probe(layer->scene, x, y, &c.probe, error, sizeof error) != 0) c.error = error;
        columns.push_back(std::move(c));
    }
    std::printf("\npixel (%d, %d) of %s:\n", x, y, sceneName().c_str());
    auto row = [&](const char* label, auto text) {
        std::printf("  %-15s", label);
        for (const Column& c : columns) std::printf(" %-44s", c.error.empty() ? text(c.probe).c_str() : "");
        std::printf("\n");
    };
    std::printf("  %-15s", "");
    for (const Column& c : columns) std::printf(" %-44s", c.name.c_str());
    std::printf("\n");
    row("ray origin", [](const RtPixelProbe& p) { return vec(p.origin); });
    row("ray direction", [](const RtPixelProbe& p) { return vec(p.direction); });
    row("hit", hitText);
    row("t", tText);
    row("colour", colorText);
    for (const Column& c : columns)
        if (!c.error.empty()) std::printf("  %s: %s\n", c.name.c_str(), c.error.c_str());
    if (columns.size() == 2 && columns[0].error.empty() && columns[1].error.empty()) {
        const RtPixelProbe &a = columns[0].probe, &b = columns[1].probe;
        if (a.hit != b.hit || (a.hit && (a.kind != b.kind || a.index != b.index)))
            std::printf("  -> the tree and the solution hit different objects here\n");
        else if (a.hit && a.t != b.t)
            std::printf("  -> same object, t differs by %.3g\n", a.t - b.t);
    }
    std::fflush(stdout);
}

}  // namespace rt::preview
