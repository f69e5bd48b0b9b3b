#include "tree_plugin.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>

namespace rt::preview {

namespace fs = std::filesystem;

namespace {

std::string shellQuote(const std::string& s)
{
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

// Runs a shell command; every line it prints goes to onLine. Returns its exit status and what it printed.
int runCommand(const std::string& command, std::string& output, const std::function<void(const std::string&)>& onLine = {})
{
    output.clear();
    FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return -1;
    std::array<char, 4096> chunk;
    std::string line;
    while (std::fgets(chunk.data(), int(chunk.size()), pipe)) {
        output += chunk.data();
        line += chunk.data();
        if (!line.empty() && line.back() == '\n') {
            line.pop_back();
            if (onLine) onLine(line);
            line.clear();
        }
    }
    if (!line.empty() && onLine) onLine(line);
    const int status = ::pclose(pipe);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

void BuildProgress::read(const std::string& text)
{
    int k = 0, n = 0, used = 0;
    if (std::sscanf(text.c_str(), "[%d/%d]%n", &k, &n, &used) == 2 && n > 0) {
        done = k;
        total = n;
        line = text.substr(std::size_t(used));
        while (!line.empty() && line.front() == ' ') line.erase(line.begin());
    } else if (!text.empty()) {
        line = text;
    }
}

TreePlugin::TreePlugin(std::string tree, fs::path buildDir, fs::path sourceDir) :
    tree_(std::move(tree)), label_(tree_), buildDir_(std::move(buildDir)), sourceDir_(std::move(sourceDir))
{
    if (tree_ == "starter" || tree_ == "solution" || tree_ == "solution_double") {
        target_ = "rt_module_" + tree_;
        modulePath_ = buildDir_ / ("rt-tree-" + tree_ + ".so");
        return;
    }
    treeDir_ = fs::absolute(tree_);
    if (!fs::is_regular_file(treeDir_ / "intersect.cpp") || !fs::is_regular_file(treeDir_ / "trace.cpp"))
        throw TreeError(tree_ + ": not a tree (expected intersect.cpp and trace.cpp in it)");
    label_ = treeDir_.lexically_normal().string();
    // The folder ./rt render --tree uses for the same tree, named by cmake/tree/folder.cmake:
    // one configure serves both.
    std::string folder;
    const std::string name = "cmake -DRT_FRAMEWORK_BUILD=" + shellQuote(buildDir_.string()) + " -DRT_TREE_DIR=" +
                             shellQuote(treeDir_.string()) + " -P " +
                             shellQuote((sourceDir_ / "cmake" / "tree" / "folder.cmake").string());
    if (runCommand(name, folder) != 0 || folder.empty())
        throw TreeError("cannot name the build folder of " + label_ + ": " + folder);
    while (!folder.empty() && (folder.back() == '\n' || folder.back() == '\r')) folder.pop_back();
    treeBuildDir_ = folder;
    target_ = "rt_module_tree";
    modulePath_ = treeBuildDir_ / "rt-tree-tree.so";
}

void TreePlugin::build(const std::function<void(const std::string&)>& onLine)
{
    std::string log;
    if (!treeBuildDir_.empty() && !fs::exists(treeBuildDir_ / "build.ninja")) {
        const std::string configure = "cmake -S " + shellQuote((sourceDir_ / "cmake" / "tree").string()) + " -B " +
                                      shellQuote(treeBuildDir_.string()) + " -G Ninja -DRT_FRAMEWORK_BUILD=" +
                                      shellQuote(buildDir_.string()) + " -DRT_TREE_DIR=" + shellQuote(treeDir_.string());
        if (onLine) onLine("configuring the build of " + label_);
        if (runCommand(configure, log, onLine) != 0) throw TreeError("cannot configure a build of " + tree_ + ":\n" + log);
    }
    const fs::path dir = treeBuildDir_.empty() ? buildDir_ : treeBuildDir_;
    if (runCommand("cmake --build " + shellQuote(dir.string()) + " --target " + target_, log, onLine) != 0)
        throw TreeError(label_ + " does not compile:\n" + log);
}

}  // namespace rt::preview
