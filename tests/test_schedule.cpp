// Row bands: every row once, on several threads, and errors come back to the caller.
#include "catch_compat.hpp"

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "rt/schedule.hpp"

using namespace rt;

TEST_CASE("Schedule, every row is rendered exactly once", "[schedule]")
{
    for (int threads : {1, 2, 7}) {
        for (int height : {1, 8, 9, 513}) {
            std::vector<std::atomic<int>> count(static_cast<std::size_t>(height));
            std::atomic<int> done{0};
            forEachBand(
                height, {threads, 8},
                [&](int b, int e) {
                    for (int y = b; y < e; ++y) ++count[std::size_t(y)];
                },
                [&](int b, int e) { done += e - b; });
            INFO(threads << " threads, height " << height);
            for (auto& c : count) CHECK(c == 1);
            CHECK(done == height);
        }
    }
}

TEST_CASE("Schedule, an exception in a band is rethrown after the others stop", "[schedule]")
{
    std::atomic<int> running{0}, started{0};
    CHECK_THROWS_WITH(forEachBand(1000, {2, 1},
                                  [&](int b, int) {
                                      ++running;
                                      ++started;
                                      if (b == 10) {
                                          --running;
                                          throw std::runtime_error("band 10 failed");
                                      }
                                      --running;
                                  }),
                      "band 10 failed");
    INFO(started << " bands started");
    CHECK(running == 0);  // no band still runs once the exception reaches the caller
    CHECK(started >= 11);
}

TEST_CASE("Schedule, on one thread no band starts after the one that threw", "[schedule]")
{
    // One thread takes the bands in order: which bands run is fixed, whatever the machine's speed.
    std::vector<int> started;
    CHECK_THROWS_WITH(forEachBand(100, {1, 1},
                                  [&](int b, int) {
                                      started.push_back(b);
                                      if (b == 10) throw std::runtime_error("band 10 failed");
                                  }),
                      "band 10 failed");
    REQUIRE(started.size() == 11);
    for (int b = 0; b <= 10; ++b) CHECK(started[std::size_t(b)] == b);
}
