// Stage 5: the speed, measured where the submission cannot reach it.
//
// The timed scenes are fresh variations of the rubric's speed scene (grader/speed/), drawn from
// the run's seed: each keeps a random part of the scene's shapes and gets a new view, at the
// variations' size, so that no render can tell a timed scene by its counts or its file. Each is
// rendered by the submission in its sandbox and by the solution wrapped the same way, one after
// the other, with the same arguments as every graded render, and each submission image must be
// within tolerance of the solution's: the image timed is an image checked. The time is the CPU
// time of every process of the child (its cgroup's cpu.stat: forks, threads and clones that
// share its memory included), never anything the child writes or measures. Only a submission whose
// every graded image is within tolerance is timed: a render that gets images wrong may skip the
// work a right one does (a routine that never reports a hit returns at once). The speed is the
// ratio of the sums; the rubric may give it points.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "rt/scene.hpp"
#include "stages.hpp"
#include "text.hpp"

namespace rt::grading {

namespace {

struct Timing {
    double subSeconds = 0, solSeconds = 0;
    bool fromCgroup = true;
    std::string problem;  // why it was not timed ("" when it was)
};

Timing timeVariations(const Run& run, const Builds& builds)
{
    const Rubric& rubric = run.rubric;
    Timing out;
    const std::vector<SceneJob> jobs = prepareSpeedVariations(run.root, run.folder->scenesDir(), rubric.speedScene,
                                                              run.seed, rubric.speedSamples, rubric.variationSize);
    for (const SceneJob& job : jobs) {
        const TimedRender sol = renderTimed(run, builds.solution.worker, job, nullptr, 600);
        if (!sol.ok) throw std::runtime_error("the solution cannot render the speed scene's variation " + job.path + ": " + sol.problem);
        const double limit = std::max(rubric.renderMinSeconds, rubric.renderFactor * sol.child.cpuSeconds);
        const TimedRender mine = renderTimed(run, builds.subWorker, job, run.sandbox.get(), limit);
        if (!mine.ok) {
            out.problem = "your render of a variation of the speed scene " + mine.problem;
            return out;
        }
        const Comparison c = compareImages(mine.image, sol.image, rubric.pixelThreshold);
        const double fraction = objectFraction(c, mine.image, sol.image, Color(loadScene(job.path).background), rubric.pixelThreshold);
        if (!c.sizesMatch || fraction > rubric.image.fullAt) {
            out.problem = format("your image of a variation of the speed scene differs from the solution's on %.2f%% of "
                                 "its object pixels: a time is only compared for an image that is right",
                                 100 * fraction);
            return out;
        }
        out.subSeconds += mine.child.cpuSeconds;
        out.solSeconds += sol.child.cpuSeconds;
        out.fromCgroup = out.fromCgroup && mine.child.cpuFromCgroup && sol.child.cpuFromCgroup;
    }
    if (!(out.solSeconds > 0)) out.problem = "the solution's renders took no measurable time";
    return out;
}

}  // namespace

SpeedOutcome scoreSpeed(const Run& run, const Builds& builds, const SceneOutcome& scenes)
{
    const Rubric& rubric = run.rubric;
    SpeedOutcome out;
    if (!builds.submission.ok) {
        out.problem = "the submission was not built";
    } else if (!scenes.allWithin) {
        out.problem = "not every image is within tolerance, and a wrong render's time compares nothing";
    } else {
        const Timing t = timeVariations(run, builds);
        if (t.problem.empty()) {
            out.ratio = t.subSeconds / t.solSeconds;
            out.fromCgroup = t.fromCgroup;
        } else {
            out.problem = t.problem;
            addEvent(out.events, t.problem.find("limit") != std::string::npos ? EventKind::Timeout : EventKind::Note,
                     toText(Group::Speed), out.problem);
        }
    }
    if (rubric.speedPoints > 0) {
        TestEntry e;
        e.group = Group::Speed;
        e.name = "speed: render time against the solution";
        e.maxScore = rubric.speedPoints;
        e.passed = out.ratio > 0 && out.ratio <= rubric.speedMaxRatio;
        e.score = e.passed ? e.maxScore : 0;
        e.output = out.ratio > 0 ? format("your renders take %.2f times the solution's CPU time (at most %.2f earns the points)",
                                          out.ratio, rubric.speedMaxRatio)
                                 : "not timed: " + out.problem;
        out.entry = e;
    }
    return out;
}

}  // namespace rt::grading
