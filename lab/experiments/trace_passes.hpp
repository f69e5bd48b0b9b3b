#pragma once
// The closest-hit query over every ray of a flattened scene, as timing passes: with the lab's
// BVH traversal and a variant, or with Embree. Shared by the scene and mesh-size experiments.
#include <functional>
#include <vector>

#include "embree_scene.hpp"
#include "rt/schedule.hpp"
#include "scene_trace.hpp"

namespace rt::lab {

// Calls trace(i) for i in [0, count), on `threads` threads in chunks of 256.
inline void forEachRay(std::size_t count, int threads, const std::function<void(std::size_t)>& trace)
{
    const int chunks = int((count + 255) / 256);
    forEachBand(chunks, BandOptions{threads, 1}, [&](int begin, int end) {
        const std::size_t last = std::min(count, std::size_t(end) * 256);
        for (std::size_t i = std::size_t(begin) * 256; i < last; ++i) trace(i);
    });
}

// Mrays/s of the closest-hit query alone (no shading), with the BVH or brute force.
template <class T, class SphereFn, class TriangleFn>
std::function<void()> tracePass(const FlatScene& f, const SceneT<T>& s, SphereFn sf, TriangleFn tf, int threads,
                                std::vector<int>& sink)
{
    return [&f, &s, sf, tf, threads, &sink] {
        forEachRay(f.rays.size(), threads, [&](std::size_t i) {
            if (closestHit(f, s, i, true, sf, tf).object == -2) sink[0]++;  // never: keeps the query
        });
    };
}

inline std::function<void()> embreePass(const FlatScene& f, const EmbreeScene& embree, int threads, std::vector<int>& sink)
{
    return [&f, &embree, threads, &sink] {
        forEachRay(f.rays.size(), threads, [&](std::size_t i) {
            if (embree.closestHit(f.rays[i]).has_value() && i == std::size_t(-1)) sink[0]++;
        });
    };
}

}  // namespace rt::lab
