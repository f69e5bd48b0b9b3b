#pragma once
// RtSceneInfo of a loaded rt::Scene: shared by the tree modules (of either precision) and the
// window, which loads each scene itself with the framework to size and aim its camera.
#include "rt/bvh.hpp"
#include "rt/scene.hpp"
#include "tree_module.h"

namespace rt::preview {

inline void describeLoadedScene(const Scene& scene, RtSceneInfo* info)
{
    auto toDoubles = [](vec3 v, double out[3]) {
        for (int a = 0; a < 3; ++a) out[a] = double(v[a]);
    };
    *info = RtSceneInfo{};
    info->width = scene.width;
    info->height = scene.height;
    toDoubles(scene.camera.eye, info->camera.eye);
    toDoubles(scene.camera.right, info->camera.right);
    toDoubles(scene.camera.up, info->camera.up);
    toDoubles(scene.camera.look, info->camera.look);
    info->camera.halfAngle = double(scene.camera.halfAngle);

    Aabb box;
    for (const SceneSphere& s : scene.spheres) {
        box.grow(s.shape.center - vec3(s.shape.radius));
        box.grow(s.shape.center + vec3(s.shape.radius));
    }
    for (const SceneTriangle& t : scene.triangles)
        for (const vec3& p : t.shape.p) box.grow(p);
    for (const Mesh& m : scene.meshes)
        if (!m.bvh.empty()) box.grow(m.bvh.bounds());
    toDoubles(box.lo, info->boundsLo);
    toDoubles(box.hi, info->boundsHi);
    info->spheres = long(scene.spheres.size());
    info->triangles = long(scene.triangleCount());
}

}  // namespace rt::preview
