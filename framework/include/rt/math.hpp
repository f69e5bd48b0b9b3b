#pragma once
// The scalar and vector types every tree is written in.
//
// rt::real is float unless the build defines RT_REAL_DOUBLE (CMake option RT_DOUBLE, or the
// double variants the grader and the lab build). Student code uses real and vec3 only, so it
// compiles either way.
#include <glm/glm.hpp>

namespace rt {

#ifdef RT_REAL_DOUBLE
using real = double;
#else
using real = float;
#endif

using vec3 = glm::vec<3, real, glm::defaultp>;

// Colours are linear RGB in [0, 1]; images store them as float whatever real is.
using Color = glm::vec3;

}  // namespace rt
