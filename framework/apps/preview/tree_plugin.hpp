#pragma once
// A tree as the preview uses it: its module (tree_module.h), found or built, for a render
// server to load. The window itself never loads a tree's code.
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

namespace rt::preview {

class TreeError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class TreePlugin {
public:
    // tree: "starter", "solution", "solution_double" (modules of the kit's own build) or the
    // folder of a tree, which is built against the kit's framework through cmake/tree, in the
    // same build folder that `./rt render --tree PATH` uses. buildDir: the kit's build folder.
    // Throws TreeError when a folder is not a tree.
    TreePlugin(std::string tree, std::filesystem::path buildDir, std::filesystem::path sourceDir);

    // Whether the module must be built before it can be used.
    bool needsBuild() const { return !std::filesystem::exists(modulePath_); }
    // Configures (the first time) and builds the module; every line the build prints goes to
    // onLine as it comes. Throws TreeError with the build's output when it fails.
    void build(const std::function<void(const std::string&)>& onLine = {});

    const std::filesystem::path& modulePath() const { return modulePath_; }
    const std::string& label() const { return label_; }  // "starter", "solution" or the folder

private:
    std::string tree_, label_;
    std::filesystem::path buildDir_, sourceDir_, treeBuildDir_, modulePath_, treeDir_;
    std::string target_;
};

// The progress of a build from the lines it printed: ninja's "[k/n]", or 0 while configuring.
struct BuildProgress {
    int done = 0, total = 0;
    std::string line;  // the last line, without the "[k/n]"
    void read(const std::string& line);
};

}  // namespace rt::preview
