#pragma once
// Slides "Ray": every point on a ray is s + t v with the scalar t >= 0.
#include "rt/math.hpp"

namespace rt {

struct Ray {
    vec3 origin;     // s
    vec3 direction;  // v; not necessarily of unit length (render() does not normalise it)

    vec3 at(real t) const { return origin + t * direction; }
};

}  // namespace rt
