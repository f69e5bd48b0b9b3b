// Calibration tree: a numerically stable sphere routine, which must score full marks and, on the
// precision scene small_sphere_far_away, earn the bonus the slides' formula in float cannot.
// Spheres: the discriminant from the ray's closest approach to the centre, computed as a vector
// (q minus its part along v) rather than as B^2 - 4AC, whose two terms agree to six digits when
// the sphere is far away; then the stable quadratic (no cancellation between -B and the root).
// Triangles: the slides' plane and area test, as in the solution.
// trace.cpp is the solution's, added when the tree is written (rt-mistakes tree).
#include <cmath>
#include <optional>

#include "rt/student.hpp"

namespace rt {

std::optional<real> intersectSphere(const Ray& ray, const Sphere& sphere)
{
    const vec3 v = ray.direction;
    const vec3 q = ray.origin - sphere.center;
    const real A = glm::dot(v, v);
    if (!(A > real(0))) return std::nullopt;  // a zero or NaN direction meets nothing
    const real halfB = glm::dot(q, v);
    const real r = sphere.radius;
    // l: from the centre to the line's closest point. r^2 - l.l is the discriminant / (4 A), free
    // of the cancellation of B^2 - 4AC.
    const vec3 l = q - (halfB / A) * v;
    const real discriminant = A * (r * r - glm::dot(l, l));
    if (!(discriminant >= real(0))) return std::nullopt;
    const real C = glm::dot(q, q) - r * r;
    const real k = -(halfB + std::copysign(std::sqrt(discriminant), halfB));
    real tNear, tFar;
    if (k == real(0)) {
        tNear = tFar = real(0);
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
    const vec3& p0 = triangle.p[0];
    const vec3& p1 = triangle.p[1];
    const vec3& p2 = triangle.p[2];
    const vec3 N = glm::cross(p1 - p0, p2 - p0);
    const real denominator = glm::dot(N, ray.direction);
    if (denominator == real(0)) return std::nullopt;
    const real t = glm::dot(N, p0 - ray.origin) / denominator;
    if (!(t >= real(0))) return std::nullopt;
    const vec3 ip = ray.origin + t * ray.direction;
    const real areaSum = (glm::length(glm::cross(p1 - p0, ip - p0)) + glm::length(glm::cross(p2 - p1, ip - p1)) +
                          glm::length(glm::cross(p0 - p2, ip - p2))) / glm::length(N);
    if (areaSum <= real(1.001)) return t;
    return std::nullopt;
}

}  // namespace rt
