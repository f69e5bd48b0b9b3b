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
    // TODO: compute q = s - c, then A = v.v, B = 2 q.v and C = q.q - r^2.
    // TODO: a negative discriminant B^2 - 4AC means no hit.
    // TODO: of the two roots, return the smallest t >= 0 (see the table on the slide "Note...").
    // TODO (beyond the slides, the "robustness" tests): a zero or NaN direction makes t1 and t2
    //       NaN, and NaN < 0 is false, so the slides' table lets it through as a hit. Write the
    //       table's tests as t1 >= 0 and t2 >= 0 (false for NaN), see docs/student-guide.md.
    return std::nullopt;  // until this is written, every sphere is background
}

// Slides "Triangle" to "Code": intersect the plane of the triangle, then test the point with
// barycentric areas.
std::optional<real> intersectTriangle(const Ray& ray, const Triangle& triangle)
{
    // TODO: the plane: N = (p1 - p0) x (p2 - p0) and D = -(N . p0).
    // TODO: t = -(D + N.s) / (N.v); no hit when N.v is zero or t < 0.
    // TODO: ip = s + t v is inside when the three areas |e_i x (ip - p_i)| sum to at most
    //       1.001 times |N| (slide "Code": alpha = 1 / (2 * triangleArea)).
    // TODO (beyond the slides, the "robustness" tests): a NaN or infinite input makes t NaN; a
    //       degenerate triangle (collinear points) has N = 0. Reject t with !(t >= 0) rather than
    //       t < 0, and keep the N.v == 0 test: see docs/student-guide.md.
    return std::nullopt;  // until this is written, every triangle is background
}

}  // namespace rt
