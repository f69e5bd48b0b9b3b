// Stage 5: the render time against the solution's (geometric mean over the scenes), and the
// points the rubric gives it when every image is within tolerance.
#include <cmath>
#include <cstdio>

#include "stages.hpp"

namespace rt::grading {

void scoreSpeed(Run& run, const SceneOutcome& scenes)
{
    if (!scenes.ratios.empty()) {
        double logSum = 0;
        for (double r : scenes.ratios) logSum += std::log(r);
        run.result.speedRatio = std::exp(logSum / double(scenes.ratios.size()));
    }
    if (run.rubric.speedPoints > 0) {
        TestEntry e;
        e.group = "speed";
        e.name = "speed: render time against the solution";
        e.maxScore = run.rubric.speedPoints;
        e.passed = scenes.allWithin && run.result.speedRatio > 0 && run.result.speedRatio <= run.rubric.speedMaxRatio;
        e.score = e.passed ? e.maxScore : 0;
        char buf[200];
        std::snprintf(buf, sizeof buf, "your renders take %.2f times the solution's (at most %.2f earns the points%s)",
                      run.result.speedRatio, run.rubric.speedMaxRatio, scenes.allWithin ? "" : "; not every image is within tolerance");
        e.output = buf;
        run.result.tests.push_back(e);
    }
}

}  // namespace rt::grading
