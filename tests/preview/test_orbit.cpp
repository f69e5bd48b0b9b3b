// The mouse camera: what a person dragging in the window relies on.
#include <cmath>

#include "catch_compat.hpp"

#include "orbit.hpp"

using rt::preview::Orbit;

namespace {

// one_sphere's camera: eye (0, 0, 4) looking at the origin, half-angle 30 degrees.
RtSceneInfo oneSphere()
{
    RtSceneInfo info{};
    info.width = info.height = 512;
    info.camera = RtCameraState{{0, 0, 4}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.5235987755982988};
    for (int a = 0; a < 3; ++a) {
        info.boundsLo[a] = -1.2;
        info.boundsHi[a] = 1.2;
    }
    return info;
}

void requireOrthonormal(const Orbit& o)
{
    CHECK(glm::length(o.right) == Approx(1).margin(1e-12));
    CHECK(glm::length(o.up) == Approx(1).margin(1e-12));
    CHECK(glm::length(o.look) == Approx(1).margin(1e-12));
    CHECK(std::abs(glm::dot(o.right, o.up)) < 1e-12);
    CHECK(std::abs(glm::dot(o.up, o.look)) < 1e-12);
    // The slides' handedness: right = up x look.
    CHECK(glm::length(glm::cross(o.up, o.look) - o.right) < 1e-12);
}

}  // namespace

TEST_CASE("Orbit: pivots on the middle of the scene, at its depth in front of the eye", "[preview][orbit]")
{
    const Orbit o = Orbit::fromScene(oneSphere());
    CHECK(o.distance == Approx(4));
    CHECK(glm::length(o.pivot()) < 1e-12);
}

TEST_CASE("Orbit: dragging turns the camera about the pivot and keeps the pivot in the middle", "[preview][orbit]")
{
    Orbit o = Orbit::fromScene(oneSphere());
    o.rotate(128, 40, 512);  // a quarter turn sideways and a little up
    INFO("eye " << o.eye.x << " " << o.eye.y << " " << o.eye.z);
    CHECK(glm::length(o.pivot()) < 1e-9);
    CHECK(glm::length(o.eye) == Approx(4));
    CHECK(std::abs(o.eye.x) > 1);  // it moved sideways
    requireOrthonormal(o);
    // The horizon stays level: right has no component along the scene's up.
    CHECK(std::abs(o.right.y) < 1e-12);
}

TEST_CASE("Orbit: dragging straight up stops short of the pole instead of flipping", "[preview][orbit]")
{
    Orbit o = Orbit::fromScene(oneSphere());
    for (int k = 0; k < 40; ++k) o.rotate(0, 50, 512);
    CHECK(std::abs(glm::dot(o.look, glm::dvec3(0, 1, 0))) <= 0.995);
    requireOrthonormal(o);
}

TEST_CASE("Orbit: panning moves the scene with the mouse, and zooming keeps the pivot", "[preview][orbit]")
{
    Orbit o = Orbit::fromScene(oneSphere());
    o.pan(100, 0, 512);  // mouse right: the scene follows it, so the camera moves left
    CHECK(o.eye.x < 0);
    CHECK(o.look == glm::dvec3(0, 0, 1));
    const glm::dvec3 p = o.pivot();
    o.zoom(3);
    CHECK(glm::length(o.pivot() - p) < 1e-12);
    CHECK(o.distance < 4);
}
