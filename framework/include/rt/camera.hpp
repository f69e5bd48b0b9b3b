#pragma once
// Slides "Rays": a camera is Right, Up and Look vectors and an Eye point, with a square screen
// at distance d = 1 / tan(theta) for the half-angle field of view theta.
//
// The slides' sign convention: the ray through screen point (x, y) is x*right + y*up - d*look,
// so `look` points from the scene back towards the eye.
#include "rt/math.hpp"

namespace rt {

struct Camera {
    vec3 eye{0, 0, 0};
    vec3 right{1, 0, 0};
    vec3 up{0, 1, 0};
    vec3 look{0, 0, 1};
    real halfAngle = real(0.7853981633974483);  // theta in radians; 45 degrees as in the slides
};

// The basis for an eye looking at target with the given up hint, in the slides' convention:
// look = normalize(eye - target), right = normalize(up x look), up = look x right.
// Precondition: eye != target and up is not parallel to the view direction (the scene loader
// checks both and reports the scene file's line).
Camera lookAt(vec3 eye, vec3 target, vec3 upHint, real halfAngle);

}  // namespace rt
