#pragma once
// Building a tree (a submission, the solution, a mistake) against the framework SDK (BUILD/sdk,
// grader/sdk/CMakeLists.txt): only the tree's intersect.cpp and trace.cpp and the worker's
// one-line entry compile. A submission compiles in its sandbox, seeing the SDK and the system only.
#include <map>
#include <string>
#include <vector>

#include "rt/files.hpp"  // readFile, writeFile: the grader's own files (never a child's: see writeNewFile)
#include "sandbox.hpp"
#include "vocabulary.hpp"

namespace rt::grading {

// The objects of a trace.cpp compiled by an earlier trusted build (the solution's), by precision,
// and the text they were compiled from: a build of one precision whose trace.cpp is the same file,
// byte for byte, links the object instead of compiling it again (0.7 s of CPU). Most trees keep
// the kit's trace.cpp: the submissions and the catalogue of mistakes.
struct TraceObjects {
    std::string source;
    std::map<Precision, std::string> byPrecision;
};

struct BuildRequest {
    std::string name;          // for messages: "your submission", "the solution"
    std::string sourceDir;     // a folder holding intersect.cpp and trace.cpp (already a private copy)
    std::string buildDir;      // a trusted build's folder, made here (a sandboxed one builds in its /tmp)
    std::string sdkDir;        // the framework SDK
    std::vector<Precision> precisions = {Precision::Float};  // a worker per precision
    const Sandbox* sandbox = nullptr;  // who compiles: the submission in its sandbox, trusted trees not
    std::string jobDir;        // with a sandbox: the compile's own folder (root's, with tmp/ given to it)
    std::string logsDir;       // with a sandbox: where its log goes
    std::string configuredCache;  // with a sandbox: where the configured build folder is kept ("": none)
    const TraceObjects* reuse = nullptr;  // objects of a trace.cpp this tree's may be (else it compiles)
    std::string symbolCache;   // with a sandbox: where the libraries' symbols are kept ("": not checked)
    double seconds = 120;      // for configure and build together
};

struct TreeBuild {
    bool ok = false;
    std::string log;           // the compiler's messages, for the report
    // Why a tree that compiled is refused, in words ("" when it is not): its objects define a
    // function or object of the C or C++ library or of the framework, which would replace theirs.
    std::string refused;
    std::string worker;        // the worker of the first precision asked for
    std::string workerDouble;  // the double-precision worker, when asked for
    double seconds = 0;
    bool cached = false;
    TraceObjects trace;        // a cached trusted build's: its trace.cpp's objects, kept in the cache
};

TreeBuild buildTree(const BuildRequest& request);

// Runs one child of a sandboxed compile's exact shape (request.sandbox, its job folder read-only
// with the one writable output in it, the SDK at its path inside, the size-limited /tmp, the
// process cap) that checks what a compile needs and writes its output. "" when it did; else why
// not, in words: bubblewrap's own messages when the sandbox failed.
std::string probeSandbox(const BuildRequest& request);

// A trusted tree (solution, mistake, calibration) built once and kept under cacheDir, keyed by
// the content of its two files and of the framework build; the workers are copied to binDir.
TreeBuild buildCachedTree(const BuildRequest& request, const std::string& cacheDir, const std::string& binDir,
                          const std::string& binName);

// Copies a tree's two files into dir (refusing links, folders and files over 1 MiB). Returns an
// error in words, or "" when done.
std::string copyTreeSources(const std::string& treeDir, const std::string& dir);

// Creates path (never following or replacing anything there) with text and mode.
void writeNewFile(const std::string& path, const std::string& text, unsigned mode);
// Reads a regular file a child wrote, never following a link, at most maxBytes.
std::string readChildFile(const std::string& path, std::size_t maxBytes);
std::string hashText(const std::string& text);  // a stable 16-hex-digit hash (FNV-1a, 64 bits)

}  // namespace rt::grading
