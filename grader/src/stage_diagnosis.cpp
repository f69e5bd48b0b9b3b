// Stage 7: per routine at fault, the catalogued mistake its lost points look like (when one
// does), and an account of it from the tests' own evidence (account.hpp).
#include <algorithm>
#include <chrono>

#include "account.hpp"
#include "diagnosis.hpp"
#include "stages.hpp"

namespace rt::grading {

namespace {

TrustedRun trustedRunOf(const Run& run, const Builds& builds)
{
    TrustedRun t;
    t.root = run.root;
    t.cacheDir = run.cacheDir;
    t.trustedDir = run.folder->trustedDir();
    t.binDir = t.trustedDir + "/bin";
    t.logsDir = run.folder->logsDir();
    t.support = run.fwBuild + "/sdk";
    t.solutionTrace = &builds.solution.trace;
    t.threshold = run.rubric.pixelThreshold;
    t.minAgreement = run.rubric.minAgreement;
    t.querySeconds = run.rubric.querySeconds;
    t.threads = run.threads;
    t.memoryBytes = run.rubric.memoryBytes;
    return t;
}

// The routines whose groups lost points, or whose shapes are in a scene that did.
std::vector<Routine> routinesLost(const Totals& totals, const SceneOutcome& scenes)
{
    std::vector<Routine> lost;
    for (const GroupTotal& g : totals.groups)
        if (routineOf(g.group) && g.score < g.maxScore - 1e-9) lost.push_back(*routineOf(g.group));
    for (const SceneEntry& s : scenes.entries)
        if (s.score < s.maxScore - 1e-9 && s.group == Group::Scenes)
            for (const SceneJob& job : scenes.jobs)
                if (job.name == s.name && job.kind == s.kind) {
                    if (job.hasSpheres) lost.push_back(Routine::Sphere);
                    if (job.hasTriangles) lost.push_back(Routine::Triangle);
                }
    std::sort(lost.begin(), lost.end());
    lost.erase(std::unique(lost.begin(), lost.end()), lost.end());
    return lost;
}

}  // namespace

DiagnosisOutcome diagnoseRun(const Run& run, const Builds& builds, const DiagnosisEvidence& evidence)
{
    DiagnosisOutcome out;
    const auto t0 = std::chrono::steady_clock::now();
    const bool lost = evidence.totals.score < evidence.totals.maxScore - 1e-9;
    if (!evidence.build.ok || !lost) return out;
    std::vector<DiagnosisEntry> catalogued;
    // Nothing rendered (it crashes at start, say): no image to compare, no catalogue worth its time.
    if (!evidence.scenes.images.sub.empty()) {
        std::vector<SceneJob> fixed;
        for (const SceneJob& job : evidence.scenes.jobs)
            if (job.kind != SceneKind::Variation && job.group == Group::Scenes) fixed.push_back(job);
        const TrustedRun trusted = trustedRunOf(run, builds);
        const DiagnosisInput in{trusted, fixed, evidence.scenes.images, evidence.tests.cases,
                                routinesLost(evidence.totals, evidence.scenes)};
        try {
            catalogued = diagnose(in);
        } catch (const std::exception& ex) {
            addEvent(out.events, EventKind::Note, "diagnosis", std::string("the diagnosis could not run: ") + ex.what());
        }
    }
    // Beside the catalogue, an account of every routine that fails a test, from the tests' own
    // evidence: each routine's catalogued mistake first, then its account.
    const std::vector<DiagnosisEntry> accounts =
        accountsOf({evidence.scenes.entries, evidence.scenes.jobs, evidence.tests.cases, evidence.tests.rays,
                    evidence.build.traceChanged, evidence.build.traceDiff});
    for (const DiagnosisEntry& a : accounts) {
        for (const DiagnosisEntry& d : catalogued)
            if (d.routine == a.routine && !a.trace && a.routine) out.entries.push_back(d);
        out.entries.push_back(a);
    }
    // A catalogued match for a routine without an account (its tests all pass; its images differ).
    for (const DiagnosisEntry& d : catalogued)
        if (std::none_of(out.entries.begin(), out.entries.end(), [&](const DiagnosisEntry& o) { return o.mistake == d.mistake; }))
            out.entries.insert(out.entries.begin(), d);
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace rt::grading
