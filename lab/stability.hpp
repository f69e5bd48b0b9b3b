#pragma once
// The stability map: sweeps of one magnitude (distance over radius, offset from the origin,
// sliver thinness, grazing angle, direction scale) and special inputs (parallel rays, degenerate
// triangles, NaN and infinity). Each sweep step is a set of rays whose right answer does not
// depend on rounding: they aim well inside the shape (hits) or well outside it (misses), so a
// variant that gets one wrong is wrong because of its own arithmetic or its input precision.
//
// The cases are made exactly, in long double; each variant gets them rounded to its own scalar
// type, the way a float or double build would store them. The truth is the long-double oracle on
// the exact cases.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "rt/stability_cases.hpp"
#include "variants.hpp"

namespace rt::lab {

using LD = long double;

// The cases, the tolerance and the scoring: rt/stability_cases.hpp, shared with the grader.
using namespace rt::sweeps;

// Rays that share an edge: the ray is aimed at a point of the edge shared by a and b.
// The ray is aimed after the vertices and the eye are rounded to the variant's type (see
// evaluateEdges), so that it passes through the rounded edge up to the rounding of its direction.
struct EdgeCase { Vec3<LD> eye; LD along; TriangleT<LD> a, b; };

// A variant in T on every case: hits and misses against the truth, and the largest relative error.
template <class T, class Variant, class Case>
StepResult evaluate(Variant v, const std::vector<Case>& cases)
{
    StepResult r;
    for (const Case& c : cases) {
        const std::optional<T> got = intersect(v, to<T>(c.ray), to<T>(shapeOf(c)));
        score(r, got ? std::optional<long double>(*got) : std::nullopt, truthOf(c));
    }
    return r;
}

// The largest magnitude up to which every step of the sweep passes; 0 when the first fails.
struct SweepOutcome {
    double holdsUpTo = 0;
    bool wholeSweep = false;  // passed at every magnitude tried
    std::vector<StepResult> steps;
};

template <class T, class Variant>
SweepOutcome runSweep(const SweepSpec& spec, Variant v, int count, std::uint64_t seed)
{
    SweepOutcome out;
    bool holding = true;
    for (double m : spec.magnitudes) {
        StepResult r;
        if constexpr (std::is_same_v<Variant, SphereVariant>) r = evaluate<T>(v, sphereCases(spec.id, m, count, seed));
        else r = evaluate<T>(v, triangleCases(spec.id, m, count, seed));
        out.steps.push_back(r);
        if (holding && r.pass()) out.holdsUpTo = m;
        else holding = false;
    }
    out.wholeSweep = holding;
    return out;
}

// ---------------------------------------------------------------------------------------------
// Cracks: a jittered grid of triangle pairs moved `offset` from the origin, and rays from 2 sizes
// away aimed exactly (in long double) at points of the edges the pairs share. The rays are rounded
// to T with the triangles; the oracle on those same rounded values always hits one of the two,
// so a variant that hits neither has a crack of its own making. `size` scales each quad and its
// eye distance together: the shared edge is about `size` long (1 for the bench's crack table), so
// that the geometry differs between sizes only in how finely T resolves it.

inline std::vector<EdgeCase> edgeCases(double offset, int count, std::uint64_t seed, double size = 1)
{
    Rng rng(seed);
    std::vector<EdgeCase> out;
    const LD O = LD(offset), S = LD(size);
    for (int i = 0; i < count; ++i) {
        const Vec3<LD> centre = O * rng.unitVector();
        const Vec3<LD> u = rng.unitVector();
        const Vec3<LD> w = rng.perpendicular(u);
        // A quad (a, b, c, d) cut along its diagonal a-c, slightly bent so that the two halves
        // are not coplanar, as in a mesh.
        const Vec3<LD> n = cross(u, w);
        const Vec3<LD> a = centre + (S * rng.uniform(LD(-0.1), LD(0.1))) * u - (S * LD(0.5)) * w;
        const Vec3<LD> c = centre + (S * rng.uniform(LD(-0.1), LD(0.1))) * u + (S * LD(0.5)) * w;
        const Vec3<LD> b = centre + (S * LD(0.5)) * u + (S * rng.uniform(LD(-0.2), LD(0.2))) * n;
        const Vec3<LD> d = centre - (S * LD(0.5)) * u + (S * rng.uniform(LD(-0.2), LD(0.2))) * n;
        EdgeCase e;
        e.a = {{a, b, c}};
        e.b = {{a, c, d}};
        e.along = rng.uniform(LD(0.05), LD(0.95));
        const Vec3<LD> target = a + e.along * (c - a);
        e.eye = target + (2 * S) * normalized(n + rng.uniform(LD(-0.5), LD(0.5)) * u + rng.uniform(LD(-0.5), LD(0.5)) * w);
        out.push_back(e);
    }
    return out;
}

struct EdgeResult {
    long rays = 0;
    long cracks = 0;       // hit neither triangle, though the oracle hits one
    long doubleHits = 0;   // hit both (harmless for a closest-hit query, but counted)
    long oracleMisses = 0; // the oracle itself hit neither (should stay 0)
};

template <class T>
EdgeResult evaluateEdges(TriangleVariant v, const std::vector<EdgeCase>& cases)
{
    EdgeResult r;
    for (const EdgeCase& c : cases) {
        const TriangleT<T> a = to<T>(c.a), b = to<T>(c.b);
        // The shared edge runs from p[0] to p[2] of a (p[0] to p[1] of b), the same rounded values.
        const Vec3<LD> edge0 = to<LD>(a.p[0]), edge1 = to<LD>(a.p[2]);
        const Vec3<LD> eye = to<LD>(to<T>(c.eye));
        const RayT<T> ray{to<T>(eye), to<T>(normalized(edge0 + c.along * (edge1 - edge0) - eye))};
        const bool hitA = intersect(v, ray, a).has_value();
        const bool hitB = intersect(v, ray, b).has_value();
        const bool oracle = triangleOracle(ray, a).has_value() || triangleOracle(ray, b).has_value();
        ++r.rays;
        if (!oracle) { ++r.oracleMisses; continue; }
        if (!hitA && !hitB) ++r.cracks;
        if (hitA && hitB) ++r.doubleHits;
    }
    return r;
}

// ---------------------------------------------------------------------------------------------
// Special inputs: each must give no hit.

struct SpecialCase {
    const char* name;
    SweepShape shape;
    SphereCase sphere;
    TriangleCase triangle;
};

inline std::vector<SpecialCase> specialCases()
{
    const LD nan = std::numeric_limits<LD>::quiet_NaN();
    const LD inf = std::numeric_limits<LD>::infinity();
    const SphereT<LD> s{{0, 0, -5}, 1};
    const RayT<LD> toS{{0, 0, 0}, {0, 0, -1}};
    const TriangleT<LD> t{{Vec3<LD>{-1, -1, -5}, Vec3<LD>{1, -1, -5}, Vec3<LD>{0, 1, -5}}};
    const RayT<LD> toT{{0, 0, 0}, {0, 0, -1}};
    std::vector<SpecialCase> out;
    auto sphere = [&](const char* name, RayT<LD> r, SphereT<LD> sp) { out.push_back({name, SweepShape::Sphere, {r, sp}, {}}); };
    auto tri = [&](const char* name, RayT<LD> r, TriangleT<LD> tr) { out.push_back({name, SweepShape::Triangle, {}, {r, tr}}); };

    sphere("NaN origin", {{nan, 0, 0}, toS.direction}, s);
    sphere("NaN direction", {toS.origin, {0, nan, -1}}, s);
    sphere("NaN centre", toS, {{0, 0, nan}, 1});
    sphere("NaN radius", toS, {s.center, nan});
    sphere("inf origin", {{0, 0, inf}, toS.direction}, s);
    sphere("inf direction", {toS.origin, {0, 0, -inf}}, s);
    sphere("zero direction", {toS.origin, {0, 0, 0}}, s);
    tri("NaN origin", {{nan, 0, 0}, toT.direction}, t);
    tri("NaN direction", {toT.origin, {nan, 0, -1}}, t);
    tri("NaN vertex", toT, {{Vec3<LD>{nan, -1, -5}, t.p[1], t.p[2]}});
    tri("inf origin", {{0, 0, inf}, toT.direction}, t);
    tri("inf direction", {toT.origin, {0, 0, -inf}}, t);
    tri("inf vertex", toT, {{Vec3<LD>{-inf, -1, -5}, t.p[1], t.p[2]}});
    tri("zero direction", {toT.origin, {0, 0, 0}}, t);
    // Parallel to the plane, 0.5 above it: the denominator N . v is exactly 0.
    tri("parallel ray", {{0, 0, LD(-4.5)}, {1, 0, 0}}, t);
    // In the plane itself: no single t; every variant must answer "no hit" rather than a NaN t.
    tri("ray in the plane", {{-3, 0, -5}, {1, 0, 0}}, t);
    tri("degenerate: collinear", toT, {{Vec3<LD>{-1, 0, -5}, Vec3<LD>{0, 0, -5}, Vec3<LD>{1, 0, -5}}});
    tri("degenerate: two equal", toT, {{Vec3<LD>{-1, -1, -5}, Vec3<LD>{-1, -1, -5}, Vec3<LD>{0, 1, -5}}});
    tri("degenerate: a point", toT, {{Vec3<LD>{0, 0, -5}, Vec3<LD>{0, 0, -5}, Vec3<LD>{0, 0, -5}}});
    return out;
}

// True when the variant gives no hit, as it must.
template <class T, class Variant>
bool passesSpecial(Variant v, const SpecialCase& c)
{
    if constexpr (std::is_same_v<Variant, SphereVariant>) return !intersect(v, to<T>(c.sphere.ray), to<T>(c.sphere.sphere));
    else return !intersect(v, to<T>(c.triangle.ray), to<T>(c.triangle.triangle));
}

}  // namespace rt::lab