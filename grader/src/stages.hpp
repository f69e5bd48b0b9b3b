#pragma once
// The stages of a grading run, in order; grade() (grade.cpp) calls them one after the other and
// puts their outcomes together into the GradeResult the reports are written from. Each stage is a
// function of what it reads (the run's context, const, and the outcomes of the stages before it)
// to what it writes (its own outcome, a value): no stage writes into another's.
//
//   prepare     stage_prepare.cpp    the run's context: rubric, paths, seed, output folder, sandbox,
//                                    run folder, SDK copy
//   build       stage_build.cpp      the solution (cached, trusted) and the submission (sandboxed),
//                                    and what was graded
//   scenes      stage_scenes.cpp     render every scene with both, compare, score the images
//   tests       stage_tests.cpp      the unit and differential tests against the submission's worker
//   speed       stage_speed.cpp      the render-time ratio, and its points
//   accuracy    accuracy_run.cpp     the routines on the lab's maps (accuracy_map.hpp)
//   totals      stage_totals.cpp     points per group and in all
//   diagnosis   stage_diagnosis.cpp  per routine at fault: its catalogued mistake and its account
//   seeds       stage_scenes.cpp     what a run's seed changes, for further seeds
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "build.hpp"
#include "compare.hpp"
#include "diagnosis.hpp"
#include "rt/image.hpp"
#include "run.hpp"
#include "scenes.hpp"
#include "unit_tests.hpp"

namespace rt::grading {

// The run's context (Run, run.hpp) from the options, and what prepare had to say (the isolation).
std::vector<Event> prepare(Run& run);

struct Builds {
    TreeBuild solution;    // workers in float and double, trusted
    TreeBuild submission;
    std::string subWorker; // the submission's worker, in the run's bin/ (when it compiled)
};

struct BuildOutcome {
    Builds builds;
    bool ok = false;
    std::string log;
    std::string problem;  // why there is no worker, in words ("" when it built)
    std::vector<GradeResult::GradedFile> files;
    bool traceChanged = false;
    std::string traceDiff;
    double compileSeconds = 0, solutionBuildSeconds = 0;
    std::vector<Event> events;
};
BuildOutcome buildTrees(const Run& run);
TreeBuild buildSolution(const Run& run);

struct SceneOutcome {
    std::vector<SceneJob> jobs;
    std::vector<SceneEntry> entries;                    // every scene, scored (public scenes held to their variations)
    std::vector<Event> events;
    SceneImages images;                                 // the fixed scenes' renders, for the diagnosis
    bool allWithin = false;                             // every image within tolerance
    std::vector<SceneEntry> fixedEntries;  // the fixed scenes' entries before the variations held them
    int renderTimeouts = 0;                // renders that ran into their limit
    double seconds = 0, meanImageError = 0;
};
// `buildProblem`: why the submission did not build (its scenes are then not rendered).
SceneOutcome renderScenes(const Run& run, const Builds& builds, const std::string& buildProblem);
// The solution's renders of the fixed scenes, into the cache (rt-grade prepare).
void renderSolutionScenes(const Run& run, const TreeBuild& solution);

struct TestOutcome {
    std::vector<TestCaseResult> cases;         // the unit tests as Catch2 ran them
    std::vector<TestEntry> tests;              // scored: the unit tests, then the differential tests
    std::vector<std::string> regressionTests;  // from the differential tests
    std::vector<RoutineRays> rays;             // the differential tests' rays by kind
    double differentialScore = 0;
    double seconds = 0;
    std::vector<Event> events;
};
TestOutcome runTests(const Run& run, const Builds& builds, const std::string& buildProblem);

// The speed: the CPU time of the submission's renders of the speed scene's fresh variations against
// the solution's, measured from outside (stage_speed.cpp).
struct SpeedOutcome {
    double ratio = 0;           // 0: not timed
    bool fromCgroup = false;
    std::string problem;        // why it was not timed
    std::optional<TestEntry> entry;  // its test, when the rubric gives it points
    std::vector<Event> events;
};
SpeedOutcome scoreSpeed(const Run& run, const Builds& builds, const SceneOutcome& scenes);

// The routines on the lab's maps (accuracy_map.hpp), as HTML for the report: the submission's and
// the solution's workers beside the stable forms, the speed stage's ratio, the lab's points from
// labCsv ("": <build>/bench/accuracy.csv, where ./rt bench writes it). "" when the submission was
// not built.
std::string mapRunAccuracy(const Run& run, const Builds& builds, const SpeedOutcome& speed, const std::string& labCsv = "");

struct Totals {
    std::vector<GroupTotal> groups;
    double score = 0, maxScore = 0;
};
Totals totalUp(const Rubric& rubric, const std::vector<TestEntry>& tests, const std::vector<SceneEntry>& scenes);

// What the diagnosis reads of the stages before it.
struct DiagnosisEvidence {
    const BuildOutcome& build;
    const SceneOutcome& scenes;
    const TestOutcome& tests;
    const Totals& totals;
};
struct DiagnosisOutcome {
    std::vector<DiagnosisEntry> entries;
    std::vector<Event> events;
    double seconds = 0;
};
DiagnosisOutcome diagnoseRun(const Run& run, const Builds& builds, const DiagnosisEvidence& evidence);

// One render of a scene as the scenes stage renders it (a job folder of its own, one file to
// write): the submission's in its sandbox, or the solution's (sandbox null) wrapped and measured
// like it, so that both CPU times include the same sandbox's cost.
struct TimedRender {
    bool ok = false;
    Image image;
    ChildResult child;
    std::string problem;
};
TimedRender renderTimed(const Run& run, const std::string& worker, const SceneJob& job, const Sandbox* sandbox, double limit);

// Options::seeds: what the seed changes (variations, differential tests), for each seed.
struct SeedsOutcome {
    std::vector<std::pair<std::uint64_t, double>> scores;  // per seed, the points of what it changes
    double maxScore = 0;
};
// `graded`: the full grading of the first seed (its scenes and its differential tests' points),
// whose fixed scenes the further seeds reuse; null: the first seed is graded like the others. The
// further seeds' images go to `outDir`, never into the first seed's report.
SeedsOutcome gradeSeeds(const Run& run, const Builds& builds, const SceneOutcome* graded, double gradedDifferential,
                        const std::string& outDir);

// Shared by the stages.
std::string sceneTag(const SceneJob& job);  // "one_sphere", "variation_one_sphere", "hidden_sphere_row"
// A query server of a tree: a job folder of its own, the worker in bin/ (or trusted/).
ChildSpec serverSpec(const Run& run, const std::string& worker, const Sandbox* sandbox, const std::string& label);

// Which tests the starter's stubs pass (cached): those are the tests a do-nothing routine passes.
// A starter that cannot be tested is said in `events`, and only [miss] tags count.
std::map<std::string, bool> stubOutcomes(const Run& run, const std::vector<TestCaseResult>& cases,
                                         std::vector<Event>& events);

}  // namespace rt::grading
