#pragma once
// What traceRay found: the closest intersection, as the slides compute it.
#include <optional>

#include "rt/math.hpp"

namespace rt {

// Which object a ray hit, so the preview and the grader can name it.
struct ObjectId {
    enum class Kind { Sphere, Triangle, Mesh };
    Kind kind = Kind::Sphere;
    int index = -1;     // into scene.spheres, scene.triangles or scene.meshes
    int triangle = -1;  // for a mesh: the triangle's index inside it
};

struct Hit {
    real t = 0;    // ray parameter of the hit
    vec3 ip{0};    // slides "Intersection": ip = s + t v
    vec3 N{0};     // unit normal, turned to face the ray
    vec3 color{0}; // the object's colour
    ObjectId object;
};

const char* kindName(ObjectId::Kind kind);

}  // namespace rt
