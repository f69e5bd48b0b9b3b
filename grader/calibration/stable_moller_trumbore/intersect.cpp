// Calibration tree: a correct solution written another way, which must score full marks.
// Spheres: the numerically stable quadratic (no cancellation between -B and the square root).
// Triangles: Möller–Trumbore (barycentric coordinates from Cramer's rule, no plane equation).
// trace.cpp is the solution's, added when the tree is written (rt-mistakes tree).
#include <cmath>
#include <optional>

#include "rt/student.hpp"

namespace rt {

std::optional<real> intersectSphere(const Ray& ray, const Sphere& sphere)
{
    const vec3 q = ray.origin - sphere.center;
    const real A = glm::dot(ray.direction, ray.direction);
    const real halfB = glm::dot(q, ray.direction);
    const real C = glm::dot(q, q) - sphere.radius * sphere.radius;
    // A zero (or NaN) direction meets nothing.
    if (!(A > real(0))) return std::nullopt;

    const real discriminant = halfB * halfB - A * C;
    if (discriminant < real(0)) return std::nullopt;

    // k = -(halfB + sign(halfB) sqrt(disc)) adds two numbers of the same sign, so it never
    // cancels; the other root then comes from Vieta's t1 t2 = C / A.
    const real k = -(halfB + std::copysign(std::sqrt(discriminant), halfB));
    real tNear, tFar;
    if (k == real(0)) {
        tNear = tFar = real(0);  // halfB = 0 and C = 0: the origin touches the sphere
    } else {
        const real ta = k / A;
        const real tb = C / k;
        tNear = std::min(ta, tb);
        tFar = std::max(ta, tb);
    }
    if (tNear >= real(0)) return tNear;
    if (tFar >= real(0)) return tFar;  // the origin is inside
    return std::nullopt;
}

std::optional<real> intersectTriangle(const Ray& ray, const Triangle& triangle)
{
    const vec3 e1 = triangle.p[1] - triangle.p[0];
    const vec3 e2 = triangle.p[2] - triangle.p[0];
    const vec3 pvec = glm::cross(ray.direction, e2);
    const real det = glm::dot(e1, pvec);
    // det = 0: the ray is parallel to the plane, or the triangle is degenerate.
    if (det == real(0) || !std::isfinite(det)) return std::nullopt;
    const real invDet = real(1) / det;

    const vec3 tvec = ray.origin - triangle.p[0];
    const real u = glm::dot(tvec, pvec) * invDet;
    const vec3 qvec = glm::cross(tvec, e1);
    const real v = glm::dot(ray.direction, qvec) * invDet;
    const real t = glm::dot(e2, qvec) * invDet;

    // The same slack as the area test's 1.001: a point outside one edge by a share a of the
    // area makes the three areas sum to 1 + 2a, so 1.001 accepts a <= 0.0005.
    const real slack = real(0.0005);
    if (u < -slack || v < -slack || u + v > real(1) + slack) return std::nullopt;
    if (!(t >= real(0))) return std::nullopt;
    return t;
}

}  // namespace rt
