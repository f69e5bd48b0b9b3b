#pragma once
// The intersection variants the lab measures, each behind the student contract
// (std::optional<T>(ray, shape): the smallest t >= 0, or no hit) and each a template on the
// scalar type, so that every one exists in float, in double and in a long-double oracle.
//
// The framework's types are fixed to rt::real; the lab's are GLM vectors of any scalar type (the
// oracle's, rt/oracle.hpp) and fromRt converts.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <type_traits>

#include "rt/geometry.hpp"
#include "rt/oracle.hpp"
#include "rt/ray.hpp"

namespace rt::lab {

// The vectors, rays and shapes on any scalar type, the stable quadratic and the watertight test:
// the oracle's (rt/oracle.hpp), which the lab measures as variants too.
using oracle::nearestAhead;
using oracle::RayT;
using oracle::sphereStable;
using oracle::SphereT;
using oracle::to;
using oracle::triangleWatertight;
using oracle::TriangleT;
using oracle::Vec3;
using glm::cross;
using glm::dot;
using glm::length;

template <class T> Vec3<T> fromRt(const rt::vec3& a) { return Vec3<T>(a); }
template <class T> RayT<T> fromRt(const rt::Ray& r) { return {fromRt<T>(r.origin), fromRt<T>(r.direction)}; }
template <class T> SphereT<T> fromRt(const rt::Sphere& s) { return {fromRt<T>(s.center), T(s.radius)}; }
template <class T> TriangleT<T> fromRt(const rt::Triangle& t)
{
    return {{fromRt<T>(t.p[0]), fromRt<T>(t.p[1]), fromRt<T>(t.p[2])}};
}

// ---------------------------------------------------------------------------------------------
// Spheres

// Slides "Spheres" to "Note...", as solution/intersect.cpp: A t^2 + B t + C = 0 with the
// textbook formula. B^2 - 4AC cancels catastrophically when the sphere is small and far
// (B^2 and 4AC agree in their leading digits), and -B + sqrt(D) cancels for the smaller root.
template <class T>
std::optional<T> sphereSlides(const RayT<T>& ray, const SphereT<T>& sphere)
{
    const Vec3<T> q = ray.origin - sphere.center;
    const Vec3<T> v = ray.direction;
    const T A = dot(v, v);
    const T B = T(2) * dot(q, v);
    const T C = dot(q, q) - sphere.radius * sphere.radius;
    const T discriminant = B * B - T(4) * A * C;
    if (discriminant < T(0)) return std::nullopt;
    const T root = std::sqrt(discriminant);
    return nearestAhead((-B - root) / (T(2) * A), (-B + root) / (T(2) * A));
}

// The numerically stable form (as in Ray Tracing Gems, ch. 7): oracle::sphereStable, the oracle's
// own routine in long double.

// ---------------------------------------------------------------------------------------------
// Triangles

// Slides "Plane" to "Code", as solution/intersect.cpp: the plane's t, then the three small
// triangles' areas must sum to at most 1.001 times the whole one.
template <class T>
std::optional<T> triangleAreaSum(const RayT<T>& ray, const TriangleT<T>& tri)
{
    const Vec3<T> s = ray.origin, v = ray.direction;
    const Vec3<T> p0 = tri.p[0], p1 = tri.p[1], p2 = tri.p[2];
    const Vec3<T> N = cross(p1 - p0, p2 - p0);
    const T D = -dot(N, p0);
    const T denominator = dot(N, v);
    if (denominator == T(0)) return std::nullopt;
    const T t = -(D + dot(N, s)) / denominator;
    if (!(t >= T(0))) return std::nullopt;
    const Vec3<T> ip = s + t * v;
    const T areaSum = length(cross(p1 - p0, ip - p0)) + length(cross(p2 - p1, ip - p1)) + length(cross(p0 - p2, ip - p2));
    if (areaSum / length(N) <= T(1.001)) return t;
    return std::nullopt;
}

// The slides' plane, then signed barycentrics: the point is inside when the three edge
// functions N . (e_i x (ip - p_i)) all have the sign of N . N, with the exact threshold 0.
// No tolerance: points on an edge are in, and each edge's two triangles decide it separately.
template <class T>
std::optional<T> triangleEdge(const RayT<T>& ray, const TriangleT<T>& tri)
{
    const Vec3<T> s = ray.origin, v = ray.direction;
    const Vec3<T> p0 = tri.p[0], p1 = tri.p[1], p2 = tri.p[2];
    const Vec3<T> N = cross(p1 - p0, p2 - p0);
    const T denominator = dot(N, v);
    if (denominator == T(0)) return std::nullopt;
    const T t = dot(N, p0 - s) / denominator;
    if (!(t >= T(0))) return std::nullopt;
    const Vec3<T> ip = s + t * v;
    const T w0 = dot(N, cross(p1 - p0, ip - p0));
    const T w1 = dot(N, cross(p2 - p1, ip - p1));
    const T w2 = dot(N, cross(p0 - p2, ip - p2));
    if (w0 >= T(0) && w1 >= T(0) && w2 >= T(0)) return t;
    return std::nullopt;
}

// Möller and Trumbore (1997): solve s + t v = p0 + u e1 + w e2 by Cramer's rule with two cross
// products and no plane equation. Two-sided; det = 0 (parallel ray, degenerate triangle) misses.
template <class T>
std::optional<T> triangleMoller(const RayT<T>& ray, const TriangleT<T>& tri)
{
    const Vec3<T> e1 = tri.p[1] - tri.p[0];
    const Vec3<T> e2 = tri.p[2] - tri.p[0];
    const Vec3<T> pvec = cross(ray.direction, e2);
    const T det = dot(e1, pvec);
    if (det == T(0)) return std::nullopt;
    const T invDet = T(1) / det;
    const Vec3<T> tvec = ray.origin - tri.p[0];
    const T u = dot(tvec, pvec) * invDet;
    if (!(u >= T(0) && u <= T(1))) return std::nullopt;
    const Vec3<T> qvec = cross(tvec, e1);
    const T w = dot(ray.direction, qvec) * invDet;
    if (!(w >= T(0) && u + w <= T(1))) return std::nullopt;
    const T t = dot(e2, qvec) * invDet;
    if (!(t >= T(0))) return std::nullopt;
    return t;
}

// Woop, Benthin and Wald's watertight test (JCGT 2013): oracle::triangleWatertight, the oracle's
// own routine in long double.

// ---------------------------------------------------------------------------------------------
// The catalogue, for loops that run every variant.

enum class SphereVariant { Slides, Stable };
enum class TriangleVariant { AreaSum, Edge, Moller, Watertight };

inline constexpr std::array<SphereVariant, 2> kSphereVariants{SphereVariant::Slides, SphereVariant::Stable};
inline constexpr std::array<TriangleVariant, 4> kTriangleVariants{
    TriangleVariant::AreaSum, TriangleVariant::Edge, TriangleVariant::Moller, TriangleVariant::Watertight};

inline const char* name(SphereVariant v) { return v == SphereVariant::Slides ? "slides-quadratic" : "stable-quadratic"; }
inline const char* name(TriangleVariant v)
{
    switch (v) {
    case TriangleVariant::AreaSum: return "slides-area-sum";
    case TriangleVariant::Edge: return "edge-functions";
    case TriangleVariant::Moller: return "moller-trumbore";
    case TriangleVariant::Watertight: return "watertight";
    }
    return "?";
}

template <class T> constexpr const char* precisionName()
{
    if constexpr (std::is_same_v<T, float>) return "float";
    else if constexpr (std::is_same_v<T, double>) return "double";
    else return "long double";
}

template <class T>
std::optional<T> intersect(SphereVariant v, const RayT<T>& ray, const SphereT<T>& s)
{
    return v == SphereVariant::Slides ? sphereSlides(ray, s) : sphereStable(ray, s);
}

template <class T>
std::optional<T> intersect(TriangleVariant v, const RayT<T>& ray, const TriangleT<T>& tri)
{
    switch (v) {
    case TriangleVariant::AreaSum: return triangleAreaSum(ray, tri);
    case TriangleVariant::Edge: return triangleEdge(ray, tri);
    case TriangleVariant::Moller: return triangleMoller(ray, tri);
    case TriangleVariant::Watertight: return triangleWatertight(ray, tri);
    }
    return std::nullopt;
}

// The oracles (rt/oracle.hpp): the stable quadratic and the watertight test, both in long double,
// on the same inputs as the variant under test.
template <class T>
std::optional<long double> sphereOracle(const RayT<T>& ray, const SphereT<T>& s)
{
    return oracle::sphere(ray, s);
}
template <class T>
std::optional<long double> triangleOracle(const RayT<T>& ray, const TriangleT<T>& tri)
{
    return oracle::triangle(ray, tri);
}

}  // namespace rt::lab
