// Stage 3: every scene rendered by the solution (the truth) and by the submission, each render a
// child of its own, compared in the grader and scored by the share of object pixels that differ.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

#include "compare.hpp"
#include "rt/image_io.hpp"
#include "rt/scene.hpp"
#include "stages.hpp"
#include "text.hpp"
#include "worker_protocol.hpp"

namespace rt::grading {

namespace fs = std::filesystem;

namespace {

struct Rendered {
    bool ok = false;
    Image image;
    ChildResult child;     // of the render that failed, or of the first
    std::string problem;   // why there is no image, in words (no output quoted)
    EventKind kind = EventKind::Note;
    double seconds = 0;
};

// Renders `job` with `worker` in a job folder of its own: the scene's file, the public meshes,
// and one file to write. `sandbox` null: a trusted worker.
Rendered renderOnce(Run& run, const std::string& worker, const SceneJob& job, const Sandbox* sandbox, double limit)
{
    Rendered out;
    RunFolder& folder = *run.folder;
    const std::string dir = folder.newJob("render", sandbox);
    struct Remove {
        std::string dir;
        ~Remove()
        {
            std::error_code ec;
            fs::remove_all(dir, ec);
        }
    } remove{dir};
    writeNewFile(dir + "/scene.json", readFile(job.path), 0644);
    const std::string meshes = folder.publicDir() + "/meshes";
    if (fs::exists(meshes)) fs::create_directory_symlink(meshes, dir + "/meshes");
    const std::string image = folder.newOutput(dir, "image.raw", sandbox);

    ChildSpec spec;
    spec.argv = {worker, "render", "scene.json", "image.raw", "--threads", std::to_string(run.threads)};
    spec.workDir = dir;
    spec.logPath = folder.newLog("render-" + sceneTag(job));
    spec.sandbox = sandbox;
    spec.readOnly = {folder.publicDir(), folder.binDir(), dir};
    spec.writable = {image};
    spec.limits.wallSeconds = limit;
    spec.limits.cpuSeconds = limit * run.threads + 1;
    spec.limits.addressSpace = run.rubric.memoryBytes;
    spec.limits.fileSize = std::size_t(64) << 20;
    spec.limits.processes = sandbox ? 256 : 0;
    out.child = runChild(spec);
    out.seconds = out.child.wallSeconds;
    if (!out.child.ok()) {
        out.kind = eventKindOf(out.child);
        out.problem = out.child.describe();
        return out;
    }
    try {
        out.image = readWorkerImage(image, job.width, job.height, sandbox ? sandbox->uid() : -1);
        out.ok = true;
    } catch (const std::exception& e) {
        out.kind = EventKind::BadImage;
        out.problem = std::string("exited with status 0 but ") + e.what();
    }
    return out;
}

// `repeats` renders, the median time, the first image kept.
Rendered render(Run& run, const std::string& worker, const SceneJob& job, const Sandbox* sandbox, int repeats, double limit)
{
    Rendered first = renderOnce(run, worker, job, sandbox, limit);
    if (!first.ok || repeats <= 1) return first;
    std::vector<double> times = {first.seconds};
    for (int k = 1; k < repeats; ++k) {
        const Rendered again = renderOnce(run, worker, job, sandbox, limit);
        if (!again.ok) return again;
        times.push_back(again.seconds);
    }
    std::sort(times.begin(), times.end());
    first.seconds = times[times.size() / 2];
    return first;
}

// The solution's render of a fixed scene, from the cache when it was rendered before (rt-grade
// prepare fills it): keyed by the worker and the scene file.
Rendered solutionRender(Run& run, const std::string& worker, const SceneJob& job, int repeats)
{
    const bool cacheable = job.kind != SceneKind::Variation;
    const std::string key = hashText(readFile(worker) + '\0' + job.contentHash);
    const std::string dir = run.cacheDir + "/solution-renders";
    const std::string file = dir + "/" + key + ".raw", seconds = dir + "/" + key + ".seconds";
    if (cacheable && fs::exists(file) && fs::exists(seconds)) {
        try {
            Rendered r;
            r.image = readWorkerImage(file, job.width, job.height, -1);
            r.seconds = std::stod(readFile(seconds));
            r.ok = true;
            return r;
        } catch (const std::exception&) {
            // A damaged entry is rendered again.
        }
    }
    Rendered r = render(run, worker, job, nullptr, repeats, 600);
    if (!r.ok) throw std::runtime_error("the solution cannot render " + job.path + ": " + r.problem + "\n" + r.child.output);
    if (cacheable) {
        fs::create_directories(dir);
        Image copy = r.image;
        std::string raw(sizeof(protocol::ImageHeader), '\0');
        protocol::ImageHeader header{protocol::kImageMagic, std::int32_t(job.width), std::int32_t(job.height)};
        std::memcpy(raw.data(), &header, sizeof header);
        raw.append(reinterpret_cast<const char*>(copy.pixels().data()), copy.pixels().size() * sizeof(Color));
        writeFile(file, raw);
        writeFile(seconds, format("%.6f", r.seconds));
    }
    return r;
}

// Foreground: the pixels where either image shows something other than the background.
long foreground(const Image& a, const Image& b, Color background, float threshold)
{
    long n = 0;
    for (std::size_t i = 0; i < a.pixels().size() && i < b.pixels().size(); ++i) {
        const Color x = a.pixels()[i], y = b.pixels()[i];
        const auto off = [&](Color c) {
            return !(std::fabs(c.r - background.r) <= threshold && std::fabs(c.g - background.g) <= threshold &&
                     std::fabs(c.b - background.b) <= threshold);
        };
        if (off(x) || off(y)) ++n;
    }
    return n;
}

// The share of the scene's object pixels that differ: a small object missing costs as much as a
// large one (a floor of 1% of the image keeps a few stray pixels from counting for everything).
double objectFraction(const Comparison& c, const Image& image, const Image& truth, Color background, float threshold)
{
    if (!c.sizesMatch) return 1;
    const long fg = foreground(image, truth, background, threshold);
    const double denominator = std::max(double(fg), 0.01 * double(c.total));
    return std::min(1.0, double(c.differing) / denominator);
}

void writePng(const std::string& path, const Image& image)
{
    Image clamped = image;
    for (Color& c : clamped.pixels())
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(c[k])) c[k] = k == 1 ? 0.0f : 1.0f;  // NaN and infinity show magenta
    writeImage(path, clamped);
}

double pointsFor(const Rubric& rubric, const SceneJob& job)
{
    if (job.group == "stability") return rubric.stabilityScenePoints;
    if (job.kind == SceneKind::Public && rubric.sceneOverrides.count(job.name)) return rubric.sceneOverrides.at(job.name);
    return job.kind == SceneKind::Hidden ? rubric.hiddenScenePoints
           : job.kind == SceneKind::Variation ? rubric.variationPoints
                                              : rubric.scenePoints;
}

// A public scene's reference image is in every student's hands and could be replayed: a public
// scene earns its points only in the proportion its fresh variation earns (drawn from this run's
// seed, it cannot be known before). A public scene without a variation of its own (a precision
// scene) is held to the variations of scenes with the same kind of shapes.
void holdPublicScenesToVariations(GradeResult& result, const std::vector<SceneJob>& jobs)
{
    auto share = [](const SceneEntry& s) { return s.maxScore > 0 ? s.score / s.maxScore : 1.0; };
    auto jobOf = [&](const SceneEntry& s) -> const SceneJob* {
        for (const SceneJob& j : jobs)
            if (j.name == s.name && j.kind == s.kind) return &j;
        return nullptr;
    };
    for (SceneEntry& s : result.scenes) {
        if (s.kind != SceneKind::Public || s.score <= 0) continue;
        const SceneJob* job = jobOf(s);
        double gate = -1;
        for (const SceneEntry& v : result.scenes)
            if (v.kind == SceneKind::Variation && v.name == s.name) gate = share(v);
        if (gate < 0 && job) {
            double sum = 0;
            int n = 0;
            for (const SceneEntry& v : result.scenes) {
                const SceneJob* vj = v.kind == SceneKind::Variation ? jobOf(v) : nullptr;
                if (vj && ((vj->hasSpheres && job->hasSpheres) || (vj->hasTriangles && job->hasTriangles))) {
                    sum += share(v);
                    ++n;
                }
            }
            gate = n > 0 ? sum / n : 1.0;
        }
        if (gate >= 0 && gate < 1 - 1e-9) {
            s.score *= gate;
            s.problem = format("held to its variation: %.0f%% of the points (a public scene scores only as far as the "
                               "same scene drawn afresh for this run does)", 100 * gate);
        }
    }
}

}  // namespace

std::string sceneTag(const SceneJob& job)
{
    return (job.kind == SceneKind::Variation ? "variation_" : job.kind == SceneKind::Hidden ? "hidden_" : "") + job.name;
}

namespace {

std::vector<SceneJob> writeScenes(Run& run)
{
    std::vector<SceneJob> jobs = prepareScenes(run.root, run.folder->scenesDir(), run.result.seed, run.rubric.variationSize,
                                               run.rubric.stabilityScenes);
    // The meshes are public: a copy the children may read. The scene files stay in trusted/.
    if (fs::exists(run.folder->scenesDir() + "/meshes")) copyTree(run.folder->scenesDir() + "/meshes", run.folder->publicDir() + "/meshes");
    return jobs;
}

}  // namespace

void renderSolutionScenes(Run& run, const TreeBuild& solution)
{
    for (const SceneJob& job : writeScenes(run)) {
        if (job.kind == SceneKind::Variation) continue;
        solutionRender(run, solution.worker, job, job.kind == SceneKind::Public ? run.rubric.rendersPerScene : 1);
        if (job.group == "stability") solutionRender(run, solution.workerDouble, job, 1);
    }
}

SceneOutcome renderScenes(Run& run, const Builds& builds)
{
    GradeResult& result = run.result;
    const Rubric& rubric = run.rubric;
    SceneOutcome outcome;
    const auto t0 = std::chrono::steady_clock::now();
    outcome.jobs = writeScenes(run);
    outcome.allWithin = builds.submission.ok;
    const std::string imagesDir = result.outDir + "/images";
    fs::create_directories(imagesDir);
    int renderTimeouts = 0, hiddenCount = 0;
    for (const SceneJob& job : outcome.jobs) {
        SceneEntry e;
        e.name = job.name;
        e.kind = job.kind;
        e.group = job.group;
        e.description = job.description;
        if (job.kind == SceneKind::Hidden) e.hiddenNumber = ++hiddenCount;
        e.maxScore = pointsFor(rubric, job);
        const bool stability = job.group == "stability";
        const std::string tag = sceneTag(job);
        const std::string where = job.kind == SceneKind::Hidden ? "hidden scene " + std::to_string(e.hiddenNumber)
                                                                 : toString(job.kind) + " " + job.name;
        if (!builds.submission.ok) {  // nothing to compare with: the solution's renders would only cost time
            e.problem = "not rendered: the submission does not compile";
            result.scenes.push_back(e);
            outcome.allWithin = false;
            continue;
        }
        const Scene scene = loadScene(job.path);
        const Color background(scene.background);
        // The public scenes are timed as the median of a few renders; the rest render once.
        const int repeats = job.kind == SceneKind::Public ? rubric.rendersPerScene : 1;
        const Rendered sol = solutionRender(run, builds.solution.worker, job, repeats);
        Image truth = sol.image;
        if (stability) {
            const Rendered dbl = solutionRender(run, builds.solution.workerDouble, job, 1);
            truth = dbl.image;
            e.truthName = "the solution in double";
            const Comparison floatVsTruth = compareImages(sol.image, truth, rubric.pixelThreshold);
            e.floatVsDouble = objectFraction(floatVsTruth, sol.image, truth, background, rubric.pixelThreshold);
        }
        e.solSeconds = sol.seconds;
        e.imageSol = "images/" + tag + "_solution.png";
        writePng(result.outDir + "/" + e.imageSol, truth);

        if (!job.reference.empty()) {
            try {
                const Comparison rc = compareImages(sol.image, readImage(job.reference), rubric.referenceThreshold);
                if (!rc.sizesMatch)
                    e.referenceNote = "reference_images/" + job.name + ".png has another size than the scene: regenerate it with ./rt references";
                else if (rc.differing > 0)
                    e.referenceNote = "reference_images/" + job.name + ".png disagrees with the solution rendered now on " +
                                      std::to_string(rc.differing) + " pixels: regenerate it with ./rt references";
            } catch (const std::exception& ex) {
                e.referenceNote = std::string("reference image unreadable: ") + ex.what();
            }
            if (!e.referenceNote.empty()) run.event(EventKind::Note, "reference image of " + job.name, e.referenceNote);
        }

        // After two renders ran into their limit the submission most likely loops: the rest get a
        // shorter one, so that grading it does not take minutes.
        const double limit = renderTimeouts >= 2 ? std::max(0.5, 2 * sol.seconds)
                                                 : std::max(rubric.renderMinSeconds, rubric.renderFactor * sol.seconds);
        const Rendered mine = render(run, builds.subWorker, job, run.sandbox.get(), repeats, limit);
        if (mine.child.outputBytes > 0) e.output = quoteOutput(mine.child.output, mine.child.outputBytes);
        if (!mine.ok) {
            e.problem = "your program " + mine.problem;
            if (mine.kind == EventKind::Timeout) ++renderTimeouts;
            run.event(mine.kind, where, e.problem + (e.output.empty() ? "" : "; " + e.output), job.kind == SceneKind::Hidden);
        } else {
            e.rendered = true;
            e.subSeconds = mine.seconds;
            const Comparison c = compareImages(mine.image, truth, rubric.pixelThreshold);
            e.fraction = objectFraction(c, mine.image, truth, background, rubric.pixelThreshold);
            e.maxDifference = c.maxDifference;
            if (c.nonFinite > 0)
                run.event(EventKind::NonFinite, where,
                          std::to_string(c.nonFinite) + " pixels are NaN or infinite (shown magenta): a t that is NaN "
                          "or infinite reached the shading", job.kind == SceneKind::Hidden);
            if (mine.child.outputBytes > 0)
                run.event(EventKind::Output, where,
                          "your program printed " + std::to_string(mine.child.outputBytes) +
                              " bytes while rendering; the grader ignores what a submission prints",
                          job.kind == SceneKind::Hidden);
            // At the extremes float itself is far from the truth (small_sphere_far_away: rings over
            // a third of the sphere), and another float formula rounds elsewhere: a float tree is held
            // to the float solution's own distance from the truth, with an allowance.
            const double excess =
                stability ? std::max(0.0, e.fraction - rubric.stabilityAllowance * e.floatVsDouble) : e.fraction;
            e.score = rubric.imageScore(excess, e.maxScore);
            e.imageSub = "images/" + tag + "_yours.png";
            e.imageDiff = "images/" + tag + "_difference.png";
            writePng(result.outDir + "/" + e.imageSub, mine.image);
            writePng(result.outDir + "/" + e.imageDiff, heatMap(truth, c, mine.image));
            if (e.solSeconds > 0 && e.subSeconds > 0) outcome.ratios.push_back(e.subSeconds / e.solSeconds);
            if (job.kind != SceneKind::Variation && !stability) {
                outcome.subImages[tag] = mine.image;
                outcome.solImages[tag] = sol.image;
            }
        }
        result.scenes.push_back(e);
    }
    holdPublicScenesToVariations(result, outcome.jobs);
    double errorSum = 0;
    for (const SceneEntry& s : result.scenes) {
        if (s.score < s.maxScore - 1e-9) outcome.allWithin = false;
        errorSum += s.rendered ? s.fraction : 1.0;
    }
    result.meanImageError = result.scenes.empty() ? 0 : errorSum / double(result.scenes.size());
    result.renderSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return outcome;
}

}  // namespace rt::grading
