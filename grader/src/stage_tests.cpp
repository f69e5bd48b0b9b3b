// Stage 4: the intersection tests (public and hidden, compiled into rt-grade) and the
// differential tests, asserted in the grader against the submission's worker.
#include <chrono>
#include <filesystem>
#include <map>

#include "diagnosis.hpp"
#include "differential.hpp"
#include "remote.hpp"
#include "stages.hpp"

namespace rt::grading {

namespace fs = std::filesystem;

namespace {


// A stub passes the tests where a miss is right (tagged [miss], or passed by the starter's
// do-nothing routines): those earn their points only in the proportion of the same routine's
// other tests (the hit tests) that pass.
void scoreUnitTests(const Run& run, const std::vector<TestCaseResult>& cases, const std::map<std::string, bool>& stubPasses,
                    TestOutcome& out)
{
    auto missType = [&](const TestCaseResult& c) {
        const auto it = stubPasses.find(c.name);
        return c.miss || (it != stubPasses.end() && it->second && !c.hit);
    };
    // By routine (none: a test that asks no routine, held to all of them): (passed, total).
    std::map<std::optional<Routine>, std::pair<int, int>> hits;
    for (const TestCaseResult& c : cases)
        if (!missType(c)) {
            auto count = [&](std::optional<Routine> key) {
                hits[key].second += 1;
                hits[key].first += c.passed ? 1 : 0;
            };
            count(c.routine);
            if (c.routine) count(std::nullopt);
        }
    for (const TestCaseResult& c : cases) {
        TestEntry e;
        e.group = c.group;
        const std::string group = toText(c.group);
        // "stability: ..." test cases keep their name as it is rather than "stability: stability: ...".
        e.name = c.name.rfind(group + ": ", 0) == 0 ? c.name : group + ": " + c.name;
        e.hidden = c.hidden;
        e.maxScore = run.rubric.testCasePoints(c.name, c.group, c.hidden);
        e.passed = c.passed;
        e.output = c.output;
        e.routine = c.routine;
        e.assertions = c.assertions;
        e.assertionsPassed = c.assertionsPassed;
        e.score = c.passed ? e.maxScore : 0;
        if (!c.passed) e.reduction = "it fails";
        if (missType(c) && c.passed) {
            const auto h = hits[c.routine];
            const double share = h.second > 0 ? double(h.first) / double(h.second) : 1.0;
            e.score = e.maxScore * share;
            if (share < 1) {
                // It passes, and says so: only its points follow the routine's other tests.
                e.gated = true;
                const std::string who = c.routine ? toText(*c.routine) : std::string("the intersection routines");
                e.reduction = "it passes, but routines that never report a hit pass it too: it earns its points in the "
                              "proportion of " + who + "'s tests that need a hit and pass (" + std::to_string(h.first) +
                              " of " + std::to_string(h.second) + ")";
                e.output = "Passed. " + e.reduction + ".";
            }
        }
        if (!c.passed && e.output.empty()) e.output = "failed";
        if (c.hidden && !c.passed) e.output = "A hidden test failed.\n" + e.output;
        out.tests.push_back(e);
        if (c.processFailed) addEvent(out.events, eventKindOf(c.process), e.name, c.output.substr(0, 600), c.hidden);
    }
}

void addDifferential(const Run& run, const DifferentialResult& d, const ChildResult& process, TestOutcome& out)
{
    const TestEntry e = differentialEntry(d, run.rubric);
    if (!d.failure.empty()) addEvent(out.events, process.started ? eventKindOf(process) : EventKind::Note, e.name, d.failure);
    if (d.disagreements > 0) out.regressionTests.push_back(d.regressionTest);
    if (d.failure.empty()) out.rays.push_back(d.tallies);
    if (d.solutionOff > 0)
        addEvent(out.events, EventKind::Note, e.name,
                 std::to_string(d.solutionOff) + " clear-cut rays where the solution itself is off were left out");
    out.tests.push_back(e);
    out.differentialScore += e.score;
}

}  // namespace

// A query server of a tree: a job folder of its own, the worker in bin/ (or trusted/).
ChildSpec serverSpec(const Run& run, const std::string& worker, const Sandbox* sandbox, const std::string& label)
{
    ChildSpec spec;
    const std::string job = run.folder->newJob("server-" + label, sandbox);
    spec.argv = {worker, "serve"};
    spec.workDir = job;
    spec.logPath = run.folder->newLog("server-" + label);
    spec.sandbox = sandbox;
    spec.readOnly = {run.folder->binDir(), job};
    spec.limits.wallSeconds = 1e9;  // each query has its own limit
    spec.limits.cpuSeconds = 120;
    spec.limits.addressSpace = run.rubric.memoryBytes;
    spec.limits.processes = sandbox ? 64 : 0;
    return spec;
}


// Which tests the starter's stubs pass (cached): those are the tests a do-nothing routine passes.
std::map<std::string, bool> stubOutcomes(const Run& run, const std::vector<TestCaseResult>& cases,
                                         std::vector<Event>& events)
{
    const std::string starter = run.root + "/starter";
    if (!fs::exists(starter + "/intersect.cpp")) return {};
    try {
        BuildRequest req;
        req.name = "the starter";
        req.sourceDir = run.folder->trustedDir() + "/starter-src";
        if (!copyTreeSources(starter, req.sourceDir).empty()) return {};
        req.sdkDir = run.fwBuild + "/sdk";
        req.seconds = 300;
        const TreeBuild build = buildCachedTree(req, run.cacheDir + "/trees", run.folder->trustedDir() + "/bin", "starter");
        if (!build.ok) return {};
        TrustedRun trusted;
        trusted.cacheDir = run.cacheDir;
        trusted.trustedDir = run.folder->trustedDir();
        trusted.logsDir = run.folder->logsDir();
        trusted.querySeconds = run.rubric.querySeconds;
        trusted.memoryBytes = run.rubric.memoryBytes;
        return cachedTestOutcomes(trusted, cases, build.worker, "starter");
    } catch (const std::exception& e) {
        addEvent(events, EventKind::Note, "stub rule",
                 std::string("the starter could not be tested, so only [miss] tags count: ") + e.what());
        return {};
    }
}

// A routine whose every test ends as the starter's stub's does (and fails some) is still the stub:
// said once, plainly, before the failing tests that follow from it.
void sayStubs(const std::vector<TestCaseResult>& cases, const std::map<std::string, bool>& stubPasses,
              std::vector<Event>& events)
{
    if (stubPasses.empty()) return;
    for (const Routine routine : kRoutines) {
        int tests = 0, failed = 0;
        bool asStub = true;
        for (const TestCaseResult& c : cases) {
            if (c.routine != routine) continue;
            const auto stub = stubPasses.find(c.name);
            if (stub == stubPasses.end()) {
                asStub = false;
                break;
            }
            ++tests;
            failed += c.passed ? 0 : 1;
            asStub = asStub && stub->second == c.passed;
        }
        if (asStub && tests > 0 && failed > 0)
            addEvent(events, EventKind::Stub, toText(routine),
                      "still the starter's stub: it never reports a hit, so every test that needs one fails (" +
                          std::to_string(failed) + " of " + std::to_string(tests) +
                          "). Fill it in as docs/student-guide.md explains");
    }
}

TestOutcome runTests(const Run& run, const Builds& builds, const std::string& buildProblem)
{
    const auto t0 = std::chrono::steady_clock::now();
    const Rubric& rubric = run.rubric;
    TestOutcome out;
    if (builds.submission.ok) {
        RemoteTree solutionTree("the solution", serverSpec(run, builds.solution.worker, nullptr, "solution"), rubric.querySeconds);
        RemoteTree subTree("your submission", serverSpec(run, builds.subWorker, run.sandbox.get(), "submission"),
                           rubric.querySeconds);
        out.cases = runUnitTests(subTree);
        const std::map<std::string, bool> stubPasses = stubOutcomes(run, out.cases, out.events);
        scoreUnitTests(run, out.cases, stubPasses, out);
        sayStubs(out.cases, stubPasses, out.events);
        const DifferentialResult spheres = differentialSpheres(subTree, solutionTree, run.seed, rubric);
        addDifferential(run, spheres, subTree.lastResult(), out);
        const DifferentialResult triangles = differentialTriangles(subTree, solutionTree, run.seed + 1, rubric);
        addDifferential(run, triangles, subTree.lastResult(), out);
    } else {
        for (TestCaseResult c : listUnitTests()) {
            c.passed = false;
            c.output = "not run: " + buildProblem;
            out.cases.push_back(c);
        }
        scoreUnitTests(run, out.cases, {}, out);
        for (const Routine routine : kRoutines) {
            DifferentialResult d;
            d.routine = routine;
            d.rays = rubric.differentialRays + (routine == Routine::Triangle ? rubric.edgeRays : 0);
            d.failure = "not run: " + buildProblem;
            addDifferential(run, d, ChildResult{}, out);
        }
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace rt::grading
