#pragma once
// What the window and its render server (render_server.cpp) exchange. Requests and replies are
// fixed-size messages on a SOCK_SEQPACKET socket; the pixels and the progress are in memory
// both map (a memfd), so that the window shows each row as soon as it is done and can still
// read where the server was when it crashed or hung.
#include <atomic>
#include <cstddef>
#include <cstdint>

#include <sys/mman.h>

#include "tree_module.h"

namespace rt::preview::protocol {

inline constexpr std::uint32_t kSharedMagic = 0x53565052;  // "RPVS"
inline constexpr int kSites = 64;         // worker threads that record their calls
inline constexpr int kMaxRows = 8192;

enum class Kind : std::uint32_t { Load = 1, Render = 2, Probe = 3 };
enum Status : std::int32_t { kOk = 0, kFailed = 1, kCancelled = 2 };

struct Request {
    Kind kind;
    std::uint32_t frame;     // Render: this frame's number, rising
    RtCameraState camera;    // Render, Probe
    std::int32_t width, height, threads;
    std::int32_t pixx, pixy; // Probe
    std::uint64_t sharedBytes;  // Render: the shared memory's size now (it may have grown)
    char path[4096];         // Load: the scene file
};

struct Reply {
    Kind kind;
    std::uint32_t frame;
    std::int32_t status;
    double seconds;          // Render: the time of the frame in the server
    RtSceneInfo info;        // Load
    RtPixelProbe probe;      // Probe
    char message[2048];      // kFailed: why
};

// The start of the shared memory; the rows' pixels (RGB floats, row 0 at the top, `width`
// floats * 3 a row) follow at pixelsOffset().
struct Shared {
    std::uint32_t magic;
    std::atomic<std::uint32_t> cancelFrame;  // window -> server: abandon frames up to this one
    std::atomic<std::uint32_t> frame;        // the frame the server renders now
    std::atomic<std::uint32_t> rowsDone;     // of that frame
    std::atomic<std::int32_t> crashedSite;   // the site of the thread that took a fatal signal, or -1
    std::atomic<std::int32_t> sitesUsed;
    std::int32_t width, height;              // of the frame
    RtCallSite sites[kSites];
    std::atomic<std::uint32_t> rowFrame[kMaxRows];  // the frame each row's pixels are of
};

inline constexpr std::size_t pixelsOffset() { return (sizeof(Shared) + 63) / 64 * 64; }
inline constexpr std::size_t sharedBytes(int width, int height)
{
    return pixelsOffset() + std::size_t(width) * std::size_t(height) * 3 * sizeof(float);
}
// Maps the first `bytes` of the shared memory again, larger, in place of the mapping `*shared`
// of `*mapped` bytes (none when null). The window grows the memory for a larger frame and the
// server follows it. False, with the old mapping kept, when mmap fails.
inline bool remap(int fd, std::size_t bytes, Shared** shared, std::size_t* mapped)
{
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) return false;
    if (*shared) ::munmap(*shared, *mapped);
    *shared = static_cast<Shared*>(p);
    *mapped = bytes;
    return true;
}

// A request about the view: a frame or a pixel, of an image of width x height seen by camera.
inline Request viewRequest(Kind kind, const RtCameraState& camera, int width, int height)
{
    Request request{};
    request.kind = kind;
    request.camera = camera;
    request.width = width;
    request.height = height;
    return request;
}

inline float* pixels(Shared* shared)
{
    return reinterpret_cast<float*>(reinterpret_cast<char*>(shared) + pixelsOffset());
}

// The tree routine an RT_ROUTINE_* names.
inline const char* routineName(int routine)
{
    switch (routine) {
    case RT_ROUTINE_LOAD_SCENE: return "loadScene";
    case RT_ROUTINE_RENDER: return "render";
    case RT_ROUTINE_TRACE_RAY: return "traceRay";
    case RT_ROUTINE_CLOSEST_HIT: return "closestHit";
    case RT_ROUTINE_PRIMARY_RAY: return "primaryRay";
    case RT_ROUTINE_INTERSECT_SPHERE: return "intersectSphere";
    case RT_ROUTINE_INTERSECT_TRIANGLE: return "intersectTriangle";
    default: return nullptr;
    }
}

}  // namespace rt::preview::protocol
