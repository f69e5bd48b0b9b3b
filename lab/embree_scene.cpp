#include "embree_scene.hpp"

#include <limits>
#include <stdexcept>
#include <string>

// Embree 4 where it is installed (Debian 13, Ubuntu 24.04), else Embree 3 (Debian 12, Ubuntu 22.04):
// lab/CMakeLists.txt says which it found. The calls differ in the intersection context only.
#if RT_EMBREE_MAJOR >= 4
#include <embree4/rtcore.h>
#else
#include <embree3/rtcore.h>
#endif

namespace rt::lab {

namespace {

std::string errorName(RTCError e)
{
    switch (e) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "unknown error";
    }
}

void check(RTCDevice device, const char* step)
{
    const RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE) throw std::runtime_error(std::string("Embree: ") + step + ": " + errorName(e));
}

}  // namespace

const char* embreeVersion()
{
    return RTC_VERSION_STRING;
}

EmbreeScene::EmbreeScene(const std::vector<Triangle>& triangles)
{
    RTCDevice device = rtcNewDevice(nullptr);
    if (!device) throw std::runtime_error("Embree: rtcNewDevice failed: " + errorName(rtcGetDeviceError(nullptr)));
    device_ = device;
    RTCScene scene = rtcNewScene(device);
    scene_ = scene;
    check(device, "rtcNewScene");

    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * triangles.size()));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangles.size()));
    check(device, "rtcSetNewGeometryBuffer");
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        for (int k = 0; k < 3; ++k) {
            for (int a = 0; a < 3; ++a) vertices[9 * i + 3 * k + a] = float(triangles[i].p[k][a]);
            indices[3 * i + k] = unsigned(3 * i + k);
        }
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene);
    check(device, "rtcCommitScene");
}

EmbreeScene::~EmbreeScene()
{
    if (scene_) rtcReleaseScene(static_cast<RTCScene>(scene_));
    if (device_) rtcReleaseDevice(static_cast<RTCDevice>(device_));
}

std::optional<EmbreeHit> EmbreeScene::closestHit(const Ray& ray) const
{
    RTCRayHit rh;
    rh.ray.org_x = float(ray.origin.x);
    rh.ray.org_y = float(ray.origin.y);
    rh.ray.org_z = float(ray.origin.z);
    rh.ray.dir_x = float(ray.direction.x);
    rh.ray.dir_y = float(ray.direction.y);
    rh.ray.dir_z = float(ray.direction.z);
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
#if RTC_VERSION_MAJOR >= 4
    // Embree 4: the context is optional (the default: closest hit, no filter), its arguments too.
    rtcIntersect1(static_cast<RTCScene>(scene_), &rh);
#else
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rtcIntersect1(static_cast<RTCScene>(scene_), &context, &rh);
#endif
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    return EmbreeHit{rh.hit.primID, rh.ray.tfar};
}

}  // namespace rt::lab
