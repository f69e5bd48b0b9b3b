// Calibration tree: a correct solution written another way, which must score full marks.
// Spheres: the geometric construction (closest approach of the ray to the centre, then
// Pythagoras), in units of length along the normalised direction.
// Triangles: the plane as in the slides, then signed edge functions N . (e_i x (ip - p_i))
// instead of the unsigned areas.
// trace.cpp is the solution's, added when the tree is written (rt-mistakes tree).
#include <cmath>
#include <optional>

#include "rt/student.hpp"

namespace rt {

std::optional<real> intersectSphere(const Ray& ray, const Sphere& sphere)
{
    const real length = glm::length(ray.direction);
    if (!(length > real(0))) return std::nullopt;
    const vec3 d = ray.direction / length;

    // tca: distance along the ray to the point closest to the centre; d2: squared distance
    // from the centre to that point.
    const vec3 L = sphere.center - ray.origin;
    const real tca = glm::dot(L, d);
    const real d2 = glm::dot(L, L) - tca * tca;
    const real r2 = sphere.radius * sphere.radius;
    if (d2 > r2) return std::nullopt;
    const real thc = std::sqrt(r2 - d2);

    const real tNear = (tca - thc) / length;
    const real tFar = (tca + thc) / length;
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
    // Behind the start of the ray, NaN, or infinite (an origin at infinity meets nothing).
    if (!(t >= real(0)) || !std::isfinite(t)) return std::nullopt;

    // N . (e_i x (ip - p_i)) is |N| times twice the signed area opposite vertex i + 2; the three
    // sum to |N|^2. A share of -0.0005 per edge is the slack the area test's 1.001 allows.
    // Written as !(x >= limit) so that a NaN (an infinite origin gives inf - inf) is a miss.
    const vec3 ip = ray.at(t);
    const real limit = real(-0.0005) * glm::dot(N, N);
    if (!(glm::dot(N, glm::cross(p1 - p0, ip - p0)) >= limit)) return std::nullopt;
    if (!(glm::dot(N, glm::cross(p2 - p1, ip - p1)) >= limit)) return std::nullopt;
    if (!(glm::dot(N, glm::cross(p0 - p2, ip - p2)) >= limit)) return std::nullopt;
    return t;
}

}  // namespace rt
