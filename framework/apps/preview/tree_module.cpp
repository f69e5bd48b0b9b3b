// The plug-in side of tree_module.h: compiled into each tree's module (rt_module_NAME, see
// cmake/RtTree.cmake) beside the tree's own intersect.cpp and trace.cpp, so every call below
// reaches that tree's functions and no other's.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "rt/scene.hpp"
#include "rt/trace.hpp"
#include "../scene_objects.hpp"
#include "scene_info.hpp"
#include "tree_module.h"

namespace {

// Where this thread records the routine it is in (RtTreeModuleApi::recordCalls), and the scene
// it renders, to name the object an intersection routine was asked about.
thread_local RtCallSite* site = nullptr;
thread_local const rt::Scene* siteScene = nullptr;

// Marks the routine for the length of a call and restores the caller's on the way out.
class Calling {
public:
    explicit Calling(int routine) : previous_(site ? site->routine : RT_ROUTINE_NONE)
    {
        if (!site) return;
        site->outer = previous_;
        site->routine = routine;
        // The record must be in memory before the call: the call may never return.
        asm volatile("" ::: "memory");
    }
    ~Calling()
    {
        if (!site) return;
        site->routine = previous_;
        site->outer = RT_ROUTINE_NONE;
    }
    Calling(const Calling&) = delete;
    Calling& operator=(const Calling&) = delete;

private:
    int previous_;
};


void recordRay(const rt::Ray& ray)
{
    for (int a = 0; a < 3; ++a) {
        site->ray[a] = float(ray.origin[a]);
        site->ray[3 + a] = float(ray.direction[a]);
    }
}

void copyMessage(const std::string& text, char* out, int size)
{
    if (!out || size <= 0) return;
    std::snprintf(out, std::size_t(size), "%s", text.c_str());
}

void toDoubles(rt::vec3 v, double out[3])
{
    for (int a = 0; a < 3; ++a) out[a] = double(v[a]);
}

// The scene and the pixel this thread works on from now on (pixx -1: only the row is known).
void recordPixel(const rt::Scene* scene, int pixx, int pixy)
{
    siteScene = scene;
    if (!site) return;
    site->pixx = pixx;
    site->pixy = pixy;
    site->object = site->mesh = -1;
}

// Runs the tree's code in f; what it throws comes back as a message and 1, as no C++ exception
// may cross the module's C boundary.
template <typename F>
int guarded(const char* what, char* error, int errorSize, F&& f)
{
    try {
        f();
        return 0;
    } catch (const std::exception& e) {
        copyMessage(std::string(what) + " threw: " + e.what(), error, errorSize);
    } catch (...) {
        copyMessage(std::string(what) + " threw an exception that is not a std::exception", error, errorSize);
    }
    return 1;
}

rt::vec3 fromDoubles(const double v[3]) { return rt::vec3(rt::real(v[0]), rt::real(v[1]), rt::real(v[2])); }

void* loadScene(const char* path, char* error, int errorSize)
{
    const Calling calling(RT_ROUTINE_LOAD_SCENE);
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
    rt::preview::describeLoadedScene(*static_cast<const rt::Scene*>(handle), info);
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
    recordPixel(static_cast<const rt::Scene*>(handle), -1, rowBegin);
    const Calling calling(RT_ROUTINE_RENDER);
    return guarded("render()", error, errorSize, [&] {
        rt::render(*static_cast<const rt::Scene*>(handle), *static_cast<rt::Image*>(image), rowBegin, rowEnd);
    });
}

int probe(const void* handle, int pixx, int pixy, RtPixelProbe* out, char* error, int errorSize)
{
    const rt::Scene& scene = *static_cast<const rt::Scene*>(handle);
    recordPixel(&scene, pixx, pixy);
    return guarded("inspecting the pixel", error, errorSize, [&] {
        *out = RtPixelProbe{};
        const rt::Ray ray = [&] {
            const Calling calling(RT_ROUTINE_PRIMARY_RAY);
            return rt::primaryRay(scene, pixx, pixy);
        }();
        toDoubles(ray.origin, out->origin);
        toDoubles(ray.direction, out->direction);
        const std::optional<rt::Hit> hit = [&] {
            const Calling calling(RT_ROUTINE_CLOSEST_HIT);
            return rt::closestHit(scene, ray);
        }();
        if (hit) {
            out->hit = 1;
            out->t = double(hit->t);
            out->kind = int(hit->object.kind);
            out->index = hit->object.index;
            out->triangle = hit->object.triangle;
        }
        const rt::vec3 color = [&] {
            const Calling calling(RT_ROUTINE_TRACE_RAY);
            return rt::traceRay(scene, ray);
        }();
        for (int a = 0; a < 3; ++a) out->color[a] = float(color[a]);
    });
}

void recordCalls(RtCallSite* where) { site = where; }

const RtTreeModuleApi kApi = {
    RT_TREE_MODULE_ABI, int(sizeof(rt::real) * 8), loadScene, freeScene, describeScene, setView, render, probe,
    recordCalls,
};

}  // namespace

// The tree's calls of its own intersection routines, from closestHit in trace.cpp, come here
// first: the module is linked with --wrap of the two (cmake/RtTree.cmake), so each call is
// recorded, with its ray and object, before the tree's routine runs.

extern "C" std::optional<rt::real> RT_WRAPPED(__wrap_, RT_SPHERE_SYMBOL)(const rt::Ray& ray, const rt::Sphere& sphere)
{
    if (site) {
        recordRay(ray);
        site->object = siteScene ? rt::apps::sphereIndex(*siteScene, sphere) : -1;
        site->mesh = -1;
    }
    const Calling calling(RT_ROUTINE_INTERSECT_SPHERE);
    return RT_WRAPPED(__real_, RT_SPHERE_SYMBOL)(ray, sphere);
}

extern "C" std::optional<rt::real> RT_WRAPPED(__wrap_, RT_TRIANGLE_SYMBOL)(const rt::Ray& ray, const rt::Triangle& triangle)
{
    if (site) {
        recordRay(ray);
        int mesh = -1;
        site->object = siteScene ? rt::apps::triangleIndex(*siteScene, triangle, mesh) : -1;
        site->mesh = mesh;
    }
    const Calling calling(RT_ROUTINE_INTERSECT_TRIANGLE);
    return RT_WRAPPED(__real_, RT_TRIANGLE_SYMBOL)(ray, triangle);
}

extern "C" __attribute__((visibility("default"))) const RtTreeModuleApi* rtTreeModule(void) { return &kApi; }
