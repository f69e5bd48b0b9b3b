// Stage 5: the speed. The worker's `time` command renders the rubric's speed scene on one thread
// and times the render call alone, in CPU time (the fastest of a few samples, each repeating the
// render for at least speed.min_seconds); the solution is timed the same way in the same run, and
// the ratio is the speed. Only a submission whose every image is within tolerance is timed: a
// render that gets images wrong may skip the work a right one does (a routine that never reports
// a hit returns at once), so its time compares nothing and would lead the speed leaderboard. The
// rubric may give the speed points.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "stages.hpp"
#include "text.hpp"

namespace rt::grading {

namespace fs = std::filesystem;

namespace {

SpeedTiming timeRender(Run& run, const std::string& worker, const SceneJob& job, const Sandbox* sandbox, double limit)
{
    RunFolder& folder = *run.folder;
    const SceneJobFolder jobFolder(folder, "time", job.path, sandbox);
    const std::string& dir = jobFolder.path();
    const std::string timing = folder.newOutput(dir, "timing.txt", sandbox);
    ChildSpec spec;
    spec.argv = {worker, "time", "scene.json", "timing.txt", format("%g", run.rubric.speedMinSeconds),
                 std::to_string(run.rubric.speedSamples)};
    spec.workDir = dir;
    spec.logPath = folder.newLog("time");
    spec.sandbox = sandbox;
    spec.readOnly = {folder.publicDir(), folder.binDir(), dir};
    spec.writable = {timing};
    // The limit is on CPU time, which is what is measured; the wall clock only catches a child
    // that sleeps, with a margin for a busy machine.
    spec.limits.cpuSeconds = limit;
    spec.limits.wallSeconds = 4 * limit + 10;
    spec.limits.addressSpace = run.rubric.memoryBytes;
    spec.limits.fileSize = std::size_t(1) << 20;
    spec.limits.processes = sandbox ? 256 : 0;
    const ChildResult r = runChild(spec);
    if (!r.ok()) {
        SpeedTiming t;
        t.problem = r.describe();
        return t;
    }
    return readSpeedTiming(timing);
}

}  // namespace

void scoreSpeed(Run& run, const Builds& builds, const SceneOutcome& scenes)
{
    const Rubric& rubric = run.rubric;
    if (!builds.submission.ok) {
        run.result.speedProblem = "the submission was not built";
    } else if (!scenes.allWithin) {
        run.result.speedProblem = "not every image is within tolerance, and a wrong render's time compares nothing";
    } else {
        const SceneJob job = prepareSpeedScene(run.root, run.folder->scenesDir(), rubric.speedScene);
        const SpeedTiming sol = timeRender(run, builds.solution.worker, job, nullptr, 600);
        if (!sol.ok) throw std::runtime_error("the solution cannot be timed on " + job.path + ": " + sol.problem);
        const double limit = std::max(rubric.renderMinSeconds,
                                      rubric.renderFactor * (rubric.speedSamples + 1) * std::max(rubric.speedMinSeconds, sol.seconds));
        const SpeedTiming mine = timeRender(run, builds.subWorker, job, run.sandbox.get(), limit);
        if (mine.ok) {
            run.result.speedRatio = mine.seconds / sol.seconds;
        } else {
            run.result.speedProblem = "your program could not be timed: " + mine.problem;
            run.event(mine.problem.find("limit") != std::string::npos ? EventKind::Timeout : EventKind::Note,
                      "speed scene " + job.name, run.result.speedProblem);
        }
    }
    if (rubric.speedPoints > 0) {
        TestEntry e;
        e.group = "speed";
        e.name = "speed: render time against the solution";
        e.maxScore = rubric.speedPoints;
        e.passed = run.result.speedRatio > 0 && run.result.speedRatio <= rubric.speedMaxRatio;
        e.score = e.passed ? e.maxScore : 0;
        e.output = run.result.speedRatio > 0
                       ? format("your render call takes %.2f times the solution's (at most %.2f earns the points)",
                                run.result.speedRatio, rubric.speedMaxRatio)
                       : "not timed: " + run.result.speedProblem;
        run.result.tests.push_back(e);
    }
}

}  // namespace rt::grading
