#pragma once
// rt-preview's command line.
#include <string>
#include <vector>

#include "views.hpp"

namespace rt::preview {

struct Options {
    std::vector<std::string> scenes;
    std::string tree;  // starter, solution or a tree's folder
    std::string screenshot, screenshotUi;
    View view = View::Tree;
    bool headless = false;  // no window: a screenshot through OSMesa, --grade or --bench
    bool bench = false, grade = false;
    int size = 0, threads = 0, frames = 30;
    long benchMesh = 0;
    double timeLimit = 3;

    bool screenshotting() const { return !screenshot.empty() || !screenshotUi.empty(); }
    // The tree is a folder of the student's, not one of the kit's own modules: it is built first.
    bool treeIsFolder() const { return tree != "starter" && tree != "solution" && tree != "solution_double"; }
};

// Reads and checks the command line. haveSolution: the checkout has the solution (the default
// tree, and --grade's default view). Throws EarlyExit: after --help (Done), or naming what is
// wrong with it (BadCommandLine).
Options parseOptions(int argc, char** argv, bool haveSolution);

}  // namespace rt::preview
