// The plug-in side of tree_module.h: compiled into each tree's module (rt_module_NAME, see
// cmake/RtTree.cmake) beside the tree's own intersect.cpp and trace.cpp, so every call below
// reaches that tree's functions and no other's.
#include <cstdio>
#include <exception>
#include <string>

#include "rt/scene.hpp"
#include "rt/student.hpp"
#include "tree_module.h"

namespace {

void copyMessage(const std::string& text, char* out, int size)
{
    if (!out || size <= 0) return;
    std::snprintf(out, std::size_t(size), "%s", text.c_str());
}

void toDoubles(rt::vec3 v, double out[3])
{
    for (int a = 0; a < 3; ++a) out[a] = double(v[a]);
}

rt::vec3 fromDoubles(const double v[3]) { return rt::vec3(rt::real(v[0]), rt::real(v[1]), rt::real(v[2])); }

void* loadScene(const char* path, char* error, int errorSize)
{
    try {
        return new rt::Scene(rt::loadScene(path));
    } catch (const std::exception& e) {
        copyMessage(e.what(), error, errorSize);
    } catch (...) {
        copyMessage(std::string(path) + ": unknown error while loading the scene", error, errorSize);
    }
    return nullptr;
}

void freeScene(void* scene) { delete static_cast<rt::Scene*>(scene); }

void describeScene(const void* handle, RtSceneInfo* info)
{
    const rt::Scene& scene = *static_cast<const rt::Scene*>(handle);
    *info = RtSceneInfo{};
    info->width = scene.width;
    info->height = scene.height;
    toDoubles(scene.camera.eye, info->camera.eye);
    toDoubles(scene.camera.right, info->camera.right);
    toDoubles(scene.camera.up, info->camera.up);
    toDoubles(scene.camera.look, info->camera.look);
    info->camera.halfAngle = double(scene.camera.halfAngle);

    rt::Aabb box;
    for (const rt::SceneSphere& s : scene.spheres) {
        box.grow(s.shape.center - rt::vec3(s.shape.radius));
        box.grow(s.shape.center + rt::vec3(s.shape.radius));
    }
    for (const rt::SceneTriangle& t : scene.triangles)
        for (const rt::vec3& p : t.shape.p) box.grow(p);
    for (const rt::Mesh& m : scene.meshes)
        if (!m.bvh.empty()) box.grow(m.bvh.bounds());
    toDoubles(box.lo, info->boundsLo);
    toDoubles(box.hi, info->boundsHi);
    info->spheres = long(scene.spheres.size());
    info->triangles = long(scene.triangleCount());
}

void setView(void* handle, const RtCameraState* camera, int width, int height)
{
    rt::Scene& scene = *static_cast<rt::Scene*>(handle);
    scene.camera.eye = fromDoubles(camera->eye);
    scene.camera.right = fromDoubles(camera->right);
    scene.camera.up = fromDoubles(camera->up);
    scene.camera.look = fromDoubles(camera->look);
    scene.camera.halfAngle = rt::real(camera->halfAngle);
    scene.width = width;
    scene.height = height;
}

int render(const void* handle, void* image, int rowBegin, int rowEnd, char* error, int errorSize)
{
    try {
        rt::render(*static_cast<const rt::Scene*>(handle), *static_cast<rt::Image*>(image), rowBegin, rowEnd);
        return 0;
    } catch (const std::exception& e) {
        copyMessage(std::string("render() threw: ") + e.what(), error, errorSize);
    } catch (...) {
        copyMessage("render() threw an exception that is not a std::exception", error, errorSize);
    }
    return 1;
}

int probe(const void* handle, int pixx, int pixy, RtPixelProbe* out, char* error, int errorSize)
{
    const rt::Scene& scene = *static_cast<const rt::Scene*>(handle);
    try {
        *out = RtPixelProbe{};
        const rt::Ray ray = rt::primaryRay(scene, pixx, pixy);
        toDoubles(ray.origin, out->origin);
        toDoubles(ray.direction, out->direction);
        if (const std::optional<rt::Hit> hit = rt::closestHit(scene, ray)) {
            out->hit = 1;
            out->t = double(hit->t);
            out->kind = int(hit->object.kind);
            out->index = hit->object.index;
            out->triangle = hit->object.triangle;
        }
        const rt::vec3 color = rt::traceRay(scene, ray);
        for (int a = 0; a < 3; ++a) out->color[a] = float(color[a]);
        return 0;
    } catch (const std::exception& e) {
        copyMessage(std::string("inspecting the pixel threw: ") + e.what(), error, errorSize);
    } catch (...) {
        copyMessage("inspecting the pixel threw an exception that is not a std::exception", error, errorSize);
    }
    return 1;
}

const RtTreeModuleApi kApi = {
    RT_TREE_MODULE_ABI, int(sizeof(rt::real) * 8), loadScene, freeScene, describeScene, setView, render, probe,
};

}  // namespace

extern "C" __attribute__((visibility("default"))) const RtTreeModuleApi* rtTreeModule(void) { return &kApi; }
