#pragma once
// A scene's closest-hit query and shading, written once for every scalar type and variant pair,
// so that the float, double and long-double renders differ only in their arithmetic.
//
// The scene is the one rt::loadScene gives the default (float) kit; its spheres and all of its
// triangles (loose and meshes together) are converted once to T. The BVH is the framework's
// rt::Bvh over those triangles, traversed in float, with the variant as its leaf test.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "rt/bvh.hpp"
#include "rt/scene.hpp"
#include "variants.hpp"

namespace rt::lab {

// Everything a render needs that does not depend on T.
struct FlatScene {
    const Scene* scene = nullptr;
    std::vector<Triangle> triangles;  // loose triangles, then each mesh's
    std::vector<vec3> triangleColors;
    Bvh bvh;                          // over `triangles`
    std::vector<Ray> rays;            // one primary ray per pixel, row by row, in float

    int spheres() const { return int(scene->spheres.size()); }
};

FlatScene flatten(const Scene& scene);

template <class T>
struct SceneT {
    std::vector<SphereT<T>> spheres;
    std::vector<TriangleT<T>> triangles;
    std::vector<RayT<T>> rays;

    explicit SceneT(const FlatScene& f)
    {
        for (const SceneSphere& s : f.scene->spheres) spheres.push_back(fromRt<T>(s.shape));
        for (const Triangle& t : f.triangles) triangles.push_back(fromRt<T>(t));
        for (const Ray& r : f.rays) rays.push_back(fromRt<T>(r));
    }
};

// The closest object: spheres are numbered first, then the triangles of FlatScene.
template <class T>
struct SceneHit {
    int object = -1;
    T t = std::numeric_limits<T>::infinity();
    explicit operator bool() const { return object >= 0; }
};

template <class T, class SphereFn, class TriangleFn>
SceneHit<T> closestHit(const FlatScene& f, const SceneT<T>& s, std::size_t rayIndex, bool useBvh, SphereFn sphereFn,
                       TriangleFn triangleFn)
{
    const RayT<T>& ray = s.rays[rayIndex];
    SceneHit<T> best;
    for (int i = 0; i < int(s.spheres.size()); ++i) {
        if (const std::optional<T> t = sphereFn(ray, s.spheres[i]); t && *t < best.t) best = {i, *t};
    }
    const int first = int(s.spheres.size());
    if (useBvh) {
        // The framework's traversal is float; the leaf answers in T and is rounded for it. The
        // exact t of the winner is kept from the leaf.
        T tExact = best.t;
        const real tMax = best.object >= 0 ? real(best.t) : std::numeric_limits<real>::infinity();
        const auto hit = f.bvh.closestHit(f.rays[rayIndex], tMax, [&](std::uint32_t k) -> std::optional<real> {
            const std::optional<T> t = triangleFn(ray, s.triangles[k]);
            if (!t) return std::nullopt;
            if (*t < tExact) tExact = *t;
            return real(*t);
        });
        if (hit && tExact <= best.t) best = {first + int(hit->first), tExact};
    } else {
        for (int k = 0; k < int(s.triangles.size()); ++k) {
            if (const std::optional<T> t = triangleFn(ray, s.triangles[k]); t && *t < best.t) best = {first + k, *t};
        }
    }
    return best;
}

// Slides "Intersection" and "Code" (lighting), in T: N from the sphere's centre or the
// triangle's edges, turned to face the ray, and Lambert's max(N . L, 0) * colour.
template <class T>
Color shade(const FlatScene& f, const SceneT<T>& s, std::size_t rayIndex, const SceneHit<T>& hit)
{
    const Scene& scene = *f.scene;
    if (!hit) return Color(scene.background);
    const RayT<T>& ray = s.rays[rayIndex];
    const Vec3<T> ip = ray.origin + hit.t * ray.direction;
    Vec3<T> N;
    vec3 color;
    if (hit.object < f.spheres()) {
        N = ip - s.spheres[hit.object].center;
        color = scene.spheres[hit.object].color;
    } else {
        const TriangleT<T>& tri = s.triangles[hit.object - f.spheres()];
        N = cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]);
        color = f.triangleColors[hit.object - f.spheres()];
    }
    N = (T(1) / length(N)) * N;
    if (dot(N, ray.direction) > T(0)) N = -N;
    Vec3<T> L = fromRt<T>(scene.light.position) - ip;
    L = (T(1) / length(L)) * L;
    const T dp = std::max(dot(N, L), T(0));
    return Color(float(dp * T(color.x)), float(dp * T(color.y)), float(dp * T(color.z)));
}

}  // namespace rt::lab
