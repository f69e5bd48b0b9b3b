// Calibration tree: the two routines written straight from the slides, as a careful student
// writes them with nothing but the slides at hand. It must score full marks on everything the
// slides teach; it loses the robustness group (a zero or NaN direction makes t1 and t2 NaN, which
// the slides' table lets through as a hit), which the slides do not teach.
// trace.cpp is the solution's, added when the tree is written (rt-mistakes tree).
#include <cmath>
#include <optional>

#include "rt/student.hpp"

namespace rt {

// Slides "Spheres", "FOIL", "Quadratic formula" and "Note...".
std::optional<real> intersectSphere(const Ray& ray, const Sphere& sphere)
{
    const vec3 q = ray.origin - sphere.center;
    const real A = glm::dot(ray.direction, ray.direction);
    const real B = 2 * glm::dot(q, ray.direction);
    const real C = glm::dot(q, q) - sphere.radius * sphere.radius;
    const real disc = B * B - 4 * A * C;
    if (disc < 0) return std::nullopt;
    const real t1 = (-B - std::sqrt(disc)) / (2 * A);
    const real t2 = (-B + std::sqrt(disc)) / (2 * A);
    if (t1 < 0 && t2 < 0) return std::nullopt;
    if (t1 < 0) return t2;
    if (t2 < 0) return t1;
    return std::min(t1, t2);
}

// Slides "Plane", "Intersection", "Barycentric", "Area" and "Code".
std::optional<real> intersectTriangle(const Ray& ray, const Triangle& triangle)
{
    const vec3& p0 = triangle.p[0];
    const vec3& p1 = triangle.p[1];
    const vec3& p2 = triangle.p[2];
    const vec3 N = glm::cross(p1 - p0, p2 - p0);
    const real D = -glm::dot(N, p0);
    const real denominator = glm::dot(N, ray.direction);
    if (denominator == 0) return std::nullopt;
    const real t = -(D + glm::dot(N, ray.origin)) / denominator;
    if (t < 0) return std::nullopt;

    const vec3 ip = ray.origin + t * ray.direction;
    const vec3 e0 = p1 - p0, e1 = p2 - p1, e2 = p0 - p2;
    const real triangleArea = glm::length(N) / 2;
    const real alpha = 1 / (2 * triangleArea);
    const real A = (glm::length(glm::cross(e0, ip - p0)) + glm::length(glm::cross(e1, ip - p1)) +
                    glm::length(glm::cross(e2, ip - p2))) * alpha;
    if (A <= real(1.001)) return t;
    return std::nullopt;
}

}  // namespace rt
