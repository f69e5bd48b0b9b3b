#include "orbit.hpp"

#include <algorithm>
#include <cmath>

#include <glm/gtc/quaternion.hpp>

namespace rt::preview {

namespace {
glm::dvec3 load(const double v[3]) { return {v[0], v[1], v[2]}; }
void store(glm::dvec3 v, double out[3]) { out[0] = v.x; out[1] = v.y; out[2] = v.z; }
}  // namespace

Orbit Orbit::fromScene(const RtSceneInfo& info)
{
    Orbit o;
    o.eye = load(info.camera.eye);
    o.right = load(info.camera.right);
    o.up = load(info.camera.up);
    o.look = load(info.camera.look);
    o.halfAngle = info.camera.halfAngle;
    o.worldUp = o.up;
    const glm::dvec3 lo = load(info.boundsLo), hi = load(info.boundsHi);
    double depth = 0;
    if (lo.x <= hi.x) depth = glm::dot((lo + hi) * 0.5 - o.eye, -o.look);
    // A scene behind the eye, or an empty one, still needs a pivot in front of it.
    o.distance = depth > 1e-6 ? depth : std::max(1.0, glm::length(hi - lo) * 0.5);
    return o;
}

void Orbit::rotate(double dx, double dy, int size)
{
    // Dragging across the whole image turns the view by half a turn.
    const double perPixel = glm::pi<double>() / std::max(1, size);
    const glm::dvec3 p = pivot();
    const glm::dquat turn = glm::angleAxis(-dx * perPixel, worldUp) * glm::angleAxis(-dy * perPixel, right);
    glm::dvec3 newLook = glm::normalize(turn * look);
    // Stop short of the poles, where right = up x look would vanish.
    if (std::abs(glm::dot(newLook, glm::normalize(worldUp))) > 0.995) newLook = look;
    look = newLook;
    right = glm::normalize(glm::cross(worldUp, look));
    up = glm::cross(look, right);
    eye = p + look * distance;
}

void Orbit::pan(double dx, double dy, int size)
{
    // One pixel is 2 distance tan(theta) / size at the pivot's depth: the pivot follows the mouse.
    const double perPixel = 2.0 * distance * std::tan(halfAngle) / std::max(1, size);
    eye += (-dx * right + dy * up) * perPixel;
}

void Orbit::zoom(double steps)
{
    const glm::dvec3 p = pivot();
    distance = std::max(1e-4, distance * std::pow(0.85, steps));
    eye = p + look * distance;
}

RtCameraState Orbit::state() const
{
    RtCameraState s{};
    store(eye, s.eye);
    store(right, s.right);
    store(up, s.up);
    store(look, s.look);
    s.halfAngle = halfAngle;
    return s;
}

}  // namespace rt::preview
