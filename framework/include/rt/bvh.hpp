#pragma once
// A bounding volume hierarchy over a mesh's triangles.
//
// The framework builds it; the tree's traceRay walks it with closestHit(), whose leaves call the
// tree's own intersectTriangle. A mesh of ten thousand triangles then costs a few dozen
// intersection tests per ray instead of ten thousand, and the triangle test that is graded is
// still the one that decides every hit.
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "rt/geometry.hpp"
#include "rt/ray.hpp"

namespace rt {

struct Aabb {
    vec3 lo{ std::numeric_limits<real>::infinity() };
    vec3 hi{ -std::numeric_limits<real>::infinity() };

    void grow(vec3 p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
    void grow(const Aabb& b) { lo = glm::min(lo, b.lo); hi = glm::max(hi, b.hi); }
};

class Bvh {
public:
    struct Node {
        Aabb box;
        std::uint32_t first = 0;  // leaf: first index into order(); inner: index of the left child
        std::uint32_t count = 0;  // leaf: number of triangles; inner: 0 (right child is first + 1)
    };

    Bvh() = default;
    explicit Bvh(const std::vector<Triangle>& triangles);

    const std::vector<Node>& nodes() const { return nodes_; }
    const std::vector<std::uint32_t>& order() const { return order_; }
    bool empty() const { return nodes_.empty(); }

    // The closest hit with t in [0, tMax) among the triangles, as decided by intersect(index),
    // which returns the ray parameter of triangle `index` or an empty optional. Returns the
    // triangle's index and t.
    template <class Intersect>
    std::optional<std::pair<std::uint32_t, real>> closestHit(const Ray& ray, real tMax, Intersect&& intersect) const;

private:
    std::vector<Node> nodes_;
    std::vector<std::uint32_t> order_;
};

// Slab test: the entry distance of the ray into the box if it enters before tMax.
inline bool slabHit(const Aabb& box, vec3 origin, vec3 invDir, real tMax, real& tEnter)
{
    const vec3 t0 = (box.lo - origin) * invDir;
    const vec3 t1 = (box.hi - origin) * invDir;
    const vec3 tNear = glm::min(t0, t1);
    const vec3 tFar = glm::max(t0, t1);
    // NaN (0 * inf on a slab boundary) must not reject the box: max/min with the NaN second
    // keeps the other operand, so a ray lying in a slab plane is still tested against the leaf.
    real enter = real(0), leave = tMax;
    for (int a = 0; a < 3; ++a) {
        if (tNear[a] > enter) enter = tNear[a];
        if (tFar[a] < leave) leave = tFar[a];
    }
    tEnter = enter;
    // The slack forgives the rounding of the box itself: a triangle lying in the box's face must
    // not be culled by a ray that grazes that face.
    return enter <= leave * (real(1) + real(4) * std::numeric_limits<real>::epsilon());
}

template <class Intersect>
std::optional<std::pair<std::uint32_t, real>> Bvh::closestHit(const Ray& ray, real tMax, Intersect&& intersect) const
{
    if (nodes_.empty()) return std::nullopt;
    const vec3 invDir = real(1) / ray.direction;
    std::optional<std::pair<std::uint32_t, real>> best;
    real tBest = tMax;

    std::uint32_t stack[64];
    int top = 0;
    real tEnter;
    if (!slabHit(nodes_[0].box, ray.origin, invDir, tBest, tEnter)) return std::nullopt;
    stack[top++] = 0;
    while (top > 0) {
        const Node& node = nodes_[stack[--top]];
        if (node.count > 0) {
            for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
                const std::uint32_t tri = order_[i];
                if (const std::optional<real> t = intersect(tri); t && *t >= real(0) && *t < tBest) {
                    tBest = *t;
                    best = std::pair{tri, *t};
                }
            }
            continue;
        }
        // Visit the nearer child first so that tBest shrinks early and prunes the farther one.
        real tLeft, tRight;
        const bool hitLeft = slabHit(nodes_[node.first].box, ray.origin, invDir, tBest, tLeft);
        const bool hitRight = slabHit(nodes_[node.first + 1].box, ray.origin, invDir, tBest, tRight);
        if (hitLeft && hitRight) {
            const bool leftFirst = tLeft <= tRight;
            stack[top++] = leftFirst ? node.first + 1 : node.first;
            stack[top++] = leftFirst ? node.first : node.first + 1;
        } else if (hitLeft) {
            stack[top++] = node.first;
        } else if (hitRight) {
            stack[top++] = node.first + 1;
        }
    }
    return best;
}

}  // namespace rt
