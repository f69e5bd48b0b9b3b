#pragma once
// When the window starts which frame: coarse frames while the camera moves (each with the
// newest camera, coarser when they take too long, finer again when there is time to spare), then the
// full-size frame once the camera has rested for a moment; a full frame at once when what is on
// screen is out of date otherwise (a new scene, view or tree). The window decides every frame it
// starts from this state alone.
#include <chrono>

namespace rt::preview {

// The coarse scale after a moving frame at `scale` took `seconds`: coarser when it took more
// than 40 ms, finer (down to 4) under 8 ms. scale 0: the first scale, 4 (1/16 of the rays).
int nextCoarseScale(int scale, double seconds);

class FramePolicy {
public:
    using Clock = std::chrono::steady_clock;
    static constexpr int kMaxScale = 32;

    // The camera moved (a drag or a scroll).
    void moved(Clock::time_point now);
    // The image on screen is out of date (another scene, view or tree, the scene's camera):
    // the next frame is a full one, started at once unless the camera is moving.
    void changed() { changed_ = true; }
    bool pending() const { return changed_ || moved_ || moving_; }
    // The frame at `scale` finished after `seconds`.
    void finished(int scale, double seconds);
    // The scale of the frame to start now, or 0 for none. running: a frame is in flight, at
    // runningScale, for runningSeconds so far.
    int next(Clock::time_point now, bool running, int runningScale, double runningSeconds);

    bool moving() const { return moving_; }
    int coarseScale() const { return coarseScale_; }

private:
    bool moved_ = false, moving_ = false, changed_ = false;
    int coarseScale_ = nextCoarseScale(0, 0);
    Clock::time_point lastMove_{};
};

}  // namespace rt::preview
