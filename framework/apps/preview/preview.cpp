// rt-preview: the live preview. Renders a scene with a tree in a render server (a child process
// that runs the tree's code, row by row on every core through the same rt::render and
// rt::forEachBand as ./rt render), and shows it 1:1 in a GLFW window, beside the solution, the
// reference image or a heat map of their difference, with an interface drawn by Dear ImGui.
//
//   rt-preview [SCENE] [--tree starter|solution|PATH] [--view V] [--size N] [--threads N]
//   rt-preview SCENE --screenshot FILE.png [--headless]     render until complete, save the image, exit
//   rt-preview SCENE --screenshot-ui FILE.png [--headless]  the same with the interface
//   rt-preview --bench [SCENE...] [--frames N]               frame times, through OSMesa
//   rt-preview --bench-mesh N                                the same on a generated mesh of N triangles
//   rt-preview SCENE... --grade [--view diff|diff-reference]  each scene's grade, one line each, no window
//
// The exit status is an ExitStatus (exit_status.hpp).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <csignal>

#include "controller.hpp"
#include "exit_status.hpp"
#include "gl_context.hpp"
#include "grade_rule.hpp"
#include "headless.hpp"
#include "options.hpp"
#include "render_process.hpp"
#include "scene_files.hpp"
#include "session.hpp"
#include "tree_plugin.hpp"
#include "window.hpp"

namespace fs = std::filesystem;

namespace rt::preview {
namespace {

// Where the preview runs: the checkout, and the build folder beside this binary (the tree
// modules and the render server are there).
struct Kit {
    fs::path sourceDir = RT_SOURCE_DIR, buildDir;
    bool haveSolution = false;  // not a handout

    static Kit here(const char* argv0)
    {
        Kit kit;
        std::error_code ec;
        kit.buildDir = fs::read_symlink("/proc/self/exe", ec).parent_path();
        if (ec) kit.buildDir = fs::absolute(argv0).parent_path();
        kit.haveSolution = fs::exists(kit.sourceDir / "solution" / "intersect.cpp");
        return kit;
    }
};

// Before building or loading anything: a window that cannot open should say so at once.
void requireDisplay(const Options& options)
{
    if (options.headless) return;
    if (const std::string why = missingDisplay(); !why.empty()) throw EarlyExit{ExitStatus::NoDisplay, why};
}

// The scenes given, the generated mesh of --bench-mesh, or the default: every one a file.
std::vector<fs::path> sceneFiles(const Options& options, const Kit& kit)
{
    std::vector<fs::path> scenes(options.scenes.begin(), options.scenes.end());
    if (options.benchMesh > 0) {
        try {
            scenes.push_back(generatedMeshScene(kit.sourceDir, kit.buildDir / "preview-meshes", options.benchMesh));
        } catch (const std::exception& e) {
            throw EarlyExit{ExitStatus::BadScene, e.what()};
        }
    } else if (scenes.empty()) {
        const fs::path oneSphere = kit.sourceDir / "scenes" / "one_sphere.json";
        scenes = options.bench ? scenesBeside(oneSphere) : std::vector<fs::path>{oneSphere};
    }
    for (const fs::path& s : scenes)
        if (!fs::is_regular_file(s)) throw EarlyExit{ExitStatus::BadScene, s.string() + ": no such scene file"};
    return scenes;
}

// The trees and their render servers: the tree's, and in the kit the solution's in float and
// in double. The window builds a student's tree itself, showing the progress; without a window
// the build runs here, printing it.
struct Trees {
    std::unique_ptr<TreePlugin> tree, solution, solutionDouble;
    std::unique_ptr<RenderProcess> treeProcess, solutionProcess, doubleProcess;
    bool windowBuildsTree = false;

    Trees(const Options& options, const Kit& kit)
    {
        const fs::path server = kit.buildDir / "rt-preview-server";
        try {
            tree = std::make_unique<TreePlugin>(options.tree, kit.buildDir, kit.sourceDir);
            const bool build = options.treeIsFolder() || tree->needsBuild();
            if (build && options.headless)
                tree->build([](const std::string& line) {
                    BuildProgress p;
                    p.read(line);
                    if (p.total > 0) std::fprintf(stderr, "rt-preview: building the tree [%d/%d]\n", p.done, p.total);
                });
            windowBuildsTree = build && !options.headless;
            treeProcess = std::make_unique<RenderProcess>(server, tree->label());
            if (!tree->needsBuild()) treeProcess->setModule(tree->modulePath());
            if (!kit.haveSolution) return;
            solution = std::make_unique<TreePlugin>("solution", kit.buildDir, kit.sourceDir);
            solutionDouble = std::make_unique<TreePlugin>("solution_double", kit.buildDir, kit.sourceDir);
            for (TreePlugin* t : {solution.get(), solutionDouble.get()})
                if (t->needsBuild()) t->build();
            solutionProcess = std::make_unique<RenderProcess>(server, "the solution");
            solutionProcess->setModule(solution->modulePath());
            doubleProcess = std::make_unique<RenderProcess>(server, "the solution in double");
            doubleProcess->setModule(solutionDouble->modulePath());
        } catch (const std::exception& e) {
            throw EarlyExit{ExitStatus::TreeFailed, e.what()};
        }
    }
};

// The rule the heat maps count and grade by: the grader's rubric in the kit, grading.json in a
// handout. Without one the heat maps have no counts, and --grade nothing to print.
GradeRule gradeRule(const Options& options, const Kit& kit)
{
    GradeRule rule;
    try {
        rule = GradeRule::load(kit.sourceDir);
    } catch (const std::exception& e) {
        std::cerr << "rt-preview: " << e.what() << " (no counts or grades in the heat maps)\n";
    }
    if (options.grade && !rule.available())
        throw EarlyExit{ExitStatus::BadCommandLine,
                        "--grade: no image rule to grade by" + (rule.why().empty() ? std::string() : ": " + rule.why())};
    return rule;
}

// The window opens at once and loads the scene while it draws; without a window there is
// nothing to keep drawing, so the load comes first. Then the view asked for.
void openFirstScene(Session& session, const Options& options, const fs::path& scene)
{
    if (options.headless) {
        try {
            session.openNow(scene);
        } catch (const std::exception& e) {
            throw EarlyExit{ExitStatus::BadScene, e.what()};
        }
    } else {
        std::fprintf(stderr, "rt-preview: loading %s\n", scene.string().c_str());
        session.open(scene);
    }
    if (const std::string why = session.select(options.view); !why.empty())
        throw EarlyExit{ExitStatus::BadCommandLine, std::string("no ") + viewName(options.view) + " view: " + why};
}

HeadlessRun headlessRun(const Options& options, const std::vector<fs::path>& scenes)
{
    HeadlessRun run;
    run.kind = options.bench ? HeadlessRun::Bench : options.grade ? HeadlessRun::Grade : HeadlessRun::Screenshot;
    run.screenshot = options.screenshot;
    run.screenshotUi = options.screenshotUi;
    run.scenes = scenes;
    run.frames = options.frames;
    return run;
}

}  // namespace
}  // namespace rt::preview

int main(int argc, char** argv)
{
    using namespace rt::preview;
    try {
        const Kit kit = Kit::here(argv[0]);
        const Options options = parseOptions(argc, argv, kit.haveSolution);
        std::signal(SIGPIPE, SIG_IGN);
        requireDisplay(options);
        const std::vector<fs::path> scenes = sceneFiles(options, kit);
        Trees trees(options, kit);
        Session session(*trees.treeProcess, trees.solutionProcess.get(), trees.doubleProcess.get(), gradeRule(options, kit),
                        options.threads, options.size);
        session.setTimeLimit(options.timeLimit);
        openFirstScene(session, options, scenes.front());
        Controller preview(session, *trees.tree);
        if (options.headless) return code(runHeadless(preview, headlessRun(options, scenes)));
        Window window(preview, options.screenshot, options.screenshotUi);
        if (trees.windowBuildsTree) preview.rebuild();
        return code(window.run());
    } catch (const EarlyExit& e) {
        if (!e.message.empty()) std::cerr << "rt-preview: " << e.message << '\n';
        return code(e.status);
    } catch (const DisplayError& e) {
        std::cerr << "rt-preview: " << e.what() << '\n';
        return code(ExitStatus::NoDisplay);
    } catch (const std::exception& e) {
        std::cerr << "rt-preview: " << e.what() << '\n';
        return code(ExitStatus::TreeFailed);
    }
}
