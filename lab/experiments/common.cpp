// The bench's shared helpers: timing and the load average.
#include <algorithm>
#include <ctime>
#include <fstream>

#include "experiment.hpp"
#include "rt/schedule.hpp"

namespace rt::lab {

int allThreads(const Options& opt) { return opt.threads > 0 ? opt.threads : hardwareThreads(); }

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double cpuSeconds()
{
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

std::string loadAverage()
{
    std::ifstream in("/proc/loadavg");
    std::string one, five, fifteen;
    if (!(in >> one >> five >> fifteen)) return "unknown";
    return one + " " + five + " " + fifteen;
}

double bestSecondsPerUnit(const std::function<void()>& pass, double work, double seconds)
{
    pass();  // warm the caches
    double best = 1e300;
    for (int rep = 0; rep < 3; ++rep) {
        const auto t0 = Clock::now();
        long n = 0;
        do { pass(); ++n; } while (secondsSince(t0) < seconds / 3);
        best = std::min(best, secondsSince(t0) / (double(n) * work));
    }
    return best;
}

std::pair<double, double> pairedSecondsPerUnit(const std::function<void()>& a, const std::function<void()>& b,
                                               double work, double seconds)
{
    a();
    b();
    double bestA = 1e300, bestB = 1e300;
    const auto t0 = Clock::now();
    int rounds = 0;
    do {
        auto t = Clock::now();
        a();
        bestA = std::min(bestA, secondsSince(t) / work);
        t = Clock::now();
        b();
        bestB = std::min(bestB, secondsSince(t) / work);
        ++rounds;
    } while (rounds < 5 || secondsSince(t0) < seconds);
    return {bestA, bestB};
}

}  // namespace rt::lab
