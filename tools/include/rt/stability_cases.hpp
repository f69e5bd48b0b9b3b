#pragma once
// The cases of the lab's stability map (lab/stability.hpp, ./rt bench) and of its random rays
// (lab/experiments/random_rays.cpp). The stability map: sweeps of one magnitude
// (distance over radius, offset from the origin, sliver thinness, grazing angle, direction scale),
// each step a set of rays whose right answer does not depend on rounding: they aim well inside the
// shape (hits) or well outside it (misses). The cases are made exactly, in long double; the truth
// is the long-double oracle (rt/oracle.hpp) on the exact cases, and a routine gets them rounded to
// its own scalar type, the way a float or double build would store them.
//
// Shared by the lab, which measures its variants on them, and the grader, which puts a
// submission's routines on the same map (grader/src/accuracy_map.cpp). The instructor's side
// only, like the oracle.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "rt/oracle.hpp"

namespace rt::sweeps {

using LD = long double;
using oracle::RayT;
using oracle::sphereStable;
using oracle::SphereT;
using oracle::triangleWatertight;
using oracle::TriangleT;
using oracle::Vec3;
using glm::cross;
using glm::dot;
using glm::length;


// The stated tolerance: every hit/miss decision right, and |t - t*| <= kRelTolerance * t*.
// 1e-4 of the distance is a tenth of a pixel at 512 pixels for any field of view the kit uses.
inline constexpr double kRelTolerance = 1e-4;

struct SphereCase { RayT<LD> ray; SphereT<LD> sphere; };
struct TriangleCase { RayT<LD> ray; TriangleT<LD> triangle; };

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

// ---------------------------------------------------------------------------------------------
// The random rays of the lab's error-against-time measure (lab/experiments/random_rays.cpp): the
// first n of the same streams, whatever n.

// Random spheres and rays at moderate scale, some rays near the silhouette. Rounded to float
// once, so that every precision gets exactly the same inputs.
inline void randomSpheres(int n, std::vector<RayT<float>>& rays, std::vector<SphereT<float>>& spheres)
{
    Rng rng(1);
    for (int i = 0; i < n; ++i) {
        const SphereT<LD> s{{rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)}, rng.uniform(LD(0.2), 1)};
        const Vec3<LD> eye = s.center + rng.uniform(3, 10) * rng.unitVector();
        const Vec3<LD> axis = normalized(s.center - eye);
        const Vec3<LD> target = s.center + (rng.uniform(0, LD(1.5)) * s.radius) * rng.perpendicular(axis);
        rays.push_back(oracle::to<float>(rayThrough(eye, target)));
        spheres.push_back(oracle::to<float>(s));
    }
}

inline void randomTriangles(int n, std::vector<RayT<float>>& rays, std::vector<TriangleT<float>>& triangles)
{
    Rng rng(2);
    for (int i = 0; i < n; ++i) {
        TriangleT<LD> t;
        for (auto& p : t.p) p = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        const Vec3<LD> centroid = LD(1) / 3 * (t.p[0] + t.p[1] + t.p[2]);
        const Vec3<LD> eye = centroid + rng.uniform(2, 5) * rng.unitVector();
        const LD l0 = rng.uniform(LD(-0.25), LD(1.25)), l1 = rng.uniform(LD(-0.25), LD(1.25));
        const Vec3<LD> target = l0 * t.p[0] + l1 * t.p[1] + (1 - l0 - l1) * t.p[2];
        rays.push_back(oracle::to<float>(rayThrough(eye, target)));
        triangles.push_back(oracle::to<float>(t));
    }
}

}  // namespace rt::sweeps
