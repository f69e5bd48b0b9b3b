#pragma once
// The diagnosis of any bug, catalogued or not: per routine that fails a test, an account built
// from the evidence the grading already holds — which kinds of rays its differential test gets
// wrong and how (a hit expected and none given, a hit where there is none, t off), with the wrong
// ray with the smallest numbers; which of its unit tests fail and the kinds their tags name; and
// which scenes of its shape lost points. trace.cpp gets an account of its own when it differs from
// the kit's and scenes lost points.
#include <vector>

#include "grade.hpp"
#include "scenes.hpp"
#include "unit_tests.hpp"

namespace rt::grading {

// What the accounts read: the scored scenes and their jobs, the unit tests as they ran, the
// differential tests' rays, and trace.cpp against the kit's.
struct AccountEvidence {
    const std::vector<SceneEntry>& scenes;
    const std::vector<SceneJob>& jobs;
    const std::vector<TestCaseResult>& cases;
    const std::vector<RoutineRays>& rays;
    bool traceChanged = false;
    const std::string& traceDiff;
};

std::vector<DiagnosisEntry> accountsOf(const AccountEvidence& evidence);

}  // namespace rt::grading
