#pragma once
// The tree's contract: the functions a tree (starter/, solution/, a submission) defines.
//
// intersect.cpp holds the two routines of the assignment (rt/student.hpp, all that it includes);
// trace.cpp holds the slides' render(), traceRay() and shadePixel(), complete in every tree, and
// includes this, with the scene and its meshes' BVH. The framework, the preview, the grader and the
// lab call nothing else of a tree.
#include <optional>

#include "rt/hit.hpp"
#include "rt/image.hpp"
#include "rt/scene.hpp"
#include "rt/student.hpp"

namespace rt {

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
