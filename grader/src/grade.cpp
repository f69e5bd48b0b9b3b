#include "grade.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <unistd.h>

#include "accuracy_map.hpp"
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

void gradeStages(Run& run, GradeResult& result)
{
    const Options& opts = run.opts;
    step(run, "building the solution (cached after the first grading) and the submission");
    const Builds builds = buildTrees(run);
    if (opts.seeds > 0 && !opts.fullFirstSeed) {
        gradeSeeds(run, builds, nullptr);
        return;
    }
    step(run, "rendering the scenes");
    const SceneOutcome scenes = renderScenes(run, builds);
    step(run, "running the intersection tests");
    const std::vector<TestCaseResult> cases = runTests(run, builds);
    step(run, "timing the speed scene");
    scoreSpeed(run, builds, scenes);
    mapRunAccuracy(run, builds);
    totalUp(run);
    step(run, "diagnosing (the first grading builds the catalogue of mistakes)");
    diagnoseRun(run, builds, scenes, cases);
    if (opts.seeds > 0) {
        step(run, "grading the further seeds");
        gradeSeeds(run, builds, &scenes);
    }
    (void)result;
}

}  // namespace

GradeResult grade(const Options& opts)
{
    const auto start = std::chrono::steady_clock::now();
    GradeResult result;
    {
        Run run(result);
        run.opts = opts;
        // Before the output folder is known there is nowhere to say it: the caller does.
        try {
            prepare(run);
            gradeStages(run, result);
        } catch (const GraderFault& fault) {
            if (result.outDir.empty()) throw;
            result.graderFault = fault.what();
        } catch (const std::exception& e) {
            if (result.outDir.empty()) throw;
            result.graderFault = e.what();
        }
    }  // the run's folder goes with `run`; the uid lease with its sandbox
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

void prepareCache(const Options& opts)
{
    GradeResult result;
    Run run(result);
    run.opts = opts;
    run.opts.quiet = true;
    prepare(run);
    const TreeBuild solution = buildSolution(run);
    stubOutcomes(run, listUnitTests());
    renderSolutionScenes(run, solution);
}

}  // namespace rt::grading
