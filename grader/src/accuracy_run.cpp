// A grading's accuracy maps (accuracy_map.hpp): the submission's routines and the solution's, each
// asked through its worker as the differential test asks them, beside the oracle's stable forms,
// with the speed stage's ratio and the lab's measured variants.
#include <cstdio>
#include <filesystem>

#include "accuracy_map.hpp"
#include "grade.hpp"
#include "remote.hpp"
#include "stages.hpp"

namespace rt::grading {

std::string mapRunAccuracy(const Run& run, const Builds& builds, const SpeedOutcome& speed, const std::string& labCsv)
{
    if (!builds.submission.ok) return "";
    const Rubric& rubric = run.rubric;
    const bool dp = run.opts.precision == Precision::Double;
    RemoteTree solution("the solution", serverSpec(run, builds.solution.worker, nullptr, "solution-map"), rubric.querySeconds);
    RemoteTree submission("your submission", serverSpec(run, builds.subWorker, run.sandbox.get(), "submission-map"),
                          rubric.querySeconds);
    auto remote = [](RemoteTree& tree, const std::string& who) {
        MapRoutines r;
        r.who = who;
        r.spheres = [&tree](const std::vector<SphereQuery>& q) { return tree.spheres(q); };
        r.triangles = [&tree](const std::vector<TriangleQuery>& q) { return tree.triangles(q); };
        return r;
    };
    MapRoutines yours = remote(submission, "yours");
    yours.speedRatio = speed.ratio;
    yours.speedNote = speed.ratio > 0 ? "timed" : "not timed: " + speed.problem;
    MapRoutines sol = remote(solution, "the solution (the slides' method)");
    sol.speedRatio = 1;
    sol.speedNote = "1 by definition";
    solution.restart();
    submission.restart();
    MapOptions options;
    options.doublePrecision = dp;
    AccuracyMap map = mapAccuracy({yours, sol, stableRoutines(dp)}, options);
    solution.stop();
    submission.stop();
    const std::string csv = labCsv.empty() ? frameworkBuild() + "/bench/accuracy.csv" : labCsv;
    map.labSource = csv;
    if (!std::filesystem::exists(csv)) {
        map.labProblem = csv + " does not exist: ./rt bench writes it";
    } else {
        try {
            map.lab = readLabAccuracy(csv);
        } catch (const std::exception& e) {
            map.labProblem = e.what();
        }
    }
    // The report says only that there are none; the cause, with its path, is the instructor's.
    if (!map.labProblem.empty() && !run.opts.quiet)
        std::fprintf(stderr, "rt-grade: the accuracy map has no lab points: %s\n", map.labProblem.c_str());
    return accuracyMapHtml(map);
}

}  // namespace rt::grading
