#include "rt/schedule.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace rt {

int hardwareThreads()
{
    const unsigned n = std::thread::hardware_concurrency();
    return n == 0 ? 1 : int(n);
}

void forEachBand(int height, const BandOptions& options, const std::function<void(int, int)>& work,
                 const std::function<void(int, int)>& onBandDone)
{
    const int bandHeight = std::max(1, options.bandHeight);
    const int bands = (height + bandHeight - 1) / bandHeight;
    const int threads = std::clamp(options.threads > 0 ? options.threads : hardwareThreads(), 1, std::max(1, bands));

    std::atomic<int> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    std::mutex errorMutex;

    auto worker = [&] {
        for (;;) {
            const int band = next.fetch_add(1);
            if (band >= bands || failed.load()) return;
            const int begin = band * bandHeight;
            const int end = std::min(height, begin + bandHeight);
            try {
                work(begin, end);
                if (onBandDone) onBandDone(begin, end);
            } catch (...) {
                std::lock_guard<std::mutex> lock(errorMutex);
                if (!error) error = std::current_exception();
                failed = true;
                return;
            }
        }
    };

    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace rt
