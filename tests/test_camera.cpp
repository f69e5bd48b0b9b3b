// The camera and the ray per pixel, in the slides' convention.
#include "catch_compat.hpp"

#include "rt/trace.hpp"

using namespace rt;

TEST_CASE("Camera, lookAt gives an orthonormal basis with look pointing back at the eye", "[camera]")
{
    const Camera cam = lookAt({1, 2, 3}, {4, 0, -1}, {0, 1, 0}, glm::radians(real(40)));
    CHECK(glm::length(cam.right) == Approx(1).epsilon(1e-6));
    CHECK(glm::length(cam.up) == Approx(1).epsilon(1e-6));
    CHECK(glm::length(cam.look) == Approx(1).epsilon(1e-6));
    CHECK(std::abs(glm::dot(cam.right, cam.up)) < 1e-6);
    CHECK(std::abs(glm::dot(cam.up, cam.look)) < 1e-6);
    const vec3 towardsTarget = glm::normalize(vec3(4, 0, -1) - vec3(1, 2, 3));
    CHECK(glm::dot(-cam.look, towardsTarget) == Approx(1));
    CHECK(cam.up.y > 0);  // the up hint keeps its side
}

TEST_CASE("Camera, the centre pixel's ray goes at the target and the corners span the half-angle", "[camera]")
{
    Scene scene;
    scene.width = scene.height = 5;  // an odd size has a centre pixel
    scene.camera = lookAt({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, glm::radians(real(45)));
    const Ray centre = primaryRay(scene, 2, 2);
    CHECK(centre.origin == vec3(0, 0, 4));
    CHECK(glm::normalize(centre.direction).z == Approx(-1));

    // Slide "Rays": x = -1 at the left column, y = 1 at the top row; d = 1 / tan(45 deg) = 1.
    const Ray topLeft = primaryRay(scene, 0, 0);
    CHECK(topLeft.direction.x == Approx(-1));
    CHECK(topLeft.direction.y == Approx(1));
    CHECK(topLeft.direction.z == Approx(-1));
    const Ray bottomRight = primaryRay(scene, 4, 4);
    CHECK(bottomRight.direction.x == Approx(1));
    CHECK(bottomRight.direction.y == Approx(-1));
}

TEST_CASE("Camera, a band of rows renders the same pixels as the whole image", "[camera]")
{
    Scene scene;
    scene.width = scene.height = 64;
    scene.camera = lookAt({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, glm::radians(real(30)));
    scene.light.position = {3, 4, 5};
    scene.spheres.push_back({Sphere{{0, 0, 0}, 1}, {1, 0.5, 0.25}});
    Image whole(64, 64), bands(64, 64);
    render(scene, whole, 0, 64);
    for (int b = 0; b < 64; b += 7) render(scene, bands, b, std::min(64, b + 7));
    CHECK(whole.pixels() == bands.pixels());
}
