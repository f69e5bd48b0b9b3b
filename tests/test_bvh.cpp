// The BVH finds the same closest triangle as testing every triangle, on the kit's mesh.
#include <catch2/catch.hpp>

#include <random>

#include "rt/student.hpp"
#include "scene_files.hpp"

using namespace rt;

namespace {

std::optional<std::pair<std::uint32_t, real>> bruteForce(const Mesh& mesh, const Ray& ray)
{
    std::optional<std::pair<std::uint32_t, real>> best;
    for (std::uint32_t i = 0; i < mesh.triangles.size(); ++i)
        if (const auto t = intersectTriangle(ray, mesh.triangles[i]); t && (!best || *t < best->second)) best = std::pair{i, *t};
    return best;
}

}  // namespace

TEST_CASE("Bvh, closest hit agrees with testing every triangle", "[bvh]")
{
    const Scene scene = loadScene(rt::test::sourcePath("scenes/torus_knot_mesh.json"));
    const Mesh& mesh = scene.meshes.at(0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    int hits = 0;
    for (int i = 0; i < 3000; ++i) {
        const Ray ray{vec3(u(rng), u(rng), 4) * real(1.5), vec3(u(rng) * 0.6, u(rng) * 0.6, -1)};
        const auto expected = bruteForce(mesh, ray);
        const auto got = mesh.bvh.closestHit(ray, std::numeric_limits<real>::infinity(),
                                             [&](std::uint32_t k) { return intersectTriangle(ray, mesh.triangles[k]); });
        INFO("ray " << i);
        REQUIRE(bool(got) == bool(expected));
        if (got) {
            ++hits;
            CHECK(got->second == expected->second);
        }
    }
    CHECK(hits > 200);  // the rays are aimed so that a good share hits the knot
}

TEST_CASE("Bvh, every triangle sits in exactly one leaf", "[bvh]")
{
    const Scene scene = loadScene(rt::test::sourcePath("scenes/torus_knot_mesh.json"));
    const Bvh& bvh = scene.meshes.at(0).bvh;
    std::vector<int> seen(scene.meshes[0].triangles.size(), 0);
    for (const Bvh::Node& n : bvh.nodes())
        for (std::uint32_t i = n.first; n.count > 0 && i < n.first + n.count; ++i) ++seen[bvh.order()[i]];
    CHECK(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
}

TEST_CASE("Bvh, an axis-aligned ray along a face of the box still finds the triangle", "[bvh]")
{
    // The triangle lies in the plane z = 0, which is both faces of its flat box; the ray runs
    // through it along z, with direction components of exactly zero (1/0 = inf in the slab test).
    const std::vector<Triangle> tris{Triangle{{vec3{0, 0, 0}, vec3{1, 0, 0}, vec3{0, 1, 0}}}};
    const Bvh bvh(tris);
    const Ray ray{{0.25, 0.25, 3}, {0, 0, -1}};
    const auto hit = bvh.closestHit(ray, std::numeric_limits<real>::infinity(),
                                    [&](std::uint32_t k) { return intersectTriangle(ray, tris[k]); });
    REQUIRE(hit);
    CHECK(hit->second == Approx(3));
}
