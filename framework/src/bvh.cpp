#include "rt/bvh.hpp"

#include <algorithm>
#include <numeric>

namespace rt {

namespace {

constexpr std::uint32_t kLeafSize = 4;
constexpr int kBins = 16;

struct Builder {
    const std::vector<Triangle>& triangles;
    std::vector<Aabb> boxes;
    std::vector<vec3> centroids;
    std::vector<std::uint32_t>& order;
    std::vector<Bvh::Node>& nodes;

    Aabb bounds(std::uint32_t first, std::uint32_t count) const
    {
        Aabb b;
        for (std::uint32_t i = first; i < first + count; ++i) b.grow(boxes[order[i]]);
        return b;
    }

    static real area(const Aabb& b)
    {
        const vec3 e = glm::max(b.hi - b.lo, vec3(0));
        return e.x * e.y + e.y * e.z + e.z * e.x;
    }

    // Binned surface-area heuristic: split where the two halves' areas times counts are least.
    // Falls back to the median of the widest axis when the centroids coincide.
    std::uint32_t split(std::uint32_t first, std::uint32_t count)
    {
        Aabb cbox;
        for (std::uint32_t i = first; i < first + count; ++i) cbox.grow(centroids[order[i]]);
        const vec3 extent = cbox.hi - cbox.lo;
        int axis = 0;
        if (extent.y > extent[axis]) axis = 1;
        if (extent.z > extent[axis]) axis = 2;
        const std::uint32_t mid = first + count / 2;
        if (!(extent[axis] > real(0))) return mid;

        Aabb binBox[kBins];
        std::uint32_t binCount[kBins] = {};
        const real scale = real(kBins) / extent[axis];
        auto binOf = [&](std::uint32_t tri) {
            const int b = int((centroids[tri][axis] - cbox.lo[axis]) * scale);
            return std::clamp(b, 0, kBins - 1);
        };
        for (std::uint32_t i = first; i < first + count; ++i) {
            const int b = binOf(order[i]);
            binBox[b].grow(boxes[order[i]]);
            ++binCount[b];
        }
        real bestCost = std::numeric_limits<real>::infinity();
        int bestBin = -1;
        for (int s = 1; s < kBins; ++s) {
            Aabb l, r;
            std::uint32_t nl = 0, nr = 0;
            for (int b = 0; b < s; ++b) { if (binCount[b]) l.grow(binBox[b]); nl += binCount[b]; }
            for (int b = s; b < kBins; ++b) { if (binCount[b]) r.grow(binBox[b]); nr += binCount[b]; }
            if (nl == 0 || nr == 0) continue;
            const real cost = area(l) * real(nl) + area(r) * real(nr);
            if (cost < bestCost) { bestCost = cost; bestBin = s; }
        }
        if (bestBin < 0) return mid;
        const auto it = std::partition(order.begin() + first, order.begin() + first + count,
                                       [&](std::uint32_t tri) { return binOf(tri) < bestBin; });
        const auto cut = std::uint32_t(it - order.begin());
        return (cut == first || cut == first + count) ? mid : cut;
    }

    void build(std::uint32_t nodeIndex, std::uint32_t first, std::uint32_t count)
    {
        nodes[nodeIndex].box = bounds(first, count);
        if (count <= kLeafSize) {
            nodes[nodeIndex].first = first;
            nodes[nodeIndex].count = count;
            return;
        }
        std::uint32_t cut = split(first, count);
        if (cut == first + count / 2) {
            // Median split: order by centroid along the widest axis first.
            const vec3 e = nodes[nodeIndex].box.hi - nodes[nodeIndex].box.lo;
            int axis = 0;
            if (e.y > e[axis]) axis = 1;
            if (e.z > e[axis]) axis = 2;
            std::nth_element(order.begin() + first, order.begin() + cut, order.begin() + first + count,
                             [&](std::uint32_t a, std::uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
        }
        const auto left = std::uint32_t(nodes.size());
        nodes.emplace_back();
        nodes.emplace_back();
        nodes[nodeIndex].first = left;
        nodes[nodeIndex].count = 0;
        build(left, first, cut - first);
        build(left + 1, cut, first + count - cut);
    }
};

}  // namespace

Bvh::Bvh(const std::vector<Triangle>& triangles)
{
    if (triangles.empty()) return;
    order_.resize(triangles.size());
    std::iota(order_.begin(), order_.end(), 0u);
    Builder b{triangles, {}, {}, order_, nodes_};
    b.boxes.resize(triangles.size());
    b.centroids.resize(triangles.size());
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        for (const vec3& p : triangles[i].p) b.boxes[i].grow(p);
        b.centroids[i] = (triangles[i].p[0] + triangles[i].p[1] + triangles[i].p[2]) / real(3);
    }
    nodes_.reserve(2 * triangles.size());
    nodes_.emplace_back();
    b.build(0, 0, std::uint32_t(triangles.size()));
}

}  // namespace rt
