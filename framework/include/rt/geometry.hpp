#pragma once
// The two shapes of the assignment, as plain values.
#include <array>

#include "rt/math.hpp"

namespace rt {

// Slides "Spheres": all points p with |p - c| = r. The loader guarantees radius > 0.
struct Sphere {
    vec3 center;  // c
    real radius;  // r
};

// Slides "Triangle": the points p0, p1, p2 (the slides' p, q, r). Counter-clockwise order
// seen from the front, though the assignment's intersection is two-sided.
struct Triangle {
    std::array<vec3, 3> p;
};

}  // namespace rt
