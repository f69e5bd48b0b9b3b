// rt-preview --bench: what a person at the window would wait for, measured on the OSMesa path
// with the same render, upload and draw code. A full frame is the render of every row by
// rt::forEachBand plus its upload and draw; a moving frame is the same at the coarse scale.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>

#include <glad/gl.h>

#include "canvas.hpp"
#include "preview.hpp"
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
    session.job().wait();
    session.pump(canvas);
    session.draw(canvas, session.height());
    glFinish();
    return {secondsSince(start), session.job().seconds()};
}

// CPU time of the whole process (workers, GL threads): on a shared machine the wall clock
// measures the neighbours too, while CPU time per frame / cores says what an idle machine gives.
double processCpuSeconds()
{
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

std::string loadAverage()
{
    std::ifstream in("/proc/loadavg");
    std::string one;
    in >> one;
    return one.empty() ? "unknown" : one;
}

}  // namespace

int runBench(Session& session, Canvas& canvas, const std::vector<std::filesystem::path>& scenes, int frames,
             const std::string& renderer)
{
    const int cores = rt::hardwareThreads();
    std::printf("rt-preview --bench: tree %s, %d hardware threads, load average %s, GL %s\n", session.treeLabel().c_str(),
                cores, loadAverage().c_str(), renderer.c_str());
    std::printf("(cpu: CPU time per full frame of all threads; idle: cores / cpu, the frames per second of an idle machine)\n");
    std::printf("%-22s %7s %7s %8s %8s %8s %8s %6s %6s | %-24s %s\n", "scene", "size", "objects", "render", "frame", "max",
                "cpu", "fps", "idle", "moving: longest (scale)", "target");
    std::printf("%-22s %7s %7s %8s %8s %8s %8s %6s %6s |\n", "", "", "", "(median)", "(median)", "", "", "", "(est.)");
    bool allMet = true;
    for (const auto& path : scenes) {
        try {
            session.open(path);
        } catch (const std::exception& e) {
            std::printf("%-24s error: %s\n", path.stem().string().c_str(), e.what());
            allMet = false;
            continue;
        }
        const bool mesh = session.info().triangles > 100;
        frame(session, canvas, 1);  // warm-up: first touch of the textures and the scene
        std::vector<double> times, renders;
        const auto start = std::chrono::steady_clock::now();
        const double cpuStart = processCpuSeconds();
        for (int k = 0; k < frames; ++k) {
            const FrameTime t = frame(session, canvas, 1);
            times.push_back(t.total);
            renders.push_back(t.render);
        }
        const double total = secondsSince(start);
        const double cpu = (processCpuSeconds() - cpuStart) / frames;
        std::sort(times.begin(), times.end());
        std::sort(renders.begin(), renders.end());

        // A drag: 40 mouse moves of 6 pixels, each answered by a coarse frame.
        int scale = nextCoarseScale(0, 0);
        double longest = 0;
        for (int k = 0; k < 40; ++k) {
            session.orbit.rotate(6, k % 2 ? 2 : -2, session.height());
            const double t = frame(session, canvas, scale).total;
            longest = std::max(longest, t);
            scale = nextCoarseScale(scale, t);
        }
        session.resetCamera();

        const double fps = double(frames) / total;
        const double target = mesh ? 5 : 30;
        const bool met = fps >= target && longest <= 0.1;
        allMet = allMet && met;
        char size[32], objects[32], moving[48];
        std::snprintf(size, sizeof size, "%dx%d", session.width(), session.height());
        const double idle = double(cores) / cpu;
        std::snprintf(objects, sizeof objects, "%ld", session.info().spheres + session.info().triangles);
        std::snprintf(moving, sizeof moving, "%.1f ms (1/%d)", longest * 1e3, scale);
        std::printf("%-22s %7s %7s %6.1fms %6.1fms %6.1fms %6.1fms %6.1f %6.1f | %-24s >= %.0f fps, moving <= 100 ms: %s\n",
                    session.sceneName().c_str(), size, objects, renders[renders.size() / 2] * 1e3,
                    times[times.size() / 2] * 1e3, times.back() * 1e3, cpu * 1e3, fps, idle,
                    moving, target, met ? "met" : "NOT MET");
        std::fflush(stdout);
    }
    return allMet ? 0 : 6;
}

}  // namespace rt::preview
