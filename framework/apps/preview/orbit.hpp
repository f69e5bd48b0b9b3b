#pragma once
// Mouse camera control in the slides' convention (look points from the scene back to the eye):
// orbit about a pivot in front of the eye, pan across the screen, zoom towards the pivot.
#include <glm/glm.hpp>

#include "tree_module.h"

namespace rt::preview {

struct Orbit {
    glm::dvec3 eye, right, up, look;
    double halfAngle = 0;
    double distance = 1;  // from the eye to the pivot, along -look
    glm::dvec3 worldUp;   // the scene's up: orbiting sideways turns about it, so the horizon stays level

    // Pivots on the scene's middle: the centre of its bounds, at its depth in front of the eye.
    static Orbit fromScene(const RtSceneInfo& info);

    glm::dvec3 pivot() const { return eye - look * distance; }
    // dx, dy: the mouse's movement in pixels of an image `size` pixels high.
    void rotate(double dx, double dy, int size);
    void pan(double dx, double dy, int size);
    void zoom(double steps);  // > 0: closer

    RtCameraState state() const;
};

}  // namespace rt::preview
