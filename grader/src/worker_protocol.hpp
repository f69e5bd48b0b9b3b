#pragma once
// What the grader and its worker (worker.cpp) exchange: binary frames of plain values, so that
// a number crosses exactly (the worker's float or double is widened to double).
#include <cstdint>

namespace rt::grading::protocol {

inline constexpr std::uint32_t kRequestMagic = 0x51475452;  // "RTGQ"
inline constexpr std::uint32_t kReplyMagic = 0x41475452;    // "RTGA"
inline constexpr std::uint32_t kImageMagic = 0x49475452;    // "RTGI"
inline constexpr std::uint32_t kSphere = 1;
inline constexpr std::uint32_t kTriangle = 2;
inline constexpr std::uint32_t kMaxBatch = 1u << 16;
inline constexpr int kReplyFd = 3;  // answers go here, not to stdout, which the tree may print on
inline constexpr int kExitOutOfMemory = 5;  // the worker's exit status when an allocation failed

// A request: header, then count records of doubles: the ray (origin, direction), then the sphere
// (centre, radius) or the triangle (p0, p1, p2).
struct RequestHeader {
    std::uint32_t magic;
    std::uint32_t kind;
    std::uint32_t count;
    std::uint32_t pad;
};
inline constexpr std::uint32_t kSphereDoubles = 10;
inline constexpr std::uint32_t kTriangleDoubles = 15;

struct ReplyHeader {
    std::uint32_t magic;
    std::uint32_t count;
};

struct Answer {
    std::uint64_t hit;  // 0 or 1; 64 bits so that the struct has no padding
    double t;
};

// Beside a rendered image, OUT.ids: width * height bytes, row 0 at the top, the kind of object
// each pixel's primary ray meets first.
inline constexpr std::uint8_t kNothing = 0;
inline constexpr std::uint8_t kSphereKind = 1;
inline constexpr std::uint8_t kTriangleKind = 2;  // a free triangle
inline constexpr std::uint8_t kMeshKind = 3;      // a mesh's triangle

// A rendered image: header, then width * height RGB floats, row 0 at the top.
struct ImageHeader {
    std::uint32_t magic;
    std::int32_t width;
    std::int32_t height;
};

}  // namespace rt::grading::protocol
