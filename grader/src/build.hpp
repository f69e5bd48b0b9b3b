#pragma once
// Building a tree (a submission, the solution, a mistake) against the prebuilt framework with
// cmake/tree: only the tree's intersect.cpp and trace.cpp and the worker's one-line entry compile.
#include <string>

#include "sandbox.hpp"

namespace rt::grading {

struct BuildRequest {
    std::string name;          // for messages: "your submission", "the solution"
    std::string sourceDir;     // a folder holding intersect.cpp and trace.cpp (already a private copy)
    std::string buildDir;      // made here
    std::string supportDir;    // holds tree_hook.cmake and worker_entry.cpp
    std::string repoRoot;      // the kit: cmake/tree lives here
    std::string frameworkBuild;
    bool withDouble = false;   // also the double-precision worker
    Identity identity;         // who compiles (the submission: unprivileged)
    double seconds = 120;      // for configure and build together
};

struct TreeBuild {
    bool ok = false;
    std::string log;           // the compiler's messages, for the report
    std::string worker;        // rt-grade-worker of the tree's own precision
    std::string workerDouble;  // with withDouble
    double seconds = 0;
    bool cached = false;
};

TreeBuild buildTree(const BuildRequest& request);

// A trusted tree (solution, mistake, calibration) built once and kept under cacheDir, keyed by
// the content of its two files and of the framework build; the workers are copied to binDir.
TreeBuild buildCachedTree(const BuildRequest& request, const std::string& cacheDir, const std::string& binDir,
                          const std::string& binName);

// Copies a tree's two files into dir (refusing links, folders and files over 1 MiB). Returns an
// error in words, or "" when done.
std::string copyTreeSources(const std::string& treeDir, const std::string& dir);

std::string readFile(const std::string& path);
void writeFile(const std::string& path, const std::string& text);
std::string hashText(const std::string& text);  // a stable 16-hex-digit hash (FNV-1a, 64 bits)

}  // namespace rt::grading
