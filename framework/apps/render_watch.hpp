#pragma once
// What the render command says when the tree's code crashes or never returns, as the preview says
// it: the signal or the time limit, the routine the thread was in (intersectSphere,
// intersectTriangle, or the tree's render() between them), the object, the scene and the pixel.
//
// The tree's calls of its two intersection routines reach this file first: rt-render-TREE is
// linked with --wrap of both (cmake/RtTree.cmake), so each thread records the routine, the object
// and the ray it asked about before the tree's routine runs. A fatal signal prints the record of
// the thread that took it; the time limit prints every busy thread's.
#include <string>

#include "rt/scene.hpp"

namespace rt::render_watch {

// Watches the rendering of `scene` from now on: a crash is reported and the process dies of its
// signal; past `seconds` of wall time (0: no limit) the render is reported and the process exits
// with kTimeLimitExit.
void start(const Scene& scene, double seconds);
// Stops the time limit (the image is done).
void stop();

// The rows a worker thread renders now (render() is called with them), and that it is done.
void enterRows(int begin, int end);
void leaveRows();

inline constexpr int kTimeLimitExit = 5;

}  // namespace rt::render_watch
