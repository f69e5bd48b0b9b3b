#pragma once
// The tree's build in the window: on a thread of its own, so that the window keeps drawing its
// progress, and what the panel shows of it.
#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tree_plugin.hpp"

namespace rt::preview {

// What the tree's build is doing, for the panel.
struct BuildState {
    bool building = false;
    BuildProgress progress;
    std::string error;               // the last build's failure (the compiler's output), or empty
    std::vector<std::string> errors; // its "file:line: error: ..." lines
    void setError(const std::string& log);
};

// Builds a tree on a thread of its own.
class Builder {
public:
    Builder() = default;
    ~Builder();
    Builder(const Builder&) = delete;
    Builder& operator=(const Builder&) = delete;

    bool running() const { return thread_.joinable(); }
    // Starts building `tree` (which must outlive the build); nothing while a build runs.
    void start(TreePlugin& tree);
    // When the build has finished: true, with the error (empty when it built).
    bool finished(std::string& error);
    BuildProgress progress();

private:
    std::thread thread_;
    std::atomic<bool> done_{false};
    std::mutex mutex_;
    BuildProgress progress_;
    std::string error_;
};

}  // namespace rt::preview
