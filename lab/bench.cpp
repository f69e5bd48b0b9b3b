// rt-bench: speed versus accuracy of the intersection variants (./rt bench [--quick] [--out DIR]).
//
// 1. Random rays: wrong hit/miss decisions and the error in t against the long-double oracle,
//    and nanoseconds per test, for every variant in float and double.
// 2. The stability map: the largest magnitude of each sweep at which a variant still meets the
//    tolerance of stability.hpp, and the special inputs that must never hit.
// 3. Cracks and double hits at shared edges, by offset from the origin, and by triangle size.
// 4. The fixed scenes: mismatched pixels against the oracle's render, Mrays/s with the framework's
//    BVH and brute force, one thread and all, and Embree 3 on the same rays, in the same run.
// 5. The framework's BVH against Embree by mesh size (the torus knot, and generated meshes of 1k
//    to 1M triangles): the build times and the speed ratios, on one thread and all.
// Tables go to stdout, progress to stderr, CSV files and PNG plots to the output folder.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "crack_sizes.hpp"
#include "embree_scene.hpp"
#include "rt/image_io.hpp"
#include "rt/progress.hpp"
#include "rt/scene.hpp"
#include "rt/schedule.hpp"
#include "scene_trace.hpp"
#include "stability.hpp"

namespace fs = std::filesystem;
using namespace rt;
using namespace rt::lab;

namespace {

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

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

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

// Repeats `pass` (which does `work` units) until `seconds` have gone by, three times, and keeps
// the fastest: seconds per unit.
double bestSecondsPerUnit(const std::function<void()>& pass, double work, double seconds)
{
    pass();  // warm the caches
    double best = 1e300;
    for (int rep = 0; rep < 3; ++rep) {
        const auto t0 = Clock::now();
        long n = 0;
        do { pass(); ++n; } while (secondsSince(t0) < seconds / 3);
        best = std::min(best, secondsSince(t0) / (double(n) * work));
    }
    return best;
}

// Times two passes over the same work in alternation, round after round, and keeps each one's
// fastest round: on a shared machine the load then falls on both alike, and their ratio holds
// better than two separate timings would.
std::pair<double, double> pairedSecondsPerUnit(const std::function<void()>& a, const std::function<void()>& b,
                                               double work, double seconds)
{
    a();
    b();
    double bestA = 1e300, bestB = 1e300;
    const auto t0 = Clock::now();
    int rounds = 0;
    do {
        auto t = Clock::now();
        a();
        bestA = std::min(bestA, secondsSince(t) / work);
        t = Clock::now();
        b();
        bestB = std::min(bestB, secondsSince(t) / work);
        ++rounds;
    } while (rounds < 5 || secondsSince(t0) < seconds);
    return {bestA, bestB};
}

std::string fmt(double v, const char* f = "%.3g")
{
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

// ---------------------------------------------------------------------------------------------
// 1. Random rays

struct AccuracyRow {
    std::string shape, variant, precision;
    long rays = 0, wrong = 0;
    double medianRel = 0, p99Rel = 0, maxRel = 0, nsPerTest = 0;
};

struct ErrorStats {
    long wrong = 0;
    std::vector<double> rel;
    void add(const std::optional<long double>& got, const std::optional<long double>& truth)
    {
        if (got.has_value() != truth.has_value()) { ++wrong; return; }
        if (!got) return;
        const long double scale = std::max(std::abs(*truth), std::numeric_limits<long double>::min());
        rel.push_back(double(std::abs(*got - *truth) / scale));
    }
    void finish(AccuracyRow& row)
    {
        row.wrong = wrong;
        if (rel.empty()) return;
        std::sort(rel.begin(), rel.end());
        row.medianRel = rel[rel.size() / 2];
        row.p99Rel = rel[std::min(rel.size() - 1, rel.size() * 99 / 100)];
        row.maxRel = rel.back();
    }
};

// Random spheres and rays at moderate scale, some rays near the silhouette. Rounded to float
// once, so that every precision gets exactly the same inputs.
void randomSpheres(int n, std::vector<RayT<float>>& rays, std::vector<SphereT<float>>& spheres)
{
    Rng rng(1);
    for (int i = 0; i < n; ++i) {
        const SphereT<LD> s{{rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)}, rng.uniform(LD(0.2), 1)};
        const Vec3<LD> eye = s.center + rng.uniform(3, 10) * rng.unitVector();
        const Vec3<LD> axis = normalized(s.center - eye);
        const Vec3<LD> target = s.center + (rng.uniform(0, LD(1.5)) * s.radius) * rng.perpendicular(axis);
        rays.push_back(to<float>(rayThrough(eye, target)));
        spheres.push_back(to<float>(s));
    }
}

void randomTriangles(int n, std::vector<RayT<float>>& rays, std::vector<TriangleT<float>>& triangles)
{
    Rng rng(2);
    for (int i = 0; i < n; ++i) {
        TriangleT<LD> t;
        for (auto& p : t.p) p = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        const Vec3<LD> centroid = LD(1) / 3 * (t.p[0] + t.p[1] + t.p[2]);
        const Vec3<LD> eye = centroid + rng.uniform(2, 5) * rng.unitVector();
        const LD l0 = rng.uniform(LD(-0.25), LD(1.25)), l1 = rng.uniform(LD(-0.25), LD(1.25));
        const Vec3<LD> target = l0 * t.p[0] + l1 * t.p[1] + (1 - l0 - l1) * t.p[2];
        rays.push_back(to<float>(rayThrough(eye, target)));
        triangles.push_back(to<float>(t));
    }
}

template <class T, class Shape, class Fn>
AccuracyRow measure(const char* shape, const char* variant, const std::vector<RayT<float>>& rays,
                    const std::vector<Shape>& shapes, Fn fn, std::function<void()>& timing, double& timingWork)
{
    using ShapeT = std::conditional_t<std::is_same_v<Shape, SphereT<float>>, SphereT<T>, TriangleT<T>>;
    std::vector<RayT<T>> raysT;
    std::vector<ShapeT> shapesT;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        raysT.push_back(to<T>(rays[i]));
        shapesT.push_back(to<T>(shapes[i]));
    }
    AccuracyRow row{shape, variant, precisionName<T>()};
    row.rays = long(rays.size());
    ErrorStats stats;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const std::optional<T> got = fn(raysT[i], shapesT[i]);
        std::optional<long double> truth;
        if constexpr (std::is_same_v<Shape, SphereT<float>>) truth = sphereOracle(rays[i], shapes[i]);
        else truth = triangleOracle(rays[i], shapes[i]);
        stats.add(got ? std::optional<long double>(*got) : std::nullopt, truth);
    }
    stats.finish(row);

    // The timing pass: the same pairs, the answers summed so that the compiler keeps the work.
    // 2048 pairs (about 120 KB), so that they stay in the cache and the timing is of the arithmetic.
    const std::size_t n = std::min<std::size_t>(raysT.size(), 2048);
    raysT.resize(n);
    shapesT.resize(n);
    auto pairs = std::make_shared<std::pair<std::vector<RayT<T>>, std::vector<ShapeT>>>(std::move(raysT), std::move(shapesT));
    timing = [pairs, fn] {
        static volatile T sink = 0;
        T acc = 0;
        for (std::size_t i = 0; i < pairs->first.size(); ++i) {
            const std::optional<T> t = fn(pairs->first[i], pairs->second[i]);
            acc += t ? *t : T(1);
        }
        sink = sink + acc;
    };
    timingWork = double(n);
    return row;
}

// Times every pass in turn, round after round, and keeps each one's fastest round: all of them
// then meet the same load on a shared machine, and their ratios hold. Seconds per unit of work.
std::vector<double> roundRobin(const std::vector<std::function<void()>>& passes, const std::vector<double>& work,
                               double seconds)
{
    std::vector<double> best(passes.size(), 1e300);
    for (const auto& p : passes) p();  // warm the caches
    const auto t0 = Clock::now();
    int rounds = 0;
    do {
        for (std::size_t i = 0; i < passes.size(); ++i) {
            const auto t = Clock::now();
            for (int k = 0; k < 16; ++k) passes[i]();
            best[i] = std::min(best[i], secondsSince(t) / (16 * work[i]));
        }
        ++rounds;
    } while (rounds < 5 || secondsSince(t0) < seconds);
    return best;
}

std::vector<AccuracyRow> randomRays(const Options& opt)
{
    std::vector<RayT<float>> sphereRays, triangleRays;
    std::vector<SphereT<float>> spheres;
    std::vector<TriangleT<float>> triangles;
    randomSpheres(opt.randomRays, sphereRays, spheres);
    randomTriangles(opt.randomRays, triangleRays, triangles);

    std::vector<AccuracyRow> rows;
    std::vector<std::function<void()>> passes;
    std::vector<double> work;
    Progress progress("random rays", 13);
    // measure() hands back its timing pass through `pass` and `units`, timed all together below.
    std::function<void()> pass;
    double units = 0;
    auto add = [&](AccuracyRow row) {
        rows.push_back(std::move(row));
        passes.push_back(pass);
        work.push_back(units);
        progress.advance();
    };
    for (SphereVariant v : kSphereVariants) {
        add(withSphereFn<float>(v, [&](auto fn) { return measure<float>("sphere", name(v), sphereRays, spheres, fn, pass, units); }));
        add(withSphereFn<double>(v, [&](auto fn) { return measure<double>("sphere", name(v), sphereRays, spheres, fn, pass, units); }));
    }
    for (TriangleVariant v : kTriangleVariants) {
        add(withTriangleFn<float>(v, [&](auto fn) { return measure<float>("triangle", name(v), triangleRays, triangles, fn, pass, units); }));
        add(withTriangleFn<double>(v, [&](auto fn) { return measure<double>("triangle", name(v), triangleRays, triangles, fn, pass, units); }));
    }
    const std::vector<double> seconds = roundRobin(passes, work, opt.timingSeconds * 12);
    for (std::size_t i = 0; i < rows.size(); ++i) rows[i].nsPerTest = seconds[i] * 1e9;
    progress.advance();
    progress.finish();
    return rows;
}

// ---------------------------------------------------------------------------------------------
// 2. Stability map

struct StabilityRow {
    std::string sweep, variant, precision;
    SweepOutcome outcome;
};

std::vector<StabilityRow> stabilityMap(const Options& opt, const std::vector<SweepSpec>& specs)
{
    std::vector<StabilityRow> rows;
    Progress progress("stability map", long(specs.size()));
    for (const SweepSpec& spec : specs) {
        if (spec.shape == SweepShape::Sphere) {
            for (SphereVariant v : kSphereVariants) {
                rows.push_back({spec.id, name(v), "float", runSweep<float>(spec, v, opt.sweepRays, 7)});
                rows.push_back({spec.id, name(v), "double", runSweep<double>(spec, v, opt.sweepRays, 7)});
            }
        } else {
            for (TriangleVariant v : kTriangleVariants) {
                rows.push_back({spec.id, name(v), "float", runSweep<float>(spec, v, opt.sweepRays, 7)});
                rows.push_back({spec.id, name(v), "double", runSweep<double>(spec, v, opt.sweepRays, 7)});
            }
        }
        progress.advance();
    }
    progress.finish();
    return rows;
}

struct SpecialRow {
    std::string shape, variant, precision;
    std::vector<std::string> failed;  // names of the special inputs that gave a hit
};

std::vector<SpecialRow> specialInputs()
{
    const std::vector<SpecialCase> cases = specialCases();
    std::vector<SpecialRow> rows;
    auto run = [&](auto variant, const char* shape, auto tag) {
        using T = decltype(tag);
        SpecialRow row{shape, name(variant), precisionName<T>(), {}};
        const SweepShape want = std::string(shape) == "sphere" ? SweepShape::Sphere : SweepShape::Triangle;
        for (const SpecialCase& c : cases)
            if (c.shape == want && !passesSpecial<T>(variant, c)) row.failed.push_back(c.name);
        rows.push_back(row);
    };
    for (SphereVariant v : kSphereVariants) { run(v, "sphere", float{}); run(v, "sphere", double{}); }
    for (TriangleVariant v : kTriangleVariants) { run(v, "triangle", float{}); run(v, "triangle", double{}); }
    return rows;
}

// ---------------------------------------------------------------------------------------------
// 3. Cracks

struct CrackRow {
    double offset;
    std::string variant, precision;
    EdgeResult result;
};

const std::vector<double> kCrackOffsets{1, 10, 100, 1e3, 1e4, 1e5, 1e6, 1e7};

std::vector<CrackRow> cracks(const Options& opt)
{
    std::vector<CrackRow> rows;
    Progress progress("cracks", long(kCrackOffsets.size()));
    for (double offset : kCrackOffsets) {
        const std::vector<EdgeCase> cases = edgeCases(offset, opt.edgeRays, 11);
        for (TriangleVariant v : kTriangleVariants) {
            rows.push_back({offset, name(v), "float", evaluateEdges<float>(v, cases)});
            rows.push_back({offset, name(v), "double", evaluateEdges<double>(v, cases)});
        }
        progress.advance();
    }
    progress.finish();
    return rows;
}

// ---------------------------------------------------------------------------------------------
// 4. Scenes

struct Renderer {
    std::string precision;
    SphereVariant sphere;
    TriangleVariant triangle;
    std::string label() const { return precision + " " + name(sphere) + " + " + name(triangle); }
};

std::vector<Renderer> renderers()
{
    std::vector<Renderer> out;
    for (const char* p : {"float", "double"}) {
        out.push_back({p, SphereVariant::Slides, TriangleVariant::AreaSum});
        out.push_back({p, SphereVariant::Stable, TriangleVariant::Edge});
        out.push_back({p, SphereVariant::Stable, TriangleVariant::Moller});
        out.push_back({p, SphereVariant::Stable, TriangleVariant::Watertight});
    }
    return out;
}

struct Frame {
    std::vector<int> objects;  // per pixel, -1 for background
    std::vector<float> t;
    std::vector<Color> colors;
};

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

// Calls trace(i) for i in [0, count), on `threads` threads in chunks of 256.
void forEachRay(std::size_t count, int threads, const std::function<void(std::size_t)>& trace)
{
    const int chunks = int((count + 255) / 256);
    forEachBand(chunks, BandOptions{threads, 1}, [&](int begin, int end) {
        const std::size_t last = std::min(count, std::size_t(end) * 256);
        for (std::size_t i = std::size_t(begin) * 256; i < last; ++i) trace(i);
    });
}

template <class T, class SphereFn, class TriangleFn>
Frame renderFrame(const FlatScene& f, const SceneT<T>& s, SphereFn sf, TriangleFn tf, int threads)
{
    Frame frame;
    const std::size_t n = f.rays.size();
    frame.objects.resize(n);
    frame.t.resize(n);
    frame.colors.resize(n);
    forEachRay(n, threads, [&](std::size_t i) {
        const SceneHit<T> hit = closestHit(f, s, i, true, sf, tf);
        frame.objects[i] = hit.object;
        frame.t[i] = float(hit.t);
        frame.colors[i] = shade(f, s, i, hit);
    });
    return frame;
}

// Mrays/s of the closest-hit query alone (no shading), with the BVH or brute force.
template <class T, class SphereFn, class TriangleFn>
std::function<void()> tracePass(const FlatScene& f, const SceneT<T>& s, SphereFn sf, TriangleFn tf, int threads,
                                std::vector<int>& sink)
{
    return [&f, &s, sf, tf, threads, &sink] {
        forEachRay(f.rays.size(), threads, [&](std::size_t i) {
            if (closestHit(f, s, i, true, sf, tf).object == -2) sink[0]++;  // never: keeps the query
        });
    };
}

std::function<void()> embreePass(const FlatScene& f, const EmbreeScene& embree, int threads, std::vector<int>& sink)
{
    return [&f, &embree, threads, &sink] {
        forEachRay(f.rays.size(), threads, [&](std::size_t i) {
            if (embree.closestHit(f.rays[i]).has_value() && i == std::size_t(-1)) sink[0]++;
        });
    };
}

template <class T, class SphereFn, class TriangleFn>
double mraysPerSecond(const FlatScene& f, const SceneT<T>& s, SphereFn sf, TriangleFn tf, bool useBvh, int threads,
                      const Options& opt)
{
    std::size_t stride = 1;
    if (!useBvh) {
        const long perRay = long(s.triangles.size() + s.spheres.size());
        while (long(f.rays.size() / stride) * perRay > opt.bruteForceBudget && stride < f.rays.size()) stride *= 2;
    }
    const std::size_t count = (f.rays.size() + stride - 1) / stride;
    std::vector<int> sink(std::size_t(std::max(1, threads)) * 64);
    const double s1 = bestSecondsPerUnit(
        [&] {
            forEachRay(count, threads, [&](std::size_t i) {
                const SceneHit<T> hit = closestHit(f, s, i * stride, useBvh, sf, tf);
                if (hit.object == -2) sink[0]++;  // never true: keeps the query from being dropped
            });
        },
        double(count), opt.timingSeconds);
    return 1e-6 / s1;
}

// The render as a PNG, for looking at what the mismatched pixels are.
void writeFrame(const FlatScene& f, const Frame& frame, const fs::path& path)
{
    Image image(f.scene->width, f.scene->height);
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) image.setPixel(x, y, frame.colors[std::size_t(y) * image.width() + x]);
    fs::create_directories(path.parent_path());
    writeImage(path.string(), image);
}

std::string slug(const Renderer& r) { return r.precision + "-" + name(r.sphere) + "+" + name(r.triangle); }

template <class T>
SceneRow runRenderer(const std::string& sceneName, const FlatScene& f, const Renderer& r, const Frame& oracle,
                     const std::optional<std::vector<std::optional<EmbreeHit>>>& embreeHits,
                     const EmbreeScene* embree, const Options& opt, int threads)
{
    const SceneT<T> s(f);
    return withSphereFn<T>(r.sphere, [&](auto sf) {
        return withTriangleFn<T>(r.triangle, [&](auto tf) {
            SceneRow row{sceneName, r.label()};
            const Frame frame = renderFrame(f, s, sf, tf, threads);
            row.pixels = long(frame.colors.size());
            for (std::size_t i = 0; i < frame.colors.size(); ++i) {
                const Color d = glm::abs(frame.colors[i] - oracle.colors[i]);
                if (std::max({d.x, d.y, d.z}) > 2.0f / 255.0f) ++row.mismatched;
                if (frame.objects[i] != oracle.objects[i]) ++row.differentObject;
            }
            if (row.mismatched > 0) writeFrame(f, frame, fs::path(opt.out) / "renders" / (sceneName + "." + slug(r) + ".png"));
            if (embreeHits) {
                // Agreement on hits: the same hit/miss and the same triangle, or a t within 1e-4
                // (a ray through a shared edge may fairly take either triangle).
                row.embreeDisagree = 0;
                const int first = f.spheres();
                for (std::size_t i = 0; i < frame.objects.size(); ++i) {
                    const auto& e = (*embreeHits)[i];
                    const bool hit = frame.objects[i] >= 0;
                    if (hit != e.has_value()) { ++row.embreeDisagree; continue; }
                    if (!hit) continue;
                    const bool same = std::uint32_t(frame.objects[i] - first) == e->primitive
                                      || std::abs(frame.t[i] - e->t) <= 1e-4f * e->t;
                    if (!same) ++row.embreeDisagree;
                }
            }
            if (embree) {
                std::vector<int> sink(1);
                const double n = double(f.rays.size());
                auto [b1, e1] = pairedSecondsPerUnit(tracePass(f, s, sf, tf, 1, sink), embreePass(f, *embree, 1, sink), n,
                                                     opt.timingSeconds * 2);
                auto [bAll, eAll] = pairedSecondsPerUnit(tracePass(f, s, sf, tf, threads, sink),
                                                         embreePass(f, *embree, threads, sink), n, opt.timingSeconds * 2);
                row.pairedBvh1 = 1e-6 / b1;
                row.pairedEmbree1 = 1e-6 / e1;
                row.pairedBvhAll = 1e-6 / bAll;
                row.pairedEmbreeAll = 1e-6 / eAll;
            }
            row.bvh1 = mraysPerSecond(f, s, sf, tf, true, 1, opt);
            row.bvhAll = mraysPerSecond(f, s, sf, tf, true, threads, opt);
            row.brute1 = mraysPerSecond(f, s, sf, tf, false, 1, opt);
            row.bruteAll = mraysPerSecond(f, s, sf, tf, false, threads, opt);
            return row;
        });
    });
}

// Every scene file of the folder, loaded before anything is measured, so that a bad one stops the
// run at once with the loader's message (file, line, field).
std::vector<Scene> loadScenes(const Options& opt)
{
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(opt.scenes))
        if (e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw std::runtime_error(opt.scenes + ": no scene files (*.json) in this folder");
    std::vector<Scene> out;
    for (const fs::path& file : files) {
        out.push_back(loadScene(file.string()));
        if (opt.sceneSide > 0) out.back().width = out.back().height = opt.sceneSide;
    }
    return out;
}

void scenes(const Options& opt, std::vector<Scene>& sceneList, std::vector<SceneRow>& rows,
            std::vector<EmbreeRow>& embreeRows)
{
    const int threads = opt.threads > 0 ? opt.threads : hardwareThreads();
    const std::vector<Renderer> all = renderers();

    Progress progress("scenes", long(sceneList.size() * (all.size() + 1)));
    for (Scene& scene : sceneList) {
        const FlatScene f = flatten(scene);

        // The oracle: the stable quadratic and the watertight test in long double.
        const SceneT<long double> sLD(f);
        const Frame oracle = renderFrame(
            f, sLD, [](const RayT<LD>& r, const SphereT<LD>& s) { return sphereStable(r, s); },
            [](const RayT<LD>& r, const TriangleT<LD>& t) { return triangleWatertight(r, t); }, threads);
        writeFrame(f, oracle, fs::path(opt.out) / "renders" / (scene.name + ".oracle.png"));
        progress.advance();

        // Embree, where the scene is triangles only (Embree would need user geometry for spheres).
        std::optional<std::vector<std::optional<EmbreeHit>>> embreeHits;
        std::unique_ptr<EmbreeScene> embreeScene;
        if (scene.spheres.empty() && !f.triangles.empty()) {
            embreeScene = std::make_unique<EmbreeScene>(f.triangles);
            const EmbreeScene& embree = *embreeScene;
            std::vector<std::optional<EmbreeHit>> hits(f.rays.size());
            forEachRay(f.rays.size(), threads, [&](std::size_t i) { hits[i] = embree.closestHit(f.rays[i]); });
            EmbreeRow er{scene.name, long(f.triangles.size())};
            for (std::size_t i = 0; i < hits.size(); ++i) {
                const bool hit = oracle.objects[i] >= 0;
                if (hit != hits[i].has_value()) ++er.oracleDisagree;
                else if (hit && std::uint32_t(oracle.objects[i]) != hits[i]->primitive
                         && std::abs(oracle.t[i] - hits[i]->t) > 1e-4f * hits[i]->t)
                    ++er.oracleDisagree;
            }
            std::vector<int> sink(1);
            auto timing = [&](int th) {
                return 1e-6 / bestSecondsPerUnit(
                                  [&] {
                                      forEachRay(f.rays.size(), th, [&](std::size_t i) {
                                          if (embree.closestHit(f.rays[i]).has_value() && i == std::size_t(-1)) sink[0]++;
                                      });
                                  },
                                  double(f.rays.size()), opt.timingSeconds);
            };
            er.mrays1 = timing(1);
            er.mraysAll = timing(threads);
            embreeRows.push_back(er);
            embreeHits = std::move(hits);
        }

        for (const Renderer& r : all) {
            if (r.precision == "float") rows.push_back(runRenderer<float>(scene.name, f, r, oracle, embreeHits, embreeScene.get(), opt, threads));
            else rows.push_back(runRenderer<double>(scene.name, f, r, oracle, embreeHits, embreeScene.get(), opt, threads));
            progress.advance();
        }
    }
    progress.finish();
}

// ---------------------------------------------------------------------------------------------
// 5. The framework's BVH against Embree by mesh size

void writeFile(const fs::path& path, const std::string& text);

struct SizeRow {
    std::string mesh, renderer;
    long triangles = 0, rays = 0, disagree = 0;
    double build1 = 0, buildAll = 0, buildAllCpu = 0, embreeBuild = 0;  // seconds (wall; CPU of all threads)
    double bvh1 = 0, embree1 = 0, bvhAll = 0, embreeAll = 0;  // Mrays/s, paired, by the wall clock
    double cpuRatio1 = 0, cpuRatioAll = 0;  // the same pairs by CPU time: Embree's CPU seconds over the BVH's
};

double cpuSeconds()
{
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// pairedSecondsPerUnit by the wall clock and by the CPU time of the process: on a machine shared
// with other work, CPU time leaves out the time the passes waited for a core.
struct PairedTimes {
    double wallA = 1e300, wallB = 1e300, cpuA = 1e300, cpuB = 1e300;
};
PairedTimes pairedTimes(const std::function<void()>& a, const std::function<void()>& b, double work, double seconds)
{
    a();
    b();
    PairedTimes best;
    const auto t0 = Clock::now();
    int rounds = 0;
    auto time = [&](const std::function<void()>& pass, double& wall, double& cpu) {
        const auto t = Clock::now();
        const double c = cpuSeconds();
        pass();
        cpu = std::min(cpu, (cpuSeconds() - c) / work);
        wall = std::min(wall, secondsSince(t) / work);
    };
    do {
        time(a, best.wallA, best.cpuA);
        time(b, best.wallB, best.cpuB);
        ++rounds;
    } while (rounds < 5 || secondsSince(t0) < seconds);
    return best;
}

std::string loadAverage()
{
    std::ifstream in("/proc/loadavg");
    std::string one, five, fifteen;
    if (!(in >> one >> five >> fifteen)) return "unknown";
    return one + " " + five + " " + fifteen;
}

// The generated knot of about n triangles (scenes/meshes/make_mesh.py), written into the mesh
// folder the first time, and a scene that frames it.
Scene generatedMesh(const Options& opt, long n)
{
    const fs::path dir = opt.meshes;
    fs::create_directories(dir);
    const fs::path obj = dir / ("knot_" + std::to_string(n) + ".obj");
    if (!fs::exists(obj)) {
        const fs::path tmp = obj.string() + ".tmp";
        const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
        const std::string cmd = python + " '" + std::string(RT_LAB_SCENES_DIR) + "/meshes/make_mesh.py' " +
                                std::to_string(n) + " > '" + tmp.string() + "'";
        if (std::system(cmd.c_str()) != 0) {
            fs::remove(tmp);
            throw std::runtime_error("could not generate " + obj.string() + ": " + cmd + " failed");
        }
        fs::rename(tmp, obj);
    }
    const int side = opt.sceneSide > 0 ? opt.sceneSide : 512;
    const std::string text =
        "{\"image\": {\"width\": " + std::to_string(side) + ", \"height\": " + std::to_string(side) +
        "}, \"camera\": {\"eye\": [0, 0.6, 4.5], \"target\": [0, 0, 0], \"up\": [0, 1, 0], \"half_angle\": 25},"
        " \"light\": {\"position\": [3, 4, 6]}, \"background\": [0.1, 0.1, 0.15],"
        " \"meshes\": [{\"file\": \"" + obj.filename().string() + "\", \"color\": [0.8, 0.7, 0.4]}]}";
    Scene scene = parseScene(text, (dir / ("knot_" + std::to_string(n) + ".json")).string());
    scene.name = "knot_" + std::to_string(n);
    return scene;
}

// Seconds of the fastest of three builds, by the wall clock and in CPU time of all threads.
std::pair<double, double> buildSeconds(const std::function<void()>& build)
{
    double best = 1e300, cpu = 1e300;
    for (int rep = 0; rep < 3; ++rep) {
        const auto t0 = Clock::now();
        const double c = cpuSeconds();
        build();
        cpu = std::min(cpu, cpuSeconds() - c);
        best = std::min(best, secondsSince(t0));
    }
    return {best, cpu};
}

std::vector<SizeRow> meshSizes(const Options& opt, const std::vector<Scene>& sceneList)
{
    const int threads = opt.threads > 0 ? opt.threads : hardwareThreads();
    std::vector<long> sizes{1000, 10000, 100000, 1000000};
    if (opt.quick) sizes = {1000, 10000};
    if (!opt.meshSizes.empty()) sizes = opt.meshSizes;
    std::vector<SizeRow> rows;
    Progress progress("BVH against Embree by mesh size", long(sizes.size()) + 1);
    auto measure = [&](const Scene& scene) {
        const FlatScene f = flatten(scene);
        const double build1 = buildSeconds([&] { Bvh b(f.triangles, 1); }).first;
        const auto [buildAll, buildAllCpu] = buildSeconds([&] { Bvh b(f.triangles, threads); });
        std::unique_ptr<EmbreeScene> embree;
        const double embreeBuild = buildSeconds([&] { embree.reset(); embree = std::make_unique<EmbreeScene>(f.triangles); }).first;
        const SceneT<float> s(f);
        auto sf = [](const RayT<float>& r, const SphereT<float>& sp) { return sphereStable(r, sp); };
        for (TriangleVariant v : {TriangleVariant::Moller, TriangleVariant::AreaSum}) {
            withTriangleFn<float>(v, [&](auto tf) {
                SizeRow row{scene.name, std::string("float ") + name(v), long(f.triangles.size()), long(f.rays.size())};
                row.build1 = build1;
                row.buildAll = buildAll;
                row.buildAllCpu = buildAllCpu;
                row.embreeBuild = embreeBuild;
                for (std::size_t i = 0; i < f.rays.size(); ++i) {
                    const SceneHit<float> hit = closestHit(f, s, i, true, sf, tf);
                    const std::optional<EmbreeHit> e = embree->closestHit(f.rays[i]);
                    if (bool(hit) != e.has_value()) ++row.disagree;
                    else if (hit && std::uint32_t(hit.object) != e->primitive && std::abs(hit.t - e->t) > 1e-4f * e->t)
                        ++row.disagree;
                }
                std::vector<int> sink(1);
                const double n = double(f.rays.size());
                const PairedTimes one = pairedTimes(tracePass(f, s, sf, tf, 1, sink), embreePass(f, *embree, 1, sink), n,
                                                    opt.timingSeconds * 4);
                const PairedTimes all = pairedTimes(tracePass(f, s, sf, tf, threads, sink),
                                                    embreePass(f, *embree, threads, sink), n, opt.timingSeconds * 4);
                row.bvh1 = 1e-6 / one.wallA;
                row.embree1 = 1e-6 / one.wallB;
                row.bvhAll = 1e-6 / all.wallA;
                row.embreeAll = 1e-6 / all.wallB;
                row.cpuRatio1 = one.cpuB / one.cpuA;
                row.cpuRatioAll = all.cpuB / all.cpuA;
                rows.push_back(row);
                return 0;
            });
        }
        progress.advance();
    };
    for (const Scene& scene : sceneList)
        if (scene.name == "torus_knot_mesh") measure(scene);
    for (long n : sizes) measure(generatedMesh(opt, n));
    progress.finish();
    return rows;
}

void reportSizes(const Options& opt, const std::vector<SizeRow>& rows, const std::string& loadBefore)
{
    const int threads = opt.threads > 0 ? opt.threads : hardwareThreads();
    const std::string loadAfter = loadAverage();
    std::printf("\n== The framework's BVH (8 wide, %s) against Embree 3 (rtcIntersect1), by mesh size: the same "
                "rays, timed in alternation ==\n", RT_BVH_AVX ? "AVX" : RT_BVH_SIMD ? "SSE" : "scalar");
    std::printf("load average before %s, after %s; %d threads = all\n", loadBefore.c_str(), loadAfter.c_str(), threads);
    std::printf("Mrays/s = ratio to Embree by the wall clock, (ratio by CPU time); build: wall seconds, (CPU "
                "seconds of all threads)\n");
    std::printf("%-16s %9s %7s %8s %17s %8s  %-22s %24s %24s %8s\n", "mesh", "triangles", "rays", "build 1t",
                "build all", "Embree", "renderer (BVH)", "1 thread", "all threads", "disagree");
    std::ostringstream csv;
    csv << "mesh,triangles,rays,threads,bvh_build_s_1thread,bvh_build_s_all_threads,bvh_build_cpu_s_all_threads,"
           "embree_build_s,renderer,bvh_mrays_1thread,embree_mrays_1thread,ratio_1thread,cpu_ratio_1thread,"
           "bvh_mrays_all_threads,embree_mrays_all_threads,ratio_all_threads,cpu_ratio_all_threads,disagree,"
           "load_before,load_after\n";
    for (const SizeRow& r : rows) {
        const double ratio1 = r.bvh1 / r.embree1, ratioAll = r.bvhAll / r.embreeAll;
        std::printf("%-16s %9ld %7ld %7.3fs %7.3fs (%5.2fs) %7.3fs  %-22s %6.2f = %5.2fx (%5.2fx) %6.2f = %5.2fx (%5.2fx) "
                    "%8ld\n", r.mesh.c_str(), r.triangles, r.rays, r.build1, r.buildAll, r.buildAllCpu, r.embreeBuild,
                    r.renderer.c_str(), r.bvh1, ratio1, r.cpuRatio1, r.bvhAll, ratioAll, r.cpuRatioAll, r.disagree);
        csv << r.mesh << ',' << r.triangles << ',' << r.rays << ',' << threads << ',' << fmt(r.build1, "%.4g") << ','
            << fmt(r.buildAll, "%.4g") << ',' << fmt(r.buildAllCpu, "%.4g") << ',' << fmt(r.embreeBuild, "%.4g") << ','
            << r.renderer << ',' << fmt(r.bvh1, "%.4g") << ',' << fmt(r.embree1, "%.4g") << ',' << fmt(ratio1, "%.4g")
            << ',' << fmt(r.cpuRatio1, "%.4g") << ',' << fmt(r.bvhAll, "%.4g") << ',' << fmt(r.embreeAll, "%.4g") << ','
            << fmt(ratioAll, "%.4g") << ',' << fmt(r.cpuRatioAll, "%.4g") << ',' << r.disagree << ',' << loadBefore << ','
            << loadAfter << '\n';
    }
    writeFile(fs::path(opt.out) / "bvh_sizes.csv", csv.str());
}

// ---------------------------------------------------------------------------------------------
// Output

std::string magnitude(const SweepOutcome& o)
{
    if (o.holdsUpTo == 0) return "fails";
    return (o.wholeSweep ? ">=" : "") + fmt(o.holdsUpTo, "%.3g");
}

// Writes through a temporary file and renames, so that an interrupted run leaves no half CSV.
void writeFile(const fs::path& path, const std::string& text)
{
    const fs::path tmp = path.string() + ".tmp";
    {
        std::ofstream out(tmp);
        if (!out) throw std::runtime_error(tmp.string() + ": cannot write");
        out << text;
        if (!out) throw std::runtime_error(tmp.string() + ": write failed");
    }
    fs::rename(tmp, path);
}

void report(const Options& opt, const std::vector<AccuracyRow>& acc, const std::vector<SweepSpec>& specs,
            const std::vector<StabilityRow>& stab, const std::vector<SpecialRow>& special,
            const std::vector<CrackRow>& crackRows, const std::vector<SceneRow>& sceneRows,
            const std::vector<EmbreeRow>& embreeRows)
{
    const fs::path out(opt.out);
    std::ostringstream csv;

    // accuracy.csv and the table
    std::printf("\n== Random rays: against the long-double oracle (%d rays per shape, float inputs) ==\n", opt.randomRays);
    std::printf("%-9s %-17s %-7s %10s %11s %11s %11s %9s\n", "shape", "variant", "prec", "wrong", "median rel",
                "p99 rel", "max rel", "ns/test");
    csv << "shape,variant,precision,rays,wrong,wrong_fraction,median_rel_error,p99_rel_error,max_rel_error,ns_per_test\n";
    for (const AccuracyRow& r : acc) {
        std::printf("%-9s %-17s %-7s %10ld %11.2e %11.2e %11.2e %9.2f\n", r.shape.c_str(), r.variant.c_str(),
                    r.precision.c_str(), r.wrong, r.medianRel, r.p99Rel, r.maxRel, r.nsPerTest);
        csv << r.shape << ',' << r.variant << ',' << r.precision << ',' << r.rays << ',' << r.wrong << ','
            << fmt(double(r.wrong) / double(r.rays), "%.6g") << ',' << fmt(r.medianRel, "%.6g") << ','
            << fmt(r.p99Rel, "%.6g") << ',' << fmt(r.maxRel, "%.6g") << ',' << fmt(r.nsPerTest, "%.4g") << '\n';
    }
    writeFile(out / "accuracy.csv", csv.str());

    // stability.csv (every step) and stability_summary.csv (the map)
    csv.str("");
    csv << "sweep,variant,precision,magnitude,rays,wrong,max_rel_error,pass\n";
    std::ostringstream summary;
    summary << "sweep,title,unit,variant,precision,holds_up_to,whole_sweep,sweep_end\n";
    std::map<std::string, const SweepSpec*> byId;
    for (const SweepSpec& s : specs) byId[s.id] = &s;
    for (const StabilityRow& r : stab) {
        const SweepSpec& spec = *byId[r.sweep];
        for (std::size_t i = 0; i < r.outcome.steps.size(); ++i) {
            const StepResult& st = r.outcome.steps[i];
            csv << r.sweep << ',' << r.variant << ',' << r.precision << ',' << fmt(spec.magnitudes[i], "%.6g") << ','
                << st.rays << ',' << st.wrong << ',' << fmt(st.maxRelError, "%.6g") << ',' << (st.pass() ? 1 : 0) << '\n';
        }
        summary << r.sweep << ",\"" << spec.title << "\"," << spec.unit << ',' << r.variant << ',' << r.precision << ','
                << fmt(r.outcome.holdsUpTo, "%.6g") << ',' << (r.outcome.wholeSweep ? 1 : 0) << ','
                << fmt(spec.magnitudes.back(), "%.6g") << '\n';
    }
    writeFile(out / "stability.csv", csv.str());
    writeFile(out / "stability_summary.csv", summary.str());

    std::printf("\n== Stability map: largest magnitude meeting the tolerance (no wrong hit/miss, rel. error in t <= %g; "
                "%d rays a step) ==\n", kRelTolerance, opt.sweepRays);
    for (SweepShape shape : {SweepShape::Sphere, SweepShape::Triangle}) {
        std::printf("%-24s", "variant");
        for (const SweepSpec& s : specs)
            if (s.shape == shape) std::printf(" %17s", s.id + (shape == SweepShape::Sphere ? 7 : 9));
        std::printf("\n");
        std::map<std::string, std::map<std::string, std::string>> cells;
        std::vector<std::string> order;
        for (const StabilityRow& r : stab) {
            if (byId[r.sweep]->shape != shape) continue;
            const std::string key = r.precision + " " + r.variant;
            if (!cells.count(key)) order.push_back(key);
            cells[key][r.sweep] = magnitude(r.outcome);
        }
        for (const std::string& key : order) {
            std::printf("%-24s", key.c_str());
            for (const SweepSpec& s : specs)
                if (s.shape == shape) std::printf(" %17s", cells[key][s.id].c_str());
            std::printf("\n");
        }
        std::printf("\n");
    }

    csv.str("");
    csv << "shape,variant,precision,failed\n";
    std::printf("== Special inputs that must give no hit (NaN, inf, zero direction, parallel, degenerate) ==\n");
    for (const SpecialRow& r : special) {
        std::string failed;
        for (const std::string& f : r.failed) failed += (failed.empty() ? "" : "; ") + f;
        std::printf("%-9s %-7s %-17s %s\n", r.shape.c_str(), r.precision.c_str(), r.variant.c_str(),
                    failed.empty() ? "all give no hit" : ("HIT on: " + failed).c_str());
        csv << r.shape << ',' << r.variant << ',' << r.precision << ",\"" << failed << "\"\n";
    }
    writeFile(out / "special.csv", csv.str());

    csv.str("");
    csv << "offset,variant,precision,rays,cracks,double_hits,oracle_misses\n";
    std::printf("\n== Cracks (hit neither triangle at a shared edge) / double hits, of %d rays, by offset ==\n", opt.edgeRays);
    std::printf("%-24s", "variant");
    for (double o : kCrackOffsets) std::printf(" %13s", fmt(o, "%g").c_str());
    std::printf("\n");
    {
        std::map<std::string, std::map<double, std::string>> cells;
        std::vector<std::string> order;
        for (const CrackRow& r : crackRows) {
            const std::string key = r.precision + " " + r.variant;
            if (!cells.count(key)) order.push_back(key);
            cells[key][r.offset] = std::to_string(r.result.cracks) + "/" + std::to_string(r.result.doubleHits);
            csv << fmt(r.offset, "%g") << ',' << r.variant << ',' << r.precision << ',' << r.result.rays << ','
                << r.result.cracks << ',' << r.result.doubleHits << ',' << r.result.oracleMisses << '\n';
        }
        for (const std::string& key : order) {
            std::printf("%-24s", key.c_str());
            for (double o : kCrackOffsets) std::printf(" %13s", cells[key][o].c_str());
            std::printf("\n");
        }
    }
    writeFile(out / "cracks.csv", csv.str());

    csv.str("");
    csv << "scene,renderer,pixels,mismatched_pixels,different_object,mrays_bvh_1thread,mrays_bvh_all_threads,"
           "mrays_brute_1thread,mrays_brute_all_threads,embree_disagree\n";
    const int threads = opt.threads > 0 ? opt.threads : hardwareThreads();
    std::printf("\n== Scenes: pixels off by > 2/255 from the oracle's render, and Mrays/s of the closest-hit query "
                "(%d threads = all) ==\n", threads);
    std::printf("%-24s %-52s %9s %8s %8s %8s %8s %8s\n", "scene", "renderer", "mismatch", "diff.obj", "bvh 1t",
                "bvh all", "brute 1t", "brute all");
    for (const SceneRow& r : sceneRows) {
        std::printf("%-24s %-52s %9ld %8ld %8.2f %8.2f %8.3f %8.3f\n", r.scene.c_str(), r.renderer.c_str(), r.mismatched,
                    r.differentObject, r.bvh1, r.bvhAll, r.brute1, r.bruteAll);
        csv << r.scene << ',' << r.renderer << ',' << r.pixels << ',' << r.mismatched << ',' << r.differentObject << ','
            << fmt(r.bvh1, "%.4g") << ',' << fmt(r.bvhAll, "%.4g") << ',' << fmt(r.brute1, "%.4g") << ','
            << fmt(r.bruteAll, "%.4g") << ',' << r.embreeDisagree << '\n';
    }
    writeFile(out / "scenes.csv", csv.str());

    csv.str("");
    csv << "scene,triangles,embree_mrays_1thread,embree_mrays_all_threads,oracle_disagree,renderer,"
           "bvh_mrays_1thread,bvh_mrays_all_threads,ratio_bvh_1thread,ratio_bvh_all_threads,renderer_disagree\n";
    std::printf("\n== Embree 3 (rtcIntersect1) against the framework's BVH with each variant: the same rays and threads, "
                "timed in alternation ==\n");
    for (const EmbreeRow& e : embreeRows) {
        std::printf("%s: %ld triangles, Embree %.2f Mrays/s on 1 thread, %.2f on %d (timed alone); the oracle "
                    "disagrees with Embree on %ld pixels\n",
                    e.scene.c_str(), e.triangles, e.mrays1, e.mraysAll, threads, e.oracleDisagree);
        std::printf("   %-52s %17s %17s %9s\n", "renderer (BVH)", "1 thread: Mrays/s", "all: Mrays/s", "disagree");
        for (const SceneRow& r : sceneRows) {
            if (r.scene != e.scene) continue;
            const double ratio1 = r.pairedBvh1 / r.pairedEmbree1, ratioAll = r.pairedBvhAll / r.pairedEmbreeAll;
            std::printf("   %-52s %6.2f = %5.2fx %6.2f = %5.2fx %9ld\n", r.renderer.c_str(), r.pairedBvh1, ratio1,
                        r.pairedBvhAll, ratioAll, r.embreeDisagree);
            csv << e.scene << ',' << e.triangles << ',' << fmt(r.pairedEmbree1, "%.4g") << ','
                << fmt(r.pairedEmbreeAll, "%.4g") << ',' << e.oracleDisagree << ',' << r.renderer << ','
                << fmt(r.pairedBvh1, "%.4g") << ',' << fmt(r.pairedBvhAll, "%.4g") << ',' << fmt(ratio1, "%.4g") << ','
                << fmt(ratioAll, "%.4g") << ',' << r.embreeDisagree << '\n';
        }
    }
    writeFile(out / "embree.csv", csv.str());

    // summary.csv: one row per variant and precision, the numbers the plots and the docs use.
    csv.str("");
    csv << "shape,variant,precision,wrong_fraction,p99_rel_error,max_rel_error,ns_per_test,special_failures,cracks";
    for (const SweepSpec& s : specs) csv << ',' << s.id;
    csv << '\n';
    for (const AccuracyRow& a : acc) {
        long failures = 0, crackCount = 0;
        for (const SpecialRow& s : special)
            if (s.variant == a.variant && s.precision == a.precision) failures = long(s.failed.size());
        for (const CrackRow& c : crackRows)
            if (c.variant == a.variant && c.precision == a.precision) crackCount += c.result.cracks;
        csv << a.shape << ',' << a.variant << ',' << a.precision << ',' << fmt(double(a.wrong) / double(a.rays), "%.6g")
            << ',' << fmt(a.p99Rel, "%.6g") << ',' << fmt(a.maxRel, "%.6g") << ',' << fmt(a.nsPerTest, "%.4g") << ','
            << failures << ',' << (a.shape == "triangle" ? std::to_string(crackCount) : "");
        for (const SweepSpec& s : specs) {
            csv << ',';
            for (const StabilityRow& r : stab)
                if (r.sweep == s.id && r.variant == a.variant && r.precision == a.precision)
                    csv << fmt(r.outcome.holdsUpTo, "%.6g");
        }
        csv << '\n';
    }
    writeFile(out / "summary.csv", csv.str());
}

// The plots of whatever CSV files the run wrote (python3-matplotlib).
void drawPlots(const Options& opt)
{
    const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string cmd = python + " '" + std::string(RT_LAB_SOURCE_DIR) + "/plot.py' '" + opt.out + "'";
    if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "rt-bench: the plots were not drawn (needs python3-matplotlib: ./rt setup installs it)\n");
}

}  // namespace

int main(int argc, char** argv)
{
    Options opt;
    CLI::App app{"rt-bench: speed versus accuracy of the intersection variants"};
    app.add_flag("--quick", opt.quick, "small sizes, for CI (under a minute)");
    app.add_option("--out", opt.out, "output folder for the CSV files and plots (default: bench/ beside this program)");
    app.add_option("--scenes", opt.scenes, "folder of scene files")->check(CLI::ExistingDirectory);
    app.add_option("--meshes", opt.meshes, "folder for the generated meshes (default: meshes/ beside this program)");
    app.add_flag("--speed-only", opt.speedOnly, "only the BVH against Embree by mesh size (section 5)");
    app.add_option("--mesh-sizes", opt.meshSizes, "triangles of the generated meshes (default: 1000 10000 100000 1000000)")
        ->check(CLI::Range(18L, long(kMaxMeshTriangles)));
    app.add_option("--threads", opt.threads, "threads for 'all threads' (default: every hardware thread)")
        ->check(CLI::Range(0, 1024));
    CLI11_PARSE(app, argc, argv);

    if (opt.out.empty()) opt.out = (fs::absolute(fs::path(argv[0])).parent_path() / "bench").string();
    if (opt.meshes.empty()) opt.meshes = (fs::absolute(fs::path(argv[0])).parent_path() / "meshes").string();
    if (opt.scenes.empty()) opt.scenes = RT_LAB_SCENES_DIR;
    if (opt.quick) {
        opt.randomRays = 20000;
        opt.sweepRays = 200;
        opt.edgeRays = 2000;
        opt.timingSeconds = 0.012;
        opt.sceneSide = 96;
        opt.bruteForceBudget = 2'000'000;
    }
    try {
        fs::create_directories(opt.out);
        const auto t0 = Clock::now();
        std::vector<Scene> sceneList = loadScenes(opt);
        if (opt.speedOnly) {
            const std::string load = loadAverage();
            reportSizes(opt, meshSizes(opt, sceneList), load);
            drawPlots(opt);
            std::printf("\nrt-bench: wrote %s in %.1f s\n", fs::path(opt.out).lexically_normal().c_str(), secondsSince(t0));
            return 0;
        }
        const std::vector<SweepSpec> specs = sweepSpecs();
        const std::vector<AccuracyRow> acc = randomRays(opt);
        const std::vector<StabilityRow> stab = stabilityMap(opt, specs);
        const std::vector<SpecialRow> special = specialInputs();
        const std::vector<CrackRow> crackRows = cracks(opt);
        const std::vector<CrackSizeRow> crackSizeRows = crackSizes(opt.edgeRays);
        std::vector<SceneRow> sceneRows;
        std::vector<EmbreeRow> embreeRows;
        scenes(opt, sceneList, sceneRows, embreeRows);
        report(opt, acc, specs, stab, special, crackRows, sceneRows, embreeRows);
        writeFile(fs::path(opt.out) / "crack_sizes.csv", reportCrackSizes(crackSizeRows, opt.edgeRays));
        const std::string load = loadAverage();
        reportSizes(opt, meshSizes(opt, sceneList), load);

        // The plots: matplotlib from Debian's python3-matplotlib, when it is there.
        const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
        const std::string cmd = python + " '" + std::string(RT_LAB_SOURCE_DIR) + "/plot.py' '" + opt.out + "'";
        if (std::system(cmd.c_str()) != 0)
            std::fprintf(stderr, "rt-bench: the plots were not drawn (needs python3-matplotlib: ./rt setup installs it)\n");
        std::printf("\nrt-bench: wrote %s (CSV and PNG) in %.1f s\n", fs::path(opt.out).lexically_normal().c_str(), secondsSince(t0));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rt-bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
