#pragma once
// A progress line on stderr for long jobs: redrawn in place on a terminal, silent otherwise.
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace rt {

class Progress {
public:
    Progress(std::string label, long total, bool enabled = true);
    ~Progress();
    void advance(long amount = 1);  // thread-safe
    void finish();                  // clears the line

private:
    void draw(long done);

    std::string label_;
    long total_;
    bool enabled_;
    std::atomic<long> done_{0};
    std::mutex mutex_;
    std::chrono::steady_clock::time_point lastDraw_{};
    bool drawn_ = false;
};

}  // namespace rt
