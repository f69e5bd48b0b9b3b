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

struct DiagnosisInput {
    std::string root, cacheDir, binDir, trustedDir, frameworkBuild, logsDir;
    std::string support;  // the framework SDK the mistakes build against
    const TraceObjects* solutionTrace = nullptr;  // which most mistakes' trace.cpp is
    float threshold = 0.02f;
    double minAgreement = 0.9, querySeconds = 2;
    int threads = 1;
    std::size_t memoryBytes = 0;
    std::vector<SceneJob> scenes;                   // the fixed scenes (public and hidden)
    const std::map<std::string, Image>* subImages;  // by scene tag, the submission's
    const std::map<std::string, Image>* solImages;
    const std::map<std::string, ObjectKinds>* subKinds = nullptr;  // by scene tag
    const std::map<std::string, ObjectKinds>* solKinds = nullptr;
    const std::map<std::string, std::string>* solRenders = nullptr;  // by scene tag, the solution's in the cache
    const std::map<std::string, Comparison>* subVsSol = nullptr;     // by scene tag, as the scenes were scored
    const std::vector<TestCaseResult>* subTests;
    std::vector<Routine> routinesLost;              // the routines whose groups or scenes lost points
};

// Which unit tests a trusted tree's worker passes, by test case name: run once, then cached
// under cacheDir by the worker's content.
std::map<std::string, bool> cachedTestOutcomes(const DiagnosisInput& in, const std::string& worker, const std::string& id);

// The best match per routine that lost points, best first; empty when the catalogue is absent.
std::vector<DiagnosisEntry> diagnose(const DiagnosisInput& in);

}  // namespace rt::grading
