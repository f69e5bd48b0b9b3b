// Stage 1: everything a grading needs before it builds anything.
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

#include "rt/schedule.hpp"
#include "stages.hpp"
#include "text.hpp"

namespace rt::grading {

namespace fs = std::filesystem;

namespace {

// The build's grader-cache/, or, for a user who may not write there (grading with a build that
// root made), a cache of that user's own.
std::string cacheFolder(const std::string& fwBuild)
{
    std::error_code ec;
    std::string dir = fwBuild + "/grader-cache";
    fs::create_directories(dir, ec);
    if (ec || ::access(dir.c_str(), W_OK | X_OK) != 0) {
        const char* xdg = std::getenv("XDG_CACHE_HOME");
        const char* home = std::getenv("HOME");
        const std::string base = xdg && *xdg ? xdg : std::string(home && *home ? home : "/tmp") + "/.cache";
        dir = base + "/rt-grade/" + hashText(fs::weakly_canonical(fwBuild).string());
        fs::create_directories(dir);
    }
    ::chmod(dir.c_str(), 0700);
    return dir;
}

// A precompiled header older than a header it read (the system's C or C++ library updated since the
// kit was built) fails every compile that uses it: the grader's fault, said before any is blamed.
// Its depfile (cmake/RtSdk.cmake) lists what it read.
void checkPrecompiledHeader(const std::string& pch)
{
    std::error_code ec;
    const auto made = fs::last_write_time(pch, ec);
    if (ec) return;  // not made here (another compiler): the trees parse the header
    std::ifstream deps(pch + ".d");
    std::string word;
    while (deps >> word) {
        if (word == "\\" || word.back() == ':') continue;
        struct stat st {};
        if (::stat(word.c_str(), &st) != 0) {
            // Gone is stale; what this user may not look at (a copy of a build made elsewhere) is not judged.
            if (errno == ENOENT)
                throw GraderFault("the SDK's precompiled header " + pch + " was made from " + word +
                                  ", which is gone: rebuild the kit (./rt setup, or cmake --build)");
            continue;
        }
        const auto changed = fs::last_write_time(word, ec);
        if (ec) {
            ec.clear();
            continue;
        }
        if (changed > made)
            throw GraderFault("the SDK's precompiled header " + pch + " is older than " + word +
                              " (the system's headers changed since the kit was built): rebuild the kit "
                              "(./rt setup, or cmake --build on its build folder)");
    }
}

// Whether namespaces work here is known from a child of a compile's exact shape, run before the
// first real one: bubblewrap's versions differ in what mount layouts they accept, and a probe of
// another shape passed where every job then failed. Sandbox::probed() decides what follows.
void chooseIsolation(Run& run)
{
    Sandbox& box = *run.sandbox;
    for (int attempt = 0; box.mode() == Isolation::Namespaces && attempt < 2; ++attempt) {
        BuildRequest probe;
        probe.sandbox = &box;
        probe.sdkDir = run.sdkDir;
        probe.jobDir = run.folder->newJob("probe", &box);
        probe.logsDir = run.folder->logsDir();
        const std::string why = rt::grading::probeSandbox(probe);
        std::error_code ec;
        fs::remove_all(probe.jobDir, ec);
        if (!box.probed(why.empty(), why)) break;
    }
}

}  // namespace

std::vector<Event> prepare(Run& run)
{
    std::vector<Event> events;
    const Options& opts = run.opts;
    run.root = repoRoot();
    run.fwBuild = frameworkBuild();
    run.rubric = loadRubric(run.root + "/grader/rubric.json");

    if (!fs::exists(run.fwBuild + "/sdk/rt-sdk-config.cmake"))
        throw std::runtime_error("the framework SDK " + run.fwBuild + "/sdk is not built (run ./rt setup)");
    checkPrecompiledHeader(run.fwBuild + "/sdk/pch/student.hpp.gch");
    run.solutionDir = opts.solution.empty() ? run.root + "/solution" : opts.solution;
    if (!fs::exists(run.solutionDir + "/intersect.cpp"))
        throw std::runtime_error("no solution to grade against: " + run.solutionDir + "/intersect.cpp is missing");
    if (!fs::is_directory(opts.tree)) throw std::runtime_error(opts.tree + ": not a folder");
    // A link is never followed into what it names (a neighbour's folder, the kit's solution/).
    std::string named = opts.tree;
    while (named.size() > 1 && named.back() == '/') named.pop_back();  // "link/" would name its target
    if (fs::is_symlink(named))
        throw std::runtime_error(cleanLine(opts.tree) + ": a link, not a folder: grade the folder itself (or a copy of it)");

    run.treeDir = fs::weakly_canonical(opts.tree).string();
    run.treeName = fs::path(run.treeDir).filename().string();
    run.seed = opts.seedGiven ? opts.seed : std::random_device{}() ^ (std::uint64_t(std::random_device{}()) << 32);
    const std::string outDir = opts.out.empty() ? run.root + "/build/grades/" + run.treeName : opts.out;
    fs::create_directories(outDir);
    run.outDir = fs::canonical(outDir).string();
    if (::geteuid() == 0) ::chmod(run.outDir.c_str(), 0700);
    if (!opts.quiet) std::cerr << "rt-grade: grading " << cleanLine(run.treeDir) << " with seed " << run.seed << "\n";

    run.cacheDir = cacheFolder(run.fwBuild);

    run.sandbox = Sandbox::create(opts.isolation, opts.uid, opts.bwrap);
    // A child of the submission and everything it starts share one memory limit and one task cap.
    run.sandbox->limitCgroups(opts.memoryMiB > 0 ? opts.memoryMiB << 20 : run.rubric.memoryBytes, 512);
    run.folder = std::make_unique<RunFolder>(run.sandbox->ownUid() ? run.sandbox->gid() : -1);
    // What the children see of the kit: the SDK, a copy of its own in the run's public folder.
    run.sdkDir = run.folder->publicDir() + "/sdk";
    copyTree(run.fwBuild + "/sdk", run.sdkDir);
    chooseIsolation(run);

    if (run.sandbox->mode() == Isolation::Fallback && !run.sandbox->ownUid()) {
        // Neither namespaces nor a uid of its own: the submission would run as the grader's own
        // user, able to read and change whatever that user may (the solution, the grader's cache).
        if (!opts.trustedSubmissions)
            throw GraderFault("refusing to run the submission as this user (" + run.sandbox->fallbackReason() +
                              ", and only root can give it a uid of its own): it could read the solution and change "
                              "the grader's files. Grade as root, or where user namespaces are allowed; or, for code "
                              "you trust (your own), pass --trusted-submissions");
        addEvent(events, EventKind::Sandbox, "isolation",
                 "--trusted-submissions: the submission ran as the grader's own user, with rlimits only");
    }
    run.isolationMode = run.sandbox->mode();
    run.isolation = run.sandbox->describe();
    if (run.sandbox->mode() == Isolation::Fallback && ::geteuid() == 0) {
        // Without namespaces only permissions keep the kit (the solution, the hidden scenes, the
        // builds) from the submission's uid: the kit's folder and its build are closed to others.
        for (const std::string& dir : {run.root, run.fwBuild}) ::chmod(dir.c_str(), 0700);
        run.isolation += "; the kit's folder and its build are closed to other users";
    }
    if (run.sandbox->mode() == Isolation::Fallback)
        addEvent(events, EventKind::Sandbox, "isolation", "the grader runs without namespaces: " + run.isolation);
    run.threads = opts.jobs > 0 ? opts.jobs : std::max(1, std::min(4, hardwareThreads()));
    return events;
}

}  // namespace rt::grading
