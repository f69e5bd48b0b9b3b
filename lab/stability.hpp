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

#include "variants.hpp"

namespace rt::lab {

using LD = long double;

// The stated tolerance: every hit/miss decision right, and |t - t*| <= kRelTolerance * t*.
// 1e-4 of the distance is a tenth of a pixel at 512 pixels for any field of view the kit uses.
inline constexpr double kRelTolerance = 1e-4;

struct SphereCase { RayT<LD> ray; SphereT<LD> sphere; };
struct TriangleCase { RayT<LD> ray; TriangleT<LD> triangle; };

// Rays that share an edge: the ray is aimed at a point of the edge shared by a and b.
// The ray is aimed after the vertices and the eye are rounded to the variant's type (see
// evaluateEdges), so that it passes through the rounded edge up to the rounding of its direction.
struct EdgeCase { Vec3<LD> eye; LD along; TriangleT<LD> a, b; };

struct StepResult {
    long rays = 0;
    long wrong = 0;          // hit/miss decisions that differ from the oracle
    double maxRelError = 0;  // over rays where both hit
    bool pass() const { return wrong == 0 && maxRelError <= kRelTolerance; }
};

class Rng {
public:
    explicit Rng(std::uint64_t seed) : engine_(seed) {}
    LD uniform(LD lo, LD hi) { return lo + (hi - lo) * LD(std::uniform_real_distribution<double>(0, 1)(engine_)); }
    Vec3<LD> unitVector()
    {
        for (;;) {
            const Vec3<LD> v{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
            const LD l2 = dot(v, v);
            if (l2 > LD(0.01) && l2 <= 1) return (LD(1) / std::sqrt(l2)) * v;
        }
    }
    // A unit vector perpendicular to n.
    Vec3<LD> perpendicular(Vec3<LD> n)
    {
        for (;;) {
            const Vec3<LD> c = cross(n, unitVector());
            const LD l = length(c);
            if (l > LD(0.1)) return (LD(1) / l) * c;
        }
    }
    std::mt19937_64& engine() { return engine_; }

private:
    std::mt19937_64 engine_;
};

inline Vec3<LD> normalized(Vec3<LD> v) { return (LD(1) / length(v)) * v; }

// A ray from `from` through `target` (direction of unit length).
inline RayT<LD> rayThrough(Vec3<LD> from, Vec3<LD> target) { return {from, normalized(target - from)}; }

// A point of the sphere's disc seen from `from`: inside at impact parameter b in [0, 0.9] r for a
// hit, outside at b in [1.1, 2] r for a miss.
inline Vec3<LD> aimAtSphere(Rng& rng, Vec3<LD> from, const SphereT<LD>& s, bool hit)
{
    const Vec3<LD> axis = normalized(s.center - from);
    const LD b = hit ? rng.uniform(0, LD(0.9)) : rng.uniform(LD(1.1), 2);
    return s.center + (b * s.radius) * rng.perpendicular(axis);
}

// A point in the triangle's plane with barycentrics (l0, l1, l2): inside with every one >= 0.05,
// or outside with one of them in [-0.5, -0.05] (5% of that edge's altitude beyond it at least).
inline Vec3<LD> aimAtTriangle(Rng& rng, const TriangleT<LD>& t, bool hit)
{
    LD l[3];
    if (hit) {
        l[0] = rng.uniform(LD(0.05), LD(0.9));
        l[1] = rng.uniform(LD(0.05), LD(0.95) - l[0]);
    } else {
        const int k = int(rng.uniform(0, 3)) % 3;
        l[k] = rng.uniform(LD(-0.5), LD(-0.05));
        l[(k + 1) % 3] = rng.uniform(LD(0.05), LD(1));
        l[(k + 2) % 3] = 1 - l[k] - l[(k + 1) % 3];
        return l[0] * t.p[0] + l[1] * t.p[1] + l[2] * t.p[2];
    }
    l[2] = 1 - l[0] - l[1];
    return l[0] * t.p[0] + l[1] * t.p[1] + l[2] * t.p[2];
}

// A triangle of about unit size around `center`, no edge shorter than 0.3 and no angle tiny,
// whose normal is within about 40 degrees of `facing` (so that the rays from that side are not
// grazing: the grazing sweep is a sweep of its own).
inline TriangleT<LD> wellShapedTriangle(Rng& rng, Vec3<LD> center, Vec3<LD> facing)
{
    const Vec3<LD> f = normalized(facing);
    const Vec3<LD> w = normalized(f + rng.uniform(0, LD(0.8)) * rng.perpendicular(f));
    const Vec3<LD> u = rng.perpendicular(w);
    const Vec3<LD> vv = cross(w, u);
    TriangleT<LD> t;
    for (int i = 0; i < 3; ++i) {
        const LD angle = LD(2.0943951023931954923) * i + rng.uniform(LD(-0.3), LD(0.3));
        const LD radius = rng.uniform(LD(0.4), LD(0.6));
        t.p[i] = center + (radius * std::cos(angle)) * u + (radius * std::sin(angle)) * vv;
    }
    return t;
}

// ---------------------------------------------------------------------------------------------
// Sweeps

enum class SweepShape { Sphere, Triangle };

struct SweepSpec {
    const char* id;        // for the CSV
    const char* title;     // for people
    const char* unit;
    SweepShape shape;
    std::vector<double> magnitudes;
};

inline std::vector<double> decades(double lo, double hi, int perDecade)
{
    std::vector<double> out;
    const int n = int(std::lround(std::log10(hi / lo) * perDecade));
    for (int i = 0; i <= n; ++i) out.push_back(lo * std::pow(10.0, double(i) / perDecade));
    return out;
}

inline std::vector<SweepSpec> sweepSpecs()
{
    return {
        {"sphere-distance", "sphere: distance / radius", "d/r", SweepShape::Sphere, decades(10, 1e6, 4)},
        {"sphere-offset", "sphere: offset from the origin", "offset", SweepShape::Sphere, decades(1, 1e7, 4)},
        {"sphere-inside", "sphere: origin inside, 1/depth", "r/depth", SweepShape::Sphere, decades(10, 1e7, 2)},
        {"sphere-dir-scale", "sphere: direction length 1/k..k", "k", SweepShape::Sphere, decades(1, 1e12, 1)},
        {"triangle-distance", "triangle: distance / size", "d/size", SweepShape::Triangle, decades(10, 1e6, 4)},
        {"triangle-offset", "triangle: offset from the origin", "offset", SweepShape::Triangle, decades(1, 1e7, 4)},
        {"triangle-sliver", "triangle: edge / altitude", "edge/alt", SweepShape::Triangle, decades(1, 1e6, 2)},
        {"triangle-grazing", "triangle: 1 / cos(angle)", "1/cos", SweepShape::Triangle,
         {1, 2, 5, 10, 57.3, 573, 5730, 57300}},
        {"triangle-dir-scale", "triangle: direction length 1/k..k", "k", SweepShape::Triangle, decades(1, 1e12, 1)},
    };
}

// The cases of one step of a sweep at magnitude m: make(rng, M, i, hit) builds the i-th, aimed to
// hit for even i and to miss for odd i.
template <class Case, class Make>
std::vector<Case> makeCases(double m, int count, std::uint64_t seed, Make make)
{
    Rng rng(seed);
    std::vector<Case> out;
    const LD M = LD(m);
    for (int i = 0; i < count; ++i) out.push_back(make(rng, M, i, i % 2 == 0));
    return out;
}

// Half the rays hit, half miss.
inline std::vector<SphereCase> sphereCases(const std::string& id, double m, int count, std::uint64_t seed)
{
    return makeCases<SphereCase>(m, count, seed, [&](Rng& rng, LD M, int i, bool hit) {
        SphereCase c;
        if (id == "sphere-distance") {
            // A unit sphere m away from a ray starting at the origin.
            c.sphere = {M * rng.unitVector(), 1};
            c.ray = rayThrough({0, 0, 0}, aimAtSphere(rng, {0, 0, 0}, c.sphere, hit));
        } else if (id == "sphere-offset") {
            // The usual picture, a unit sphere 4 away from the eye, moved m from the origin.
            c.sphere = {M * rng.unitVector(), 1};
            const Vec3<LD> eye = c.sphere.center + LD(4) * rng.unitVector();
            c.ray = rayThrough(eye, aimAtSphere(rng, eye, c.sphere, hit));
        } else if (id == "sphere-inside") {
            // The origin inside, 1/m of the radius below the surface (a secondary ray leaving a
            // surface it was offset into): every ray hits, and the answer is the far root.
            c.sphere = {rng.unitVector(), 1};
            c.ray = {c.sphere.center + (1 - 1 / M) * rng.unitVector(), rng.unitVector()};
        } else if (id == "sphere-dir-scale") {
            // An unnormalised direction: t scales by 1/k, the hit point must not move.
            c.sphere = {rng.unitVector(), 1};
            const Vec3<LD> eye = c.sphere.center + LD(4) * rng.unitVector();
            c.ray = rayThrough(eye, aimAtSphere(rng, eye, c.sphere, hit));
            const LD k = (i / 2) % 2 == 0 ? M : 1 / M;
            c.ray.direction = k * c.ray.direction;
        }
        return c;
    });
}

inline std::vector<TriangleCase> triangleCases(const std::string& id, double m, int count, std::uint64_t seed)
{
    return makeCases<TriangleCase>(m, count, seed, [&](Rng& rng, LD M, int i, bool hit) {
        TriangleCase c;
        if (id == "triangle-distance") {
            // A unit triangle m away from a ray starting at the origin.
            const Vec3<LD> centre = M * rng.unitVector();
            c.triangle = wellShapedTriangle(rng, centre, -centre);
            c.ray = rayThrough({0, 0, 0}, aimAtTriangle(rng, c.triangle, hit));
        } else if (id == "triangle-offset") {
            // The usual picture, a unit triangle 2 away from the eye, moved m from the origin.
            const Vec3<LD> centre = M * rng.unitVector();
            const Vec3<LD> toEye = rng.unitVector();
            c.triangle = wellShapedTriangle(rng, centre, toEye);
            c.ray = rayThrough(centre + LD(2) * toEye, aimAtTriangle(rng, c.triangle, hit));
        } else if (id == "triangle-sliver") {
            // Edge 1, altitude 1/m, with the apex anywhere along the edge; seen from 2 away,
            // within about 40 degrees of the normal.
            const Vec3<LD> centre = rng.unitVector();
            const Vec3<LD> u = rng.unitVector();
            const Vec3<LD> w = rng.perpendicular(u);
            c.triangle.p[0] = centre - LD(0.5) * u;
            c.triangle.p[1] = centre + LD(0.5) * u;
            c.triangle.p[2] = centre + rng.uniform(LD(-0.5), LD(0.5)) * u + (1 / M) * w;
            const Vec3<LD> n = cross(u, w);
            const Vec3<LD> eye = centre + LD(2) * normalized(n + rng.uniform(0, LD(0.8)) * rng.perpendicular(n));
            c.ray = rayThrough(eye, aimAtTriangle(rng, c.triangle, hit));
        } else if (id == "triangle-grazing") {
            // The ray meets the plane at angle acos(1/m) from the normal, 2 away from its target.
            c.triangle = wellShapedTriangle(rng, rng.unitVector(), rng.unitVector());
            const Vec3<LD> N = normalized(cross(c.triangle.p[1] - c.triangle.p[0], c.triangle.p[2] - c.triangle.p[0]));
            const Vec3<LD> target = aimAtTriangle(rng, c.triangle, hit);
            const LD cosA = 1 / M, sinA = std::sqrt(std::max(LD(0), 1 - cosA * cosA));
            const Vec3<LD> along = rng.perpendicular(N);
            const Vec3<LD> dir = (-cosA) * N + sinA * along;
            c.ray = {target - LD(2) * dir, dir};
        } else if (id == "triangle-dir-scale") {
            const Vec3<LD> centre = rng.unitVector();
            const Vec3<LD> toEye = rng.unitVector();
            c.triangle = wellShapedTriangle(rng, centre, toEye);
            c.ray = rayThrough(centre + LD(2) * toEye, aimAtTriangle(rng, c.triangle, hit));
            const LD k = (i / 2) % 2 == 0 ? M : 1 / M;
            c.ray.direction = k * c.ray.direction;
        }
        return c;
    });
}

inline void score(StepResult& r, const std::optional<long double>& got, const std::optional<long double>& truth)
{
    ++r.rays;
    if (got.has_value() != truth.has_value()) { ++r.wrong; return; }
    if (!got) return;
    const long double scale = std::max(std::abs(*truth), std::numeric_limits<long double>::min());
    const double rel = double(std::abs(*got - *truth) / scale);
    if (!(rel <= r.maxRelError)) r.maxRelError = std::isnan(rel) ? std::numeric_limits<double>::infinity() : rel;
}

// The case's shape, and the stable answer it is scored against.
inline const SphereT<LD>& shapeOf(const SphereCase& c) { return c.sphere; }
inline const TriangleT<LD>& shapeOf(const TriangleCase& c) { return c.triangle; }
inline std::optional<long double> truthOf(const SphereCase& c) { return sphereStable(c.ray, c.sphere); }
inline std::optional<long double> truthOf(const TriangleCase& c) { return triangleWatertight(c.ray, c.triangle); }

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
