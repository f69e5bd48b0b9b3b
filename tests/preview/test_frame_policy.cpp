// The coarse-to-fine frames: what a person dragging the camera waits for.
#include "catch_compat.hpp"

#include "frame_policy.hpp"

using rt::preview::FramePolicy;
using rt::preview::nextCoarseScale;
using namespace std::chrono_literals;

TEST_CASE("FramePolicy: a move starts a coarse frame, and the camera at rest a full one after 150 ms", "[preview][policy]")
{
    FramePolicy p;
    const auto t0 = FramePolicy::Clock::now();
    CHECK(p.next(t0, false, 1, 0) == 0);  // nothing moved: nothing to start
    p.moved(t0);
    CHECK(p.moving());
    CHECK(p.next(t0, false, 1, 0) == 4);  // a quarter of the size each way
    CHECK(p.next(t0 + 10ms, true, 4, 0.01) == 0);  // no new frame while nothing moved
    p.finished(4, 0.02);
    CHECK(p.next(t0 + 100ms, false, 4, 0) == 0);  // resting, but not for long enough
    CHECK(p.next(t0 + 200ms, false, 4, 0) == 1);  // the full frame
    CHECK_FALSE(p.moving());
    CHECK(p.next(t0 + 300ms, false, 1, 0) == 0);  // once
}

TEST_CASE("FramePolicy: moving frames get coarser when slow and finer when fast", "[preview][policy]")
{
    CHECK(nextCoarseScale(0, 0) == 4);
    CHECK(nextCoarseScale(4, 0.050) == 8);
    CHECK(nextCoarseScale(8, 0.020) == 8);
    CHECK(nextCoarseScale(8, 0.005) == 4);
    CHECK(nextCoarseScale(4, 0.001) == 4);  // never finer than a quarter while moving
    CHECK(nextCoarseScale(FramePolicy::kMaxScale, 1.0) == FramePolicy::kMaxScale);

    FramePolicy p;
    const auto t0 = FramePolicy::Clock::now();
    p.moved(t0);
    CHECK(p.next(t0, false, 1, 0) == 4);
    p.finished(4, 0.060);
    p.moved(t0 + 70ms);
    CHECK(p.next(t0 + 70ms, false, 4, 0) == 8);
    p.finished(1, 5.0);  // a full frame's time says nothing about moving frames
    CHECK(p.coarseScale() == 8);
}

TEST_CASE("FramePolicy: a move during a coarse frame waits for it, unless it is already too slow", "[preview][policy]")
{
    FramePolicy p;
    const auto t0 = FramePolicy::Clock::now();
    p.moved(t0);
    CHECK(p.next(t0, false, 1, 0) == 4);
    p.moved(t0 + 5ms);
    CHECK(p.next(t0 + 5ms, true, 4, 0.005) == 0);   // the coarse frame in flight finishes first
    CHECK(p.next(t0 + 20ms, false, 4, 0) == 4);     // then the newest camera
    // A big mesh: the coarse frame has run 300 ms already; a coarser one replaces it.
    p.moved(t0 + 30ms);
    CHECK(p.next(t0 + 330ms, true, 4, 0.3) == 8);
    // A move during a full frame replaces it at once.
    FramePolicy q;
    q.moved(t0);
    CHECK(q.next(t0, true, 1, 2.0) == 4);
}
