// rt-preview-server: the process that runs a tree's code for the preview, so that a tree that
// crashes or never returns costs this process and never the window.
//
//   rt-preview-server MODULE SOCKET_FD SHARED_FD
//
// Loads the tree module, then answers the requests of render_protocol.hpp on the socket one at
// a time: Load a scene, Render a frame (row by row on worker threads, through the same
// rt::forEachBand as ./rt render, each row's pixels into the shared memory as soon as it is
// done), Probe a pixel. Exits when the socket closes.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <dlfcn.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <unistd.h>

#include "render_protocol.hpp"
#include "rt/image.hpp"
#include "rt/schedule.hpp"

namespace proto = rt::preview::protocol;

namespace {

proto::Shared* shared = nullptr;
std::size_t mappedBytes = 0;
int sharedFd = -1;
thread_local int mySite = -1;
thread_local std::uint32_t mySiteFrame = 0;

// Says which thread took the signal, then dies of it: the window reads the rest from the
// thread's call site. Only async-signal-safe work here.
void onFatalSignal(int signal)
{
    if (shared) shared->crashedSite.store(mySite);
    std::signal(signal, SIG_DFL);
    std::raise(signal);
}

bool mapShared(std::size_t bytes)
{
    return bytes <= mappedBytes || proto::remap(sharedFd, bytes, &shared, &mappedBytes);
}

void copyText(const std::string& text, char* out, std::size_t size) { std::snprintf(out, size, "%s", text.c_str()); }

struct Cancelled {};

class Server {
public:
    Server(const RtTreeModuleApi& api, int socket) : api_(api), socket_(socket) {}

    int run()
    {
        proto::Request request{};
        for (;;) {
            const ssize_t n = ::recv(socket_, &request, sizeof request, 0);
            if (n == 0) return 0;  // the window is gone
            if (n != ssize_t(sizeof request)) return n < 0 ? 1 : 2;
            proto::Reply reply{};
            reply.kind = request.kind;
            reply.frame = request.frame;
            switch (request.kind) {
            case proto::Kind::Load: load(request, reply); break;
            case proto::Kind::Render: render(request, reply); break;
            case proto::Kind::Probe: probe(request, reply); break;
            default: reply.status = proto::kFailed; copyText("unknown request", reply.message, sizeof reply.message);
            }
            if (::send(socket_, &reply, sizeof reply, MSG_NOSIGNAL) != ssize_t(sizeof reply)) return 0;
        }
    }

private:
    // Every time: the shared memory may have been mapped again (a larger frame) since.
    void bindSite(std::uint32_t frame)
    {
        if (mySite < 0 || mySiteFrame != frame) {
            mySite = std::min(proto::kSites - 1, shared->sitesUsed.fetch_add(1));
            mySiteFrame = frame;
        }
        api_.recordCalls(&shared->sites[mySite]);
    }

    void resetSites()
    {
        shared->sitesUsed.store(0);
        shared->crashedSite.store(-1);
        for (RtCallSite& s : shared->sites) {
            s.routine = s.outer = RT_ROUTINE_NONE;
            s.pixx = s.pixy = s.object = s.mesh = -1;
        }
    }

    void load(const proto::Request& request, proto::Reply& reply)
    {
        resetSites();
        bindSite(0);
        if (scene_) api_.freeScene(scene_);
        scene_ = api_.loadScene(request.path, reply.message, int(sizeof reply.message));
        if (!scene_) {
            reply.status = proto::kFailed;
            return;
        }
        api_.describeScene(scene_, &reply.info);
        reply.status = proto::kOk;
    }

    void render(const proto::Request& request, proto::Reply& reply)
    {
        if (!scene_) {
            reply.status = proto::kFailed;
            copyText("no scene is loaded", reply.message, sizeof reply.message);
            return;
        }
        if (request.height > proto::kMaxRows || !mapShared(request.sharedBytes) ||
            proto::sharedBytes(request.width, request.height) > mappedBytes) {
            reply.status = proto::kFailed;
            copyText("the frame does not fit the shared memory", reply.message, sizeof reply.message);
            return;
        }
        const std::uint32_t frame = request.frame;
        if (shared->cancelFrame.load() >= frame) {
            reply.status = proto::kCancelled;
            return;
        }
        resetSites();
        shared->width = request.width;
        shared->height = request.height;
        shared->rowsDone.store(0);
        shared->frame.store(frame);
        api_.setView(scene_, &request.camera, request.width, request.height);
        if (image_.width() != request.width || image_.height() != request.height)
            image_ = rt::Image(request.width, request.height);
        float* out = proto::pixels(shared);
        const std::size_t rowFloats = std::size_t(request.width) * 3;
        const auto start = std::chrono::steady_clock::now();
        rt::BandOptions options;
        options.threads = request.threads;
        std::string error;
        try {
            // A row at a time: the window shows every finished row, and a cancelled frame stops
            // within a row.
            rt::forEachBand(request.height, options, [&](int rowBegin, int rowEnd) {
                bindSite(frame);
                for (int y = rowBegin; y < rowEnd; ++y) {
                    if (shared->cancelFrame.load(std::memory_order_relaxed) >= frame) throw Cancelled{};
                    char message[512] = "";
                    if (api_.render(scene_, &image_, y, y + 1, message, sizeof message) != 0)
                        throw std::runtime_error(message);
                    std::memcpy(out + std::size_t(y) * rowFloats, &image_.pixels()[std::size_t(y) * std::size_t(request.width)],
                                rowFloats * sizeof(float));
                    shared->rowFrame[y].store(frame, std::memory_order_release);
                    shared->rowsDone.fetch_add(1, std::memory_order_relaxed);
                }
            });
            reply.status = proto::kOk;
        } catch (const Cancelled&) {
            reply.status = proto::kCancelled;
        } catch (const std::exception& e) {
            reply.status = proto::kFailed;
            copyText(e.what(), reply.message, sizeof reply.message);
        }
        reply.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }

    void probe(const proto::Request& request, proto::Reply& reply)
    {
        if (!scene_) {
            reply.status = proto::kFailed;
            copyText("no scene is loaded", reply.message, sizeof reply.message);
            return;
        }
        resetSites();
        bindSite(0);
        api_.setView(scene_, &request.camera, request.width, request.height);
        reply.status = api_.probe(scene_, request.pixx, request.pixy, &reply.probe, reply.message, int(sizeof reply.message)) == 0
                           ? proto::kOk
                           : proto::kFailed;
    }

    const RtTreeModuleApi& api_;
    int socket_;
    void* scene_ = nullptr;
    rt::Image image_;
};

}  // namespace

int main(int argc, char** argv)
{
    if (argc != 4) {
        std::fprintf(stderr, "rt-preview-server: started by rt-preview, as rt-preview-server MODULE SOCKET_FD SHARED_FD\n");
        return 1;
    }
    const int socket = std::atoi(argv[2]);
    sharedFd = std::atoi(argv[3]);
    if (!mapShared(proto::pixelsOffset()) || shared->magic != proto::kSharedMagic) {
        std::fprintf(stderr, "rt-preview-server: fd %s is not the preview's shared memory\n", argv[3]);
        return 1;
    }
    for (int signal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(signal, onFatalSignal);
    void* handle = ::dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        std::fprintf(stderr, "rt-preview-server: cannot load %s: %s\n", argv[1], ::dlerror());
        return 3;
    }
    auto entry = reinterpret_cast<RtTreeModuleEntry>(::dlsym(handle, RT_TREE_MODULE_SYMBOL));
    const RtTreeModuleApi* api = entry ? entry() : nullptr;
    if (!api || api->abi != RT_TREE_MODULE_ABI) {
        std::fprintf(stderr, "rt-preview-server: %s is not a tree module of this kit (rebuild it)\n", argv[1]);
        return 3;
    }
    return Server(*api, socket).run();
}
