#pragma once
// Differential tests: the submission's and the solution's routines on thousands of random and
// adversarial rays (grazing, through edges and vertices, from on or inside the surface, parallel
// to a triangle), and, for triangles, a fixed set of rays just outside an edge (the same in every
// run). A ray counts only where the exact answer (long double) is clear-cut: near an edge or a
// tangent, the slides' 1.001 and rounding make either answer right.
//
// The points are proportional to the share of the counted rays that agree (the rubric's band),
// so that one unlucky ray out of thousands never decides them, and a run's seed moves them little.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "grade.hpp"
#include "ray_kinds.hpp"
#include "remote.hpp"
#include "rubric.hpp"

namespace rt::grading {

struct DifferentialResult {
    Routine routine = Routine::Sphere;
    long rays = 0;        // sent
    long edgeRays = 0;    // of them, the fixed rays just outside an edge
    long counted = 0;     // clear-cut, where the solution agrees with the exact answer
    long disagreements = 0;
    long edgeDisagreements = 0;
    std::string smallestDisagreement;  // the wrong ray with the smallest numbers, in words
    std::string regressionTest;     // a ready-to-paste Catch2 TEST_CASE of that ray
    std::string failure;            // the tree's process failed (crash, hang)
    long solutionOff = 0;           // clear-cut rays where the solution itself is off (calibration)
    RoutineRays tallies;            // the counted rays by kind and by trait
    double share() const { return counted > 0 ? double(disagreements) / double(counted) : 1.0; }
    bool passed() const { return failure.empty() && disagreements == 0 && counted > 0; }
};

// `seed` draws the random rays; rubric.differentialRays of them, and rubric.edgeRays fixed ones
// for triangles.
DifferentialResult differentialSpheres(RemoteTree& submission, RemoteTree& solution, std::uint64_t seed,
                                       const Rubric& rubric);
DifferentialResult differentialTriangles(RemoteTree& submission, RemoteTree& solution, std::uint64_t seed,
                                         const Rubric& rubric);

// The test's line in the results: points by the rubric's band on the share of disagreeing rays.
// In the routine's group.
TestEntry differentialEntry(const DifferentialResult& d, const Rubric& rubric);

}  // namespace rt::grading
