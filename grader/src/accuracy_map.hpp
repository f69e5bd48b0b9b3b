#pragma once
// Where a tree's two routines sit on the lab's speed-versus-accuracy maps (docs/speed-vs-accuracy.md):
//
//   the stability map   the lab's sweeps (rt/stability_cases.hpp: distance over radius, offset from
//                       the origin, slivers, grazing rays, direction scale), each step's rays scored
//                       against the long-double oracle on the exact cases, as the lab scores its
//                       variants: the largest magnitude up to which every hit/miss decision is right
//                       and |t - t*| <= 1e-4 t*;
//   the Pareto plot     the error on the lab's random rays (their 99th percentile of |t - t*| / t*)
//                       against the time, beside the lab's own measured variants (its accuracy.csv,
//                       written by ./rt bench), the time being the speed stage's ratio to the
//                       solution for a submission and ns per test over the slides' float for the
//                       lab's variants.
//
// The submission's routines are asked through its worker, like the differential test's: batches
// of double queries, each value rounded first to the precision the tree is built in.
#include <functional>
#include <string>
#include <vector>

#include "remote.hpp"
#include "vocabulary.hpp"

namespace rt::grading {

// A tree's routines as the grader can call them: RemoteTree::spheres and ::triangles, or an
// in-process routine (the oracle's stable forms, a test's tree).
struct MapRoutines {
    std::string who;  // "yours", "the solution (the slides' method)", ...
    std::function<std::vector<protocol::Answer>(const std::vector<SphereQuery>&)> spheres;
    std::function<std::vector<protocol::Answer>(const std::vector<TriangleQuery>&)> triangles;
    double speedRatio = 0;  // the render's CPU time over the solution's (0: not timed)
    std::string speedNote;  // why it was not timed, or what the ratio is of
};

struct MapStep {
    double magnitude = 0;
    long rays = 0, wrong = 0;
    double maxRelError = 0;
    bool pass = false;
};

struct MapSweep {
    std::string id, title, unit;
    bool sphere = true;
    std::vector<MapStep> steps;
    double holdsUpTo = 0;  // the largest magnitude up to which every step passes (0: the first fails)
    bool wholeSweep = false;
};

struct MapSeries {
    std::string who;
    std::vector<MapSweep> sweeps;
    // The lab's random rays, per shape ([0] spheres, [1] triangles).
    long randomRays[2] = {0, 0};
    long randomWrong[2] = {0, 0};
    double p99RelError[2] = {0, 0};
    double speedRatio = 0;
    std::string speedNote;
    std::string failure;  // the tree's process failed: what it said ("" when it answered everything)
};

// A measured point of the lab's accuracy.csv.
struct LabPoint {
    Routine shape = Routine::Sphere;  // the routine it is of (the CSV's "sphere" or "triangle")
    std::string variant;
    Precision precision = Precision::Float;
    double p99RelError = 0, nsPerTest = 0;
    double relativeTime = 0;  // ns per test over the slides' variant's in float, same shape
};

struct AccuracyMap {
    std::vector<MapSeries> series;
    std::vector<LabPoint> lab;
    std::string labSource;   // the CSV the lab points come from
    std::string labProblem;  // why there are none ("" when there are; the report says only that there are none)
};

struct MapOptions {
    int raysPerStep = 200;    // per step of a sweep (the lab's full run: 2000)
    int randomRays = 20000;   // of the lab's random-ray streams, per shape (the lab's: 400000)
    bool doublePrecision = false;  // the trees are built with rt::real = double
    unsigned seed = 7;        // the lab's stability map's seed
};

// Every tree on every sweep and on the random rays. A tree whose process fails keeps what it
// answered before, with the failure said.
AccuracyMap mapAccuracy(const std::vector<MapRoutines>& trees, const MapOptions& options);

// The oracle's stable quadratic and watertight test in float (or double), in process: the best a
// routine of that precision does on these maps.
MapRoutines stableRoutines(bool doublePrecision);

// The lab's measured variants from its accuracy.csv (./rt bench writes it to build/bench/). Throws
// std::runtime_error naming the file and the cause for a file that is not the lab's.
std::vector<LabPoint> readLabAccuracy(const std::string& csvPath);

// The two maps as an HTML fragment with inline SVG, for report.html.
std::string accuracyMapHtml(const AccuracyMap& map);

// A grading's maps are made by mapRunAccuracy (stages.hpp, accuracy_run.cpp): the submission's and
// the solution's workers on the maps beside the stable forms, the speed stage's ratio, the lab's
// points from labCsv ("": <build>/bench/accuracy.csv, where ./rt bench writes it).

}  // namespace rt::grading
