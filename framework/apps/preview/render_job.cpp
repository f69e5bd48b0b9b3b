#include "render_job.hpp"

#include <stdexcept>

#include "rt/schedule.hpp"

namespace rt::preview {

namespace {
struct Cancelled {};
}  // namespace

void RenderJob::start(std::vector<RenderTarget> targets, int height, int threads)
{
    cancel();
    stop_ = false;
    finished_ = false;
    cancelled_ = false;
    seconds_ = 0;
    error_.clear();
    {
        std::lock_guard<std::mutex> lock(mutex_);
        done_.clear();
    }
    thread_ = std::thread([this, targets = std::move(targets), height, threads] {
        const auto begin = std::chrono::steady_clock::now();
        BandOptions options;
        options.threads = threads;
        try {
            forEachBand(
                height, options,
                [&](int rowBegin, int rowEnd) {
                    // forEachBand stops handing out bands when one throws: that is cancellation.
                    if (stop_.load()) throw Cancelled{};
                    for (const RenderTarget& t : targets) {
                        char message[512] = "";
                        if (t.api->render(t.scene, t.image, rowBegin, rowEnd, message, sizeof message) != 0)
                            throw std::runtime_error(message);
                    }
                },
                [&](int rowBegin, int rowEnd) {
                    std::lock_guard<std::mutex> lock(mutex_);
                    done_.emplace_back(rowBegin, rowEnd);
                });
        } catch (const Cancelled&) {
            cancelled_ = true;
        } catch (const std::exception& e) {
            error_ = e.what();
        }
        seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
        finished_ = true;
    });
}

void RenderJob::join()
{
    if (thread_.joinable()) thread_.join();
}

void RenderJob::cancel()
{
    stop_ = true;
    join();
}

void RenderJob::wait() { join(); }

std::vector<std::pair<int, int>> RenderJob::takeDoneBands()
{
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::pair<int, int>> bands;
    bands.swap(done_);
    return bands;
}

}  // namespace rt::preview
