#include "scene_trace.hpp"

namespace rt::lab {

FlatScene flatten(const Scene& scene)
{
    FlatScene f;
    f.scene = &scene;
    for (const SceneTriangle& t : scene.triangles) {
        f.triangles.push_back(t.shape);
        f.triangleColors.push_back(t.color);
    }
    for (const Mesh& m : scene.meshes) {
        f.triangles.insert(f.triangles.end(), m.triangles.begin(), m.triangles.end());
        f.triangleColors.insert(f.triangleColors.end(), m.triangles.size(), m.color);
    }
    f.bvh = Bvh(f.triangles);
    // Each leaf's triangles side by side, as Embree keeps its own copy of them in its leaves.
    const std::vector<std::uint32_t> order = f.bvh.renumberInLeafOrder();
    std::vector<Triangle> triangles(order.size());
    std::vector<vec3> colors(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        triangles[i] = f.triangles[order[i]];
        colors[i] = f.triangleColors[order[i]];
    }
    f.triangles = std::move(triangles);
    f.triangleColors = std::move(colors);

    // Slide "Rays", as primaryRay() makes them: rayDir = x right + y up - d look. Computed in
    // long double and rounded once to float, so that every variant traces the same rays.
    const Camera& cam = scene.camera;
    const long double d = 1.0L / std::tan((long double)cam.halfAngle);
    const long double dy = 2.0L / (long double)(scene.height - 1);
    const long double dx = 2.0L / (long double)(scene.width - 1);
    f.rays.reserve(std::size_t(scene.width) * std::size_t(scene.height));
    for (int pixy = 0; pixy < scene.height; ++pixy) {
        const long double y = 1.0L - pixy * dy;
        for (int pixx = 0; pixx < scene.width; ++pixx) {
            const long double x = -1.0L + pixx * dx;
            vec3 dir;
            for (int a = 0; a < 3; ++a)
                dir[a] = real(x * (long double)cam.right[a] + y * (long double)cam.up[a] - d * (long double)cam.look[a]);
            f.rays.push_back(Ray{cam.eye, dir});
        }
    }
    return f;
}

}  // namespace rt::lab
