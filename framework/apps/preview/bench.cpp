// rt-preview --bench: what a person at the window would wait for, measured on the OSMesa path
// with the same render servers, upload and draw code. A full frame is the request to the
// server, its render of every row by rt::forEachBand, the rows' upload and the draw; a moving
// frame is the same at the coarse scale.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include <unistd.h>
#include <string>

#include <glad/gl.h>

#include "canvas.hpp"
#include "frame_policy.hpp"
#include "bench.hpp"
#include "rt/schedule.hpp"
#include "session.hpp"

namespace rt::preview {

namespace {

double secondsSince(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct FrameTime {
    double total = 0, render = 0;
};

FrameTime frame(Session& session, Canvas& canvas, int scale)
{
    const auto start = std::chrono::steady_clock::now();
    session.startFrame(canvas, scale);
    session.waitFrame(canvas);
    if (!session.frameDone()) throw std::runtime_error(session.failure());
    session.draw(canvas, Canvas::Area{0, 0, session.width(), session.height()}, session.height());
    glFinish();
    return {secondsSince(start), session.renderSeconds()};
}

// CPU time of a process by its /proc/PID/stat (utime + stime), in seconds.
double cpuSecondsOf(pid_t pid)
{
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t close = text.rfind(')');
    if (close == std::string::npos) return 0;
    std::istringstream fields(text.substr(close + 2));
    std::string field;
    double ticks = 0;
    for (int i = 3; i <= 15 && fields >> field; ++i)
        if (i == 14 || i == 15) ticks += std::stod(field);
    return ticks / double(sysconf(_SC_CLK_TCK));
}

// CPU time of the window's process (GL) and of the render servers (the rendering): on a shared
// machine the wall clock measures the neighbours too, while CPU time per frame / cores says
// what an idle machine gives.
double processCpuSeconds(Session& session)
{
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    double cpu = double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
    for (pid_t pid : session.serverPids()) cpu += cpuSecondsOf(pid);
    return cpu;
}

std::string loadAverage()
{
    std::ifstream in("/proc/loadavg");
    std::string one;
    in >> one;
    return one.empty() ? "unknown" : one;
}

}  // namespace

ExitStatus runBench(Session& session, Canvas& canvas, const std::vector<std::filesystem::path>& scenes, int frames,
                    const std::string& renderer)
{
    const int cores = rt::hardwareThreads();
    std::printf("rt-preview --bench: tree %s, %d hardware threads, load average %s, GL %s\n", session.treeLabel().c_str(),
                cores, loadAverage().c_str(), renderer.c_str());
    std::printf("(load: the window's load of the scene, and the first full frame after it, the render server's load included;\n"
                " cpu: CPU time per full frame of the window's process and its render servers; idle: cores / cpu, the frames per\n"
                " second of an idle machine; coarse: 40 coarse frames of a drag, each answered before the next move, per second\n"
                " by the wall clock and idle, and the longest of them, by the wall clock and as CPU time / cores)\n");
    std::printf("%-22s %7s %8s %13s %8s %8s %8s %8s %6s %6s | %-42s %s\n", "scene", "size", "objects", "load, first", "render",
                "frame", "max", "cpu", "fps", "idle", "coarse: fps, idle, longest, idle (scale)", "target (by the idle columns)");
    std::printf("%-22s %7s %8s %13s %8s %8s %8s %8s %6s %6s |\n", "", "", "", "", "(median)", "(median)", "", "", "", "(est.)");
    bool allMet = true;
    for (const auto& path : scenes) {
        const auto loadStart = std::chrono::steady_clock::now();
        try {
            session.openNow(path);
        } catch (const std::exception& e) {
            std::printf("%-24s error: %s\n", path.stem().string().c_str(), e.what());
            allMet = false;
            continue;
        }
        const double loadSeconds = secondsSince(loadStart);
        const long triangles = session.info().triangles;
        double firstSeconds = 0;
        try {
            // Warm-up: the server starts, loads the scene, first touch of the textures.
            firstSeconds = frame(session, canvas, 1).total;
        } catch (const std::exception& e) {
            std::printf("%-24s error: %s\n", path.stem().string().c_str(), e.what());
            allMet = false;
            continue;
        }
        std::vector<double> times, renders;
        const auto start = std::chrono::steady_clock::now();
        const double cpuStart = processCpuSeconds(session);
        for (int k = 0; k < frames; ++k) {
            const FrameTime t = frame(session, canvas, 1);
            times.push_back(t.total);
            renders.push_back(t.render);
        }
        const double total = secondsSince(start);
        const double cpu = (processCpuSeconds(session) - cpuStart) / frames;
        std::sort(times.begin(), times.end());
        std::sort(renders.begin(), renders.end());

        // A drag: 40 mouse moves of 6 pixels, each answered by a coarse frame.
        constexpr int kMoves = 40;
        FramePolicy policy;
        double longest = 0, longestIdle = 0;
        int scale = policy.coarseScale();
        const auto dragStart = std::chrono::steady_clock::now();
        const double dragCpuStart = processCpuSeconds(session);
        for (int k = 0; k < kMoves; ++k) {
            session.orbit.rotate(6, k % 2 ? 2 : -2, session.height());
            scale = policy.coarseScale();
            const double c0 = processCpuSeconds(session);
            const double t = frame(session, canvas, scale).total;
            // On an idle machine a frame takes its CPU time spread over the cores, at best.
            const double idleT = (processCpuSeconds(session) - c0) / double(cores);
            longest = std::max(longest, t);
            longestIdle = std::max(longestIdle, idleT);
            // The policy steers by what this machine gives now, as in the window.
            policy.finished(scale, t);
        }
        const double coarseFps = kMoves / secondsSince(dragStart);
        const double coarseIdleFps = double(cores) * kMoves / std::max(1e-9, processCpuSeconds(session) - dragCpuStart);
        session.resetCamera();

        const double fps = double(frames) / total;
        const double target = triangles > 100000 ? 2 : triangles > 100 ? 5 : 30;
        const double idleFps = double(cores) / cpu;
        // A busy machine must not decide it: the targets are judged by the CPU time.
        const bool met = idleFps >= target && longestIdle <= 0.1;
        allMet = allMet && met;
        char size[32], objects[32], load[32], coarse[64];
        std::snprintf(size, sizeof size, "%dx%d", session.width(), session.height());
        std::snprintf(objects, sizeof objects, "%ld", session.info().spheres + triangles);
        std::snprintf(load, sizeof load, "%.2fs %.2fs", loadSeconds, firstSeconds);
        std::snprintf(coarse, sizeof coarse, "%.1f, %.1f, %.1f ms, %.1f ms (1/%d)", coarseFps, coarseIdleFps, longest * 1e3,
                      longestIdle * 1e3, scale);
        std::printf("%-22s %7s %8s %13s %6.1fms %6.1fms %6.1fms %6.1fms %6.1f %6.1f | %-42s >= %.0f fps, coarse <= 100 ms: %s\n",
                    session.sceneName().c_str(), size, objects, load, renders[renders.size() / 2] * 1e3,
                    times[times.size() / 2] * 1e3, times.back() * 1e3, cpu * 1e3, fps, idleFps, coarse, target,
                    met ? "met" : "NOT MET");
        std::fflush(stdout);
    }
    std::printf("load average after: %s\n", loadAverage().c_str());
    return allMet ? ExitStatus::Done : ExitStatus::TargetMissed;
}

}  // namespace rt::preview
