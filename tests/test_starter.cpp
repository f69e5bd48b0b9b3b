// The starter as a student first meets it: it compiles, and every scene renders as background.
#include "catch_compat.hpp"

#include "rt/schedule.hpp"
#include "rt/trace.hpp"
#include "scene_files.hpp"

using namespace rt;

TEST_CASE("Starter, renders every fixed scene as background", "[starter]")
{
    const auto scenes = rt::test::fixedScenes();
    REQUIRE(scenes.size() >= 10);
    for (const std::string& path : scenes) {
        const Scene scene = loadScene(path);
        Image image(scene.width, scene.height, Color(-1));  // no colour a render can produce
        forEachBand(scene.height, {}, [&](int b, int e) { render(scene, image, b, e); });
        std::size_t other = 0;
        for (const Color& c : image.pixels()) other += c != Color(scene.background);
        INFO(path << ": the stubs return no hit, so every pixel must be the background colour");
        CHECK(other == 0);
    }
}

TEST_CASE("Starter, the stubs report no hit", "[starter]")
{
    CHECK_FALSE(intersectSphere(Ray{{0, 0, 5}, {0, 0, -1}}, Sphere{{0, 0, 0}, 1}));
    CHECK_FALSE(intersectTriangle(Ray{{0.2, 0.2, 5}, {0, 0, -1}}, Triangle{{vec3{0, 0, 0}, vec3{1, 0, 0}, vec3{0, 1, 0}}}));
}
