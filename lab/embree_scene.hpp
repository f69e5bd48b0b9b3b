#pragma once
// Embree (4 where installed, else 3) as the bar: the same triangles, traced with rtcIntersect1 one
// ray at a time, as the framework's BVH is.
#include <cstdint>
#include <optional>
#include <vector>

#include "rt/geometry.hpp"
#include "rt/ray.hpp"

namespace rt::lab {

// The version of Embree the lab was built with, e.g. "4.3.3".
const char* embreeVersion();

struct EmbreeHit {
    std::uint32_t primitive;
    float t;
};

class EmbreeScene {
public:
    // Throws std::runtime_error naming Embree's error when the device or the scene fails.
    explicit EmbreeScene(const std::vector<Triangle>& triangles);
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    std::optional<EmbreeHit> closestHit(const Ray& ray) const;

private:
    void* device_ = nullptr;  // RTCDevice
    void* scene_ = nullptr;   // RTCScene
};

}  // namespace rt::lab
