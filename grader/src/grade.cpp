#include "grade.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <random>
#include <sys/stat.h>
#include <unistd.h>

#include "build.hpp"
#include "compare.hpp"
#include "diagnosis.hpp"
#include "differential.hpp"
#include "remote.hpp"
#include "rt/image_io.hpp"
#include "rt/scene.hpp"
#include "rt/schedule.hpp"
#include "sandbox.hpp"
#include "scenes.hpp"
#include "unit_tests.hpp"

namespace rt::grading {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string repoRoot()
{
    if (const char* env = std::getenv("RT_GRADE_SOURCE_DIR")) return env;
    return RT_GRADE_SOURCE_DIR;
}

std::string frameworkBuild()
{
    if (const char* env = std::getenv("RT_GRADE_FRAMEWORK_BUILD")) return env;
    return RT_GRADE_FRAMEWORK_BUILD;
}

namespace {

double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

double median(std::vector<double> v)
{
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct Rendered {
    bool ok = false;
    Image image;
    std::string problem;
    double seconds = 0;
};

// One grading run's folders, identities and workers.
struct Run {
    Options opts;
    Rubric rubric;
    GradeResult& result;
    std::string sandbox, binDir, scenesDir, subDir, trustedDir, logsDir, cacheDir;
    Identity sub, compile;
    int threads = 1;
    int counter = 0;

    explicit Run(GradeResult& r) : result(r) {}

    void event(const std::string& kind, const std::string& where, const std::string& detail)
    {
        result.events.push_back({kind, where, detail});
    }

    // Renders job with worker, `repeats` times (the median time), the first image kept.
    Rendered render(const std::string& worker, const SceneJob& job, bool trusted, int repeats, double limit)
    {
        Rendered out;
        std::vector<double> times;
        for (int k = 0; k < repeats; ++k) {
            const std::string workDir = (trusted ? trustedDir : subDir) + "/run" + std::to_string(++counter);
            fs::create_directories(workDir);
            if (!trusted && sub.uid >= 0) ::chown(workDir.c_str(), uid_t(sub.uid), gid_t(sub.gid));
            ::chmod(workDir.c_str(), 0700);
            // Each render sees its own scene only (the hidden ones are not in reach of another render,
            // which could print them into its report); the meshes are public.
            fs::copy_file(job.path, workDir + "/scene.json", fs::copy_options::overwrite_existing);
            ::chmod((workDir + "/scene.json").c_str(), 0644);
            if (fs::exists(scenesDir + "/meshes")) fs::create_symlink(scenesDir + "/meshes", workDir + "/meshes");
            ChildSpec spec;
            spec.argv = {worker, "render", "scene.json", "image.raw", "--threads", std::to_string(threads)};
            spec.workDir = workDir;
            spec.logPath = logsDir + "/run" + std::to_string(counter) + ".log";
            spec.identity = trusted ? Identity{} : sub;
            spec.limits.wallSeconds = limit;
            spec.limits.cpuSeconds = limit * threads + 1;
            spec.limits.addressSpace = rubric.memoryBytes;
            spec.limits.fileSize = std::size_t(64) << 20;
            spec.limits.processes = trusted ? 0 : 256;
            const ChildResult r = runChild(spec);
            if (!r.ok()) {
                out.problem = r.describe();
                if (!r.output.empty()) out.problem += "; its last output:\n" + r.output.substr(0, 2000);
                fs::remove_all(workDir);
                return out;
            }
            if (k == 0) {
                try {
                    out.image = readWorkerImage(workDir + "/image.raw", job.width, job.height, trusted ? -1 : sub.uid);
                } catch (const std::exception& e) {
                    out.problem = std::string("exited with status 0 but ") + e.what();
                    fs::remove_all(workDir);
                    return out;
                }
                if (!r.output.empty() && !trusted)
                    event("output", "render of " + job.name,
                          "your program printed " + std::to_string(r.output.size()) +
                              " bytes while rendering; the grader ignores what a submission prints");
            }
            times.push_back(r.wallSeconds);
            fs::remove_all(workDir);
        }
        out.ok = true;
        out.seconds = median(times);
        return out;
    }

    ChildSpec serverSpec(const std::string& worker, bool trusted, const std::string& label)
    {
        const std::string workDir = (trusted ? trustedDir : subDir) + "/server-" + label;
        fs::create_directories(workDir);
        if (!trusted && sub.uid >= 0) ::chown(workDir.c_str(), uid_t(sub.uid), gid_t(sub.gid));
        ChildSpec spec;
        spec.argv = {worker, "serve"};
        spec.workDir = workDir;
        spec.logPath = logsDir + "/server-" + label + ".log";
        spec.identity = trusted ? Identity{} : sub;
        spec.limits.wallSeconds = 1e9;  // each query has its own limit
        spec.limits.cpuSeconds = 120;
        spec.limits.addressSpace = rubric.memoryBytes;
        spec.limits.processes = trusted ? 0 : 64;
        return spec;
    }
};

int groupIndex(const std::string& group) { return group == "sphere" ? 0 : group == "triangle" ? 1 : 2; }

// A stub passes the tests where a miss is right (tagged [miss], or passed by the starter's
// do-nothing routines): those earn their points only in the proportion of the same routine's
// other tests (the hit tests) that pass.
void scoreUnitTests(Run& run, const std::vector<TestCaseResult>& cases, const std::map<std::string, bool>& stubPasses)
{
    auto missType = [&](const TestCaseResult& c) {
        const auto it = stubPasses.find(c.name);
        return c.miss || (it != stubPasses.end() && it->second && !c.hit);
    };
    std::map<std::string, std::pair<int, int>> hits;  // routine -> (passed, total); "" all routines
    for (const TestCaseResult& c : cases)
        if (!missType(c)) {
            auto count = [&](const std::string& key) {
                hits[key].second += 1;
                hits[key].first += c.passed ? 1 : 0;
            };
            count(c.routine);
            if (!c.routine.empty()) count("");
        }
    for (const TestCaseResult& c : cases) {
        TestEntry e;
        std::string group = c.group;
        if (group == "other") group = c.routine == "intersectTriangle" ? "triangle" : "sphere";
        e.group = group;
        // "stability: ..." test cases keep their name as it is rather than "stability: stability: ...".
        e.name = c.name.rfind(group + ": ", 0) == 0 ? c.name : group + ": " + c.name;
        e.hidden = c.hidden;
        const int gi = groupIndex(group);
        e.maxScore = run.rubric.testOverrides.count(c.name) ? run.rubric.testOverrides.at(c.name)
                     : c.hidden                             ? run.rubric.hiddenTestPoints[gi]
                                                            : run.rubric.testPoints[gi];
        e.passed = c.passed;
        e.output = c.output;
        e.score = c.passed ? e.maxScore : 0;
        if (missType(c) && c.passed) {
            const auto h = hits[c.routine];
            const double share = h.second > 0 ? double(h.first) / double(h.second) : 1.0;
            e.score = e.maxScore * share;
            if (share < 1) {
                e.passed = false;
                e.gated = true;
                const std::string who = c.routine.empty() ? std::string("the intersection routines") : c.routine;
                e.output = "This test passes, but routines that never report a hit pass it too: it earns its points in "
                           "the proportion of " + who + "'s other tests that pass (" + std::to_string(h.first) + " of " +
                           std::to_string(h.second) + ").";
            }
        }
        if (!c.passed && e.output.empty()) e.output = "failed";
        if (c.hidden && !c.passed) e.output = "A hidden test failed.\n" + e.output;
        run.result.tests.push_back(e);
        if (c.output.find("your intersect") != std::string::npos) {
            const bool hang = c.output.find("time limit") != std::string::npos;
            run.event(hang ? "timeout" : "crash", e.name, c.output.substr(0, 600));
        }
    }
}

void addDifferential(Run& run, const DifferentialResult& d, const std::string& group)
{
    TestEntry e;
    e.group = group;
    e.name = group + ": " + d.routine + ": differential test against the solution on " + std::to_string(d.rays) + " rays";
    e.maxScore = run.rubric.differentialPoints[groupIndex(group)];
    e.passed = d.passed();
    e.score = e.passed ? e.maxScore : 0;
    std::string& out = e.output;
    out = std::to_string(d.counted) + " of the rays are clear-cut (grazing, edge and vertex rays where rounding decides are "
          "left out); " + std::to_string(d.disagreements) + " disagree with the solution.";
    if (!d.failure.empty()) {
        out = d.failure;
        run.event(d.failure.find("time limit") != std::string::npos ? "timeout" : "crash", e.name, d.failure);
    }
    if (d.disagreements > 0) {
        out += "\nThe first: " + d.firstDisagreement + "\nAs a test case to paste into a test file:\n" + d.regressionTest;
        run.result.regressionTests.push_back(d.regressionTest);
    }
    if (d.solutionOff > 0)
        run.event("note", e.name, std::to_string(d.solutionOff) + " clear-cut rays where the solution itself is off were left out");
    run.result.tests.push_back(e);
}

void writePng(const std::string& path, const Image& image)
{
    Image clamped = image;
    for (Color& c : clamped.pixels())
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(c[k])) c[k] = k == 1 ? 0.0f : 1.0f;  // NaN and infinity show magenta
    writeImage(path, clamped);
}

// Which tests the starter's stubs pass (cached): those are the tests a do-nothing routine passes.
std::map<std::string, bool> stubOutcomes(Run& run, const std::string& root, const std::string& fwBuild,
                                         const std::string& support, const std::vector<TestCaseResult>& cases)
{
    const std::string starter = root + "/starter";
    if (!fs::exists(starter + "/intersect.cpp")) return {};
    try {
        BuildRequest req;
        req.name = "the starter";
        req.sourceDir = run.trustedDir + "/starter-src";
        if (!copyTreeSources(starter, req.sourceDir).empty()) return {};
        req.supportDir = support;
        req.repoRoot = root;
        req.frameworkBuild = fwBuild;
        req.seconds = 300;
        const TreeBuild build = buildCachedTree(req, run.cacheDir + "/trees", run.trustedDir + "/bin", "starter");
        if (!build.ok) return {};
        DiagnosisInput in;
        in.cacheDir = run.cacheDir;
        in.trustedDir = run.trustedDir;
        in.logsDir = run.logsDir;
        in.querySeconds = run.rubric.querySeconds;
        in.memoryBytes = run.rubric.memoryBytes;
        in.subTests = &cases;
        return cachedTestOutcomes(in, build.worker, "starter");
    } catch (const std::exception& e) {
        run.event("note", "stub rule", std::string("the starter could not be tested, so only [miss] tags count: ") + e.what());
        return {};
    }
}

}  // namespace

GradeResult grade(const Options& opts)
{
    const auto start = Clock::now();
    GradeResult result;
    Run run(result);
    run.opts = opts;
    const std::string root = repoRoot(), fwBuild = frameworkBuild();
    run.rubric = loadRubric(root + "/grader/rubric.json");
    const Rubric& rubric = run.rubric;

    if (!fs::exists(fwBuild + "/rt-framework-config.cmake"))
        throw std::runtime_error("the framework build " + fwBuild + " is not configured (run ./rt setup)");
    const std::string solutionDir = opts.solution.empty() ? root + "/solution" : opts.solution;
    if (!fs::exists(solutionDir + "/intersect.cpp"))
        throw std::runtime_error("no solution to grade against: " + solutionDir + "/intersect.cpp is missing");
    if (!fs::is_directory(opts.tree)) throw std::runtime_error(opts.tree + ": not a folder");

    result.treeDir = fs::weakly_canonical(opts.tree).string();
    result.treeName = fs::path(result.treeDir).filename().string();
    result.seed = opts.seedGiven ? opts.seed : std::random_device{}() ^ (std::uint64_t(std::random_device{}()) << 32);
    result.outDir = opts.out.empty() ? root + "/build/grades/" + result.treeName : opts.out;
    fs::create_directories(result.outDir);
    result.outDir = fs::canonical(result.outDir).string();
    if (!opts.quiet) std::cerr << "rt-grade: grading " << result.treeDir << " with seed " << result.seed << "\n";

    // The run's folder: traversable by the submission's user, with the trusted parts closed to it.
    char tmpl[] = "/tmp/rt-grade-XXXXXX";
    if (!::mkdtemp(tmpl)) throw std::runtime_error("cannot make a folder in /tmp");
    run.sandbox = tmpl;
    ::chmod(run.sandbox.c_str(), 0711);
    run.binDir = run.sandbox + "/bin";
    run.scenesDir = run.sandbox + "/scenes";
    run.subDir = run.sandbox + "/submission";
    run.trustedDir = run.sandbox + "/trusted";
    run.logsDir = run.sandbox + "/logs";
    for (const auto& d : {run.binDir, run.scenesDir, run.subDir, run.trustedDir, run.logsDir}) fs::create_directories(d);
    ::chmod(run.binDir.c_str(), 0755);
    ::chmod(run.trustedDir.c_str(), 0700);
    ::chmod(run.logsDir.c_str(), 0700);
    run.cacheDir = fwBuild + "/grader-cache";
    fs::create_directories(run.cacheDir);
    ::chmod(run.cacheDir.c_str(), 0700);
    if (::geteuid() == 0) ::chmod(result.outDir.c_str(), 0700);

    run.sub = unprivilegedIdentity(opts.uid);
    if (run.sub.uid >= 0) {
        ::chown(run.subDir.c_str(), uid_t(run.sub.uid), gid_t(run.sub.gid));
        ::chmod(run.subDir.c_str(), 0700);
        // What the submission's processes must not see: the whole kit (solution, rubric, hidden
        // scenes, reference images, the grader's cache) and the grader's output.
        run.sub.hiddenPaths = {root, result.outDir, run.cacheDir, fwBuild};
        run.sub.privateTmpKeeping = run.sandbox;
        // The compiler needs the framework's headers and build, but nothing else of the kit.
        run.compile = run.sub;
        run.compile.hiddenPaths = {root + "/solution", root + "/reference_images", root + "/grader", root + "/tests",
                                   root + "/lab", root + "/scenes", result.outDir, run.cacheDir};
        if (fs::weakly_canonical(fwBuild) != fs::weakly_canonical(root + "/build")) run.compile.hiddenPaths.push_back(root + "/build");
        for (const char* other : {"/.git"}) run.compile.hiddenPaths.push_back(root + other);
        run.compile.keptThroughTmp = {root, fwBuild};
        if (!mountNamespacesWork())
            run.event("sandbox", "isolation", "no mount namespace here: only file permissions hide the kit from the submission");
    } else {
        run.event("sandbox", "isolation",
                  "the grader is not root: the submission runs as the same user, and only a time, memory and output "
                  "limit protect the grader (run as root, or on Gradescope, for the full sandbox)");
    }
    run.threads = opts.jobs > 0 ? opts.jobs : std::max(1, std::min(4, hardwareThreads()));

    // The worker's entry and the hook for cmake/tree, where the compiler (grader/ hidden) finds them.
    const std::string support = run.sandbox + "/support";
    fs::create_directories(support);
    ::chmod(support.c_str(), 0755);
    for (const char* f : {"tree_hook.cmake", "worker_entry.cpp"})
        fs::copy_file(root + "/grader/src/" + f, support + "/" + f, fs::copy_options::overwrite_existing);

    // 1. The solution, float and double, built once and cached.
    auto t0 = Clock::now();
    BuildRequest solReq;
    solReq.name = "the solution";
    solReq.sourceDir = run.trustedDir + "/solution-src";
    if (const std::string err = copyTreeSources(solutionDir, solReq.sourceDir); !err.empty())
        throw std::runtime_error("the solution: " + err);
    solReq.supportDir = support;
    solReq.repoRoot = root;
    solReq.frameworkBuild = fwBuild;
    solReq.withDouble = true;
    solReq.seconds = rubric.compileSeconds * 3;
    // The trusted workers live where the submission's user cannot read or run them (it could
    // otherwise ask the solution for its answers).
    const TreeBuild sol = buildCachedTree(solReq, run.cacheDir + "/trees", run.trustedDir + "/bin", "solution");
    if (!sol.ok) throw std::runtime_error("the solution does not build:\n" + sol.log);
    result.solutionBuildSeconds = since(t0);

    // 2. The submission, from a copy, compiled as the unprivileged user.
    t0 = Clock::now();
    TreeBuild subBuild;
    const std::string subSrc = run.subDir + "/src";
    const std::string copyError = copyTreeSources(opts.tree, subSrc);
    if (!copyError.empty()) {
        subBuild.log = copyError;
        run.event("missing_file", "submission", copyError);
    } else {
        if (run.sub.uid >= 0) {
            ::chown(subSrc.c_str(), uid_t(run.sub.uid), gid_t(run.sub.gid));
            for (const char* f : {"/intersect.cpp", "/trace.cpp"})
                ::chown((subSrc + f).c_str(), uid_t(run.sub.uid), gid_t(run.sub.gid));
        }
        BuildRequest req = solReq;
        req.name = "your submission";
        req.sourceDir = subSrc;
        req.buildDir = run.subDir + "/build";
        req.identity = run.compile;
        req.withDouble = opts.precision == "double";
        req.seconds = rubric.compileSeconds;
        subBuild = buildTree(req);
        if (!subBuild.ok) run.event("compile_error", "build", "your code does not compile; the compiler's messages are in the report");
    }
    result.compileSeconds = since(t0);
    result.buildOk = subBuild.ok;
    result.buildLog = subBuild.log;
    std::string subWorker;
    if (subBuild.ok) {
        subWorker = run.binDir + "/submission";
        fs::copy_file(opts.precision == "double" ? subBuild.workerDouble : subBuild.worker, subWorker,
                      fs::copy_options::overwrite_existing);
        ::chmod(subWorker.c_str(), 0755);
    }

    // 3. Scenes: the solution (truth), the submission, compared in the grader.
    t0 = Clock::now();
    const std::vector<SceneJob> jobs = prepareScenes(root, run.scenesDir, result.seed, rubric.variationSize, rubric.stabilityScenes);
    // The scene files are the grader's (0600, in a folder the submission may pass through but not
    // list); only the meshes they share are the submission's to read.
    ::chmod(run.scenesDir.c_str(), 0711);
    for (const SceneJob& job : jobs) ::chmod(job.path.c_str(), 0600);
    if (fs::exists(run.scenesDir + "/meshes")) {
        ::chmod((run.scenesDir + "/meshes").c_str(), 0755);
        for (const auto& mesh : fs::directory_iterator(run.scenesDir + "/meshes")) ::chmod(mesh.path().c_str(), 0644);
    }
    std::map<std::string, Image> subImages, solImages;  // fixed scenes, for the diagnosis
    std::vector<double> ratios;
    double errorSum = 0;
    int renderTimeouts = 0;
    bool allWithin = subBuild.ok;
    const std::string imagesDir = result.outDir + "/images";
    fs::create_directories(imagesDir);
    for (const SceneJob& job : jobs) {
        SceneEntry e;
        e.name = job.name;
        e.kind = job.kind;
        e.group = job.group;
        e.description = job.description;
        const bool stability = job.group == "stability";
        e.maxScore = stability ? rubric.stabilityScenePoints
                     : rubric.sceneOverrides.count(job.name) && job.kind == "scene" ? rubric.sceneOverrides.at(job.name)
                     : job.kind == "hidden scene" ? rubric.hiddenScenePoints
                     : job.kind == "variation"    ? rubric.variationPoints
                                                  : rubric.scenePoints;
        const std::string tag = (job.kind == "variation" ? "variation_" : job.kind == "hidden scene" ? "hidden_" : "") + job.name;
        const Scene scene = loadScene(job.path);
        const Color background(scene.background);

        if (!subBuild.ok) {  // nothing to compare with: the solution's renders would only cost time
            e.problem = "not rendered: the submission does not compile";
            result.scenes.push_back(e);
            allWithin = false;
            errorSum += 1.0;
            continue;
        }
        // The public scenes are timed as the median of a few renders; the rest render once.
        const int repeats = job.kind == "scene" ? rubric.rendersPerScene : 1;
        const Rendered sol1 = run.render(sol.worker, job, true, repeats, 600);
        if (!sol1.ok) throw std::runtime_error("the solution cannot render " + job.path + ": " + sol1.problem);
        Image truth = sol1.image;
        Comparison floatVsTruth;
        if (stability) {
            const Rendered dbl = run.render(sol.workerDouble, job, true, 1, 600);
            if (!dbl.ok) throw std::runtime_error("the double solution cannot render " + job.path + ": " + dbl.problem);
            truth = dbl.image;
            e.truthName = "the solution in double";
            floatVsTruth = compareImages(sol1.image, truth, rubric.pixelThreshold);
            e.floatVsDouble = objectFraction(floatVsTruth, sol1.image, truth, background, rubric.pixelThreshold);
        }
        e.solSeconds = sol1.seconds;
        e.imageSol = "images/" + tag + "_solution.png";
        writePng(result.outDir + "/" + e.imageSol, truth);

        if (!job.reference.empty()) {
            try {
                const Image ref = readImage(job.reference);
                const Comparison rc = compareImages(sol1.image, ref, rubric.referenceThreshold);
                if (!rc.sizesMatch)
                    e.referenceNote = "reference_images/" + job.name + ".png has another size than the scene: regenerate it with ./rt references";
                else if (rc.differing > 0)
                    e.referenceNote = "reference_images/" + job.name + ".png disagrees with the solution rendered now on " +
                                      std::to_string(rc.differing) + " pixels: regenerate it with ./rt references";
            } catch (const std::exception& ex) {
                e.referenceNote = std::string("reference image unreadable: ") + ex.what();
            }
            if (!e.referenceNote.empty()) run.event("note", "reference image of " + job.name, e.referenceNote);
        }

        if (!subBuild.ok) {
            e.problem = "not rendered: the submission does not compile";
        } else {
            // After two renders ran into their limit the submission most likely loops: the rest get a
            // shorter one, so that grading it does not take minutes.
            const double limit = renderTimeouts >= 2 ? std::max(0.5, 2 * sol1.seconds)
                                                     : std::max(rubric.renderMinSeconds, rubric.renderFactor * sol1.seconds);
            const Rendered mine = run.render(subWorker, job, false, repeats, limit);
            if (!mine.ok) {
                e.problem = "your program " + mine.problem;
                const bool hang = mine.problem.find("time limit") != std::string::npos;
                if (hang) ++renderTimeouts;
                run.event(hang ? "timeout" : mine.problem.find("crashed") != std::string::npos ? "crash" : "bad_image",
                          job.kind + " " + job.name, e.problem);
            } else {
                e.rendered = true;
                e.subSeconds = mine.seconds;
                const Comparison c = compareImages(mine.image, truth, rubric.pixelThreshold);
                e.fraction = objectFraction(c, mine.image, truth, background, rubric.pixelThreshold);
                e.maxDifference = c.maxDifference;
                if (c.nonFinite > 0)
                    run.event("nonfinite", job.kind + " " + job.name,
                              std::to_string(c.nonFinite) + " pixels are NaN or infinite (shown magenta): a t that is NaN "
                              "or infinite reached the shading");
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
                if (e.solSeconds > 0 && e.subSeconds > 0) ratios.push_back(e.subSeconds / e.solSeconds);
                if (job.kind != "variation" && !stability) {
                    subImages[tag] = mine.image;
                    solImages[tag] = sol1.image;
                }
            }
        }
        if (e.score < e.maxScore - 1e-9) allWithin = false;
        errorSum += e.rendered ? e.fraction : 1.0;
        result.scenes.push_back(e);
    }
    result.meanImageError = jobs.empty() ? 0 : errorSum / double(jobs.size());
    if (!ratios.empty()) {
        double logSum = 0;
        for (double r : ratios) logSum += std::log(r);
        result.speedRatio = std::exp(logSum / double(ratios.size()));
    }
    result.renderSeconds = since(t0);

    // 4. Unit tests and differential tests, asserted here against the submission's worker.
    t0 = Clock::now();
    std::vector<TestCaseResult> cases;
    RemoteTree solutionTree("the solution", run.serverSpec(sol.worker, true, "solution"), rubric.querySeconds);
    if (subBuild.ok) {
        RemoteTree subTree("your submission", run.serverSpec(subWorker, false, "submission"), rubric.querySeconds);
        cases = runUnitTests(subTree);
        scoreUnitTests(run, cases, stubOutcomes(run, root, fwBuild, support, cases));
        addDifferential(run, differentialSpheres(subTree, solutionTree, result.seed, rubric.differentialRays), "sphere");
        addDifferential(run, differentialTriangles(subTree, solutionTree, result.seed + 1, rubric.differentialRays), "triangle");
    } else {
        for (TestCaseResult c : listUnitTests()) {
            c.passed = false;
            c.output = "not run: the submission does not compile";
            cases.push_back(c);
        }
        scoreUnitTests(run, cases, {});
        for (const char* g : {"sphere", "triangle"}) {
            DifferentialResult d;
            d.routine = std::string(g) == "sphere" ? "intersectSphere" : "intersectTriangle";
            d.rays = rubric.differentialRays;
            d.failure = "not run: the submission does not compile";
            TestEntry e;
            addDifferential(run, d, g);
        }
    }
    result.testSeconds = since(t0);

    // 5. Speed, when every image is within tolerance.
    if (rubric.speedPoints > 0) {
        TestEntry e;
        e.group = "speed";
        e.name = "speed: render time against the solution";
        e.maxScore = rubric.speedPoints;
        e.passed = allWithin && result.speedRatio > 0 && result.speedRatio <= rubric.speedMaxRatio;
        e.score = e.passed ? e.maxScore : 0;
        char buf[200];
        std::snprintf(buf, sizeof buf, "your renders take %.2f times the solution's (at most %.2f earns the points%s)",
                      result.speedRatio, rubric.speedMaxRatio, allWithin ? "" : "; not every image is within tolerance");
        e.output = buf;
        result.tests.push_back(e);
    }

    // 6. Totals per group.
    std::map<std::string, GroupTotal> totals;
    for (const char* g : {"sphere", "triangle", "scenes", "stability"}) totals[g] = GroupTotal{g, rubric.groupTitles.count(g) ? rubric.groupTitles.at(g) : g};
    if (rubric.speedPoints > 0) totals["speed"] = GroupTotal{"speed", rubric.groupTitles.count("speed") ? rubric.groupTitles.at("speed") : "speed"};
    for (const TestEntry& t : result.tests) {
        totals[t.group].score += t.score;
        totals[t.group].maxScore += t.maxScore;
    }
    for (const SceneEntry& s : result.scenes) {
        totals[s.group].score += s.score;
        totals[s.group].maxScore += s.maxScore;
    }
    for (const char* g : {"sphere", "triangle", "scenes", "stability", "speed"})
        if (totals.count(g)) result.groups.push_back(totals[g]);
    for (const GroupTotal& g : result.groups) {
        result.score += g.score;
        result.maxScore += g.maxScore;
    }

    // 7. Diagnosis: which catalogued mistake the lost points look like.
    t0 = Clock::now();
    // Nothing rendered (it crashes at start, say): no image to compare, no diagnosis worth its time.
    if (subBuild.ok && result.score < result.maxScore - 1e-9 && !subImages.empty()) {
        DiagnosisInput in;
        in.root = root;
        in.cacheDir = run.cacheDir;
        in.binDir = run.trustedDir + "/bin";
        in.trustedDir = run.trustedDir;
        in.support = support;
        in.frameworkBuild = fwBuild;
        in.threshold = rubric.pixelThreshold;
        in.minAgreement = rubric.minAgreement;
        in.querySeconds = rubric.querySeconds;
        in.threads = run.threads;
        in.memoryBytes = rubric.memoryBytes;
        in.logsDir = run.logsDir;
        for (const SceneJob& job : jobs)
            if (job.kind != "variation" && job.group == "scenes") in.scenes.push_back(job);
        in.subImages = &subImages;
        in.solImages = &solImages;
        in.subTests = &cases;
        for (const GroupTotal& g : result.groups)
            if ((g.name == "sphere" || g.name == "triangle") && g.score < g.maxScore - 1e-9) in.groupsLost.push_back(g.name);
        for (const SceneEntry& s : result.scenes)
            if (s.score < s.maxScore - 1e-9 && s.group == "scenes") {
                for (const SceneJob& job : jobs)
                    if (job.name == s.name && job.kind == s.kind) {
                        if (job.hasSpheres) in.groupsLost.push_back("sphere");
                        if (job.hasTriangles) in.groupsLost.push_back("triangle");
                    }
            }
        std::sort(in.groupsLost.begin(), in.groupsLost.end());
        in.groupsLost.erase(std::unique(in.groupsLost.begin(), in.groupsLost.end()), in.groupsLost.end());
        try {
            result.diagnosis = diagnose(in);
        } catch (const std::exception& ex) {
            run.event("note", "diagnosis", std::string("the diagnosis could not run: ") + ex.what());
        }
    }
    result.diagnosisSeconds = since(t0);

    std::error_code ec;
    fs::remove_all(run.sandbox, ec);
    result.seconds = since(start);
    return result;
}

}  // namespace rt::grading
