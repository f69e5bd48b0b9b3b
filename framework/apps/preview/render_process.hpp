#pragma once
// The window's side of a render server (render_server.cpp): a child process that runs one
// tree's code. Nothing here waits for the child: requests are sent, and poll() picks up what
// came back, notices a child that died (and of which signal, in which routine, at which pixel)
// and stops a frame that runs past the time limit. A crash or a hang costs the child only; the
// next request starts a fresh one.
#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <sys/types.h>

#include "rt/image.hpp"
#include "tree_module.h"

namespace rt::preview {

namespace protocol {
struct Shared;
struct Request;
struct Reply;
enum class Kind : std::uint32_t;
}  // namespace protocol

class RenderProcess {
public:
    // server: the rt-preview-server executable; label names the tree in reports.
    RenderProcess(std::filesystem::path server, std::string label);
    ~RenderProcess();  // kills the child
    RenderProcess(const RenderProcess&) = delete;
    RenderProcess& operator=(const RenderProcess&) = delete;

    const std::string& label() const { return label_; }

    // The module the child loads (rt-tree-NAME.so). A new one restarts the child.
    void setModule(const std::filesystem::path& module);
    // The scene the child renders; the child loads it at its next request.
    void setScene(const std::filesystem::path& scene, const std::string& sceneName);
    // Starts the server now, where the module is built, so that it loads the scene while the
    // window does (a first scene: nothing else is on screen to keep).
    void preload();
    // A frame that runs longer than this is stopped and reported as a hang.
    void setTimeLimit(double seconds) { limitSeconds_ = seconds; }
    double timeLimit() const { return limitSeconds_; }

    // Starts a frame of width x height with the camera, cancelling the frame before it.
    // threads 0: all cores.
    void startFrame(const RtCameraState& camera, int width, int height, int threads);
    // Asks for primaryRay, closestHit and traceRay at one pixel, after the frames asked for.
    void probe(const RtCameraState& camera, int width, int height, int pixx, int pixy);

    // Reads what came back; call it often. Returns true when anything changed.
    bool poll();
    // Blocks until the frame is done or has failed (headless screenshots, the benchmark).
    void waitFrame();

    enum class State { Idle, Rendering, Done, Failed };
    State state() const { return state_; }
    bool rendering() const { return state_ == State::Rendering; }
    // The server is loading the scene (the framework's work: the meshes and their BVHs).
    bool loadingScene() const;
    bool sceneLoaded() const { return sceneLoaded_; }
    int width() const { return width_; }
    int height() const { return height_; }
    // Rows of this frame done so far, and the time since it was asked for (or its length).
    int rowsDone() const;
    double seconds() const;
    // The time the server took for the finished frame.
    double renderSeconds() const { return renderSeconds_; }
    // When state() is Failed: what went wrong, for the window ("crashed", "hung", "failed").
    const std::string& failure() const { return failure_; }
    const std::string& failureKind() const { return failureKind_; }

    // Copies the rows done since the last call into image (width() x height()) and returns
    // them as ranges [begin, end).
    std::vector<std::pair<int, int>> takeRows(Image& image);

    struct ProbeAnswer {
        bool ok = false;
        RtPixelProbe probe{};
        std::string error;
    };
    std::optional<ProbeAnswer> takeProbe();
    bool probing() const { return probing_; }

    // The child's process id, or -1 (tests).
    pid_t pid() const { return pid_; }
    // Kills the child now; the next request starts another.
    void stop();

private:
    bool ensureChild();
    void sendLoad();
    bool send(const protocol::Request& request);
    void closeChild();
    void handle(const protocol::Reply& reply);
    void childDied(int status);
    std::string whereNow(int site, bool all) const;
    void fail(const std::string& kind, const std::string& text);
    bool growShared(std::size_t bytes);

    std::filesystem::path server_, module_, scene_, moduleCopyDir_;
    std::string label_, sceneName_;
    pid_t pid_ = -1;
    int socket_ = -1, sharedFd_ = -1;
    protocol::Shared* shared_ = nullptr;
    std::size_t sharedBytes_ = 0;
    bool sceneLoaded_ = false;
    std::uint32_t frame_ = 0, framesSent_ = 0;
    State state_ = State::Idle;
    int width_ = 0, height_ = 0;
    RtCameraState camera_{};
    std::vector<std::uint8_t> rowTaken_;
    std::chrono::steady_clock::time_point start_;
    double limitSeconds_ = 3, renderSeconds_ = 0, endSeconds_ = 0;
    std::string failure_, failureKind_, loadError_;
    std::deque<protocol::Kind> outstanding_;  // requests sent and not yet answered, in order
    std::chrono::steady_clock::time_point headStart_;  // when the server began the first of them
    bool probing_ = false;
    std::optional<ProbeAnswer> probeAnswer_;
};

}  // namespace rt::preview
