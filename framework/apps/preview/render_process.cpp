#include "render_process.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "render_protocol.hpp"

namespace rt::preview {

namespace fs = std::filesystem;
namespace proto = protocol;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string signalName(int signal)
{
    const char* abbrev = ::sigabbrev_np(signal);
    const char* description = ::strsignal(signal);
    return std::string(abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(signal)) + " (" +
           (description ? description : "?") + ")";
}

double dot3(const double a[3], const float b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

RenderProcess::RenderProcess(fs::path server, std::string label) : server_(std::move(server)), label_(std::move(label)) {}

RenderProcess::~RenderProcess()
{
    stop();
    if (shared_) ::munmap(shared_, sharedBytes_);
    if (sharedFd_ >= 0) ::close(sharedFd_);
}

void RenderProcess::setModule(const fs::path& module)
{
    stop();
    module_ = module;
    state_ = State::Idle;
    failure_.clear();
    failureKind_.clear();
}

void RenderProcess::setScene(const fs::path& scene, const std::string& sceneName)
{
    scene_ = scene;
    sceneName_ = sceneName;
    sceneLoaded_ = false;
    loadError_.clear();
    if (pid_ >= 0) sendLoad();
}

void RenderProcess::preload()
{
    if (!module_.empty() && !scene_.empty()) ensureChild();
}

bool RenderProcess::growShared(std::size_t bytes)
{
    if (bytes <= sharedBytes_) return true;
    bytes = std::max(bytes, proto::sharedBytes(512, 512));
    if (::ftruncate(sharedFd_, off_t(bytes)) != 0) return false;
    return proto::remap(sharedFd_, bytes, &shared_, &sharedBytes_);
}

bool RenderProcess::ensureChild()
{
    if (pid_ >= 0) return true;
    if (module_.empty()) {
        fail("building", label_ + " is not built yet");
        return false;
    }
    if (sharedFd_ < 0) {
        sharedFd_ = ::memfd_create("rt-preview-frame", MFD_CLOEXEC);
        if (sharedFd_ < 0 || !growShared(proto::sharedBytes(512, 512))) {
            fail("failed", std::string("cannot make shared memory for the render server: ") + std::strerror(errno));
            return false;
        }
        shared_->magic = proto::kSharedMagic;
    }
    // Frames before the one asked for now (frame_) are over.
    shared_->cancelFrame.store(frame_ > 0 ? frame_ - 1 : 0);
    shared_->frame.store(0);
    shared_->crashedSite.store(-1);
    shared_->sitesUsed.store(0);

    // The child loads a private copy of the module: a rebuild may rewrite the file meanwhile.
    char dirTemplate[] = "/tmp/rt-preview-XXXXXX";
    if (!::mkdtemp(dirTemplate)) {
        fail("failed", "cannot make a temporary folder in /tmp");
        return false;
    }
    moduleCopyDir_ = dirTemplate;
    const fs::path copy = moduleCopyDir_ / module_.filename();
    std::error_code ec;
    fs::copy_file(module_, copy, ec);
    if (ec) {
        fail("failed", "cannot copy " + module_.string() + ": " + ec.message());
        fs::remove_all(moduleCopyDir_, ec);
        return false;
    }

    int sockets[2];
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sockets) != 0) {
        fail("failed", std::string("cannot make a socket for the render server: ") + std::strerror(errno));
        return false;
    }
    const std::string serverPath = server_.string(), modulePath = copy.string();
    const std::string socketArg = std::to_string(sockets[1]), sharedArg = std::to_string(sharedFd_);
    const pid_t pid = ::fork();
    if (pid == 0) {
        // Only async-signal-safe calls between fork and exec.
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // the window gone, for whatever reason: so is the server
        ::fcntl(sockets[1], F_SETFD, 0);
        ::fcntl(sharedFd_, F_SETFD, 0);
        char* argv[] = {const_cast<char*>(serverPath.c_str()), const_cast<char*>(modulePath.c_str()),
                        const_cast<char*>(socketArg.c_str()), const_cast<char*>(sharedArg.c_str()), nullptr};
        ::execv(argv[0], argv);
        ::_exit(127);
    }
    ::close(sockets[1]);
    if (pid < 0) {
        ::close(sockets[0]);
        fail("failed", std::string("cannot start the render server: ") + std::strerror(errno));
        return false;
    }
    pid_ = pid;
    socket_ = sockets[0];
    outstanding_.clear();
    sceneLoaded_ = false;
    if (!scene_.empty()) sendLoad();
    return true;
}

bool RenderProcess::send(const proto::Request& request)
{
    if (pid_ < 0) return false;
    if (outstanding_.empty()) headStart_ = Clock::now();
    outstanding_.push_back(request.kind);
    // A full socket would block the window: the requests are few and small, so it never is.
    return ::send(socket_, &request, sizeof request, MSG_NOSIGNAL | MSG_DONTWAIT) == ssize_t(sizeof request);
}

void RenderProcess::sendLoad()
{
    proto::Request request{};
    request.kind = proto::Kind::Load;
    std::snprintf(request.path, sizeof request.path, "%s", scene_.c_str());
    send(request);
}

void RenderProcess::startFrame(const RtCameraState& camera, int width, int height, int threads)
{
    if (shared_) shared_->cancelFrame.store(frame_);
    ++frame_;
    width_ = width;
    height_ = height;
    camera_ = camera;
    rowTaken_.assign(std::size_t(std::max(0, height)), 0);
    start_ = Clock::now();
    renderSeconds_ = 0;
    failure_.clear();
    failureKind_.clear();
    state_ = State::Rendering;
    if (height > proto::kMaxRows) {
        fail("failed", "the preview renders at most " + std::to_string(proto::kMaxRows) + " rows");
        return;
    }
    if (!ensureChild()) return;
    if (!growShared(proto::sharedBytes(width, height))) {
        fail("failed", "cannot grow the shared memory to " + std::to_string(width) + "x" + std::to_string(height));
        return;
    }
    proto::Request request = proto::viewRequest(proto::Kind::Render, camera, width, height);
    request.frame = frame_;
    request.threads = threads;
    request.sharedBytes = sharedBytes_;
    send(request);
}

void RenderProcess::probe(const RtCameraState& camera, int width, int height, int pixx, int pixy)
{
    probeAnswer_.reset();
    probing_ = true;
    if (!ensureChild()) {
        probing_ = false;
        probeAnswer_ = ProbeAnswer{false, {}, failure_};
        return;
    }
    proto::Request request = proto::viewRequest(proto::Kind::Probe, camera, width, height);
    request.pixx = pixx;
    request.pixy = pixy;
    send(request);
}

void RenderProcess::handle(const proto::Reply& reply)
{
    if (!outstanding_.empty()) outstanding_.pop_front();
    headStart_ = Clock::now();
    switch (reply.kind) {
    case proto::Kind::Load: {
        std::error_code ec;
        if (!moduleCopyDir_.empty()) fs::remove_all(moduleCopyDir_, ec);  // the mapping outlives the file
        moduleCopyDir_.clear();
        sceneLoaded_ = reply.status == proto::kOk;
        if (!sceneLoaded_) {
            loadError_ = reply.message;
            fail("failed", label_ + " cannot load the scene: " + loadError_);
        }
        break;
    }
    case proto::Kind::Render:
        if (reply.frame != frame_ || state_ != State::Rendering) break;
        endSeconds_ = since(start_);
        if (reply.status == proto::kOk) {
            state_ = State::Done;
            renderSeconds_ = reply.seconds;
        } else if (reply.status == proto::kFailed) {
            fail("failed", label_ + ": " + (loadError_.empty() ? std::string(reply.message) : "cannot load the scene: " + loadError_));
        } else {
            state_ = State::Idle;
        }
        break;
    case proto::Kind::Probe:
        probing_ = false;
        probeAnswer_ = ProbeAnswer{reply.status == proto::kOk, reply.probe, reply.message};
        break;
    }
}

bool RenderProcess::poll()
{
    if (pid_ < 0) return false;
    bool changed = false;
    proto::Reply reply{};
    for (;;) {
        const ssize_t n = ::recv(socket_, &reply, sizeof reply, MSG_DONTWAIT);
        if (n == ssize_t(sizeof reply)) {
            handle(reply);
            changed = true;
            continue;
        }
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) break;
        // End of file or a broken socket: the server is gone; waitpid says how.
        int status = 0;
        ::waitpid(pid_, &status, 0);
        childDied(status);
        return true;
    }
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        childDied(status);
        return true;
    }
    // Loading is the framework's work (the meshes' BVHs), not the tree's: a big mesh may take a while.
    const double limit = !outstanding_.empty() && outstanding_.front() == proto::Kind::Load ? std::max(120.0, limitSeconds_) : limitSeconds_;
    if (!outstanding_.empty() && since(headStart_) > limit) {
        const bool rendering = outstanding_.front() == proto::Kind::Render;
        char limitText[32];
        std::snprintf(limitText, sizeof limitText, "%.1f s", limit);
        std::string text = "The tree's code ran for more than " + std::string(limitText) + " without finishing ";
        text += rendering ? "the frame" : outstanding_.front() == proto::Kind::Probe ? "the pixel inspection" : "loading the scene";
        text += ", so it was stopped.\n" + whereNow(-1, true);
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        closeChild();
        fail("hung", text);
        if (probing_) {
            probing_ = false;
            probeAnswer_ = ProbeAnswer{false, {}, "it did not finish in time"};
        }
        return true;
    }
    return changed;
}

bool RenderProcess::loadingScene() const { return !outstanding_.empty() && outstanding_.front() == proto::Kind::Load; }

void RenderProcess::waitFrame()
{
    while (state_ == State::Rendering) {
        if (pid_ < 0) {
            fail("failed", label_ + ": the render server is not running");
            return;
        }
        pollfd p{socket_, POLLIN, 0};
        ::poll(&p, 1, 20);
        poll();
    }
}

void RenderProcess::closeChild()
{
    if (socket_ >= 0) ::close(socket_);
    socket_ = -1;
    pid_ = -1;
    outstanding_.clear();
    sceneLoaded_ = false;
    std::error_code ec;
    if (!moduleCopyDir_.empty()) fs::remove_all(moduleCopyDir_, ec);
    moduleCopyDir_.clear();
}

void RenderProcess::childDied(int status)
{
    const bool busy = !outstanding_.empty();
    const proto::Kind doing = busy ? outstanding_.front() : proto::Kind::Render;
    closeChild();
    std::string text;
    if (WIFSIGNALED(status)) {
        const int site = shared_ ? shared_->crashedSite.load() : -1;
        text = "The tree's code crashed with " + signalName(WTERMSIG(status)) + ".\n" + whereNow(site, true);
    } else {
        text = "The render server of " + label_ + " exited with status " + std::to_string(WEXITSTATUS(status)) +
               (WEXITSTATUS(status) == 127 ? " (it could not be started)" : "") +
               " (did the tree call exit()?).\n" + whereNow(-1, true);
    }
    if (probing_) {
        probing_ = false;
        probeAnswer_ = ProbeAnswer{false, {}, "the tree's code crashed"};
    }
    if (busy || state_ == State::Rendering) {
        endSeconds_ = since(start_);
        fail(WIFSIGNALED(status) ? "crashed" : "exited", text);
    }
    (void)doing;
}

// Where the tree's code was: the call site of one thread, or of every busy thread.
std::string RenderProcess::whereNow(int site, bool all) const
{
    if (!shared_) return {};
    const int used = std::clamp(shared_->sitesUsed.load(), 0, proto::kSites);
    auto describe = [&](const RtCallSite& s) {
        const char* routine = proto::routineName(s.routine);
        if (!routine) return std::string();
        std::string text = std::string("in ") + routine;
        if (const char* outer = proto::routineName(s.outer); outer && s.outer != s.routine) text += " (called from " + std::string(outer) + ")";
        if (s.routine == RT_ROUTINE_INTERSECT_SPHERE && s.object >= 0) text += ", sphere " + std::to_string(s.object);
        if (s.routine == RT_ROUTINE_INTERSECT_TRIANGLE && s.object >= 0)
            text += s.mesh >= 0 ? ", mesh " + std::to_string(s.mesh) + " triangle " + std::to_string(s.object)
                                : ", triangle " + std::to_string(s.object);
        text += ", scene " + sceneName_;
        int pixx = s.pixx;
        const int pixy = s.pixy;
        // Rendering records the row; the intersection routines' ray gives the column.
        const bool intersecting = s.routine == RT_ROUTINE_INTERSECT_SPHERE || s.routine == RT_ROUTINE_INTERSECT_TRIANGLE;
        if (pixx < 0 && intersecting && width_ > 1 && height_ > 1) {
            const float dir[3] = {s.ray[3], s.ray[4], s.ray[5]};
            const double rr = dot3(camera_.right, camera_.right), uu = dot3(camera_.up, camera_.up);
            if (rr > 0 && uu > 0) {
                const double x = dot3(camera_.right, dir) / rr, y = dot3(camera_.up, dir) / uu;
                const double d = 1.0 / std::tan(camera_.halfAngle);
                const double depth = -dot3(camera_.look, dir) / std::max(1e-30, dot3(camera_.look, camera_.look));
                if (depth > 0) {
                    const long px = std::lround((x * d / depth + 1) * (width_ - 1) / 2);
                    const long py = std::lround((1 - y * d / depth) * (height_ - 1) / 2);
                    if (px >= 0 && px < width_ && py == pixy) pixx = int(px);
                }
            }
        }
        if (pixy >= 0 && s.routine != RT_ROUTINE_LOAD_SCENE) {
            char where[96];
            if (pixx >= 0)
                std::snprintf(where, sizeof where, ", pixel (%d, %d) of %dx%d", pixx, pixy, width_, height_);
            else
                std::snprintf(where, sizeof where, ", row %d of %dx%d", pixy, width_, height_);
            text += where;
        }
        return text;
    };
    if (site >= 0 && site < proto::kSites) {
        const std::string text = describe(shared_->sites[site]);
        if (!text.empty()) return "It was " + text + ".";
    }
    if (!all) return {};
    std::vector<std::string> lines;
    for (int i = 0; i < used; ++i) {
        const std::string text = describe(shared_->sites[i]);
        if (!text.empty()) lines.push_back(text);
    }
    if (lines.empty()) return "It was in none of the tree's routines (scene " + sceneName_ + ").";
    std::string text = "It was " + lines.front() + ".";
    if (lines.size() > 1) text += "\n(" + std::to_string(lines.size() - 1) + " more thread" + (lines.size() > 2 ? "s" : "") + ": " + lines[1] + ")";
    return text;
}

void RenderProcess::fail(const std::string& kind, const std::string& text)
{
    state_ = State::Failed;
    failureKind_ = kind;
    failure_ = text;
}

int RenderProcess::rowsDone() const
{
    if (!shared_ || shared_->frame.load() != frame_) return 0;
    return int(shared_->rowsDone.load());
}

double RenderProcess::seconds() const { return state_ == State::Rendering ? since(start_) : endSeconds_; }

std::vector<std::pair<int, int>> RenderProcess::takeRows(Image& image)
{
    std::vector<std::pair<int, int>> rows;
    if (!shared_ || image.width() != width_ || image.height() != height_) return rows;
    const float* pixels = proto::pixels(shared_);
    const std::size_t rowFloats = std::size_t(width_) * 3;
    for (int y = 0; y < height_; ++y) {
        if (rowTaken_[std::size_t(y)] || shared_->rowFrame[y].load(std::memory_order_acquire) != frame_) continue;
        rowTaken_[std::size_t(y)] = 1;
        std::memcpy(&image.pixels()[std::size_t(y) * std::size_t(width_)], pixels + std::size_t(y) * rowFloats,
                    rowFloats * sizeof(float));
        if (!rows.empty() && rows.back().second == y)
            rows.back().second = y + 1;
        else
            rows.emplace_back(y, y + 1);
    }
    return rows;
}

std::optional<RenderProcess::ProbeAnswer> RenderProcess::takeProbe()
{
    auto answer = std::move(probeAnswer_);
    probeAnswer_.reset();
    return answer;
}

void RenderProcess::stop()
{
    if (pid_ < 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    closeChild();
    if (state_ == State::Rendering) state_ = State::Idle;
    probing_ = false;
}

}  // namespace rt::preview
