// Stage 2: the solution (trusted, cached by content) and the submission (in its sandbox).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <sys/stat.h>

#include "line_diff.hpp"
#include "stages.hpp"

namespace rt::grading {

namespace fs = std::filesystem;

namespace {

double since(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

TreeBuild buildSolution(const Run& run)
{
    BuildRequest solReq;
    solReq.name = "the solution";
    solReq.sourceDir = run.folder->trustedDir() + "/solution-src";
    if (const std::string err = copyTreeSources(run.solutionDir, solReq.sourceDir); !err.empty())
        throw std::runtime_error("the solution: " + err);
    solReq.sdkDir = run.fwBuild + "/sdk";
    solReq.precisions = {Precision::Float, Precision::Double};
    solReq.seconds = run.rubric.compileSeconds * 3;
    // The trusted workers live where the submission's uid cannot read or run them (it could
    // otherwise ask the solution for its answers).
    TreeBuild solution = buildCachedTree(solReq, run.cacheDir + "/trees", run.folder->trustedDir() + "/bin", "solution");
    if (!solution.ok) throw std::runtime_error("the solution does not build:\n" + solution.log);
    return solution;
}

namespace {

// The files graded, and the lines where trace.cpp differs from the kit's (the starter's, which is
// the framework given to every student).
void describeSources(const Run& run, const std::string& dir, BuildOutcome& out)
{
    for (const char* name : {"intersect.cpp", "trace.cpp"}) {
        const std::string text = readFile(dir + "/" + name);
        out.files.push_back({name, text.size(), std::size_t(std::count(text.begin(), text.end(), '\n'))});
    }
    const std::string kit = run.root + "/starter/trace.cpp";
    if (!fs::exists(kit)) return;
    const LineDiff diff = lineDiff(readFile(kit), readFile(dir + "/trace.cpp"), "the kit's", "yours");
    out.traceChanged = !diff.same;
    out.traceDiff = diff.text;
}

}  // namespace

BuildOutcome buildTrees(const Run& run)
{
    BuildOutcome out;
    Builds& builds = out.builds;
    const auto t00 = std::chrono::steady_clock::now();
    builds.solution = buildSolution(run);
    out.solutionBuildSeconds = since(t00);

    const auto t0 = std::chrono::steady_clock::now();
    const std::string subSrc = run.folder->publicDir() + "/src";
    if (const std::string copyError = copyTreeSources(run.opts.tree, subSrc); !copyError.empty()) {
        builds.submission.log = copyError;
        out.problem = copyError;
        addEvent(out.events, EventKind::MissingFile, "submission", copyError);
    } else {
        ::chmod(subSrc.c_str(), 0755);
        describeSources(run, subSrc, out);
        BuildRequest req;
        req.name = "your submission";
        req.sourceDir = subSrc;
        req.sdkDir = run.sdkDir;
        req.precisions = {run.opts.precision};
        req.sandbox = run.sandbox.get();
        req.jobDir = run.folder->newJob("compile", run.sandbox.get());
        req.logsDir = run.folder->logsDir();
        req.configuredCache = run.cacheDir + "/configured";
        req.seconds = run.rubric.compileSeconds;
        req.reuse = &builds.solution.trace;
        req.symbolCache = run.cacheDir;
        builds.submission = buildTree(req);
        if (builds.submission.ok) {
            // The worker, copied out of the file the compile could write into one it cannot.
            builds.subWorker = run.folder->binDir() + "/submission";
            try {
                const std::string worker = readChildFile(builds.submission.worker, std::size_t(256) << 20);
                if (worker.empty()) throw std::runtime_error("the worker file is empty");
                writeNewFile(builds.subWorker, worker, 0755);
            } catch (const std::exception& e) {
                builds.submission.ok = false;
                builds.submission.log += std::string("\nthe build made no usable worker: ") + e.what();
            }
        }
        if (!builds.submission.ok && !builds.submission.refused.empty()) {
            out.problem = builds.submission.refused;
            addEvent(out.events, EventKind::CompileError, "build", builds.submission.refused);
        } else if (!builds.submission.ok) {
            out.problem = "the submission does not compile (the compiler's messages are in the report)";
            addEvent(out.events, EventKind::CompileError, "build",
                     "your code does not compile; the compiler's messages are in the report");
        }
    }
    out.compileSeconds = since(t0);
    out.ok = builds.submission.ok;
    out.log = builds.submission.log;
    return out;
}

}  // namespace rt::grading
