#pragma once
// Which sphere or triangle of a scene an intersection routine was handed: the preview's and the
// render command's crash and hang reports name it. Pointer arithmetic, as it runs on every call.
#include <cstddef>
#include <optional>
#include <vector>

#include "rt/scene.hpp"
#include "rt/student.hpp"

namespace rt::apps {

// The index of the item whose member is `shape`, or -1.
template <typename Item, typename Shape>
int indexIn(const std::vector<Item>& items, const Shape* shape, const Shape& (*member)(const Item&))
{
    if (items.empty()) return -1;
    const char* first = reinterpret_cast<const char*>(&member(items.front()));
    const char* p = reinterpret_cast<const char*>(shape);
    if (p < first) return -1;
    const std::size_t offset = std::size_t(p - first);
    if (offset % sizeof(Item) != 0 || offset / sizeof(Item) >= items.size()) return -1;
    return int(offset / sizeof(Item));
}

inline const Sphere& sphereOf(const SceneSphere& s) { return s.shape; }
inline const Triangle& triangleOf(const SceneTriangle& t) { return t.shape; }
inline const Triangle& itself(const Triangle& t) { return t; }

// The sphere's index in scene.spheres, or -1.
inline int sphereIndex(const Scene& scene, const Sphere& sphere) { return indexIn(scene.spheres, &sphere, sphereOf); }

// The triangle's index in scene.triangles (mesh -1), or in the triangles of mesh `mesh`; -1 when none.
inline int triangleIndex(const Scene& scene, const Triangle& triangle, int& mesh)
{
    mesh = -1;
    int object = indexIn(scene.triangles, &triangle, triangleOf);
    for (std::size_t m = 0; m < scene.meshes.size() && object < 0; ++m)
        if ((object = indexIn(scene.meshes[m].triangles, &triangle, itself)) >= 0) mesh = int(m);
    return object;
}

}  // namespace rt::apps

// The two routines by their linker names, as cmake/RtTree.cmake's --wrap names them: a program
// linked with it reaches RT_WRAPPED(__wrap_, ...) for every call of the tree's own routine, which
// is RT_WRAPPED(__real_, ...). The render command (render_watch.cpp) and the preview's tree module
// (tree_module.cpp) each define the wrappers.
#define RT_SPHERE_SYMBOL _ZN2rt15intersectSphereERKNS_3RayERKNS_6SphereE
#define RT_TRIANGLE_SYMBOL _ZN2rt17intersectTriangleERKNS_3RayERKNS_8TriangleE
#define RT_GLUE(a, b) a##b
#define RT_WRAPPED(prefix, symbol) RT_GLUE(prefix, symbol)

extern "C" std::optional<rt::real> RT_WRAPPED(__real_, RT_SPHERE_SYMBOL)(const rt::Ray&, const rt::Sphere&);
extern "C" std::optional<rt::real> RT_WRAPPED(__real_, RT_TRIANGLE_SYMBOL)(const rt::Ray&, const rt::Triangle&);
