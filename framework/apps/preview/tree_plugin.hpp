#pragma once
// A tree loaded as a plug-in (tree_module.h): found or built, copied, dlopen'ed, and rebuilt and
// loaded again on request.
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "tree_module.h"

namespace rt::preview {

class TreeError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class TreePlugin {
public:
    // tree: "starter", "solution" (modules of the kit's own build) or the folder of a tree, which
    // is built against the kit's framework through cmake/tree, in the same build folder that
    // `./rt render --tree PATH` uses. buildDir: the kit's build folder. Throws TreeError with the
    // compiler's messages when the tree does not build.
    TreePlugin(std::string tree, std::filesystem::path buildDir, std::filesystem::path sourceDir);
    ~TreePlugin();
    TreePlugin(const TreePlugin&) = delete;
    TreePlugin& operator=(const TreePlugin&) = delete;

    // Rebuilding, in two steps so that the first can run on another thread while the old module
    // keeps rendering: build() compiles the module (TreeError with the compiler's messages on
    // failure); load() replaces the loaded module with the new file, and needs every scene of the
    // old one freed first. On failure of either, the old module stays loaded.
    void build();
    void load();

    const RtTreeModuleApi& api() const { return *api_; }
    const std::string& label() const { return label_; }  // "starter", "solution" or the folder

private:

    std::string tree_, label_;
    std::filesystem::path buildDir_, sourceDir_, treeBuildDir_, modulePath_;
    std::string target_;
    void* handle_ = nullptr;
    const RtTreeModuleApi* api_ = nullptr;
    int loads_ = 0;
};

}  // namespace rt::preview
