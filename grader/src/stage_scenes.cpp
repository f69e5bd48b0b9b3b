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
Rendered renderOnce(Run& run, const std::string& worker, const SceneJob& job, const Sandbox* sandbox, double limit,
                    const Sandbox* measuredLike = nullptr)
{
    Rendered out;
    RunFolder& folder = *run.folder;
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
// prepare fills it): keyed by the worker and the scene file. A variation is drawn from the run's
// seed: cached too when the seed was given (a batch's submissions share one, and so do gradings
// run again with --seed), never for a seed drawn at random, which no later grading meets.
Rendered solutionRender(Run& run, const std::string& worker, const SceneJob& job, int repeats)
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
    if (job.kind == SceneKind::Variation) return rubric.variationPoints;
    if (job.group == Group::Stability) return rubric.stabilityScenePoints;
    if (job.kind == SceneKind::Public && rubric.sceneOverrides.count(job.name)) return rubric.sceneOverrides.at(job.name);
    return job.kind == SceneKind::Hidden ? rubric.hiddenScenePoints
           : job.kind == SceneKind::Variation ? rubric.variationPoints
                                              : rubric.scenePoints;
}

// A public scene's reference image is in every student's hands and could be replayed: a public
// scene earns its points only in the proportion its fresh variation earns (drawn from this run's
// seed, it cannot be known before). Every public scene has a variation of its own, the precision
// scenes too, so that no scene is held to another scene's image.
void holdPublicScenesToVariations(GradeResult& result)
{
    // A variation that earns at least half its points leaves the public scene its own: the gate is
    // there for a replayed image (a variation's share near 0), and a tree that is nearly right
    // must not see each seed's variation moved twice into its points.
    auto share = [](const SceneEntry& s) { return s.maxScore > 0 ? std::min(1.0, 2 * s.score / s.maxScore) : 1.0; };
    for (SceneEntry& s : result.scenes) {
        s.imageScore = s.score;
        if (s.kind != SceneKind::Public || s.score <= 0) continue;
        for (const SceneEntry& v : result.scenes) {
            if (v.kind != SceneKind::Variation || v.name != s.name) continue;
            const double gate = share(v);
            if (gate < 1 - 1e-9) {
                s.score *= gate;
                s.reduction += std::string(s.reduction.empty() ? "" : "; then ") +
                               format("held to its variation: %.0f%% of the points, because the same scene drawn "
                                      "afresh for this run earns %s of its %s (a public scene scores only as far as its "
                                      "variation earns at least half its points)",
                                      100 * gate, format("%.1f", v.score).c_str(), format("%.1f", v.maxScore).c_str());
            }
        }
    }
}

}  // namespace

TimedRender renderTimed(Run& run, const std::string& worker, const SceneJob& job, const Sandbox* sandbox, double limit)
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

std::vector<SceneJob> writeScenes(Run& run)
{
    std::vector<SceneJob> jobs = prepareScenes(run.root, run.folder->scenesDir(), run.result.seed, run.rubric.variationSize,
                                               run.rubric.stabilityScenes);
    // The meshes are public: a copy the children may read. The scene files stay in trusted/.
    // (Once per run: with Options::seeds the scenes are written again for each seed.)
    if (fs::exists(run.folder->scenesDir() + "/meshes") && !fs::exists(run.folder->publicDir() + "/meshes"))
        copyTree(run.folder->scenesDir() + "/meshes", run.folder->publicDir() + "/meshes");
    return jobs;
}

}  // namespace

void renderSolutionScenes(Run& run, const TreeBuild& solution)
{
    for (const SceneJob& job : writeScenes(run)) {
        if (job.kind == SceneKind::Variation) continue;
        solutionRender(run, solution.worker, job, 1);
        if (job.group == Group::Stability) solutionRender(run, solution.workerDouble, job, 1);
    }
}

// Renders one scene with both trees, compares and scores it, and adds its entry to the result.
void renderJob(Run& run, const Builds& builds, const SceneJob& job, SceneOutcome& outcome, int& renderTimeouts,
               int& hiddenCount)
{
    GradeResult& result = run.result;
    const Rubric& rubric = run.rubric;
    SceneEntry e;
    e.name = job.name;
    e.kind = job.kind;
    e.group = job.group;
    e.description = job.description;
    if (job.kind == SceneKind::Hidden) e.hiddenNumber = ++hiddenCount;
    e.maxScore = pointsFor(rubric, job);
    const bool stability = job.group == Group::Stability;
    const std::string tag = sceneTag(job);
    const std::string where = job.kind == SceneKind::Hidden ? "hidden scene " + std::to_string(e.hiddenNumber)
                                                             : toString(job.kind) + " " + job.name;
    if (!builds.submission.ok) {  // nothing to compare with: the solution's renders would only cost time
        e.problem = "not rendered: " + result.buildProblem;
        e.reduction = e.problem;
        result.scenes.push_back(e);
        outcome.allWithin = false;
        return;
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
        writeSolutionPng(result.outDir + "/" + e.imageSol, dbl);
    } else {
        writeSolutionPng(result.outDir + "/" + e.imageSol, sol);
    }
    e.solSeconds = sol.seconds;

    if (!job.reference.empty()) {
        e.referenceNote = referenceNote(sol, job, rubric.referenceThreshold);
        if (!e.referenceNote.empty()) run.event(EventKind::Note, "reference image of " + job.name, e.referenceNote);
    }

    // After two renders ran into their limit the submission most likely loops: the rest get a
    // shorter one, so that grading it does not take minutes.
    const double limit = renderTimeouts >= 2 ? std::max(0.5, 2 * sol.seconds)
                                             : std::max(rubric.renderMinSeconds, rubric.renderFactor * sol.seconds);
    const Rendered mine = render(run, builds.subWorker, job, run.sandbox.get(), repeats, limit);
    if (!mine.ok) {
        // What it printed helps to find a crash; after a render that worked it is only noise.
        if (mine.child.outputBytes > 0) e.output = quoteOutput(mine.child.output, mine.child.outputBytes);
        e.problem = "your program " + mine.problem;
        e.reduction = "no image: " + e.problem;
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
        // a third of the sphere): the outline and the shading are held to the float solution's
        // own, and what a tree gets right beyond it earns a bonus (precisionScore, scoring.hpp).
        const std::string band = format("full marks up to %s, none from %s, linear between",
                                        percent(rubric.image.fullAt).c_str(), percent(rubric.image.zeroFrom).c_str());
        if (stability) {
            const PrecisionScore p =
                precisionScore(c, floatVsTruth, mine.image, sol.image, truth, background, rubric, e.maxScore);
            // The bonus is the public scene's (one per precision scene): its variation only checks it.
            e.bonus = job.kind == SceneKind::Variation ? 0 : p.bonus;
            e.score = p.score + e.bonus;
            e.outline = p.outline;
            e.floatOutline = p.floatOutline;
            e.rightWhereFloatWrong = p.floatWrong > 0 ? p.rightWhereFloatWrong : -1;
            if (p.score < e.maxScore - 1e-9)
                e.reduction = format("held to the float solution's own error: the outline differs on %s of the object "
                                     "pixels (%s forgiven, twice the float solution's) and the shading on %s (%s "
                                     "forgiven); what is beyond is scored %s",
                                     percent(p.outline).c_str(), percent(2 * p.floatOutline).c_str(),
                                     percent(p.shading).c_str(), percent(rubric.stabilityAllowance * p.floatShading).c_str(),
                                     band.c_str());
        } else {
            e.score = rubric.imageScore(e.fraction, e.maxScore);
            if (e.score < e.maxScore - 1e-9)
                e.reduction = percent(e.fraction) + " of the object pixels differ from " + e.truthName + " (" + band + ")";
        }
        e.imageSub = images + tag + "_yours.png";
        e.imageDiff = images + tag + "_difference.png";
        writePng(result.outDir + "/" + e.imageSub, mine.image);
        const Image heat = heatMap(truth, c, mine.image);
        writePng(result.outDir + "/" + e.imageDiff, heat);
        if (job.kind != SceneKind::Hidden) {
            e.thumbSub = "images/thumbs/" + tag + "_yours.png";
            e.thumbSol = "images/thumbs/" + tag + "_solution.png";
            e.thumbDiff = "images/thumbs/" + tag + "_difference.png";
            writePng(result.outDir + "/" + e.thumbSub, shrunk(mine.image, 128));
            writePng(result.outDir + "/" + e.thumbSol, shrunk(truth, 128));
            writePng(result.outDir + "/" + e.thumbDiff, shrunk(heat, 128));
        }
        if (job.kind != SceneKind::Variation && !stability) {
            outcome.subImages[tag] = mine.image;
            outcome.solImages[tag] = sol.image;
            outcome.subKinds[tag] = mine.kinds;
            outcome.solKinds[tag] = sol.kinds;
            outcome.solRenders[tag] = sol.cacheFile;
            outcome.subVsSol[tag] = c;
        }
    }
    result.scenes.push_back(e);
}

SceneOutcome renderScenes(Run& run, const Builds& builds)
{
    GradeResult& result = run.result;
    SceneOutcome outcome;
    const auto t0 = std::chrono::steady_clock::now();
    outcome.jobs = writeScenes(run);
    outcome.allWithin = builds.submission.ok;
    fs::create_directories(result.outDir + "/images/thumbs");
    fs::create_directories(result.outDir + "/instructor/images");
    int renderTimeouts = 0, hiddenCount = 0;
    for (const SceneJob& job : outcome.jobs) renderJob(run, builds, job, outcome, renderTimeouts, hiddenCount);
    outcome.renderTimeouts = renderTimeouts;
    for (const SceneEntry& e : result.scenes)
        if (e.kind != SceneKind::Variation) outcome.fixedEntries.push_back(e);
    holdPublicScenesToVariations(result);
    double errorSum = 0;
    for (const SceneEntry& s : result.scenes) {
        if (s.score < s.maxScore - 1e-9) outcome.allWithin = false;
        errorSum += s.rendered ? s.fraction : 1.0;
    }
    result.meanImageError = result.scenes.empty() ? 0 : errorSum / double(result.scenes.size());
    result.renderSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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

void gradeSeeds(Run& run, const Builds& builds, const SceneOutcome* graded)
{
    const Rubric& rubric = run.rubric;
    GradeResult& result = run.result;
    const std::uint64_t first = result.seed;
    double maxPoints = 0;
    for (const Routine r : kRoutines) maxPoints += rubric.differentialPoints.at(groupOf(r));
    std::vector<SceneEntry> fixed;
    int renderTimeouts = 0;
    // A full grading of the first seed keeps its scenes, events and images for the reports: the
    // further seeds are graded beside them, into a folder of the run's own.
    const std::vector<SceneEntry> firstScenes = result.scenes;
    const std::vector<Event> firstEvents = result.events;
    const std::string outDir = result.outDir;
    if (graded) {
        fixed = graded->fixedEntries;
        renderTimeouts = graded->renderTimeouts;
        for (const SceneEntry& e : result.scenes) maxPoints += e.maxScore;
        result.seedScores.push_back({first, seededPoints(result.scenes, result.differentialScore)});
        result.outDir = run.folder->root() + "/further-seeds";
    }
    fs::create_directories(result.outDir + "/images/thumbs");
    fs::create_directories(result.outDir + "/instructor/images");
    // One query process of each tree answers the differential tests of every seed, as one answers
    // every unit test of a grading (a process that crashes or hangs is replaced).
    std::optional<RemoteTree> solutionTree, subTree;
    if (builds.submission.ok) {
        solutionTree.emplace("the solution", serverSpec(run, builds.solution.worker, nullptr, "solution"), rubric.querySeconds);
        subTree.emplace("your submission", serverSpec(run, builds.subWorker, run.sandbox.get(), "submission"),
                        rubric.querySeconds);
    }
    for (int k = graded ? 1 : 0; k < run.opts.seeds; ++k) {
        result.seed = first + std::uint64_t(k);
        SceneOutcome outcome;
        outcome.jobs = writeScenes(run);
        int hiddenCount = 0;
        result.scenes.clear();
        // The fixed scenes do not change with the seed: rendered once, their points then held to
        // each seed's variations as in a full grading.
        for (const SceneJob& job : outcome.jobs)
            if (job.kind == SceneKind::Variation || fixed.empty()) renderJob(run, builds, job, outcome, renderTimeouts, hiddenCount);
        if (fixed.empty()) {
            for (const SceneEntry& e : result.scenes)
                if (e.kind != SceneKind::Variation) fixed.push_back(e);
        } else {
            result.scenes.insert(result.scenes.begin(), fixed.begin(), fixed.end());
        }
        holdPublicScenesToVariations(result);
        if (k == 0)
            for (const SceneEntry& e : result.scenes) maxPoints += e.maxScore;
        double differential = 0;
        if (subTree) {
            differential += differentialEntry(differentialSpheres(*subTree, *solutionTree, result.seed, rubric), rubric).score;
            differential +=
                differentialEntry(differentialTriangles(*subTree, *solutionTree, result.seed + 1, rubric), rubric).score;
        }
        result.seedScores.push_back({result.seed, seededPoints(result.scenes, differential)});
    }
    result.seededMaxScore = maxPoints;
    result.seed = first;
    if (graded) {
        result.scenes = firstScenes;
        result.events = firstEvents;
        result.outDir = outDir;
    }
}

}  // namespace rt::grading
