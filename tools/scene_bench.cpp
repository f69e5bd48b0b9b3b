// rt-scene-bench (./rt speed): how fast the solution renders the fixed scenes, on one thread and on all.
//
//   rt-scene-bench [SCENE...] [--repeat N]
//
// Prints a table: per scene the median time of N renders and the primary rays per second. The
// two columns come from the same run, so their ratio is the parallel speed-up on this machine.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "rt/schedule.hpp"
#include "rt/trace.hpp"

namespace {

double medianSeconds(const rt::Scene& scene, int threads, int repeat)
{
    rt::Image image(scene.width, scene.height);
    std::vector<double> seconds;
    for (int k = 0; k < repeat; ++k) {
        const auto start = std::chrono::steady_clock::now();
        rt::forEachBand(scene.height, {threads, 8}, [&](int b, int e) { rt::render(scene, image, b, e); });
        seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(seconds.begin(), seconds.end());
    return seconds[seconds.size() / 2];
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"Render speed of the fixed scenes, one thread and all threads"};
    std::vector<std::string> scenes;
    int repeat = 5;
    app.add_option("scenes", scenes, "scene files (default: scenes/*.json)");
    app.add_option("--repeat", repeat, "renders per measurement; the median is reported")->check(CLI::Range(1, 1000));
    CLI11_PARSE(app, argc, argv);
    if (scenes.empty()) {
        for (const auto& e : std::filesystem::directory_iterator("scenes"))
            if (e.path().extension() == ".json") scenes.push_back(e.path().string());
        std::sort(scenes.begin(), scenes.end());
    }
    if (scenes.empty()) {
        std::fprintf(stderr, "error: no scenes given and none in ./scenes\n");
        return 1;
    }

    const int all = rt::hardwareThreads();
    const bool tty = ::isatty(2);
    std::printf("%-24s %9s %12s %8s %12s %8s %8s\n", "scene", "triangles", "1 thread ms", "Mrays/s",
                (std::to_string(all) + " threads ms").c_str(), "Mrays/s", "speed-up");
    double worst = 0;
    for (const std::string& path : scenes) {
        rt::Scene scene;
        try {
            scene = rt::loadScene(path);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "error: %s\n", e.what());
            return 2;
        }
        if (tty) std::fprintf(stderr, "measuring %s...\r", scene.name.c_str());
        const double rays = double(scene.width) * scene.height;
        const double one = medianSeconds(scene, 1, repeat);
        const double many = medianSeconds(scene, all, repeat);
        worst = std::max(worst, many);
        if (tty) std::fprintf(stderr, "\033[K");
        std::printf("%-24s %9zu %12.1f %8.2f %12.1f %8.2f %7.2fx\n", scene.name.c_str(), scene.triangleCount(), one * 1e3,
                    rays / one / 1e6, many * 1e3, rays / many / 1e6, one / many);
    }
    std::printf("slowest scene on all threads: %.1f ms (target: under 1000 ms at 512x512)\n", worst * 1e3);
    return 0;
}
