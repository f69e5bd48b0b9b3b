#pragma once
// What the bench's experiments share: the options, the timing helpers, the variants as callables,
// and the entry points of the five experiments (one file each, rt-bench's main in lab/bench.cpp
// runs them in turn). Each experiment runs (progress to stderr) and reports afterwards: its tables
// to stdout and its CSV files to the output folder.
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "rt/files.hpp"  // writeFile: through a temporary file, so that an interrupted run leaves no half CSV
#include "rt/scene.hpp"
#include "stability.hpp"

namespace rt::lab {

struct Options {
    bool quick = false;
    std::string out;
    std::string scenes;
    std::string meshes;  // where the generated meshes are written and found again
    bool speedOnly = false;
    std::vector<long> meshSizes;  // triangles of the generated meshes; empty: 1k to 1M (--quick: 1k, 10k)
    int threads = 0;
    // Sizes; --quick divides them so that the whole run fits in CI's minute.
    int randomRays = 400000;
    int sweepRays = 2000;
    int edgeRays = 20000;
    double timingSeconds = 0.25;
    int sceneSide = 0;  // 0: the scene's own size
    long bruteForceBudget = 40'000'000;  // ray-triangle tests per brute-force timing pass
};

// --threads, or every hardware thread.
int allThreads(const Options& opt);

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0);
// CPU seconds of the whole process (all threads).
double cpuSeconds();
// /proc/loadavg's three figures, or "unknown".
std::string loadAverage();

// Repeats `pass` (which does `work` units) until `seconds` have gone by, three times, and keeps
// the fastest: seconds per unit.
double bestSecondsPerUnit(const std::function<void()>& pass, double work, double seconds);
// Times two passes over the same work in alternation, round after round, and keeps each one's
// fastest round: on a shared machine the load then falls on both alike, and their ratio holds
// better than two separate timings would.
std::pair<double, double> pairedSecondsPerUnit(const std::function<void()>& a, const std::function<void()>& b,
                                               double work, double seconds);

// Calls f with the variant as a callable (ray, shape) -> std::optional<T>, so that the loops
// over variants instantiate each one's code where it is measured.
template <class T, class F>
auto withSphereFn(SphereVariant v, F&& f)
{
    if (v == SphereVariant::Slides) return f([](const RayT<T>& r, const SphereT<T>& s) { return sphereSlides(r, s); });
    return f([](const RayT<T>& r, const SphereT<T>& s) { return sphereStable(r, s); });
}

template <class T, class F>
auto withTriangleFn(TriangleVariant v, F&& f)
{
    switch (v) {
    case TriangleVariant::AreaSum: return f([](const RayT<T>& r, const TriangleT<T>& t) { return triangleAreaSum(r, t); });
    case TriangleVariant::Edge: return f([](const RayT<T>& r, const TriangleT<T>& t) { return triangleEdge(r, t); });
    case TriangleVariant::Moller: return f([](const RayT<T>& r, const TriangleT<T>& t) { return triangleMoller(r, t); });
    case TriangleVariant::Watertight: break;
    }
    return f([](const RayT<T>& r, const TriangleT<T>& t) { return triangleWatertight(r, t); });
}

// ---------------------------------------------------------------------------------------------
// 1. Random rays (random_rays.cpp): wrong hit/miss decisions and the error in t against the
//    long-double oracle, and nanoseconds per test, for every variant in float and double.

struct AccuracyRow {
    std::string shape, variant, precision;
    long rays = 0, wrong = 0;
    double medianRel = 0, p99Rel = 0, maxRel = 0, nsPerTest = 0;
};
std::vector<AccuracyRow> randomRays(const Options& opt);
void reportRandomRays(const Options& opt, const std::vector<AccuracyRow>& rows);  // accuracy.csv

// ---------------------------------------------------------------------------------------------
// 2. The stability map (stability_map.cpp): the largest magnitude of each sweep at which a
//    variant still meets the tolerance of stability.hpp, and the special inputs that must never hit.

struct StabilityRow {
    std::string sweep, variant, precision;
    SweepOutcome outcome;
};
struct SpecialRow {
    std::string shape, variant, precision;
    std::vector<std::string> failed;  // names of the special inputs that gave a hit
};
std::vector<StabilityRow> stabilityMap(const Options& opt, const std::vector<SweepSpec>& specs);
std::vector<SpecialRow> specialInputs();
// stability.csv (every step), stability_summary.csv (the map), special.csv
void reportStability(const Options& opt, const std::vector<SweepSpec>& specs, const std::vector<StabilityRow>& rows,
                     const std::vector<SpecialRow>& special);

// ---------------------------------------------------------------------------------------------
// 3. Cracks (cracks.cpp): cracks and double hits at shared edges, by offset from the origin, and
//    by triangle size.

struct CrackRow {
    double offset;
    std::string variant, precision;
    EdgeResult result;
};
struct CrackSizeRow {
    double size, offset;
    std::string variant;
    EdgeResult result;
};
std::vector<CrackRow> cracks(const Options& opt);
// The quads of kCrackSizes at the offsets of kCrackSizeOffsets, in float.
std::vector<CrackSizeRow> crackSizes(int rays);
void reportCracks(const Options& opt, const std::vector<CrackRow>& rows);                  // cracks.csv
void reportCrackSizes(const Options& opt, const std::vector<CrackSizeRow>& rows);           // crack_sizes.csv

// ---------------------------------------------------------------------------------------------
// 4. The fixed scenes (scenes.cpp): mismatched pixels against the oracle's render, Mrays/s with
//    the framework's BVH and brute force, one thread and all, and Embree on the same rays.

struct SceneRow {
    std::string scene, renderer;
    long pixels = 0, mismatched = 0, differentObject = 0;
    double bvh1 = 0, bvhAll = 0, brute1 = 0, bruteAll = 0;  // Mrays/s
    long embreeDisagree = -1;                              // pixels, -1: no Embree run
    // Timed in alternation with Embree on the same rays (Mrays/s): 1 thread and all threads.
    double pairedBvh1 = 0, pairedEmbree1 = 0, pairedBvhAll = 0, pairedEmbreeAll = 0;
};
struct EmbreeRow {
    std::string scene;
    long triangles = 0;
    double mrays1 = 0, mraysAll = 0;
    long oracleDisagree = 0;
};
// Every scene file of the folder, loaded before anything is measured, so that a bad one stops the
// run at once with the loader's message (file, line, field).
std::vector<Scene> loadScenes(const Options& opt);
void scenes(const Options& opt, std::vector<Scene>& sceneList, std::vector<SceneRow>& rows,
            std::vector<EmbreeRow>& embreeRows);
void reportScenes(const Options& opt, const std::vector<SceneRow>& rows, const std::vector<EmbreeRow>& embreeRows);  // scenes.csv, embree.csv

// ---------------------------------------------------------------------------------------------
// 5. The framework's BVH against Embree by mesh size (mesh_sizes.cpp): the torus knot, and
//    generated meshes of 1k to 1M triangles; the build times and the speed ratios, one thread and all.

struct SizeRow {
    std::string mesh, renderer;
    long triangles = 0, rays = 0, disagree = 0;
    double build1 = 0, buildAll = 0, buildAllCpu = 0, embreeBuild = 0;  // seconds (wall; CPU of all threads)
    double bvh1 = 0, embree1 = 0, bvhAll = 0, embreeAll = 0;  // Mrays/s, paired, by the wall clock
    double cpuRatio1 = 0, cpuRatioAll = 0;  // the same pairs by CPU time: Embree's CPU seconds over the BVH's
};
std::vector<SizeRow> meshSizes(const Options& opt, const std::vector<Scene>& sceneList);
void reportSizes(const Options& opt, const std::vector<SizeRow>& rows, const std::string& loadBefore);  // bvh_sizes.csv

// ---------------------------------------------------------------------------------------------
// summary.csv (summary.cpp): one row per variant and precision, the numbers the plots and the docs use.
void reportSummary(const Options& opt, const std::vector<AccuracyRow>& acc, const std::vector<SweepSpec>& specs,
                   const std::vector<StabilityRow>& stab, const std::vector<SpecialRow>& special,
                   const std::vector<CrackRow>& crackRows);

}  // namespace rt::lab
