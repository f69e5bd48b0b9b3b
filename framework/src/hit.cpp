#include "rt/hit.hpp"

namespace rt {

const char* kindName(ObjectId::Kind kind)
{
    switch (kind) {
    case ObjectId::Kind::Sphere: return "sphere";
    case ObjectId::Kind::Triangle: return "triangle";
    case ObjectId::Kind::Mesh: return "mesh";
    }
    return "?";
}

}  // namespace rt
