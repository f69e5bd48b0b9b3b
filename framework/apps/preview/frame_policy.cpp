#include "frame_policy.hpp"

#include <algorithm>

namespace rt::preview {

int nextCoarseScale(int scale, double seconds)
{
    if (scale <= 0) return 4;  // a quarter of the size each way: 1/16 of the rays
    if (seconds > 0.040 && scale < FramePolicy::kMaxScale) return scale * 2;
    if (seconds < 0.008 && scale > 4) return scale / 2;
    return scale;
}

void FramePolicy::moved(Clock::time_point now)
{
    moved_ = moving_ = true;
    lastMove_ = now;
}

void FramePolicy::finished(int scale, double seconds)
{
    if (scale > 1) coarseScale_ = nextCoarseScale(coarseScale_, seconds);
}

int FramePolicy::next(Clock::time_point now, bool running, int runningScale, double runningSeconds)
{
    if (moved_) {
        // A coarse frame in flight finishes first, unless it is already too slow to be worth
        // waiting for (a big mesh): then a coarser one replaces it.
        if (running && runningScale > 1) {
            if (runningSeconds <= 0.1 || runningScale >= kMaxScale) return 0;
            coarseScale_ = std::min(kMaxScale, std::max(coarseScale_, runningScale * 2));
        }
        moved_ = false;
        return coarseScale_;
    }
    if (moving_ && !running && now - lastMove_ > std::chrono::milliseconds(150)) {
        moving_ = changed_ = false;
        return 1;
    }
    if (changed_ && !moving_) {
        changed_ = false;
        return 1;
    }
    return 0;
}

}  // namespace rt::preview
