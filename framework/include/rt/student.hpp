#pragma once
// The student contract: the functions a tree (starter/, solution/, a submission) defines.
//
// intersect.cpp holds the two routines of the assignment; trace.cpp holds the slides' render(),
// traceRay() and shadePixel(), complete in every tree. The framework, the preview, the grader and
// the lab call nothing else of a tree.
#include <optional>

#include "rt/geometry.hpp"
#include "rt/hit.hpp"
#include "rt/image.hpp"
#include "rt/ray.hpp"
#include "rt/scene.hpp"

namespace rt {

// Slides "Spheres" to "Note...": the smallest t >= 0 with |s + t v - c| = r, or no hit.
std::optional<real> intersectSphere(const Ray& ray, const Sphere& sphere);

// Slides "Triangle" to "Code": the t >= 0 where the ray meets the triangle's plane, if that point
// is inside the triangle (barycentric area test), or no hit.
std::optional<real> intersectTriangle(const Ray& ray, const Triangle& triangle);

// Slides "Code" (lighting): Lambert's cosine term, max(N . L, 0) * objColor.
vec3 shadePixel(vec3 objColor, vec3 lightPosition, vec3 ip, vec3 N);

// The closest hit among all of the scene's spheres, triangles and meshes, or none.
std::optional<Hit> closestHit(const Scene& scene, const Ray& ray);

// Slides "Raytracing": the shaded colour of the closest hit, or the background.
vec3 traceRay(const Scene& scene, const Ray& ray);

// The ray through pixel (pixx, pixy), exactly as render() makes it.
Ray primaryRay(const Scene& scene, int pixx, int pixy);

// Slides "Rays": a ray per pixel for the rows [rowBegin, rowEnd), written into image.
// The framework calls it on bands of rows from several threads at once.
void render(const Scene& scene, Image& image, int rowBegin, int rowEnd);

}  // namespace rt
