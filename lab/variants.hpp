#pragma once
// The intersection variants the lab measures, each behind the student contract
// (std::optional<T>(ray, shape): the smallest t >= 0, or no hit) and each a template on the
// scalar type, so that every one exists in float, in double and in a long-double oracle.
//
// The framework's types are fixed to rt::real; the lab has its own small Vec3<T> and converts.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <type_traits>

#include "rt/geometry.hpp"
#include "rt/ray.hpp"

namespace rt::lab {

template <class T>
struct Vec3 {
    T x{}, y{}, z{};

    constexpr T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    friend constexpr Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
    friend constexpr Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
    friend constexpr Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
    friend constexpr Vec3 operator*(T s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
};

template <class T> constexpr T dot(Vec3<T> a, Vec3<T> b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T> constexpr Vec3<T> cross(Vec3<T> a, Vec3<T> b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T> T length(Vec3<T> a) { return std::sqrt(dot(a, a)); }

template <class T> struct RayT { Vec3<T> origin, direction; };
template <class T> struct SphereT { Vec3<T> center; T radius; };
template <class T> struct TriangleT { std::array<Vec3<T>, 3> p; };

// Rounds (or widens) between scalar types. The oracle's inputs are the same values the float and
// double variants get, so any difference comes from their arithmetic.
template <class T, class U> constexpr Vec3<T> to(Vec3<U> a) { return {T(a.x), T(a.y), T(a.z)}; }
template <class T, class U> constexpr RayT<T> to(const RayT<U>& r) { return {to<T>(r.origin), to<T>(r.direction)}; }
template <class T, class U> constexpr SphereT<T> to(const SphereT<U>& s) { return {to<T>(s.center), T(s.radius)}; }
template <class T, class U> constexpr TriangleT<T> to(const TriangleT<U>& t)
{
    return {{to<T>(t.p[0]), to<T>(t.p[1]), to<T>(t.p[2])}};
}
template <class T> Vec3<T> fromRt(const rt::vec3& a) { return {T(a.x), T(a.y), T(a.z)}; }
template <class T> RayT<T> fromRt(const rt::Ray& r) { return {fromRt<T>(r.origin), fromRt<T>(r.direction)}; }
template <class T> SphereT<T> fromRt(const rt::Sphere& s) { return {fromRt<T>(s.center), T(s.radius)}; }
template <class T> TriangleT<T> fromRt(const rt::Triangle& t)
{
    return {{fromRt<T>(t.p[0]), fromRt<T>(t.p[1]), fromRt<T>(t.p[2])}};
}

// The slides' table "Note...": the smallest of two roots that is >= 0. Written with >= so that a
// NaN root never counts as ahead of the ray.
template <class T>
std::optional<T> nearestAhead(T t1, T t2)
{
    const bool ahead1 = t1 >= T(0);
    const bool ahead2 = t2 >= T(0);
    if (ahead1 && ahead2) return std::min(t1, t2);
    if (ahead1) return t1;
    if (ahead2) return t2;
    return std::nullopt;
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

// The numerically stable form (as in Ray Tracing Gems, ch. 7). The discriminant is rebuilt from
// the ray's perpendicular distance to the centre: with l = q - (q.v / v.v) v,
//   B^2 - 4AC = 4A (r^2 - l.l) = 4A (r - |l|)(r + |l|),
// which subtracts two numbers of the size of r, not of the distance. The roots are then taken
// without subtracting nearly equal numbers: h = -(B + sign(B) sqrt(D)) / 2, t = h / A, t = C / h.
template <class T>
std::optional<T> sphereStable(const RayT<T>& ray, const SphereT<T>& sphere)
{
    const Vec3<T> q = ray.origin - sphere.center;
    const Vec3<T> v = ray.direction;
    const T r = sphere.radius;
    const T A = dot(v, v);
    const T B = T(2) * dot(q, v);
    const T C = dot(q, q) - r * r;
    const Vec3<T> l = q - (dot(q, v) / A) * v;
    const T lLength = length(l);
    const T discriminant = T(4) * A * (r - lLength) * (r + lLength);
    if (discriminant < T(0)) return std::nullopt;
    // sign(0) = +1: a ray through the centre (B = 0) still gets h = -sqrt(D) / 2, not 0.
    const T h = -(B + std::copysign(std::sqrt(discriminant), B)) / T(2);
    return nearestAhead(h / A, C / h);
}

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

// Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection" (JCGT 2013). The vertices are
// moved into a frame where the ray runs along +z from the origin; the 2-D edge functions there
// are computed from the same sheared coordinates by every triangle that shares the edge, so a ray
// through an edge gets opposite-signed, equal values from both sides and hits at least one.
template <class T>
struct Wider { using type = long double; };
template <>
struct Wider<float> { using type = double; };

template <class T>
std::optional<T> triangleWatertight(const RayT<T>& ray, const TriangleT<T>& tri)
{
    const Vec3<T> d = ray.direction;
    // The dimension where the direction is largest becomes z; swapping x and y when it points
    // down keeps the winding, and so the sign of the edge functions, the same.
    int kz = 0;
    if (std::abs(d.y) > std::abs(d[kz])) kz = 1;
    if (std::abs(d.z) > std::abs(d[kz])) kz = 2;
    int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
    if (d[kz] < T(0)) std::swap(kx, ky);
    const T Sx = d[kx] / d[kz], Sy = d[ky] / d[kz], Sz = T(1) / d[kz];

    const Vec3<T> A = tri.p[0] - ray.origin, B = tri.p[1] - ray.origin, C = tri.p[2] - ray.origin;
    const T Ax = A[kx] - Sx * A[kz], Ay = A[ky] - Sy * A[kz];
    const T Bx = B[kx] - Sx * B[kz], By = B[ky] - Sy * B[kz];
    const T Cx = C[kx] - Sx * C[kz], Cy = C[ky] - Sy * C[kz];

    T U = Cx * By - Cy * Bx;
    T V = Ax * Cy - Ay * Cx;
    T W = Bx * Ay - By * Ax;
    // An edge function that rounds to exactly 0 is recomputed wider, so that its sign, which
    // decides the edge, is the true sign of the sheared coordinates' product (the paper's step).
    if constexpr (!std::is_same_v<T, long double>) {
        if (U == T(0) || V == T(0) || W == T(0)) {
            using H = typename Wider<T>::type;
            U = T(H(Cx) * H(By) - H(Cy) * H(Bx));
            V = T(H(Ax) * H(Cy) - H(Ay) * H(Cx));
            W = T(H(Bx) * H(Ay) - H(By) * H(Ax));
        }
    }
    if ((U < T(0) || V < T(0) || W < T(0)) && (U > T(0) || V > T(0) || W > T(0))) return std::nullopt;
    const T det = U + V + W;
    if (det == T(0)) return std::nullopt;  // degenerate, or the ray lies in the triangle's plane
    const T Az = Sz * A[kz], Bz = Sz * B[kz], Cz = Sz * C[kz];
    const T t = (U * Az + V * Bz + W * Cz) / det;
    if (!(t >= T(0))) return std::nullopt;
    return t;
}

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

// The oracles: the stable quadratic and the watertight test, both in long double, on the same
// inputs as the variant under test.
template <class T>
std::optional<long double> sphereOracle(const RayT<T>& ray, const SphereT<T>& s)
{
    return sphereStable(to<long double>(ray), to<long double>(s));
}
template <class T>
std::optional<long double> triangleOracle(const RayT<T>& ray, const TriangleT<T>& tri)
{
    return triangleWatertight(to<long double>(ray), to<long double>(tri));
}

}  // namespace rt::lab
