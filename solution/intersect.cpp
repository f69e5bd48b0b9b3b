// The two routines of the assignment. Everything else of the raytracer is given.
//
// Each returns the ray parameter t of the nearest intersection with t >= 0, or std::nullopt for
// a miss. traceRay() turns t into the point ip = s + t v and the normal N.
#include <cmath>
#include <optional>

#include "rt/student.hpp"

namespace rt {

// Slides "Spheres" to "Note...": substitute s + t v into |p - c| = r and solve A t^2 + B t + C = 0.
std::optional<real> intersectSphere(const Ray& ray, const Sphere& sphere)
{
    // BEGIN SOLUTION
    const vec3 s = ray.origin;
    const vec3 v = ray.direction;
    const vec3 c = sphere.center;
    const real r = sphere.radius;

    // Slide "FOIL": with q = s - c the coefficients are dot products.
    const vec3 q = s - c;
    const real A = glm::dot(v, v);
    const real B = real(2) * glm::dot(q, v);
    const real C = glm::dot(q, q) - r * r;

    // A negative discriminant means the ray's line passes the sphere by.
    const real discriminant = B * B - real(4) * A * C;
    if (discriminant < real(0)) return std::nullopt;

    const real root = std::sqrt(discriminant);
    const real t1 = (-B - root) / (real(2) * A);
    const real t2 = (-B + root) / (real(2) * A);

    // Slide "Note...": the table of signs. Written with >= so that a NaN (a zero direction) misses.
    const bool ahead1 = t1 >= real(0);
    const bool ahead2 = t2 >= real(0);
    if (ahead1 && ahead2) return std::min(t1, t2);
    if (ahead1) return t1;
    if (ahead2) return t2;  // the origin is inside the sphere: the far root
    return std::nullopt;    // both roots behind the start of the ray
    // END SOLUTION
    // STUB: // TODO: compute q = s - c, then A = v.v, B = 2 q.v and C = q.q - r^2.
    // STUB: // TODO: a negative discriminant B^2 - 4AC means no hit.
    // STUB: // TODO: of the two roots, return the smallest t >= 0 (see the table on the slide "Note...").
    // STUB: // TODO (beyond the slides, the "robustness" tests): a zero or NaN direction makes t1 and t2
    // STUB: //       NaN, and NaN < 0 is false, so the slides' table lets it through as a hit. Write the
    // STUB: //       table's tests as t1 >= 0 and t2 >= 0 (false for NaN), see docs/student-guide.md.
    // STUB: return std::nullopt;  // until this is written, every sphere is background
}

// Slides "Triangle" to "Code": intersect the plane of the triangle, then test the point with
// barycentric areas.
std::optional<real> intersectTriangle(const Ray& ray, const Triangle& triangle)
{
    // BEGIN SOLUTION
    const vec3 s = ray.origin;
    const vec3 v = ray.direction;
    const vec3& p0 = triangle.p[0];
    const vec3& p1 = triangle.p[1];
    const vec3& p2 = triangle.p[2];

    // Slide "Plane": N = (q - p) x (r - p) and D = -(N . p).
    const vec3 N = glm::cross(p1 - p0, p2 - p0);
    const real D = -glm::dot(N, p0);

    // A zero denominator is a ray parallel to the plane (or a degenerate triangle, N = 0).
    const real denominator = glm::dot(N, v);
    if (denominator == real(0)) return std::nullopt;
    const real t = -(D + glm::dot(N, s)) / denominator;
    if (!(t >= real(0))) return std::nullopt;  // behind the start of the ray (or NaN)

    // Slide "Code": q_i = e_i x (ip - p_i); the lengths of the q_i are twice the areas of the
    // three small triangles, and |N| is twice the area of the whole one, so alpha = 1 / |N|.
    const vec3 ip = s + t * v;
    const vec3 e0 = p1 - p0;
    const vec3 e1 = p2 - p1;
    const vec3 e2 = p0 - p2;
    const vec3 q0 = glm::cross(e0, ip - p0);
    const vec3 q1 = glm::cross(e1, ip - p1);
    const vec3 q2 = glm::cross(e2, ip - p2);
    const real alpha = real(1) / glm::length(N);
    const real areaSum = (glm::length(q0) + glm::length(q1) + glm::length(q2)) * alpha;

    // 1.001, not 1: the three areas are rounded, and points exactly on an edge would otherwise miss.
    if (areaSum <= real(1.001)) return t;
    return std::nullopt;
    // END SOLUTION
    // STUB: // TODO: the plane: N = (p1 - p0) x (p2 - p0) and D = -(N . p0).
    // STUB: // TODO: t = -(D + N.s) / (N.v); no hit when N.v is zero or t < 0.
    // STUB: // TODO: ip = s + t v is inside when the three areas |e_i x (ip - p_i)| sum to at most
    // STUB: //       1.001 times |N| (slide "Code": alpha = 1 / (2 * triangleArea)).
    // STUB: // TODO (beyond the slides, the "robustness" tests): a NaN or infinite input makes t NaN; a
    // STUB: //       degenerate triangle (collinear points) has N = 0. Reject t with !(t >= 0) rather than
    // STUB: //       t < 0, and keep the N.v == 0 test: see docs/student-guide.md.
    // STUB: return std::nullopt;  // until this is written, every triangle is background
}

}  // namespace rt
