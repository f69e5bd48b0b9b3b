#include "rt/progress.hpp"

#include <cstdio>
#include <unistd.h>

namespace rt {

Progress::Progress(std::string label, long total, bool enabled) :
    label_(std::move(label)), total_(total > 0 ? total : 1), enabled_(enabled && ::isatty(2))
{}

Progress::~Progress() { finish(); }

void Progress::advance(long amount)
{
    const long done = done_ += amount;
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (done < total_ && drawn_ && now - lastDraw_ < std::chrono::milliseconds(50)) return;
    lastDraw_ = now;
    draw(done);
}

void Progress::draw(long done)
{
    constexpr int width = 30;
    const int filled = int(width * done / total_);
    std::string bar(std::size_t(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r%s [%s] %3d%%", label_.c_str(), bar.c_str(), int(100 * done / total_));
    std::fflush(stderr);
    drawn_ = true;
}

void Progress::finish()
{
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (drawn_) std::fprintf(stderr, "\r\033[K");
    drawn_ = false;
}

}  // namespace rt
