#include "rt/camera.hpp"

namespace rt {

Camera lookAt(vec3 eye, vec3 target, vec3 upHint, real halfAngle)
{
    Camera cam;
    cam.eye = eye;
    cam.look = glm::normalize(eye - target);  // points back at the eye: rays go along -look
    cam.right = glm::normalize(glm::cross(upHint, cam.look));
    cam.up = glm::cross(cam.look, cam.right);
    cam.halfAngle = halfAngle;
    return cam;
}

}  // namespace rt
