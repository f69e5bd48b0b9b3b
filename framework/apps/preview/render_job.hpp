#pragma once
// One frame of one or more trees, rendered on worker threads in row bands by rt::forEachBand,
// exactly as ./rt render does it, while the GL thread shows the bands that are done.
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "rt/image.hpp"
#include "tree_module.h"

namespace rt::preview {

struct RenderTarget {
    const RtTreeModuleApi* api;
    const void* scene;  // at the image's size
    Image* image;
};

class RenderJob {
public:
    RenderJob() = default;
    ~RenderJob() { cancel(); }
    RenderJob(const RenderJob&) = delete;
    RenderJob& operator=(const RenderJob&) = delete;

    // Starts rendering every target (all of one height), band by band. threads 0: all cores.
    void start(std::vector<RenderTarget> targets, int height, int threads);
    // Stops after the bands in flight and waits for the workers.
    void cancel();
    // Waits for the frame to finish.
    void wait();

    bool running() const { return thread_.joinable() && !finished_.load(); }
    bool finished() const { return finished_.load(); }
    bool cancelled() const { return cancelled_; }
    double seconds() const { return seconds_; }
    const std::string& error() const { return error_; }

    // The row ranges finished since the last call.
    std::vector<std::pair<int, int>> takeDoneBands();

private:
    void join();

    std::thread thread_;
    std::atomic<bool> stop_{false}, finished_{false};
    bool cancelled_ = false;
    double seconds_ = 0;
    std::string error_;
    std::mutex mutex_;
    std::vector<std::pair<int, int>> done_;
};

}  // namespace rt::preview
