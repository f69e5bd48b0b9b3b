// rt-grade-worker: the one program of a graded tree that the grader runs. It is linked with the
// tree (submission, solution, a mistake) and nothing of the grader, and runs in a sandboxed child.
//
//   rt-grade-worker render SCENE OUT [--threads N] [--cpu-seconds S]
//                                                    render SCENE, write OUT as a raw float image
//                                                    and OUT.ids, the kind of object each pixel shows;
//                                                    SIGXCPU after S seconds of CPU time
//   rt-grade-worker serve                            answer intersection queries: fd 0 in, fd 3 out
//
// It links no OpenImageIO, so that a child starts in milliseconds. The grader trusts only the
// image file it asked for and the answers on fd 3; whatever the tree prints goes to a capped log.
#include <cerrno>
#include <cmath>
#include <csignal>
#include <ctime>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>
#include <unistd.h>

#include "rt/schedule.hpp"
#include "rt/trace.hpp"
#include "worker_protocol.hpp"

namespace {

using namespace rt;
namespace proto = rt::grading::protocol;

// Moves `size` bytes through fd with op (::read or ::write), across short transfers and EINTR.
template <class Op, class Byte>
bool transferAll(Op op, int fd, Byte* p, std::size_t size)
{
    while (size > 0) {
        const ssize_t n = op(fd, p, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        p += n;
        size -= std::size_t(n);
    }
    return true;
}

bool readAll(int fd, void* data, std::size_t size) { return transferAll(::read, fd, static_cast<char*>(data), size); }

bool writeAll(int fd, const void* data, std::size_t size)
{
    return transferAll(::write, fd, static_cast<const char*>(data), size);
}

vec3 toVec(const double* d) { return vec3(real(d[0]), real(d[1]), real(d[2])); }

int serve()
{
    std::vector<double> in;
    std::vector<proto::Answer> out;
    for (;;) {
        proto::RequestHeader header{};
        if (!readAll(0, &header, sizeof header)) return 0;  // the grader closed the pipe: done
        if (header.magic != proto::kRequestMagic || header.count > proto::kMaxBatch) {
            std::fprintf(stderr, "rt-grade-worker: bad request\n");
            return 2;
        }
        const std::size_t per = header.kind == proto::kSphere ? proto::kSphereDoubles : proto::kTriangleDoubles;
        in.resize(per * header.count);
        if (!readAll(0, in.data(), in.size() * sizeof(double))) return 2;
        out.assign(header.count, proto::Answer{});
        for (std::uint32_t i = 0; i < header.count; ++i) {
            const double* d = in.data() + per * i;
            const Ray ray{toVec(d), toVec(d + 3)};
            std::optional<real> t;
            if (header.kind == proto::kSphere) {
                t = intersectSphere(ray, Sphere{toVec(d + 6), real(d[9])});
            } else {
                t = intersectTriangle(ray, Triangle{{toVec(d + 6), toVec(d + 9), toVec(d + 12)}});
            }
            out[i].hit = t ? 1 : 0;
            out[i].t = t ? double(*t) : 0.0;
        }
        const proto::ReplyHeader reply{proto::kReplyMagic, header.count};
        if (!writeAll(proto::kReplyFd, &reply, sizeof reply)) return 2;
        if (!writeAll(proto::kReplyFd, out.data(), out.size() * sizeof(proto::Answer))) return 2;
    }
}

bool load(const std::string& scenePath, Scene& scene)
{
    try {
        scene = loadScene(scenePath);
        return true;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return false;
    }
}

// What each pixel's primary ray meets first, by the tree's own closestHit: the grader tells by it
// which routine a differing pixel is the work of.
std::vector<std::uint8_t> objectKinds(const Scene& scene, int threads)
{
    std::vector<std::uint8_t> kinds(std::size_t(scene.width) * std::size_t(scene.height), proto::kNothing);
    BandOptions options;
    options.threads = threads;
    forEachBand(scene.height, options, [&](int begin, int end) {
        for (int y = begin; y < end; ++y)
            for (int x = 0; x < scene.width; ++x) {
                const std::optional<Hit> hit = closestHit(scene, primaryRay(scene, x, y));
                if (!hit) continue;
                kinds[std::size_t(y) * std::size_t(scene.width) + std::size_t(x)] =
                    hit->object.kind == ObjectId::Kind::Sphere     ? proto::kSphereKind
                    : hit->object.kind == ObjectId::Kind::Triangle ? proto::kTriangleKind
                                                                   : proto::kMeshKind;
            }
    });
    return kinds;
}

// The grader's limit on a render's CPU time, all threads together, to the hundredth of a second:
// the RLIMIT_CPU it sets as well counts whole seconds. A tree could disarm this timer; it cannot
// lift the rlimit, which then stops it a second or two later.
void limitCpu(double seconds)
{
    sigevent event{};
    event.sigev_notify = SIGEV_SIGNAL;
    event.sigev_signo = SIGXCPU;
    timer_t timer;
    if (::timer_create(CLOCK_PROCESS_CPUTIME_ID, &event, &timer) != 0) return;
    itimerspec when{};
    when.it_value.tv_sec = std::time_t(seconds);
    when.it_value.tv_nsec = long((seconds - std::floor(seconds)) * 1e9);
    ::timer_settime(timer, 0, &when, nullptr);
}

int renderScene(const std::string& scenePath, const std::string& outPath, int threads)
{
    Scene scene;
    if (!load(scenePath, scene)) return 2;
    Image image(scene.width, scene.height, Color(scene.background));
    BandOptions options;
    options.threads = threads;
    forEachBand(scene.height, options, [&](int begin, int end) { render(scene, image, begin, end); });
    const std::vector<std::uint8_t> kinds = objectKinds(scene, threads);

    std::FILE* f = std::fopen(outPath.c_str(), "wb");
    if (!f) {
        std::fprintf(stderr, "error: cannot write %s: %s\n", outPath.c_str(), std::strerror(errno));
        return 3;
    }
    const proto::ImageHeader header{proto::kImageMagic, std::int32_t(image.width()), std::int32_t(image.height())};
    bool ok = std::fwrite(&header, sizeof header, 1, f) == 1;
    ok = ok && std::fwrite(image.pixels().data(), sizeof(Color), image.pixels().size(), f) == image.pixels().size();
    ok = (std::fclose(f) == 0) && ok;
    if (ok) {
        std::FILE* ids = std::fopen((outPath + ".ids").c_str(), "wb");
        ok = ids && std::fwrite(kinds.data(), 1, kinds.size(), ids) == kinds.size();
        ok = ids && (std::fclose(ids) == 0) && ok;
    }
    if (!ok) {
        std::fprintf(stderr, "error: writing %s failed\n", outPath.c_str());
        return 3;
    }
    return 0;
}

}  // namespace

int rtGradeWorkerMain(int argc, char** argv)
{
    const std::vector<std::string> args(argv + 1, argv + argc);
    try {
        if (args.size() == 1 && args[0] == "serve") return serve();
        if (args.size() >= 3 && args.size() % 2 == 1 && args[0] == "render") {
            int threads = 1;
            for (std::size_t i = 3; i < args.size(); i += 2) {
                if (args[i] == "--threads") threads = std::stoi(args[i + 1]);
                else if (args[i] == "--cpu-seconds") limitCpu(std::stod(args[i + 1]));
                else throw std::invalid_argument("render: unknown option " + args[i]);
            }
            return renderScene(args[1], args[2], threads);
        }
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "error: out of memory\n");
        return rt::grading::protocol::kExitOutOfMemory;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 4;
    }
    std::fprintf(stderr, "usage: rt-grade-worker render SCENE OUT [--threads N] [--cpu-seconds S] | serve\n");
    return 1;
}
