#pragma once
// One grading run: build the submission and the solution, render and compare every scene, run
// the unit and differential tests, diagnose, score by the rubric. report.cpp writes it out.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ray_kinds.hpp"
#include "rubric.hpp"
#include "sandbox.hpp"
#include "scenes.hpp"

namespace rt::grading {

struct Options {
    std::string tree = "starter";
    std::string out;
    std::string solution;           // default: the kit's solution/
    std::uint64_t seed = 0;
    bool seedGiven = false;
    int jobs = 0;                   // render threads; 0: the cores
    Precision precision = Precision::Float;
    int uid = 0;                    // run the submission as exactly this uid (root only); 0: lease one
    IsolationRequest isolation = IsolationRequest::Auto;
    std::string bwrap;              // the bubblewrap to run ("": $RT_GRADE_BWRAP, else bwrap on PATH)
    // Grade even where nothing separates the submission from the grader's own user (no namespaces,
    // no uid of its own: an ordinary user where user namespaces are off).
    bool trustedSubmissions = false;
    // The memory every child of the submission may hold, all its processes together (its cgroup;
    // 0: the rubric's limits.memory_mib). Gradescope's default machine has 768 MB.
    std::size_t memoryMiB = 0;
    bool quiet = false;
    int seeds = 0;                  // > 0: grade what the seed changes, for seeds seed, seed + 1, ...
    bool fullFirstSeed = false;     // with seeds: grade the first seed in full, for the reports
};

enum class EventKind { CompileError, Crash, Timeout, OutOfMemory, Exit, BadImage, NonFinite, Output, MissingFile, Sandbox, Stub, Note };
// "compile_error", "crash", ... as results.json and the tests name them.
std::string toString(EventKind kind);
// What a failed child's exit says it was: a timeout, a crash, running out of memory, an exit.
EventKind eventKindOf(const ChildResult& result);

struct Event {
    EventKind kind;
    std::string where;   // "render of one_sphere", "intersectSphere: ..."
    std::string detail;  // in words a student understands
    bool hidden = false; // about hidden material: only in what is published after the deadline
};

struct TestEntry {           // one line of results.json's tests[]
    std::string name;        // "sphere: intersectSphere: ..."
    Group group = Group::Sphere;
    double score = 0, maxScore = 0;
    bool passed = false;
    bool hidden = false;
    bool gated = false;      // passes, but a do-nothing stub would too: scored by the routine's other tests
    std::optional<Routine> routine;  // the routine it asks (none: the speed)
    int assertions = 0, assertionsPassed = 0;  // a unit test's (0 for the differential tests)
    std::string output;
    std::string reduction;   // why it earns less than its points, in words ("" when it earns them all)
};

struct SceneEntry {
    std::string name;
    SceneKind kind = SceneKind::Public;
    Group group = Group::Scenes;
    std::string description;
    int hiddenNumber = 0;       // hidden scenes are "hidden scene: N" in what a student sees
    double score = 0, maxScore = 0;
    double share = 0;           // of full marks its image earns (before any hold), whatever its points
    double fraction = 1;        // of differing pixels against the truth
    double maxDifference = 0;
    std::optional<double> floatVsDouble;  // stability: the float solution's own fraction against the double one
    double bonus = 0;           // stability: extra points (in score, not in maxScore) for pixels float gets wrong
    // Stability: precisionScore()'s shares (rightWhereFloatWrong: none where float is never wrong).
    std::optional<double> outline, floatOutline, rightWhereFloatWrong;
    double subSeconds = 0, solSeconds = 0;
    bool rendered = false;
    std::string problem;        // why it has no image, in words
    std::string reduction;      // why it earns less than its points, in words ("" when it earns them all)
    std::string output;         // what the submission printed while rendering it, quoted
    std::string referenceNote;  // reference_images/ against the solution rendered now
    std::string imageSub, imageSol, imageDiff;  // PNGs beside report.html
    std::string thumbSub, thumbSol, thumbDiff;  // the same, 128 pixels wide, for Gradescope's page (not hidden scenes)
    std::string truthName = "the solution";
};

struct DiagnosisEntry {
    Group group = Group::Scenes;  // the routine's group, or the scenes for trace.cpp and images alone
    std::string mistake, title, explanation;  // mistake: the catalogue's id ("" for an account)
    // A catalogued mistake's: the share of the evidence that agrees with it, in all and of the
    // pixels and of the failing tests (none where there was no such evidence).
    double agreement = 0;
    std::optional<double> imageAgreement, testAgreement;
    // Where the lost points come from: a routine, or trace.cpp (trace), or neither said (images
    // that differ while the routines pass every test and trace.cpp is the kit's).
    std::optional<Routine> routine;
    bool trace = false;
    std::string culprit() const { return routine ? toText(*routine) : trace ? "trace.cpp" : ""; }
    // The kinds of rays it gets wrong, most often wrong first (an account built from the tests'
    // evidence names them; a catalogued mistake may too).
    std::vector<RayKind> rayKinds;
    bool catalogued() const { return !mistake.empty(); }
};

struct GroupTotal {
    Group group = Group::Sphere;
    std::string title;
    double score = 0, maxScore = 0;
};

struct GradeResult {
    std::string treeName, treeDir, outDir;
    // Why the grader could not grade this submission ("" when it could): a fault of the grader or
    // the kit (the sandbox, the solution's build), never the submission's. Then nothing below
    // counts: the reports say so and give no score, and rt-grade exits 2.
    std::string graderFault;
    std::string isolation;      // what protected the host, in words
    Isolation isolationMode = Isolation::Fallback;
    std::uint64_t seed = 0;
    bool buildOk = false;
    std::string buildLog;
    // Why there is no worker, in words ("" when it built): the compile failed, or a file of the
    // submission is missing or refused. The summary, the report and every test not run say it.
    std::string buildProblem;
    // What was graded: each file of the submission with its size in bytes and lines; and, when its
    // trace.cpp is not the kit's, the lines where it differs.
    struct GradedFile {
        std::string name;
        std::size_t bytes = 0, lines = 0;
    };
    std::vector<GradedFile> files;
    bool traceChanged = false;
    std::string traceDiff;
    std::vector<TestEntry> tests;
    std::vector<SceneEntry> scenes;
    std::vector<DiagnosisEntry> diagnosis;
    std::vector<Event> events;
    std::vector<GroupTotal> groups;
    std::vector<std::string> regressionTests;  // from the differential tests
    std::vector<RoutineRays> rays;             // the differential tests' rays by kind, for the diagnosis
    std::string accuracyMapHtml;  // accuracy_map.hpp: the routines on the lab's maps ("": not mapped)
    double score = 0, maxScore = 0;
    // With Options::seeds: per seed, the points of what the seed changes (variations, differential tests).
    std::vector<std::pair<std::uint64_t, double>> seedScores;
    double differentialScore = 0;  // the differential tests' points, which the seed's rays decide
    double seededMaxScore = 0;
    double speedRatio = 0;      // submission / solution CPU time on the speed scene's variations; 0: not timed
    bool speedFromCgroup = false;  // measured in the children's cgroups (else from the processes waited for)
    std::string speedProblem;   // why it was not timed, in words
    double meanImageError = 0;  // mean differing fraction over the scenes
    double seconds = 0, compileSeconds = 0, solutionBuildSeconds = 0, renderSeconds = 0, testSeconds = 0,
           diagnosisSeconds = 0;
};

// Grades opts.tree. A fault of the grader's or the kit's once the output folder is known ends in
// GradeResult::graderFault; one before it (no such folder, no SDK) is thrown as
// std::runtime_error or GraderFault.
GradeResult grade(const Options& opts);
// "the grader could not grade this submission: " + what.
std::string graderFaultText(const std::string& what);

// Fills the grader's cache with all that does not depend on a submission: the solution's builds,
// the starter's stub outcomes, the solution's renders of the fixed scenes (rt-grade prepare).
void prepareCache(const Options& opts);

std::string repoRoot();
std::string frameworkBuild();

}  // namespace rt::grading
