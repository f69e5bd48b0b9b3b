#pragma once
// The diagnosis: build each catalogued mistake (grader/mistakes, through its API), render the
// fixed scenes and run the unit tests with it (cached), and name the mistake whose images and
// test results agree best with the submission's, per group that lost points.
//
// Each routine is judged on its own evidence: a sphere mistake on the pixels where the
// solution, the submission or the mistake shows a sphere, and on the intersectSphere tests; a
// triangle mistake on the pixels that show a triangle (free or of a mesh) and on the
// intersectTriangle tests. Two bugs in two routines then give two diagnoses.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "build.hpp"
#include "compare.hpp"
#include "grade.hpp"
#include "rt/image.hpp"
#include "scenes.hpp"
#include "unit_tests.hpp"

namespace rt::grading {

// Per pixel, the kind of object its primary ray meets first (worker_protocol.hpp: kNothing,
// kSphereKind, kTriangleKind, kMeshKind); empty when the worker wrote none.
using ObjectKinds = std::vector<std::uint8_t>;

// OUT.ids as the worker writes it; empty (never an error) when it is missing or of another size.
ObjectKinds readObjectKinds(const std::string& path, int width, int height);

// Where and how the grader runs its trusted trees (the catalogue's mistakes, the starter): made
// from the run's context by trustedRunOf (stage_diagnosis.cpp).
struct TrustedRun {
    std::string root;       // the kit: its solution/ and grader/mistakes/
    std::string cacheDir, trustedDir, binDir, logsDir;
    std::string support;    // the framework SDK the mistakes build against
    const TraceObjects* solutionTrace = nullptr;  // which most mistakes' trace.cpp is (null: compile it)
    float threshold = 0.02f;
    double minAgreement = 0.9, querySeconds = 2;
    int threads = 1;
    std::size_t memoryBytes = 0;
};

// The fixed scenes' renders, by scene tag ("one_sphere", "hidden_sphere_row"), as the scenes
// stage scored them: what the diagnosis compares the mistakes' renders with.
struct SceneImages {
    std::map<std::string, Image> sub, sol;
    std::map<std::string, ObjectKinds> subKinds, solKinds;  // what each pixel shows
    std::map<std::string, std::string> solRenders;          // the solution's render in the cache ("": none)
    std::map<std::string, Comparison> subVsSol;             // the submission's render against the solution's
};

struct DiagnosisInput {
    const TrustedRun& run;
    const std::vector<SceneJob>& scenes;      // the fixed scenes (public and hidden)
    const SceneImages& images;
    const std::vector<TestCaseResult>& subTests;
    std::vector<Routine> routinesLost;        // the routines whose groups or scenes lost points
};

// Which unit tests a trusted tree's worker passes, by test case name (`cases`: the test cases
// run, as the submission's ran): run once, then cached under the cache by the worker's content.
std::map<std::string, bool> cachedTestOutcomes(const TrustedRun& run, const std::vector<TestCaseResult>& cases,
                                               const std::string& worker, const std::string& id);

// The best match per routine that lost points, best first; empty when the catalogue is absent.
std::vector<DiagnosisEntry> diagnose(const DiagnosisInput& in);

}  // namespace rt::grading
