// Stage 3: every scene rendered by the solution (the truth) and by the submission, each render a
// child of its own, compared in the grader and scored by the share of object pixels that differ.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

#include "compare.hpp"
#include "differential.hpp"
#include "diagnosis.hpp"
#include "rt/image_io.hpp"
#include "rt/scene.hpp"
#include "stages.hpp"
#include "text.hpp"
#include "worker_protocol.hpp"

namespace rt::grading {

namespace fs = std::filesystem;

namespace {

// CPU time a render may spend beyond its limit on starting: the scene's load and the BVH's build,
// which the solution's time includes too. Tens of milliseconds for the kit's scenes.
constexpr double kRenderStartSeconds = 0.25;

struct Rendered {
    bool ok = false;
    Image image;
    ObjectKinds kinds;     // what each pixel shows, by the tree's own closestHit (for the diagnosis)
    ChildResult child;     // of the render that failed, or of the first
    std::string problem;   // why there is no image, in words (no output quoted)
    EventKind kind = EventKind::Note;
    double seconds = 0;
    std::string cacheFile;  // a solution's render kept in the cache: its entry there (else "")
};

// Renders `job` with `worker` in a job folder of its own: the scene's file, the public meshes,
// and one file to write. `sandbox` null: a trusted worker.
Rendered renderOnce(const Run& run, const std::string& worker, const SceneJob& job, const Sandbox* sandbox, double limit,
                    const Sandbox* measuredLike = nullptr)
{
    Rendered out;
    const RunFolder& folder = *run.folder;
    const SceneJobFolder jobFolder(folder, "render", job.path, sandbox);
    const std::string& dir = jobFolder.path();
    const std::string image = folder.newOutput(dir, "image.raw", sandbox);
    const std::string ids = folder.newOutput(dir, "image.raw.ids", sandbox);

    // The limit is on CPU time, which a loop that never ends spends at once and a busy machine
    // does not inflate; the wall clock only stops what waits forever without spending any. The
    // worker stops itself at the limit (a CPU-time timer); RLIMIT_CPU, in whole seconds and a
    // second above, is the bound the tree cannot lift.
    const double cpu = limit * run.threads + kRenderStartSeconds;
    char cpuText[32];
    std::snprintf(cpuText, sizeof cpuText, "%.3f", cpu);
    ChildSpec spec;
    spec.argv = {worker, "render", "scene.json", "image.raw", "--threads", std::to_string(run.threads), "--cpu-seconds", cpuText};
    spec.workDir = dir;
    spec.logPath = folder.newLog("render-" + sceneTag(job));
    spec.sandbox = sandbox;
    spec.readOnly = {folder.publicDir(), folder.binDir(), dir};
    spec.measuredLike = sandbox ? nullptr : measuredLike;
    if (spec.measuredLike) spec.readOnly.push_back(fs::path(worker).parent_path().string());  // the trusted worker's folder
    spec.writable = {image, ids};
    spec.limits.cpuSeconds = cpu + 1;
    spec.limits.wallSeconds = 2 * limit + 2;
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
        out.kinds = readObjectKinds(ids, job.width, job.height);
        out.ok = true;
    } catch (const std::exception& e) {
        out.kind = EventKind::BadImage;
        out.problem = std::string("exited with status 0 but ") + e.what();
    }
    return out;
}

// `repeats` renders, the median time, the first image kept.
Rendered render(const Run& run, const std::string& worker, const SceneJob& job, const Sandbox* sandbox, int repeats, double limit)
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
// prepare fills it): keyed by the worker and the scene file. A variation is drawn from the run's
// seed: cached too when the seed was given (a batch's submissions share one, and so do gradings
// run again with --seed), never for a seed drawn at random, which no later grading meets.
Rendered solutionRender(const Run& run, const std::string& worker, const SceneJob& job, int repeats)
{
    const bool cacheable = job.kind != SceneKind::Variation || run.opts.seedGiven;
    const std::string key = hashText(readFile(worker) + '\0' + job.contentHash);
    const std::string dir = run.cacheDir + "/solution-renders";
    const std::string file = dir + "/" + key + ".raw", seconds = dir + "/" + key + ".seconds";
    if (cacheable && fs::exists(file) && fs::exists(seconds)) {
        try {
            Rendered r;
            r.image = readWorkerImage(file, job.width, job.height, -1);
            r.kinds = readObjectKinds(file + ".ids", job.width, job.height);
            r.seconds = std::stod(readFile(seconds));
            r.ok = true;
            r.cacheFile = file;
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
        writeFile(file + ".ids", std::string(r.kinds.begin(), r.kinds.end()));
        writeFile(file, raw);
        writeFile(seconds, format("%.6f", r.seconds));
        r.cacheFile = file;
    }
    return r;
}

// A copy `width` pixels wide (and as tall as its shape makes it), each pixel the mean of the block
// of the original it covers: the thumbnails Gradescope's page embeds.
Image shrunk(const Image& image, int width)
{
    const int factor = std::max(1, image.width() / width);
    Image out(std::max(1, image.width() / factor), std::max(1, image.height() / factor));
    for (int y = 0; y < out.height(); ++y)
        for (int x = 0; x < out.width(); ++x) {
            Color sum(0);
            for (int dy = 0; dy < factor; ++dy)
                for (int dx = 0; dx < factor; ++dx) {
                    const Color c = image.pixel(x * factor + dx, y * factor + dy);
                    for (int k = 0; k < 3; ++k) sum[k] += std::isfinite(c[k]) ? c[k] : (k == 1 ? 0.0f : 1.0f);
                }
            out.setPixel(x, y, sum / float(factor * factor));
        }
    return out;
}

void writePng(const std::string& path, const Image& image)
{
    Image clamped = image;
    for (Color& c : clamped.pixels())
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(c[k])) c[k] = k == 1 ? 0.0f : 1.0f;  // NaN and infinity show magenta
    writeImage(path, clamped);
}

// The solution's image for the report: a cached render's is written once, into the cache beside
// it, and copied from there.
void writeSolutionPng(const std::string& path, const Rendered& sol)
{
    if (sol.cacheFile.empty()) return writePng(path, sol.image);
    const std::string png = sol.cacheFile + ".png";
    if (!fs::exists(png)) writePng(png, sol.image);
    fs::copy_file(png, path, fs::copy_options::overwrite_existing);
}

// What the solution's render says of the scene's reference image, "" when they agree: compared
// once for each pair of render and reference file, the answer kept in the cache.
std::string referenceNote(const Rendered& sol, const SceneJob& job, double threshold)
{
    std::string reference;
    try {
        reference = readFile(job.reference);
    } catch (const std::exception& ex) {
        return std::string("reference image unreadable: ") + ex.what();
    }
    const std::string kept = sol.cacheFile.empty() ? "" : sol.cacheFile + "." + hashText(reference) + ".reference";
    if (!kept.empty() && fs::exists(kept)) return readFile(kept);
    std::string note;
    try {
        const Comparison rc = compareImages(sol.image, readImage(job.reference), threshold);
        if (!rc.sizesMatch)
            note = "reference_images/" + job.name + ".png has another size than the scene: regenerate it with ./rt references";
        else if (rc.differing > 0)
            note = "reference_images/" + job.name + ".png disagrees with the solution rendered now on " +
                   std::to_string(rc.differing) + " pixels: regenerate it with ./rt references";
    } catch (const std::exception& ex) {
        return std::string("reference image unreadable: ") + ex.what();
    }
    if (!kept.empty()) writeFile(kept, note);
    return note;
}

double pointsFor(const Rubric& rubric, const SceneJob& job)
{
    const bool precision = job.group == Group::Stability;
    switch (job.kind) {
    case SceneKind::Variation: return precision ? rubric.stabilityVariationPoints : rubric.variationPoints;
    case SceneKind::Hidden: return precision ? rubric.stabilityScenePoints : rubric.hiddenScenePoints;
    case SceneKind::Public: break;
    }
    return rubric.publicScenePoints(job.name);  // the preview's and the catalogue's rule too
}

// A public scene's reference image is in every student's hands and could be replayed: a public
// scene earns its points only in the proportion its fresh variation earns (drawn from this run's
// seed, it cannot be known before). Every public scene has a variation of its own, the precision
// scenes too, so that no scene is held to another scene's image.
void holdPublicScenesToVariations(std::vector<SceneEntry>& scenes)
{
    // A variation that earns at least half its points leaves the public scene its own: the gate is
    // there for a replayed image (a variation's share near 0), and a tree that is nearly right
    // must not see each seed's variation moved twice into its points.
    auto share = [](const SceneEntry& s) { return std::min(1.0, 2 * s.share); };
    for (SceneEntry& s : scenes) {
        if (s.kind != SceneKind::Public || s.score <= 0) continue;
        for (const SceneEntry& v : scenes) {
            if (v.kind != SceneKind::Variation || v.name != s.name) continue;
            const double gate = share(v);
            if (gate < 1 - 1e-9) {
                s.score *= gate;
                s.reduction += std::string(s.reduction.empty() ? "" : "; then ") +
                               format("held to its variation: %.0f%% of the points, because the same scene drawn "
                                      "afresh for this run scores %s of full marks as an image (a public scene scores "
                                      "only as far as its variation scores at least half)",
                                      100 * gate, percent(v.share).c_str());
            }
        }
    }
}

}  // namespace

TimedRender renderTimed(const Run& run, const std::string& worker, const SceneJob& job, const Sandbox* sandbox, double limit)
{
    const Rendered r = renderOnce(run, worker, job, sandbox, limit, run.sandbox.get());
    TimedRender t;
    t.ok = r.ok;
    t.image = r.image;
    t.child = r.child;
    t.problem = r.problem;
    return t;
}

std::string sceneTag(const SceneJob& job)
{
    return (job.kind == SceneKind::Variation ? "variation_" : job.kind == SceneKind::Hidden ? "hidden_" : "") + job.name;
}

namespace {

std::vector<SceneJob> writeScenes(const Run& run, std::uint64_t seed)
{
    std::vector<SceneJob> jobs = prepareScenes(run.root, run.folder->scenesDir(), seed, run.rubric.variationSize,
                                               run.rubric.stabilityScenes);
    // The meshes are public: a copy the children may read. The scene files stay in trusted/.
    // (Once per run: with Options::seeds the scenes are written again for each seed.)
    if (fs::exists(run.folder->scenesDir() + "/meshes") && !fs::exists(run.folder->publicDir() + "/meshes"))
        copyTree(run.folder->scenesDir() + "/meshes", run.folder->publicDir() + "/meshes");
    return jobs;
}

// A scene's outcome: its entry, what happened, and (a fixed scene's) the images the diagnosis reads.
struct RenderedScene {
    SceneEntry entry;
    std::vector<Event> events;
    bool timedOut = false;  // the submission's render ran into its limit
    struct Images {
        Image sub, sol;
        ObjectKinds subKinds, solKinds;
        std::string solRender;
        Comparison subVsSol;
    };
    std::optional<Images> images;  // a fixed scene that rendered, not a precision one
};

// Renders one scene with both trees, compares and scores it. `hiddenNumber`: what a hidden scene
// is called ("hidden scene N"); `looping`: earlier renders ran into their limit twice, so this one
// gets a shorter one; the images go to `outDir`.
RenderedScene renderJob(const Run& run, const Builds& builds, const SceneJob& job, const std::string& buildProblem,
                        int hiddenNumber, bool looping, const std::string& outDir)
{
    const Rubric& rubric = run.rubric;
    RenderedScene out;
    SceneEntry& e = out.entry;
    e.name = job.name;
    e.kind = job.kind;
    e.group = job.group;
    e.description = job.description;
    e.hiddenNumber = hiddenNumber;
    e.maxScore = pointsFor(rubric, job);
    const bool stability = job.group == Group::Stability;
    const std::string tag = sceneTag(job);
    const std::string where = job.kind == SceneKind::Hidden ? "hidden scene " + std::to_string(e.hiddenNumber)
                                                             : toString(job.kind) + " " + job.name;
    if (!builds.submission.ok) {  // nothing to compare with: the solution's renders would only cost time
        e.problem = "not rendered: " + buildProblem;
        e.reduction = e.problem;
        return out;
    }
    const Scene scene = loadScene(job.path);
    const Color background(scene.background);
    // The speed is timed in the worker on the speed scene (stage_speed.cpp): one render each.
    const int repeats = 1;
    const Rendered sol = solutionRender(run, builds.solution.worker, job, repeats);
    Image truth = sol.image;
    Comparison floatVsTruth;
    // A hidden scene's images (and their names) are the instructor's: in instructor/, which the
    // student's report.html never shows (report.cpp).
    const std::string images = job.kind == SceneKind::Hidden ? "instructor/images/" : "images/";
    e.imageSol = images + tag + "_solution.png";
    if (stability) {
        const Rendered dbl = solutionRender(run, builds.solution.workerDouble, job, 1);
        truth = dbl.image;
        e.truthName = "the solution in double";
        floatVsTruth = compareImages(sol.image, truth, rubric.pixelThreshold);
        e.floatVsDouble = objectFraction(floatVsTruth, sol.image, truth, background, rubric.pixelThreshold);
        writeSolutionPng(outDir + "/" + e.imageSol, dbl);
    } else {
        writeSolutionPng(outDir + "/" + e.imageSol, sol);
    }
    e.solSeconds = sol.seconds;

    if (!job.reference.empty()) {
        e.referenceNote = referenceNote(sol, job, rubric.referenceThreshold);
        if (!e.referenceNote.empty()) addEvent(out.events, EventKind::Note, "reference image of " + job.name, e.referenceNote);
    }

    // After two renders ran into their limit the submission most likely loops: the rest get a
    // shorter one, so that grading it does not take minutes.
    const double limit = looping ? std::max(0.5, 2 * sol.seconds) : std::max(rubric.renderMinSeconds, rubric.renderFactor * sol.seconds);
    const Rendered mine = render(run, builds.subWorker, job, run.sandbox.get(), repeats, limit);
    const bool hidden = job.kind == SceneKind::Hidden;
    if (!mine.ok) {
        // What it printed helps to find a crash; after a render that worked it is only noise.
        if (mine.child.outputBytes > 0) e.output = quoteOutput(mine.child.output, mine.child.outputBytes);
        e.problem = "your program " + mine.problem;
        e.reduction = "no image: " + e.problem;
        out.timedOut = mine.kind == EventKind::Timeout;
        addEvent(out.events, mine.kind, where, e.problem + (e.output.empty() ? "" : "; " + e.output), hidden);
        return out;
    }
    e.rendered = true;
    e.subSeconds = mine.seconds;
    const Comparison c = compareImages(mine.image, truth, rubric.pixelThreshold);
    e.fraction = objectFraction(c, mine.image, truth, background, rubric.pixelThreshold);
    e.maxDifference = c.maxDifference;
    if (c.nonFinite > 0)
        addEvent(out.events, EventKind::NonFinite, where,
                 std::to_string(c.nonFinite) + " pixels are NaN or infinite (shown magenta): a t that is NaN "
                 "or infinite reached the shading", hidden);
    if (mine.child.outputBytes > 0)
        addEvent(out.events, EventKind::Output, where,
                 "your program printed " + std::to_string(mine.child.outputBytes) +
                     " bytes while rendering; the grader ignores what a submission prints", hidden);
    // At the extremes float itself is far from the truth (small_sphere_far_away: rings over
    // a third of the sphere): the outline and the shading are held to the float solution's
    // own, and what a tree gets right beyond it earns a bonus (precisionScore, scoring.hpp).
    const std::string band = format("full marks up to %s, none from %s, linear between",
                                    percent(rubric.image.fullAt).c_str(), percent(rubric.image.zeroFrom).c_str());
    if (stability) {
        // Scored on a point of its own when it has none (a precision scene's variation: a check).
        const double points = e.maxScore > 0 ? e.maxScore : 1.0;
        const PrecisionScore p = precisionScore(c, floatVsTruth, mine.image, sol.image, truth, background, rubric, points);
        e.share = p.score / points;
        // The bonus is the public scene's (one per precision scene): its variation only checks it.
        e.bonus = job.kind == SceneKind::Variation ? 0 : p.bonus;
        e.score = e.share * e.maxScore + e.bonus;
        e.outline = p.outline;
        e.floatOutline = p.floatOutline;
        if (p.floatWrong > 0) e.rightWhereFloatWrong = p.rightWhereFloatWrong;
        if (e.share < 1 - 1e-9)
            e.reduction = format("held to the float solution's own error: the outline differs on %s of the object "
                                 "pixels (%s forgiven, twice the float solution's) and the shading on %s (%s "
                                 "forgiven); what is beyond is scored %s",
                                 percent(p.outline).c_str(), percent(2 * p.floatOutline).c_str(), percent(p.shading).c_str(),
                                 percent(rubric.stabilityAllowance * p.floatShading).c_str(), band.c_str());
    } else {
        e.share = rubric.imageScore(e.fraction, 1.0);
        e.score = e.share * e.maxScore;
        if (e.share < 1 - 1e-9)
            e.reduction = percent(e.fraction) + " of the object pixels differ from " + e.truthName + " (" + band + ")";
    }
    e.imageSub = images + tag + "_yours.png";
    e.imageDiff = images + tag + "_difference.png";
    writePng(outDir + "/" + e.imageSub, mine.image);
    const Image heat = heatMap(truth, c, mine.image);
    writePng(outDir + "/" + e.imageDiff, heat);
    if (!hidden) {
        e.thumbSub = "images/thumbs/" + tag + "_yours.png";
        e.thumbSol = "images/thumbs/" + tag + "_solution.png";
        e.thumbDiff = "images/thumbs/" + tag + "_difference.png";
        writePng(outDir + "/" + e.thumbSub, shrunk(mine.image, 128));
        writePng(outDir + "/" + e.thumbSol, shrunk(truth, 128));
        writePng(outDir + "/" + e.thumbDiff, shrunk(heat, 128));
    }
    if (job.kind != SceneKind::Variation && !stability)
        out.images = RenderedScene::Images{mine.image, sol.image, mine.kinds, sol.kinds, sol.cacheFile, c};
    return out;
}

// The scenes of `jobs` rendered one after the other (`fixed`: the entries of the fixed scenes
// already rendered, which are not rendered again), into `outDir`; `renderTimeouts` counts on from
// the renders before.
SceneOutcome renderAll(const Run& run, const Builds& builds, std::vector<SceneJob> jobs, const std::string& buildProblem,
                       const std::string& outDir, const std::vector<SceneEntry>* fixed, int renderTimeouts)
{
    SceneOutcome outcome;
    outcome.jobs = std::move(jobs);
    outcome.allWithin = builds.submission.ok;
    outcome.renderTimeouts = renderTimeouts;
    fs::create_directories(outDir + "/images/thumbs");
    fs::create_directories(outDir + "/instructor/images");
    if (fixed) outcome.entries = *fixed;
    int hiddenCount = 0;
    for (const SceneJob& job : outcome.jobs) {
        if (job.kind == SceneKind::Hidden) ++hiddenCount;
        if (fixed && job.kind != SceneKind::Variation) continue;
        RenderedScene r = renderJob(run, builds, job, buildProblem, job.kind == SceneKind::Hidden ? hiddenCount : 0,
                                    outcome.renderTimeouts >= 2, outDir);
        if (r.timedOut) ++outcome.renderTimeouts;
        outcome.events.insert(outcome.events.end(), r.events.begin(), r.events.end());
        if (r.images) {
            const std::string tag = sceneTag(job);
            outcome.images.sub[tag] = std::move(r.images->sub);
            outcome.images.sol[tag] = std::move(r.images->sol);
            outcome.images.subKinds[tag] = std::move(r.images->subKinds);
            outcome.images.solKinds[tag] = std::move(r.images->solKinds);
            outcome.images.solRenders[tag] = r.images->solRender;
            outcome.images.subVsSol[tag] = std::move(r.images->subVsSol);
        }
        outcome.entries.push_back(std::move(r.entry));
    }
    for (const SceneEntry& e : outcome.entries)
        if (e.kind != SceneKind::Variation) outcome.fixedEntries.push_back(e);
    holdPublicScenesToVariations(outcome.entries);
    double errorSum = 0;
    for (const SceneEntry& s : outcome.entries) {
        if (s.share < 1 - 1e-9 || s.score < s.maxScore - 1e-9) outcome.allWithin = false;
        errorSum += s.rendered ? s.fraction : 1.0;
    }
    outcome.meanImageError = outcome.entries.empty() ? 0 : errorSum / double(outcome.entries.size());
    return outcome;
}

}  // namespace

void renderSolutionScenes(const Run& run, const TreeBuild& solution)
{
    for (const SceneJob& job : writeScenes(run, run.seed)) {
        if (job.kind == SceneKind::Variation) continue;
        solutionRender(run, solution.worker, job, 1);
        if (job.group == Group::Stability) solutionRender(run, solution.workerDouble, job, 1);
    }
}

SceneOutcome renderScenes(const Run& run, const Builds& builds, const std::string& buildProblem)
{
    const auto t0 = std::chrono::steady_clock::now();
    SceneOutcome outcome = renderAll(run, builds, writeScenes(run, run.seed), buildProblem, run.outDir, nullptr, 0);
    outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return outcome;
}

namespace {
// The points of what a seed changes: the scenes, the variations' hold on the public ones
// included, and the differential tests.
double seededPoints(const std::vector<SceneEntry>& scenes, double differential)
{
    double points = differential;
    for (const SceneEntry& e : scenes) points += e.score;
    return points;
}
}  // namespace

SeedsOutcome gradeSeeds(const Run& run, const Builds& builds, const SceneOutcome* graded, double gradedDifferential,
                        const std::string& outDir)
{
    const Rubric& rubric = run.rubric;
    SeedsOutcome out;
    for (const Routine r : kRoutines) out.maxScore += rubric.differentialPoints.at(groupOf(r));
    std::vector<SceneEntry> fixed;
    int renderTimeouts = 0;
    if (graded) {
        // The full grading of the first seed is its first score; the further seeds reuse its fixed scenes.
        fixed = graded->fixedEntries;
        renderTimeouts = graded->renderTimeouts;
        for (const SceneEntry& e : graded->entries) out.maxScore += e.maxScore;
        out.scores.push_back({run.seed, seededPoints(graded->entries, gradedDifferential)});
    }
    // One query process of each tree answers the differential tests of every seed, as one answers
    // every unit test of a grading (a process that crashes or hangs is replaced).
    std::optional<RemoteTree> solutionTree, subTree;
    if (builds.submission.ok) {
        solutionTree.emplace("the solution", serverSpec(run, builds.solution.worker, nullptr, "solution"), rubric.querySeconds);
        subTree.emplace("your submission", serverSpec(run, builds.subWorker, run.sandbox.get(), "submission"),
                        rubric.querySeconds);
    }
    for (int k = graded ? 1 : 0; k < run.opts.seeds; ++k) {
        const std::uint64_t seed = run.seed + std::uint64_t(k);
        // The fixed scenes do not change with the seed: rendered once, their points then held to
        // each seed's variations as in a full grading.
        const SceneOutcome scenes = renderAll(run, builds, writeScenes(run, seed), "", outDir,
                                              fixed.empty() ? nullptr : &fixed, renderTimeouts);
        renderTimeouts = scenes.renderTimeouts;
        if (fixed.empty()) {
            fixed = scenes.fixedEntries;
            for (const SceneEntry& e : scenes.entries) out.maxScore += e.maxScore;
        }
        double differential = 0;
        if (subTree) {
            differential += differentialEntry(differentialSpheres(*subTree, *solutionTree, seed, rubric), rubric).score;
            differential += differentialEntry(differentialTriangles(*subTree, *solutionTree, seed + 1, rubric), rubric).score;
        }
        out.scores.push_back({seed, seededPoints(scenes.entries, differential)});
    }
    return out;
}

}  // namespace rt::grading
