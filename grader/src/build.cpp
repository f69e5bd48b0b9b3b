#include "build.hpp"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace rt::grading {

namespace fs = std::filesystem;

std::string readFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + path);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

void writeFile(const std::string& path, const std::string& text)
{
    const std::string temp = path + ".tmp" + std::to_string(::getpid());
    {
        std::ofstream out(temp, std::ios::binary);
        if (!out) throw std::runtime_error("cannot write " + path);
        out << text;
        if (!out.flush()) throw std::runtime_error("cannot write " + path);
    }
    fs::rename(temp, path);
}

std::string hashText(const std::string& text)
{
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : text) {
        h ^= c;
        h *= 1099511628211ull;
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

std::string copyTreeSources(const std::string& treeDir, const std::string& dir)
{
    fs::create_directories(dir);
    for (const char* file : {"intersect.cpp", "trace.cpp"}) {
        const fs::path from = fs::path(treeDir) / file;
        std::error_code ec;
        const auto status = fs::symlink_status(from, ec);
        if (ec || !fs::exists(status)) return std::string(file) + " is missing (a submission holds intersect.cpp and trace.cpp)";
        if (!fs::is_regular_file(status)) return std::string(file) + " is not a plain file (a link or a folder)";
        if (fs::file_size(from) > (std::size_t(1) << 20)) return std::string(file) + " is over 1 MiB";
        writeFile((fs::path(dir) / file).string(), readFile(from.string()));
    }
    return {};
}

TreeBuild buildTree(const BuildRequest& request)
{
    TreeBuild build;
    const auto start = std::chrono::steady_clock::now();
    fs::create_directories(request.buildDir);
    if (request.identity.uid >= 0) {
        ::chown(request.buildDir.c_str(), uid_t(request.identity.uid), gid_t(request.identity.gid));
        ::chmod(request.buildDir.c_str(), 0700);
    }

    ChildSpec configure;
    configure.argv = {"/usr/bin/cmake", "-S", request.repoRoot + "/cmake/tree", "-B", request.buildDir, "-G", "Ninja",
                      "-DCMAKE_BUILD_TYPE=Release", "-DRT_FRAMEWORK_BUILD=" + request.frameworkBuild,
                      "-DRT_TREE_DIR=" + request.sourceDir, "-DRT_TREE_NAME=tree",
                      "-DRT_TREE_HOOKS=" + request.supportDir + "/tree_hook.cmake"};
    if (request.withDouble) configure.argv.push_back("-DRT_TREE_DOUBLE=ON");
    configure.workDir = request.buildDir;
    configure.logPath = request.buildDir + ".configure.log";
    configure.identity = request.identity;
    configure.env = {"TMPDIR=" + request.buildDir};
    configure.limits.wallSeconds = request.seconds;
    configure.limits.cpuSeconds = request.seconds;
    configure.limits.addressSpace = std::size_t(4) << 30;
    configure.limits.fileSize = std::size_t(512) << 20;
    configure.limits.outputKept = 64 << 10;
    const ChildResult configured = runChild(configure);
    if (!configured.ok()) {
        build.log = "configuring the build failed: " + configured.describe() + "\n" + configured.output;
        return build;
    }

    ChildSpec compile = configure;
    compile.argv = {"/usr/bin/cmake", "--build", request.buildDir, "--target", "rt-grade-worker-tree"};
    if (request.withDouble) compile.argv.push_back("rt-grade-worker-tree_double");
    compile.argv.push_back("--");
    compile.argv.push_back("-j2");
    compile.logPath = request.buildDir + ".build.log";
    compile.limits.wallSeconds = compile.limits.cpuSeconds =
        std::max(10.0, request.seconds - configured.wallSeconds);
    const ChildResult compiled = runChild(compile);
    build.log = compiled.output;
    build.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!compiled.ok()) {
        if (compiled.timedOut) build.log = "the compiler ran past its time limit\n" + build.log;
        return build;
    }
    build.worker = request.buildDir + "/rt-grade-worker-tree";
    if (request.withDouble) build.workerDouble = request.buildDir + "/rt-grade-worker-tree_double";
    build.ok = fs::exists(build.worker) && (!request.withDouble || fs::exists(build.workerDouble));
    if (!build.ok) build.log += "\nthe build finished without making the worker";
    return build;
}

TreeBuild buildCachedTree(const BuildRequest& request, const std::string& cacheDir, const std::string& binDir,
                          const std::string& binName)
{
    // The key: the tree's files, the precision, and the framework and worker libraries it links.
    std::string key = readFile(request.sourceDir + "/intersect.cpp") + '\0' + readFile(request.sourceDir + "/trace.cpp");
    key += request.withDouble ? "double" : "float";
    for (const char* lib : {"/rt-framework-targets.cmake", "/framework/librt_framework_float.a",
                            "/framework/librt_framework_double.a", "/grader/librt_grade_worker_float.a",
                            "/grader/librt_grade_worker_double.a"}) {
        std::error_code ec;
        const auto when = fs::last_write_time(request.frameworkBuild + lib, ec);
        if (!ec) key += std::to_string(when.time_since_epoch().count());
    }
    const std::string dir = cacheDir + "/" + hashText(key);
    // Graders of a batch share the cache: one builds a tree while the others wait for it.
    fs::create_directories(cacheDir);
    const int lock = ::open((dir + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
    if (lock >= 0) ::flock(lock, LOCK_EX);
    struct Unlock {
        int fd;
        ~Unlock() { if (fd >= 0) ::close(fd); }
    } unlock{lock};
    TreeBuild build;
    const std::string worker = dir + "/worker", workerDouble = dir + "/worker_double";
    if (fs::exists(worker) && (!request.withDouble || fs::exists(workerDouble))) {
        build.ok = true;
        build.cached = true;
    } else {
        BuildRequest here = request;
        here.buildDir = dir + ".build";
        std::error_code ec;
        fs::remove_all(here.buildDir, ec);
        fs::create_directories(dir);
        build = buildTree(here);
        if (!build.ok) return build;
        fs::copy_file(build.worker, worker, fs::copy_options::overwrite_existing);
        if (request.withDouble) fs::copy_file(build.workerDouble, workerDouble, fs::copy_options::overwrite_existing);
        fs::remove_all(here.buildDir, ec);
    }
    // A copy per run, in the run's own folder: the sandboxed children cannot see the cache.
    fs::create_directories(binDir);
    build.worker = binDir + "/" + binName;
    fs::copy_file(worker, build.worker, fs::copy_options::overwrite_existing);
    if (request.withDouble) {
        build.workerDouble = binDir + "/" + binName + "_double";
        fs::copy_file(workerDouble, build.workerDouble, fs::copy_options::overwrite_existing);
    }
    return build;
}

}  // namespace rt::grading
