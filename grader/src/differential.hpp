#pragma once
// Differential tests: the submission's and the solution's routines on thousands of random and
// adversarial rays (grazing, through edges and vertices, from on or inside the surface, parallel
// to a triangle). A ray counts only where the exact answer (long double) is clear-cut: near an
// edge or a tangent, the slides' 1.001 and rounding make either answer right.
#include <cstdint>
#include <string>

#include "remote.hpp"

namespace rt::grading {

struct DifferentialResult {
    std::string routine;  // intersectSphere or intersectTriangle
    long rays = 0;        // sent
    long counted = 0;     // clear-cut, where the solution agrees with the exact answer
    long disagreements = 0;
    std::string firstDisagreement;  // in words
    std::string regressionTest;     // a ready-to-paste Catch2 TEST_CASE
    std::string failure;            // the tree's process failed (crash, hang)
    long solutionOff = 0;           // clear-cut rays where the solution itself is off (calibration)
    bool passed() const { return failure.empty() && disagreements == 0 && counted > 0; }
};

DifferentialResult differentialSpheres(RemoteTree& submission, RemoteTree& solution, std::uint64_t seed, int count);
DifferentialResult differentialTriangles(RemoteTree& submission, RemoteTree& solution, std::uint64_t seed, int count);

}  // namespace rt::grading
