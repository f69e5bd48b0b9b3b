#include "options.hpp"

#include <CLI/CLI.hpp>

#include "exit_status.hpp"
#include "rt/scene.hpp"  // kMaxMeshTriangles

namespace rt::preview {

namespace {

// "diff or diff-reference": the views --grade can grade, the heat maps.
std::string heatMapNames()
{
    std::vector<const char*> names;
    for (const ViewInfo& v : kViews)
        if (v.heatMap()) names.push_back(v.name);
    std::string text;
    for (std::size_t i = 0; i < names.size(); ++i) text += std::string(i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
    return text;
}

EarlyExit bad(const std::string& message) { return EarlyExit{ExitStatus::BadCommandLine, message}; }

}  // namespace

Options parseOptions(int argc, char** argv, bool haveSolution)
{
    CLI::App app{"rt-preview: the live preview of a tree's raytracer, beside the solution"};
    Options options;
    options.tree = haveSolution ? "solution" : "starter";
    std::string view;
    app.add_option("scene", options.scenes, "scene file (JSON); default scenes/one_sphere.json; with --bench, the scenes to time (default all)");
    app.add_option("--tree", options.tree, "starter, solution or the folder of a tree (default: solution, or starter in a handout)");
    app.add_option("--screenshot", options.screenshot, "render until complete, save the image as the window shows it (the bytes ./rt render writes) to this PNG, exit");
    app.add_option("--screenshot-ui", options.screenshotUi, "the same with the interface: the whole window, panel included");
    app.add_flag("--headless", options.headless, "draw off-screen through OSMesa, no window (needs --screenshot, --screenshot-ui or --bench)");
    app.add_option("--size", options.size, "override the scene's image size with SIZE x SIZE")->check(CLI::Range(2, 8192));
    app.add_option("--view", view, viewNames() + " (default: " + viewName(View::Tree) + ")");
    app.add_option("-t,--threads", options.threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
    app.add_option("--time-limit", options.timeLimit, "seconds a frame of the tree may take before it is stopped as a hang (at least; default 3, or 10 x the solution's time)")
        ->check(CLI::Range(0.1, 3600.0));
    app.add_flag("--grade", options.grade,
                 "no window: render each scene given and print its count and grade as the view's heat map counts them, "
                 "one line each (--view diff, the default in the kit, or diff-reference, the default in a handout)");
    app.add_flag("--bench", options.bench, "print full and moving frame times of the scenes (OSMesa, no window needed)");
    app.add_option("--frames", options.frames, "full frames per scene in --bench")->check(CLI::Range(1, 10000));
    app.add_option("--bench-mesh", options.benchMesh,
                   "--bench on a generated torus knot of about N triangles (scenes/meshes/make_mesh.py; made once in the build folder)")
        ->check(CLI::Range(18L, long(rt::kMaxMeshTriangles)));
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // CLI11 prints the help, or what it refused and the hint to --help.
        throw EarlyExit{app.exit(e) == 0 ? ExitStatus::Done : ExitStatus::BadCommandLine, ""};
    }

    if (options.benchMesh > 0) options.bench = true;
    if (options.grade) {
        if (options.bench || options.screenshotting()) throw bad("--grade prints grades only: not with --bench or a screenshot");
        options.headless = true;
        if (view.empty() || view == viewName(View::Tree)) view = viewName(haveSolution ? View::DiffSolution : View::DiffReference);
        const std::optional<View> graded = parseView(view);
        if (!graded || !viewInfo(*graded).heatMap())
            throw bad("--grade --view " + view + ": expected " + heatMapNames() + " (a heat map)");
    }
    if (options.headless && !options.screenshotting() && !options.bench && !options.grade)
        throw bad("--headless has no window to show: give --screenshot FILE.png (or --screenshot-ui, or --bench)");
    if (!options.bench && !options.grade && options.scenes.size() > 1)
        throw bad("one scene at a time (N and P switch scenes in the window)");
    if (options.bench) options.headless = true;
    if (!view.empty()) {
        const std::optional<View> parsed = parseView(view);
        if (!parsed) throw bad("--view " + view + ": expected " + viewNames());
        options.view = *parsed;
    }
    return options;
}

}  // namespace rt::preview
