#include "tree_plugin.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <dlfcn.h>
#include <sys/wait.h>
#include <unistd.h>

namespace rt::preview {

namespace fs = std::filesystem;

namespace {

std::string shellQuote(const std::string& s)
{
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

// Runs a shell command, returns its exit status and what it printed.
int runCommand(const std::string& command, std::string& output)
{
    output.clear();
    FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return -1;
    std::array<char, 4096> chunk;
    while (std::size_t n = std::fread(chunk.data(), 1, chunk.size(), pipe)) output.append(chunk.data(), n);
    const int status = ::pclose(pipe);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TreePlugin::TreePlugin(std::string tree, fs::path buildDir, fs::path sourceDir) :
    tree_(std::move(tree)), label_(tree_), buildDir_(std::move(buildDir)), sourceDir_(std::move(sourceDir))
{
    if (tree_ == "starter" || tree_ == "solution" || tree_ == "solution_double") {
        target_ = "rt_module_" + tree_;
        modulePath_ = buildDir_ / ("rt-tree-" + tree_ + ".so");
        if (!fs::exists(modulePath_)) build();
    } else {
        const fs::path dir = fs::absolute(tree_);
        if (!fs::is_regular_file(dir / "intersect.cpp") || !fs::is_regular_file(dir / "trace.cpp"))
            throw TreeError(tree_ + ": not a tree (expected intersect.cpp and trace.cpp in it)");
        label_ = dir.lexically_normal().string();
        // The folder ./rt render --tree uses for the same tree: the first 12 hex digits of the
        // md5 of its absolute path. One configure serves both.
        std::string digest;
        if (runCommand("printf '%s' " + shellQuote(dir.string()) + " | md5sum", digest) != 0 || digest.size() < 12)
            throw TreeError("md5sum failed: " + digest);
        treeBuildDir_ = buildDir_ / "trees" / digest.substr(0, 12);
        target_ = "rt_module_tree";
        modulePath_ = treeBuildDir_ / "rt-tree-tree.so";
        if (!fs::exists(treeBuildDir_ / "build.ninja")) {
            std::string log;
            const std::string configure = "cmake -S " + shellQuote((sourceDir_ / "cmake" / "tree").string()) + " -B " +
                                          shellQuote(treeBuildDir_.string()) + " -G Ninja -DRT_FRAMEWORK_BUILD=" +
                                          shellQuote(buildDir_.string()) + " -DRT_TREE_DIR=" + shellQuote(dir.string());
            if (runCommand(configure, log) != 0) throw TreeError("cannot configure a build of " + tree_ + ":\n" + log);
        }
        build();
    }
    load();
}

TreePlugin::~TreePlugin()
{
    if (handle_) ::dlclose(handle_);
}

void TreePlugin::build()
{
    const fs::path dir = treeBuildDir_.empty() ? buildDir_ : treeBuildDir_;
    std::string log;
    if (runCommand("cmake --build " + shellQuote(dir.string()) + " --target " + target_, log) != 0)
        throw TreeError(label_ + " does not compile:\n" + log);
}

void TreePlugin::load()
{
    // dlopen of a path already loaded returns the old module, and a module may refuse to unload
    // at all (libstdc++'s unique symbols): load a private copy of a new name each time instead.
    char dirTemplate[] = "/tmp/rt-preview-XXXXXX";
    if (!::mkdtemp(dirTemplate)) throw TreeError("cannot make a temporary folder in /tmp");
    const fs::path copy = fs::path(dirTemplate) / (std::to_string(++loads_) + "-" + modulePath_.filename().string());
    std::error_code ec;
    fs::copy_file(modulePath_, copy, ec);
    void* handle = ec ? nullptr : ::dlopen(copy.c_str(), RTLD_NOW | RTLD_LOCAL);
    const std::string why = ec ? ec.message() : handle ? std::string() : std::string(::dlerror());
    fs::remove_all(dirTemplate, ec);  // the mapping outlives the file
    if (!handle) throw TreeError("cannot load " + modulePath_.string() + ": " + why);

    auto entry = reinterpret_cast<RtTreeModuleEntry>(::dlsym(handle, RT_TREE_MODULE_SYMBOL));
    const RtTreeModuleApi* api = entry ? entry() : nullptr;
    if (!api || api->abi != RT_TREE_MODULE_ABI) {
        ::dlclose(handle);
        throw TreeError(modulePath_.string() + ": not a tree module of this kit (rebuild it)");
    }
    if (handle_) ::dlclose(handle_);
    handle_ = handle;
    api_ = api;
}

}  // namespace rt::preview
