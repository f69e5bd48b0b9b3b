#pragma once
// What a student's intersect.cpp includes: the two routines of the assignment, and what they are
// written in, nothing more:
//   rt::real     float, or double in the double build (rt/math.hpp)
//   rt::vec3     GLM's vector of three reals, with glm::dot, glm::cross, glm::length, ...
//   rt::Ray      origin s and direction v, ray.at(t) = s + t v (rt/ray.hpp)
//   rt::Sphere   center and radius; rt::Triangle: the points p[0], p[1], p[2] (rt/geometry.hpp)
//   std::optional
// Nothing of the scene or its BVH: trace.cpp, the rest of a tree, includes rt/trace.hpp.
#include <optional>

#include "rt/geometry.hpp"
#include "rt/math.hpp"
#include "rt/ray.hpp"

namespace rt {

// Slides "Spheres" to "Note...": the smallest t >= 0 with |s + t v - c| = r, or no hit.
std::optional<real> intersectSphere(const Ray& ray, const Sphere& sphere);

// Slides "Triangle" to "Code": the t >= 0 where the ray meets the triangle's plane, if that point
// is inside the triangle (barycentric area test), or no hit.
std::optional<real> intersectTriangle(const Ray& ray, const Triangle& triangle);

}  // namespace rt
