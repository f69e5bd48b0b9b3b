#pragma once
// A bounding volume hierarchy over a mesh's triangles.
//
// The framework builds it; the tree's traceRay walks it with closestHit(), whose leaves call the
// tree's own intersectTriangle. A mesh of ten thousand triangles then costs a few dozen
// intersection tests per ray instead of ten thousand, and the triangle test that is graded is
// still the one that decides every hit.
//
// The tree is 8 wide: each node holds the boxes of up to eight children side by side (x, y and z
// of all eight lows, then of all eight highs), so that SIMD instructions compare a ray with four
// boxes at once (SSE2, in every x86-64) or eight (AVX, where the build enables it). Where SSE2 is
// missing (or RT_BVH_SCALAR is defined) the same nodes are walked one box at a time; every walk
// gives the same answers. It is built with a binned surface-area heuristic on every hardware
// thread.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

// The SIMD walk is in float: the double build (RT_REAL_DOUBLE) walks one box at a time.
#if defined(__SSE2__) && !defined(RT_BVH_SCALAR) && !defined(RT_REAL_DOUBLE)
#include <immintrin.h>
#define RT_BVH_SIMD 1
#else
#define RT_BVH_SIMD 0
#endif
#if RT_BVH_SIMD && defined(__AVX__)
#define RT_BVH_AVX 1
#else
#define RT_BVH_AVX 0
#endif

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
    static constexpr int kWidth = 8;
    // A child reference: an inner node's index, or kLeaf | first << kCountBits | count, where the
    // leaf's triangles are order()[first, first + count). An unused slot is a leaf of none.
    static constexpr std::uint32_t kLeaf = 0x80000000u;
    static constexpr int kCountBits = 4;
    static constexpr std::uint32_t kMaxLeafCount = (1u << kCountBits) - 1;
    static constexpr std::uint32_t kMaxTriangles = 1u << (31 - kCountBits);

    struct alignas(64) Node {
        // bound[a][i]: child i's low coordinate on axis a (a = 0, 1, 2) and its high (a = 3, 4, 5).
        // An unused slot has low +inf and high -inf, which no ray enters.
        real bound[6][kWidth];
        std::uint32_t child[kWidth];

        Aabb box(int i) const
        {
            return {vec3(bound[0][i], bound[1][i], bound[2][i]), vec3(bound[3][i], bound[4][i], bound[5][i])};
        }
    };

    static bool isLeaf(std::uint32_t ref) { return (ref & kLeaf) != 0; }
    static std::uint32_t leafFirst(std::uint32_t ref) { return (ref & ~kLeaf) >> kCountBits; }
    static std::uint32_t leafCount(std::uint32_t ref) { return ref & kMaxLeafCount; }

    Bvh() = default;
    // Builds the tree on `threads` threads (0: every hardware thread). Throws std::length_error
    // for more than kMaxTriangles triangles.
    explicit Bvh(const std::vector<Triangle>& triangles, int threads = 0);

    // nodes()[0] is the root; empty() when there are no triangles.
    const std::vector<Node>& nodes() const { return nodes_; }
    const std::vector<std::uint32_t>& order() const { return order_; }
    bool empty() const { return nodes_.empty(); }
    // The box around every triangle.
    const Aabb& bounds() const { return bounds_; }

    // Renumbers the triangles in the order the leaves hold them, so that each leaf's triangles
    // lie side by side in memory once the caller reorders its own array the same way: returns
    // that order (new triangle i is old triangle result[i]), after which order() is 0, 1, 2, ...
    std::vector<std::uint32_t> renumberInLeafOrder();

    // The closest hit among the triangles, as decided by intersect(index), which returns the ray
    // parameter of triangle `index` or an empty optional. The answer is treated as traceRay treats
    // a loose triangle: any t below the best so far (starting from tMax) wins, a negative one too;
    // at equal t the lower index wins. So for every routine that answers only for triangles the
    // ray's line passes through, the result is the one testing every triangle in index order
    // with `t < tBest` gives: the tree walks every box the whole line s + t v enters before the
    // best t, behind the ray's origin as well. Returns the triangle's index and t.
    template <class Intersect>
    std::optional<std::pair<std::uint32_t, real>> closestHit(const Ray& ray, real tMax, Intersect&& intersect) const
    {
#if RT_BVH_SIMD
        return closestHitSimd(ray, tMax, intersect);
#else
        return closestHitScalar(ray, tMax, intersect);
#endif
    }

    // The walk one box at a time, the fallback where SSE2 is missing; compiled everywhere so that it
    // stays tested.
    template <class Intersect>
    std::optional<std::pair<std::uint32_t, real>> closestHitScalar(const Ray& ray, real tMax, Intersect&& intersect) const;

#if RT_BVH_SIMD
    // Four or eight boxes at a time (float only).
    template <class Intersect>
    std::optional<std::pair<std::uint32_t, real>> closestHitSimd(const Ray& ray, real tMax, Intersect&& intersect) const;
#endif

private:
    std::vector<Node> nodes_;
    std::vector<std::uint32_t> order_;
    Aabb bounds_;

    // The deepest a walk can go is bounded by the build (see bvh.cpp): every wide level pushes at
    // most kWidth - 1 children.
    static constexpr int kStackSize = 512;

    struct Entry {
        std::uint32_t ref;
        real enter;
    };

    // A box is entered when enter <= leave up to a few units in the last place of either: the
    // slab distances are rounded, and a triangle lying in a face of its box must not be culled
    // by a ray that grazes that face.
    static constexpr real kSlack = real(4) * std::numeric_limits<real>::epsilon();
    static real widenDown(real x) { return x - std::abs(x) * kSlack; }
    static real widenUp(real x) { return x + std::abs(x) * kSlack; }

    template <class Intersect>
    struct Best {
        Intersect& intersect;
        real t;
        std::uint32_t tri = 0;
        bool found = false;

        void leaf(const std::uint32_t* order, std::uint32_t ref)
        {
            const std::uint32_t* p = order + leafFirst(ref);
            for (const std::uint32_t* end = p + leafCount(ref); p != end; ++p) {
                const std::optional<real> tHit = intersect(*p);
                if (tHit && (*tHit < t || (found && *tHit == t && *p < tri))) {
                    t = *tHit;
                    tri = *p;
                    found = true;
                }
            }
        }
        std::optional<std::pair<std::uint32_t, real>> result() const
        {
            if (!found) return std::nullopt;
            return std::pair{tri, t};
        }
    };

    // The slab order for a ray: for each axis the row of bound[] it enters by, and the one it
    // leaves by.
    struct Slabs {
        vec3 origin, invDir;
        int nearRow[3], farRow[3];
        explicit Slabs(const Ray& ray) : origin(ray.origin), invDir(real(1) / ray.direction)
        {
            for (int a = 0; a < 3; ++a) {
                const bool negative = std::signbit(invDir[a]);
                nearRow[a] = negative ? a + 3 : a;
                farRow[a] = negative ? a : a + 3;
            }
        }
    };

    // Pushes the entered children of a node nearest last, so that the nearest is walked first,
    // and returns the nearest (or nothing to walk when none is entered).
    static bool sortEntered(Entry* stack, int& top, Entry* hit, int n, Entry& next)
    {
        if (n == 0) return false;
        // Insertion sort, farthest first: n <= kWidth.
        for (int i = 1; i < n; ++i) {
            const Entry e = hit[i];
            int j = i;
            for (; j > 0 && hit[j - 1].enter < e.enter; --j) hit[j] = hit[j - 1];
            hit[j] = e;
        }
        for (int i = 0; i < n - 1; ++i) stack[top++] = hit[i];
        next = hit[n - 1];
        return true;
    }
};

template <class Intersect>
std::optional<std::pair<std::uint32_t, real>> Bvh::closestHitScalar(const Ray& ray, real tMax, Intersect&& intersect) const
{
    if (nodes_.empty()) return std::nullopt;
    const Slabs s(ray);
    Best<Intersect> best{intersect, tMax};
    Entry stack[kStackSize];
    int top = 0;
    Entry next{0, -std::numeric_limits<real>::infinity()};
    for (;;) {
        if (isLeaf(next.ref)) {
            best.leaf(order_.data(), next.ref);
        } else {
            const Node& node = nodes_[next.ref];
            Entry hit[kWidth];
            int n = 0;
            const real leaveMax = best.t;
            for (int i = 0; i < kWidth; ++i) {
                // The same operations in the same order as the SIMD walk: NaN (0 * inf on a slab
                // boundary) is skipped by the comparisons, so it never rejects a box.
                real enter = -std::numeric_limits<real>::infinity(), leave = leaveMax;
                for (int a = 2; a >= 0; --a) {
                    const real tNear = (node.bound[s.nearRow[a]][i] - s.origin[a]) * s.invDir[a];
                    const real tFar = (node.bound[s.farRow[a]][i] - s.origin[a]) * s.invDir[a];
                    enter = tNear > enter ? tNear : enter;
                    leave = tFar < leave ? tFar : leave;
                }
                const real enterW = widenDown(enter);
                if (enterW <= widenUp(leave)) hit[n++] = Entry{node.child[i], enterW};
            }
            if (sortEntered(stack, top, hit, n, next)) continue;
        }
        for (;;) {
            if (top == 0) return best.result();
            next = stack[--top];
            if (next.enter <= widenUp(best.t)) break;
        }
    }
}

#if RT_BVH_SIMD
template <class Intersect>
std::optional<std::pair<std::uint32_t, real>> Bvh::closestHitSimd(const Ray& ray, real tMax, Intersect&& intersect) const
{
    static_assert(std::is_same_v<real, float>, "the SIMD walk is in float");
    if (nodes_.empty()) return std::nullopt;
    const Slabs s(ray);
    Best<Intersect> best{intersect, tMax};
#if RT_BVH_AVX
    const __m256 origin8[3] = {_mm256_set1_ps(s.origin.x), _mm256_set1_ps(s.origin.y), _mm256_set1_ps(s.origin.z)};
    const __m256 invDir8[3] = {_mm256_set1_ps(s.invDir.x), _mm256_set1_ps(s.invDir.y), _mm256_set1_ps(s.invDir.z)};
    const __m256 absMask8 = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
    const __m256 slack8 = _mm256_set1_ps(kSlack);
#else
    const __m128 origin[3] = {_mm_set1_ps(s.origin.x), _mm_set1_ps(s.origin.y), _mm_set1_ps(s.origin.z)};
    const __m128 invDir[3] = {_mm_set1_ps(s.invDir.x), _mm_set1_ps(s.invDir.y), _mm_set1_ps(s.invDir.z)};
    const __m128 absMask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const __m128 slack = _mm_set1_ps(kSlack);
    const __m128 minusInf = _mm_set1_ps(-std::numeric_limits<float>::infinity());
#endif
    Entry stack[kStackSize];
    int top = 0;
    Entry next{0, -std::numeric_limits<real>::infinity()};
    for (;;) {
        if (isLeaf(next.ref)) {
            best.leaf(order_.data(), next.ref);
        } else {
            const Node& node = nodes_[next.ref];
            // _mm_max_ps(a, b) is a > b ? a : b and _mm_min_ps(a, b) is a < b ? a : b, as in the
            // scalar walk: a NaN slab distance leaves enter and leave as they were.
            alignas(32) float enters[kWidth];
#if RT_BVH_AVX
            __m256 enter = _mm256_set1_ps(-std::numeric_limits<float>::infinity()), leave = _mm256_set1_ps(best.t);
            for (int a = 2; a >= 0; --a) {
                const __m256 tNear = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.bound[s.nearRow[a]]), origin8[a]), invDir8[a]);
                const __m256 tFar = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.bound[s.farRow[a]]), origin8[a]), invDir8[a]);
                enter = _mm256_max_ps(tNear, enter);
                leave = _mm256_min_ps(tFar, leave);
            }
            const __m256 enterW = _mm256_sub_ps(enter, _mm256_mul_ps(_mm256_and_ps(enter, absMask8), slack8));
            const __m256 leaveW = _mm256_add_ps(leave, _mm256_mul_ps(_mm256_and_ps(leave, absMask8), slack8));
            int mask = _mm256_movemask_ps(_mm256_cmp_ps(enterW, leaveW, _CMP_LE_OQ));
            _mm256_store_ps(enters, enterW);
#else
            int mask = 0;
            for (int h = 0; h < kWidth; h += 4) {
                __m128 enter = minusInf, leave = _mm_set1_ps(best.t);
                for (int a = 2; a >= 0; --a) {
                    const __m128 tNear = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(node.bound[s.nearRow[a]] + h), origin[a]), invDir[a]);
                    const __m128 tFar = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(node.bound[s.farRow[a]] + h), origin[a]), invDir[a]);
                    enter = _mm_max_ps(tNear, enter);
                    leave = _mm_min_ps(tFar, leave);
                }
                const __m128 enterW = _mm_sub_ps(enter, _mm_mul_ps(_mm_and_ps(enter, absMask), slack));
                const __m128 leaveW = _mm_add_ps(leave, _mm_mul_ps(_mm_and_ps(leave, absMask), slack));
                mask |= _mm_movemask_ps(_mm_cmple_ps(enterW, leaveW)) << h;
                _mm_store_ps(enters + h, enterW);
            }
#endif
            if (mask != 0) {
                if ((mask & (mask - 1)) == 0) {
                    const int i = __builtin_ctz(unsigned(mask));
                    next = Entry{node.child[i], enters[i]};
                    continue;
                }
                Entry hit[kWidth];
                int n = 0;
                for (; mask != 0; mask &= mask - 1) {
                    const int i = __builtin_ctz(unsigned(mask));
                    hit[n++] = Entry{node.child[i], enters[i]};
                    // The children waiting on the stack are fetched from memory meanwhile.
                    if (!isLeaf(node.child[i])) {
                        const char* p = reinterpret_cast<const char*>(&nodes_[node.child[i]]);
                        for (std::size_t line = 0; line < sizeof(Node); line += 64) _mm_prefetch(p + line, _MM_HINT_T0);
                    }
                }
                sortEntered(stack, top, hit, n, next);
                continue;
            }
        }
        for (;;) {
            if (top == 0) return best.result();
            next = stack[--top];
            if (next.enter <= widenUp(best.t)) break;
        }
    }
}
#endif

}  // namespace rt
