// 1. Random rays: wrong hit/miss decisions and the error in t against the long-double oracle,
//    and nanoseconds per test, for every variant in float and double.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <type_traits>

#include "experiment.hpp"
#include "rt/progress.hpp"
#include "table.hpp"

namespace rt::lab {

namespace {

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

// The random rays and shapes: randomSpheres and randomTriangles, rt/stability_cases.hpp.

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

}  // namespace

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

void reportRandomRays(const Options& opt, const std::vector<AccuracyRow>& rows)
{
    std::printf("\n== Random rays: against the long-double oracle (%d rays per shape, float inputs) ==\n", opt.randomRays);
    Table table({{"shape", "shape", "%-9s"},
                 {"variant", "variant", "%-17s"},
                 {"precision", "prec", "%-7s"},
                 {"rays", "", ""},
                 {"wrong", "wrong", "%10s"},
                 {"wrong_fraction", "", ""},
                 {"median_rel_error", "median rel", "%11s"},
                 {"p99_rel_error", "p99 rel", "%11s"},
                 {"max_rel_error", "max rel", "%11s"},
                 {"ns_per_test", "ns/test", "%9s"}});
    for (const AccuracyRow& r : rows)
        table.add({text(r.shape, "%-9s"), text(r.variant, "%-17s"), text(r.precision, "%-7s"), written(std::to_string(r.rays)),
                   count(r.wrong, "%10ld"), written(format("%.6g", double(r.wrong) / double(r.rays))),
                   number(r.medianRel, "%11.2e", "%.6g"), number(r.p99Rel, "%11.2e", "%.6g"),
                   number(r.maxRel, "%11.2e", "%.6g"), number(r.nsPerTest, "%9.2f", "%.4g")});
    table.print();
    writeFile(std::filesystem::path(opt.out) / "accuracy.csv", table.csv());
}

}  // namespace rt::lab
