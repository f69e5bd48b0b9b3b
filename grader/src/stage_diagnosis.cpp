// Stage 7: which catalogued mistake the lost points look like, per routine that lost them.
#include <algorithm>
#include <chrono>

#include "account.hpp"
#include "diagnosis.hpp"
#include "stages.hpp"

namespace rt::grading {

void diagnoseRun(Run& run, const Builds& builds, const SceneOutcome& scenes, const std::vector<TestCaseResult>& cases)
{
    GradeResult& result = run.result;
    const Rubric& rubric = run.rubric;
    const auto t0 = std::chrono::steady_clock::now();
    // Nothing rendered (it crashes at start, say): no image to compare, no diagnosis worth its time.
    if (result.buildOk && result.score < result.maxScore - 1e-9 && !scenes.subImages.empty()) {
        DiagnosisInput in;
        in.root = run.root;
        in.cacheDir = run.cacheDir;
        in.binDir = run.folder->trustedDir() + "/bin";
        in.trustedDir = run.folder->trustedDir();
        in.support = run.fwBuild + "/sdk";
        in.solutionTrace = &builds.solution.trace;
        in.frameworkBuild = run.fwBuild;
        in.threshold = rubric.pixelThreshold;
        in.minAgreement = rubric.minAgreement;
        in.querySeconds = rubric.querySeconds;
        in.threads = run.threads;
        in.memoryBytes = rubric.memoryBytes;
        in.logsDir = run.folder->logsDir();
        for (const SceneJob& job : scenes.jobs)
            if (job.kind != SceneKind::Variation && job.group == Group::Scenes) in.scenes.push_back(job);
        in.subImages = &scenes.subImages;
        in.subKinds = &scenes.subKinds;
        in.solKinds = &scenes.solKinds;
        in.solImages = &scenes.solImages;
        in.solRenders = &scenes.solRenders;
        in.subVsSol = &scenes.subVsSol;
        in.subTests = &cases;
        for (const GroupTotal& g : result.groups)
            if (routineOf(g.group) && g.score < g.maxScore - 1e-9) in.routinesLost.push_back(*routineOf(g.group));
        for (const SceneEntry& s : result.scenes)
            if (s.score < s.maxScore - 1e-9 && s.group == Group::Scenes) {
                for (const SceneJob& job : scenes.jobs)
                    if (job.name == s.name && job.kind == s.kind) {
                        if (job.hasSpheres) in.routinesLost.push_back(Routine::Sphere);
                        if (job.hasTriangles) in.routinesLost.push_back(Routine::Triangle);
                    }
            }
        std::sort(in.routinesLost.begin(), in.routinesLost.end());
        in.routinesLost.erase(std::unique(in.routinesLost.begin(), in.routinesLost.end()), in.routinesLost.end());
        try {
            result.diagnosis = diagnose(in);
        } catch (const std::exception& ex) {
            run.event(EventKind::Note, "diagnosis", std::string("the diagnosis could not run: ") + ex.what());
        }
    }
    // Beside the catalogue, an account of every routine that fails a test, from the tests' own
    // evidence: each routine's catalogued mistake first, then its account.
    if (result.buildOk && result.score < result.maxScore - 1e-9) {
        std::vector<DiagnosisEntry> catalogued = std::move(result.diagnosis), ordered;
        const std::vector<DiagnosisEntry> accounts = accountsOf(result, cases, scenes.jobs);
        for (const DiagnosisEntry& a : accounts) {
            for (const DiagnosisEntry& d : catalogued)
                if (d.routine == a.routine) ordered.push_back(d);
            ordered.push_back(a);
        }
        // A catalogued match for a routine without an account (its tests all pass; its images differ).
        for (const DiagnosisEntry& d : catalogued)
            if (std::none_of(ordered.begin(), ordered.end(), [&](const DiagnosisEntry& o) { return o.mistake == d.mistake; }))
                ordered.insert(ordered.begin(), d);
        result.diagnosis = ordered;
    }
    result.diagnosisSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace rt::grading
