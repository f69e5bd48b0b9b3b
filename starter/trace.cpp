// The raytracer of the slides: render() makes a ray per pixel, traceRay() finds the closest
// sphere or triangle, shadePixel() does Lambert shading. Complete as given; the assignment is
// in intersect.cpp.
#include <cmath>
#include <limits>
#include <optional>

#include "rt/trace.hpp"

namespace rt {

// Slide "Code" (lighting).
vec3 shadePixel(vec3 objColor, vec3 lightPosition, vec3 ip, vec3 N)
{
    const vec3 L = glm::normalize(lightPosition - ip);
    real dp = glm::dot(N, L);
    dp = std::max(dp, real(0));
    return dp * objColor;
}

// Slide "Raytracing": find the closest object intersected by the ray.
std::optional<Hit> closestHit(const Scene& scene, const Ray& ray)
{
    std::optional<Hit> best;
    real tBest = std::numeric_limits<real>::infinity();

    for (int i = 0; i < int(scene.spheres.size()); ++i) {
        const std::optional<real> t = intersectSphere(ray, scene.spheres[i].shape);
        if (t && *t < tBest) {
            tBest = *t;
            best = Hit{*t, {}, {}, scene.spheres[i].color, {ObjectId::Kind::Sphere, i, -1}};
        }
    }
    for (int i = 0; i < int(scene.triangles.size()); ++i) {
        const std::optional<real> t = intersectTriangle(ray, scene.triangles[i].shape);
        if (t && *t < tBest) {
            tBest = *t;
            best = Hit{*t, {}, {}, scene.triangles[i].color, {ObjectId::Kind::Triangle, i, -1}};
        }
    }
    // A mesh's triangles are many: its BVH skips those the ray cannot reach, and asks
    // intersectTriangle about the rest.
    for (int i = 0; i < int(scene.meshes.size()); ++i) {
        const Mesh& mesh = scene.meshes[i];
        const auto hit = mesh.bvh.closestHit(ray, tBest, [&](std::uint32_t k) {
            return intersectTriangle(ray, mesh.triangles[k]);
        });
        if (hit) {
            tBest = hit->second;
            best = Hit{hit->second, {}, {}, mesh.color, {ObjectId::Kind::Mesh, i, int(hit->first)}};
        }
    }
    if (!best) return std::nullopt;

    // Slide "Intersection": ip = s + t v, and the normal of what was hit.
    best->ip = ray.at(best->t);
    vec3 N;
    switch (best->object.kind) {
    case ObjectId::Kind::Sphere:
        N = best->ip - scene.spheres[best->object.index].shape.center;
        break;
    case ObjectId::Kind::Triangle: {
        const Triangle& tri = scene.triangles[best->object.index].shape;
        N = glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]);
        break;
    }
    case ObjectId::Kind::Mesh: {
        const Triangle& tri = scene.meshes[best->object.index].triangles[best->object.triangle];
        N = glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]);
        break;
    }
    }
    N = glm::normalize(N);
    // Triangles have two sides, and a camera inside a sphere sees its inner side: turn N to
    // face the ray so that shading lights the side we see.
    if (glm::dot(N, ray.direction) > real(0)) N = -N;
    best->N = N;
    return best;
}

vec3 traceRay(const Scene& scene, const Ray& ray)
{
    const std::optional<Hit> hit = closestHit(scene, ray);
    if (!hit) return scene.background;
    return shadePixel(hit->color, scene.light.position, hit->ip, hit->N);
}

namespace {

// Slide "Rays": the screen's constants. The slides compute them once, before the pixel loop.
struct Screen {
    real d, dx, dy;
};

Screen screenOf(const Scene& scene)
{
    // tan in double, rounded once to real: the C libraries' float tan differ in the last bit (the
    // tan of 30 degrees in glibc 2.36 and 2.41), and d moves every ray. In double, every system
    // renders the same pixels.
    const real d = real(1) / real(std::tan(double(scene.camera.halfAngle)));
    const real dy = real(2) / real(scene.height - 1);
    const real dx = real(2) / real(scene.width - 1);
    return {d, dx, dy};
}

// The ray from the eye through screen point (x, y) of the square screen at distance d.
Ray rayThrough(const Camera& cam, const Screen& screen, int pixx, int pixy)
{
    // y = 1 - pixy dy rather than the slides' running y -= dy: a band of rows that starts halfway
    // down the image must get the same y as a render that started at the top.
    const real y = real(1) - real(pixy) * screen.dy;
    const real x = real(-1) + real(pixx) * screen.dx;
    const vec3 rayDir = x * cam.right + y * cam.up - screen.d * cam.look;
    return Ray{cam.eye, rayDir};
}

}  // namespace

Ray primaryRay(const Scene& scene, int pixx, int pixy) { return rayThrough(scene.camera, screenOf(scene), pixx, pixy); }

// Slide "Rays": for every pixel, generate the ray from the eye through it and trace it.
void render(const Scene& scene, Image& image, int rowBegin, int rowEnd)
{
    const Screen screen = screenOf(scene);
    for (int pixy = rowBegin; pixy < rowEnd; ++pixy) {
        for (int pixx = 0; pixx < image.width(); ++pixx) {
            const vec3 color = traceRay(scene, rayThrough(scene.camera, screen, pixx, pixy));
            image.setPixel(pixx, pixy, Color(color));
        }
    }
}

}  // namespace rt
