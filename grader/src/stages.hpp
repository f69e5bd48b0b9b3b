#pragma once
// The stages of a grading run, in order; grade() (grade.cpp) calls them one after the other.
//
//   prepare     stage_prepare.cpp    rubric, paths, seed, output folder, sandbox, run folder, SDK copy
//   build       stage_build.cpp      the solution (cached, trusted) and the submission (sandboxed)
//   scenes      stage_scenes.cpp     render every scene with both, compare, score the images
//   tests       stage_tests.cpp      the unit and differential tests against the submission's worker
//   speed       stage_speed.cpp      the render-time ratio, and its points
//   totals      stage_totals.cpp     points per group and in all
//   diagnosis   stage_diagnosis.cpp  which catalogued mistake the lost points look like
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "build.hpp"
#include "compare.hpp"
#include "rt/image.hpp"
#include "run.hpp"
#include "scenes.hpp"
#include "unit_tests.hpp"

namespace rt::grading {

void prepare(Run& run);

struct Builds {
    TreeBuild solution;    // workers in float and double, trusted
    TreeBuild submission;
    std::string subWorker; // the submission's worker, in the run's bin/ (when it compiled)
};
Builds buildTrees(Run& run);
TreeBuild buildSolution(Run& run);

struct SceneOutcome {
    std::vector<SceneJob> jobs;
    std::map<std::string, Image> subImages, solImages;  // the fixed scenes, by tag, for the diagnosis
    std::map<std::string, std::vector<std::uint8_t>> subKinds, solKinds;  // what each of their pixels shows
    std::map<std::string, std::string> solRenders;      // the solution's render of each in the cache ("": none)
    std::map<std::string, Comparison> subVsSol;         // the submission's render of each against the solution's
    bool allWithin = false;                             // every image within tolerance
    std::vector<SceneEntry> fixedEntries;  // the fixed scenes' entries before the variations held them
    int renderTimeouts = 0;                // renders that ran into their limit
};
SceneOutcome renderScenes(Run& run, const Builds& builds);
// The solution's renders of the fixed scenes, into the cache (rt-grade prepare).
void renderSolutionScenes(Run& run, const TreeBuild& solution);

std::vector<TestCaseResult> runTests(Run& run, const Builds& builds);

// The speed: the CPU time of the submission's renders of the speed scene's fresh variations against
// the solution's, measured from outside (stage_speed.cpp).
void scoreSpeed(Run& run, const Builds& builds, const SceneOutcome& scenes);

// One render of a scene as the scenes stage renders it (a job folder of its own, one file to
// write): the submission's in its sandbox, or the solution's (sandbox null) wrapped and measured
// like it, so that both CPU times include the same sandbox's cost.
struct TimedRender {
    bool ok = false;
    Image image;
    ChildResult child;
    std::string problem;
};
TimedRender renderTimed(Run& run, const std::string& worker, const SceneJob& job, const Sandbox* sandbox, double limit);
// Options::seeds: what the seed changes (variations, differential tests), for each seed. `graded`:
// the full grading of the first seed, whose fixed scenes the further seeds reuse; null: the first
// seed is graded like the others.
void gradeSeeds(Run& run, const Builds& builds, const SceneOutcome* graded);

void totalUp(Run& run);

void diagnoseRun(Run& run, const Builds& builds, const SceneOutcome& scenes, const std::vector<TestCaseResult>& cases);

// Shared by the stages.
std::string sceneTag(const SceneJob& job);  // "one_sphere", "variation_one_sphere", "hidden_sphere_row"
// A query server of a tree: a job folder of its own, the worker in bin/ (or trusted/).
ChildSpec serverSpec(Run& run, const std::string& worker, const Sandbox* sandbox, const std::string& label);

// Which tests the starter's stubs pass (cached): those are the tests a do-nothing routine passes.
std::map<std::string, bool> stubOutcomes(Run& run, const std::vector<TestCaseResult>& cases);

}  // namespace rt::grading
