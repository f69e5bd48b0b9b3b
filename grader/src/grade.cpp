#include "grade.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <unistd.h>

#include "stages.hpp"

namespace rt::grading {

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

std::string toString(EventKind kind)
{
    switch (kind) {
    case EventKind::CompileError: return "compile_error";
    case EventKind::Crash: return "crash";
    case EventKind::Timeout: return "timeout";
    case EventKind::OutOfMemory: return "out_of_memory";
    case EventKind::Exit: return "exit";
    case EventKind::BadImage: return "bad_image";
    case EventKind::NonFinite: return "nonfinite";
    case EventKind::Output: return "output";
    case EventKind::MissingFile: return "missing_file";
    case EventKind::Sandbox: return "sandbox";
    case EventKind::Stub: return "stub";
    case EventKind::Note: return "note";
    }
    return "note";
}

EventKind eventKindOf(const ChildResult& r)
{
    if (!r.started) return EventKind::Sandbox;
    if (r.timedOut) return EventKind::Timeout;
    if (r.signal == SIGXFSZ) return EventKind::Exit;
    if (r.signal != 0) return EventKind::Crash;  // SIGABRT included: an abort() is a crash
    if (r.outOfMemory()) return EventKind::OutOfMemory;
    return EventKind::Exit;
}

namespace {
// A stage's name on stderr as it starts, for whoever watches a terminal: the first grading builds
// and renders the solution and the catalogue of mistakes, a minute or more. Logs and pipes (the
// batch, Gradescope, the tests) get the summary alone.
void step(const Run& run, const char* what)
{
    if (!run.opts.quiet && ::isatty(2)) std::fprintf(stderr, "rt-grade: %s\n", what);
}
}  // namespace

std::string graderFaultText(const std::string& what) { return "the grader could not grade this submission: " + what; }

namespace {

void append(std::vector<Event>& to, const std::vector<Event>& from) { to.insert(to.end(), from.begin(), from.end()); }

// The stages after prepare, one after the other, each from the outcomes before it; the result is
// put together from their outcomes.
void gradeStages(const Run& run, GradeResult& result)
{
    const Options& opts = run.opts;
    step(run, "building the solution (cached after the first grading) and the submission");
    const BuildOutcome build = buildTrees(run);
    const Builds& builds = build.builds;
    append(result.events, build.events);
    result.buildOk = build.ok;
    result.buildLog = build.log;
    result.buildProblem = build.problem;
    result.files = build.files;
    result.traceChanged = build.traceChanged;
    result.traceDiff = build.traceDiff;
    result.compileSeconds = build.compileSeconds;
    result.solutionBuildSeconds = build.solutionBuildSeconds;
    auto takeSeeds = [&](const SeedsOutcome& seeds) {
        result.seedScores = seeds.scores;
        result.seededMaxScore = seeds.maxScore;
    };
    if (opts.seeds > 0 && !opts.fullFirstSeed) {
        takeSeeds(gradeSeeds(run, builds, nullptr, 0, run.folder->root() + "/seeds"));
        return;
    }
    step(run, "rendering the scenes");
    const SceneOutcome scenes = renderScenes(run, builds, build.problem);
    append(result.events, scenes.events);
    result.scenes = scenes.entries;
    result.meanImageError = scenes.meanImageError;
    result.renderSeconds = scenes.seconds;

    step(run, "running the intersection tests");
    const TestOutcome tests = runTests(run, builds, build.problem);
    append(result.events, tests.events);
    result.tests = tests.tests;
    result.regressionTests = tests.regressionTests;
    result.rays = tests.rays;
    result.differentialScore = tests.differentialScore;
    result.testSeconds = tests.seconds;

    step(run, "timing the speed scene");
    const SpeedOutcome speed = scoreSpeed(run, builds, scenes);
    append(result.events, speed.events);
    result.speedRatio = speed.ratio;
    result.speedFromCgroup = speed.fromCgroup;
    result.speedProblem = speed.problem;
    if (speed.entry) result.tests.push_back(*speed.entry);
    result.accuracyMapHtml = mapRunAccuracy(run, builds, speed);

    const Totals totals = totalUp(run.rubric, result.tests, result.scenes);
    result.groups = totals.groups;
    result.score = totals.score;
    result.maxScore = totals.maxScore;

    step(run, "diagnosing (the first grading builds the catalogue of mistakes)");
    const DiagnosisOutcome diagnosis = diagnoseRun(run, builds, {build, scenes, tests, totals});
    append(result.events, diagnosis.events);
    result.diagnosis = diagnosis.entries;
    result.diagnosisSeconds = diagnosis.seconds;
    if (opts.seeds > 0) {
        step(run, "grading the further seeds");
        takeSeeds(gradeSeeds(run, builds, &scenes, tests.differentialScore, run.folder->root() + "/further-seeds"));
    }
}

}  // namespace

GradeResult grade(const Options& opts)
{
    const auto start = std::chrono::steady_clock::now();
    GradeResult result;
    {
        Run run;
        run.opts = opts;
        // Who is graded and where the reports go, as far as prepare got.
        auto identify = [&] {
            result.treeDir = run.treeDir;
            result.treeName = run.treeName;
            result.outDir = run.outDir;
            result.seed = run.seed;
            result.isolation = run.isolation;
            result.isolationMode = run.isolationMode;
        };
        // Before the output folder is known there is nowhere to say it: the caller does.
        try {
            result.events = prepare(run);
            identify();
            gradeStages(run, result);
        } catch (const GraderFault& fault) {
            identify();
            if (result.outDir.empty()) throw;
            result.graderFault = fault.what();
        } catch (const std::exception& e) {
            identify();
            if (result.outDir.empty()) throw;
            result.graderFault = e.what();
        }
    }  // the run's folder goes with `run`; the uid lease with its sandbox
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

void prepareCache(const Options& opts)
{
    Run run;
    run.opts = opts;
    run.opts.quiet = true;
    prepare(run);
    const TreeBuild solution = buildSolution(run);
    std::vector<Event> ignored;
    stubOutcomes(run, listUnitTests(), ignored);
    renderSolutionScenes(run, solution);
}

}  // namespace rt::grading
