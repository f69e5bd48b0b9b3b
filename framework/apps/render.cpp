// The render command: loads a scene, renders it with the tree it is linked with, writes PNG or EXR.
//
//   rt-render-solution scenes/one_sphere.json -o one_sphere.png [--threads N] [--repeat K] [--seconds S]
//
// Exit status: 0 rendered, 1 bad command line, 2 bad scene, 3 image not written, 4 render failed
// (the tree threw), 5 the render passed its time limit; a crash of the tree's code is said
// (the signal, the routine, the object, the scene and the pixel) and the process dies of it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

#include <CLI/CLI.hpp>

#include "render_watch.hpp"
#include "rt/image_io.hpp"
#include "rt/progress.hpp"
#include "rt/schedule.hpp"
#include "rt/trace.hpp"

int rtRenderMain(int argc, char** argv)
{
    CLI::App app{"Render a scene with this tree's raytracer"};
    std::string scenePath, output;
    int threads = 0, repeat = 1, size = 0;
    double limit = -1;
    bool quiet = false;
    app.add_option("scene", scenePath, "scene file (JSON)")->required();
    app.add_option("-o,--output", output, "image to write: .png (8-bit) or .exr (float); default SCENE-NAME.png");
    app.add_option("-t,--threads", threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
    app.add_option("--repeat", repeat, "render this many times and report the median time")->check(CLI::Range(1, 1000));
    app.add_option("--size", size, "override the scene's image size with SIZE x SIZE")->check(CLI::Range(2, rt::kMaxImageSide));
    app.add_option("--seconds", limit,
                   "stop a render that takes longer than this, saying where the tree's code was "
                   "(default 120 for a 512x512 image, in proportion to its pixels and --repeat; 0: no limit)")
        ->check(CLI::Range(0.0, 1e7));
    app.add_flag("-q,--quiet", quiet, "no progress and no summary");
    CLI11_PARSE(app, argc, argv);

    rt::Scene scene;
    try {
        scene = rt::loadScene(scenePath);
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << '\n';
        return 2;
    }
    if (size > 0) scene.width = scene.height = size;
    if (output.empty()) output = scene.name + ".png";

    if (limit < 0) limit = 120.0 * std::max(1.0, double(scene.width) * scene.height / (512.0 * 512.0)) * repeat;

    rt::Image image(scene.width, scene.height, rt::Color(scene.background));
    rt::BandOptions options;
    options.threads = threads;
    std::vector<double> seconds;
    rt::render_watch::start(scene, limit);
    try {
        for (int k = 0; k < repeat; ++k) {
            rt::Progress progress("rendering " + scene.name, scene.height, !quiet);
            const auto start = std::chrono::steady_clock::now();
            rt::forEachBand(
                scene.height, options,
                [&](int begin, int end) {
                    rt::render_watch::enterRows(begin, end);
                    rt::render(scene, image, begin, end);
                    rt::render_watch::leaveRows();
                },
                [&](int begin, int end) { progress.advance(end - begin); });
            seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        }
    } catch (const std::exception& e) {
        rt::render_watch::stop();
        std::cerr << "error: rendering " << scenePath << " failed: " << e.what() << '\n';
        return 4;
    }
    rt::render_watch::stop();

    try {
        rt::writeImage(output, image);
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << '\n';
        return 3;
    }

    if (!quiet) {
        std::sort(seconds.begin(), seconds.end());
        const double median = seconds[seconds.size() / 2];
        const double rays = double(scene.width) * double(scene.height);
        const int used = std::min(threads > 0 ? threads : rt::hardwareThreads(), (scene.height + options.bandHeight - 1) / options.bandHeight);
        std::fprintf(stderr, "%s: %dx%d, %zu spheres, %zu triangles, in %.3f s%s, %.2f Mrays/s on %d thread%s -> %s\n",
                     scene.name.c_str(), scene.width, scene.height, scene.spheres.size(), scene.triangleCount(), median,
                     repeat > 1 ? " (median)" : "", rays / median / 1e6, used, used == 1 ? "" : "s", output.c_str());
    }
    return 0;
}
