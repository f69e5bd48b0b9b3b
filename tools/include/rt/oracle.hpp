#pragma once
// The kit's oracle: the reference answers that float and double intersection code is judged
// against. Both routines are templates on the scalar type and are meant to be run in long double
// on the same inputs (rounded to float once) as the code under test, so that any difference comes
// from that code's arithmetic:
//
//   sphereStable        the numerically stable quadratic (Ray Tracing Gems, ch. 7)
//   triangleWatertight  Woop, Benthin and Wald's watertight test (JCGT 2013)
//   sphere, triangle    the two in long double: the oracle itself
//
// The lab (lab/variants.hpp) also measures the two templates in float and in double as variants;
// the grader's differential test (grader/src/differential.cpp) takes the oracle's hit and t for
// the rays it counts as clear-cut. Nothing here depends on rt::real: a build in float and one in
// double get the same oracle. The vectors are GLM's, with the scalar as their component type, so
// that glm::vec<3, long double> really computes in long double.
//
// The instructor's side only (tools/, the CMake target rt::oracle): these are correct intersection
// routines, which a student's handout must not carry.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <type_traits>

#include <glm/glm.hpp>

namespace rt::oracle {

template <class T> using Vec3 = glm::vec<3, T, glm::defaultp>;
using ldvec3 = Vec3<long double>;

template <class T> struct RayT { Vec3<T> origin, direction; };
template <class T> struct SphereT { Vec3<T> center; T radius; };
template <class T> struct TriangleT { std::array<Vec3<T>, 3> p; };

// Rounds (or widens) between scalar types, component by component.
template <class T, class U> constexpr Vec3<T> to(const Vec3<U>& a) { return Vec3<T>(a); }
template <class T, class U> constexpr RayT<T> to(const RayT<U>& r) { return {Vec3<T>(r.origin), Vec3<T>(r.direction)}; }
template <class T, class U> constexpr SphereT<T> to(const SphereT<U>& s) { return {Vec3<T>(s.center), T(s.radius)}; }
template <class T, class U> constexpr TriangleT<T> to(const TriangleT<U>& t)
{
    return {{Vec3<T>(t.p[0]), Vec3<T>(t.p[1]), Vec3<T>(t.p[2])}};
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

// The numerically stable quadratic. The discriminant is rebuilt from the ray's perpendicular
// distance to the centre: with l = q - (q.v / v.v) v,
//   B^2 - 4AC = 4A (r^2 - l.l) = 4A (r - |l|)(r + |l|),
// which subtracts two numbers of the size of r, not of the distance. The roots are then taken
// without subtracting nearly equal numbers: h = -(B + sign(B) sqrt(D)) / 2, t = h / A, t = C / h.
template <class T>
std::optional<T> sphereStable(const RayT<T>& ray, const SphereT<T>& sphere)
{
    const Vec3<T> q = ray.origin - sphere.center;
    const Vec3<T> v = ray.direction;
    const T r = sphere.radius;
    const T A = glm::dot(v, v);
    const T B = T(2) * glm::dot(q, v);
    const T C = glm::dot(q, q) - r * r;
    const Vec3<T> l = q - (glm::dot(q, v) / A) * v;
    const T lLength = glm::length(l);
    const T discriminant = T(4) * A * (r - lLength) * (r + lLength);
    if (discriminant < T(0)) return std::nullopt;
    // sign(0) = +1: a ray through the centre (B = 0) still gets h = -sqrt(D) / 2, not 0.
    const T h = -(B + std::copysign(std::sqrt(discriminant), B)) / T(2);
    return nearestAhead(h / A, C / h);
}

// The scalar type an edge function that rounds to 0 is recomputed in.
template <class T> struct Wider { using type = long double; };
template <> struct Wider<float> { using type = double; };

// Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection" (JCGT 2013). The vertices are
// moved into a frame where the ray runs along +z from the origin; the 2-D edge functions there
// are computed from the same sheared coordinates by every triangle that shares the edge, so a ray
// through an edge gets opposite-signed, equal values from both sides and hits at least one.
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

// The oracle: the smallest t >= 0 of the ray against the shape, in long double, from inputs of
// any scalar type (widened exactly).
template <class T>
std::optional<long double> sphere(const RayT<T>& ray, const SphereT<T>& s)
{
    return sphereStable(to<long double>(ray), to<long double>(s));
}
template <class T>
std::optional<long double> triangle(const RayT<T>& ray, const TriangleT<T>& tri)
{
    return triangleWatertight(to<long double>(ray), to<long double>(tri));
}

}  // namespace rt::oracle
