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
// boxes at once (SSE2, in every x86-64) or eight (AVX). The AVX walk is compiled into every x86
// build by GCC and Clang and chosen at run time where the processor has AVX, so that one binary
// runs everywhere; a build for AVX (-mavx, -march=...) walks with it alone. Where SSE2 is
// missing (or RT_BVH_SCALAR is defined) the same nodes are walked one box at a time. Every walk
// gives the same answers, and all of them are one loop (walk()) around a different box test. The
// tree is built with a binned surface-area heuristic on every hardware thread.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

// The SIMD walks are in float: the double build (RT_REAL_DOUBLE) walks one box at a time.
#if defined(__SSE2__) && !defined(RT_BVH_SCALAR) && !defined(RT_REAL_DOUBLE)
#include <immintrin.h>
#define RT_BVH_SIMD 1
#else
#define RT_BVH_SIMD 0
#endif
// RT_BVH_AVX: the AVX walk is compiled in. RT_BVH_AVX_ONLY: the build targets AVX, so that it is
// the walk without asking the processor.
#if RT_BVH_SIMD && defined(__AVX__)
#define RT_BVH_AVX 1
#define RT_BVH_AVX_ONLY 1
#elif RT_BVH_SIMD && (defined(__GNUC__) || defined(__clang__))
#define RT_BVH_AVX 1
#define RT_BVH_AVX_ONLY 0
#else
#define RT_BVH_AVX 0
#define RT_BVH_AVX_ONLY 0
#endif
#if RT_BVH_AVX && !RT_BVH_AVX_ONLY
#define RT_BVH_TARGET_AVX __attribute__((target("avx")))
#else
#define RT_BVH_TARGET_AVX
#endif
#if defined(__GNUC__) || defined(__clang__)
#define RT_BVH_INLINE __attribute__((always_inline)) inline
#define RT_BVH_FLATTEN __attribute__((flatten))
#else
#define RT_BVH_INLINE inline
#define RT_BVH_FLATTEN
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
#if RT_BVH_AVX_ONLY
        return closestHitAvx(ray, tMax, intersect);
#elif RT_BVH_AVX
        if (avx_) return closestHitAvx(ray, tMax, intersect);
        return closestHitSimd(ray, tMax, intersect);
#elif RT_BVH_SIMD
        return closestHitSimd(ray, tMax, intersect);
#else
        return closestHitScalar(ray, tMax, intersect);
#endif
    }

    // The box tests closestHit() uses on this processor: "AVX", "SSE" or "scalar".
    static const char* walkName()
    {
#if RT_BVH_AVX_ONLY
        return "AVX";
#elif RT_BVH_AVX
        return cpuRunsAvx() ? "AVX" : "SSE";
#elif RT_BVH_SIMD
        return "SSE";
#else
        return "scalar";
#endif
    }
    // Whether this processor (and its operating system) runs AVX instructions.
    static bool cpuRunsAvx();

    // The walk one box at a time, the fallback where SSE2 is missing; compiled everywhere so that it
    // stays tested.
    template <class Intersect>
    std::optional<std::pair<std::uint32_t, real>> closestHitScalar(const Ray& ray, real tMax, Intersect&& intersect) const
    {
        Found found;
        if (!walk<ScalarBoxes>(ray, tMax, intersect, found)) return std::nullopt;
        return std::pair{found.tri, found.t};
    }

#if RT_BVH_SIMD
    // Four boxes at a time (float only).
    template <class Intersect>
    std::optional<std::pair<std::uint32_t, real>> closestHitSimd(const Ray& ray, real tMax, Intersect&& intersect) const
    {
        Found found;
        if (!walk<SseBoxes>(ray, tMax, intersect, found)) return std::nullopt;
        return std::pair{found.tri, found.t};
    }
#endif

#if RT_BVH_AVX
    // Eight boxes at a time (float only). Only where cpuRunsAvx().
    template <class Intersect>
    std::optional<std::pair<std::uint32_t, real>> closestHitAvx(const Ray& ray, real tMax, Intersect&& intersect) const
    {
        Found found;
        if (!walkAvx(ray, tMax, intersect, found)) return std::nullopt;
        return std::pair{found.tri, found.t};
    }
#endif

private:
    // The answer of a walk that found a hit.
    struct Found {
        std::uint32_t tri = 0;
        real t = 0;
    };

#if RT_BVH_AVX
    // The AVX walk, a function of its own, compiled for AVX (where the build does not target it).
    // It answers through `found` and its bool, not with the optional: the optional's 12 bytes came
    // back in two registers loaded from three narrower stores, which the processor cannot forward
    // to the loads, a sixth of the walk's time on the torus knot. Flattened, so that a routine the
    // leaves call whose code is in sight is compiled into the walk (a call per triangle spared, and
    // the walk's state kept across it); GCC does not always manage (rt-bench's mesh-size
    // experiment, with its many instantiations, still calls the variants), and the small
    // functions the walk calls (sortEntered and the like) are RT_BVH_INLINE, which alone inlines
    // them for certain.
    template <class Intersect>
    RT_BVH_TARGET_AVX RT_BVH_FLATTEN bool walkAvx(const Ray& ray, real tMax, Intersect& intersect, Found& found) const
    {
        return walk<AvxBoxes>(ray, tMax, intersect, found);
    }
#endif

    std::vector<Node> nodes_;
    std::vector<std::uint32_t> order_;
    Aabb bounds_;
    bool avx_ = false;  // cpuRunsAvx(), asked once by the build
    bool inLeafOrder_ = false;  // order_ is 0, 1, 2, ... (renumberInLeafOrder())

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

        RT_BVH_INLINE void test(std::uint32_t index)
        {
            const std::optional<real> tHit = intersect(index);
            if (tHit && (*tHit < t || (found && *tHit == t && index < tri))) {
                t = *tHit;
                tri = index;
                found = true;
            }
        }
        // order is null where it is 0, 1, 2, ...: the leaf's triangles are then its slots, and
        // the walk reads no index array.
        RT_BVH_INLINE void leaf(const std::uint32_t* order, std::uint32_t ref)
        {
            const std::uint32_t first = leafFirst(ref), end = first + leafCount(ref);
            if (order) {
                for (std::uint32_t k = first; k != end; ++k) test(order[k]);
            } else {
                for (std::uint32_t k = first; k != end; ++k) test(k);
            }
        }
        bool result(Found& out) const
        {
            out.tri = tri;
            out.t = t;
            return found;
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

    // The box tests. test(node, tBest, enters) returns the mask of the children the ray enters
    // before tBest (bit i for child i) and writes each child's widened entry distance to enters[i].
    // All of them do the same operations in the same order: NaN (0 * inf on a slab boundary) is
    // skipped by the comparisons, so it never rejects a box; _mm_max_ps(a, b) is a > b ? a : b
    // and _mm_min_ps(a, b) is a < b ? a : b, as in the scalar test.
    struct ScalarBoxes {
        Slabs s;
        explicit ScalarBoxes(const Ray& ray) : s(ray) {}
        unsigned test(const Node& node, real tBest, real* enters) const
        {
            unsigned mask = 0;
            for (int i = 0; i < kWidth; ++i) {
                real enter = -std::numeric_limits<real>::infinity(), leave = tBest;
                for (int a = 2; a >= 0; --a) {
                    const real tNear = (node.bound[s.nearRow[a]][i] - s.origin[a]) * s.invDir[a];
                    const real tFar = (node.bound[s.farRow[a]][i] - s.origin[a]) * s.invDir[a];
                    enter = tNear > enter ? tNear : enter;
                    leave = tFar < leave ? tFar : leave;
                }
                enters[i] = widenDown(enter);
                if (enters[i] <= widenUp(leave)) mask |= 1u << i;
            }
            return mask;
        }
    };

#if RT_BVH_SIMD
    struct SseBoxes {
        Slabs s;
        __m128 origin[3], invDir[3];
        explicit SseBoxes(const Ray& ray) : s(ray)
        {
            for (int a = 0; a < 3; ++a) {
                origin[a] = _mm_set1_ps(s.origin[a]);
                invDir[a] = _mm_set1_ps(s.invDir[a]);
            }
        }
        unsigned test(const Node& node, real tBest, real* enters) const
        {
            const __m128 absMask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
            const __m128 slack = _mm_set1_ps(kSlack);
            unsigned mask = 0;
            for (int h = 0; h < kWidth; h += 4) {
                __m128 enter = _mm_set1_ps(-std::numeric_limits<float>::infinity()), leave = _mm_set1_ps(tBest);
                for (int a = 2; a >= 0; --a) {
                    const __m128 tNear = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(node.bound[s.nearRow[a]] + h), origin[a]), invDir[a]);
                    const __m128 tFar = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(node.bound[s.farRow[a]] + h), origin[a]), invDir[a]);
                    enter = _mm_max_ps(tNear, enter);
                    leave = _mm_min_ps(tFar, leave);
                }
                const __m128 enterW = _mm_sub_ps(enter, _mm_mul_ps(_mm_and_ps(enter, absMask), slack));
                const __m128 leaveW = _mm_add_ps(leave, _mm_mul_ps(_mm_and_ps(leave, absMask), slack));
                mask |= unsigned(_mm_movemask_ps(_mm_cmple_ps(enterW, leaveW))) << h;
                _mm_store_ps(enters + h, enterW);
            }
            return mask;
        }
    };
#endif

#if RT_BVH_AVX
    // All eight boxes in one pass.
    struct AvxBoxes {
        Slabs s;
        __m256 origin[3], invDir[3];
        RT_BVH_TARGET_AVX explicit AvxBoxes(const Ray& ray) : s(ray)
        {
            for (int a = 0; a < 3; ++a) {
                origin[a] = _mm256_set1_ps(s.origin[a]);
                invDir[a] = _mm256_set1_ps(s.invDir[a]);
            }
        }
        RT_BVH_TARGET_AVX unsigned test(const Node& node, real tBest, real* enters) const
        {
            const __m256 absMask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
            const __m256 slack = _mm256_set1_ps(kSlack);
            __m256 enter = _mm256_set1_ps(-std::numeric_limits<float>::infinity()), leave = _mm256_set1_ps(tBest);
            for (int a = 2; a >= 0; --a) {
                const __m256 tNear = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.bound[s.nearRow[a]]), origin[a]), invDir[a]);
                const __m256 tFar = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(node.bound[s.farRow[a]]), origin[a]), invDir[a]);
                enter = _mm256_max_ps(tNear, enter);
                leave = _mm256_min_ps(tFar, leave);
            }
            const __m256 enterW = _mm256_sub_ps(enter, _mm256_mul_ps(_mm256_and_ps(enter, absMask), slack));
            const __m256 leaveW = _mm256_add_ps(leave, _mm256_mul_ps(_mm256_and_ps(leave, absMask), slack));
            _mm256_store_ps(enters, enterW);
            return unsigned(_mm256_movemask_ps(_mm256_cmp_ps(enterW, leaveW, _CMP_LE_OQ)));
        }
    };
#endif

    RT_BVH_INLINE static int lowestBit(unsigned mask)
    {
#if defined(__GNUC__) || defined(__clang__)
        return __builtin_ctz(mask);
#else
        int i = 0;
        for (; (mask & 1u) == 0; mask >>= 1) ++i;
        return i;
#endif
    }

    // Asks for the node's cache lines ahead of the walk's arrival there.
    RT_BVH_INLINE static void prefetch(const Node& node)
    {
#if defined(__GNUC__) || defined(__clang__)
        const char* p = reinterpret_cast<const char*>(&node);
        for (std::size_t line = 0; line < sizeof(Node); line += 64) __builtin_prefetch(p + line);
#else
        (void)node;
#endif
    }

    // A stack entry as an integer that orders as its distance does (then by child reference): the
    // distance's bits, turned so that unsigned comparison sorts floats, above the reference.
    RT_BVH_INLINE static std::uint64_t sortKey(const Entry& e)
    {
        std::uint32_t bits;
        static_assert(sizeof(float) == sizeof bits, "a float of 32 bits");
        const float enter = float(e.enter);  // a no-op in the float build, the only one that sorts by key
        std::memcpy(&bits, &enter, sizeof bits);
        bits = (bits & 0x80000000u) ? ~bits : bits | 0x80000000u;
        return std::uint64_t(bits) << 32 | e.ref;
    }
    RT_BVH_INLINE static Entry fromKey(std::uint64_t key)
    {
        std::uint32_t bits = std::uint32_t(key >> 32);
        bits = (bits & 0x80000000u) ? bits & 0x7fffffffu : ~bits;
        float enter;
        std::memcpy(&enter, &bits, sizeof bits);
        return Entry{std::uint32_t(key), enter};
    }
    // Puts the larger key first.
    RT_BVH_INLINE static void order2(std::uint64_t& x, std::uint64_t& y)
    {
        const std::uint64_t lo = x < y ? x : y, hi = x < y ? y : x;
        x = hi;
        y = lo;
    }

    // Pushes the entered children of a node nearest last, so that the nearest is walked first,
    // and returns the nearest.
    RT_BVH_INLINE static Entry sortEntered(Entry* stack, int& top, Entry* hit, int n)
    {
        if (n == 2) {
            // The most common count, without a branch on the distances (mispredicted half the
            // time): the walk is about a tenth faster for it.
            const bool swap = hit[0].enter < hit[1].enter;
            stack[top++] = swap ? hit[1] : hit[0];
            return swap ? hit[0] : hit[1];
        }
        if (std::is_same_v<real, float> && (n == 3 || n == 4)) {
            // Sorting networks on keys that order as the distances do, compared and exchanged with
            // selects: no branch on the distances either (float only: the key holds its bits).
            std::uint64_t k[4];
            for (int i = 0; i < 4; ++i) k[i] = i < n ? sortKey(hit[i]) : 0;
            order2(k[0], k[1]);
            order2(k[2], k[3]);
            order2(k[0], k[2]);
            order2(k[1], k[3]);
            order2(k[1], k[2]);
            for (int i = 0; i < n - 1; ++i) stack[top++] = fromKey(k[i]);
            return fromKey(k[n - 1]);
        }
        // Insertion sort, farthest first: n <= kWidth.
        for (int i = 1; i < n; ++i) {
            const Entry e = hit[i];
            int j = i;
            for (; j > 0 && hit[j - 1].enter < e.enter; --j) hit[j] = hit[j - 1];
            hit[j] = e;
        }
        for (int i = 0; i < n - 1; ++i) stack[top++] = hit[i];
        return hit[n - 1];
    }

    // The walk, nearest child first, with the box test of Boxes. Inlined into each closestHit*
    // (the AVX one into walkAvx), so that the AVX one is compiled for AVX as a whole.
    template <class Boxes, class Intersect>
    RT_BVH_INLINE bool walk(const Ray& ray, real tMax, Intersect& intersect, Found& found) const
    {
        if (nodes_.empty()) return false;
        const Boxes boxes(ray);
        Best<Intersect> best{intersect, tMax};
        Entry stack[kStackSize];
        int top = 0;
        const std::uint32_t* order = inLeafOrder_ ? nullptr : order_.data();
        Entry next{0, -std::numeric_limits<real>::infinity()};
        for (;;) {
            if (isLeaf(next.ref)) {
                best.leaf(order, next.ref);
            } else {
                const Node& node = nodes_[next.ref];
                alignas(32) real enters[kWidth];
                unsigned mask = boxes.test(node, best.t, enters);
                if (mask != 0) {
                    if ((mask & (mask - 1)) == 0) {
                        const int i = lowestBit(mask);
                        next = Entry{node.child[i], enters[i]};
                        continue;
                    }
                    Entry hit[kWidth];
                    int n = 0;
                    for (; mask != 0; mask &= mask - 1) {
                        const int i = lowestBit(mask);
                        hit[n++] = Entry{node.child[i], enters[i]};
                        // The children waiting on the stack are fetched from memory meanwhile.
                        if (!isLeaf(node.child[i])) prefetch(nodes_[node.child[i]]);
                    }
                    next = sortEntered(stack, top, hit, n);
                    continue;
                }
            }
            for (;;) {
                if (top == 0) return best.result(found);
                next = stack[--top];
                if (next.enter <= widenUp(best.t)) break;
            }
        }
    }
};

}  // namespace rt
