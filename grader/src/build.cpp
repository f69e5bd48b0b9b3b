#include "build.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "text.hpp"

namespace rt::grading {

namespace fs = std::filesystem;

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

void writeNewFile(const std::string& path, const std::string& text, unsigned mode)
{
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode_t(mode));
    if (fd < 0) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
    std::size_t done = 0;
    while (done < text.size()) {
        const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n <= 0) {
            ::close(fd);
            throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
        }
        done += std::size_t(n);
    }
    ::fchmod(fd, mode_t(mode));
    ::close(fd);
}

std::string readChildFile(const std::string& path, std::size_t maxBytes)
{
    const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw std::runtime_error("no file was written");
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        throw std::runtime_error("what was written is not a plain file");
    }
    if (std::size_t(st.st_size) > maxBytes) {
        ::close(fd);
        throw std::runtime_error("the file written is larger than " + std::to_string(maxBytes >> 20) + " MiB");
    }
    std::string text(std::size_t(st.st_size), '\0');
    const ssize_t n = ::pread(fd, text.data(), text.size(), 0);
    ::close(fd);
    if (n != ssize_t(text.size())) throw std::runtime_error("the file written cannot be read");
    return text;
}

std::string copyTreeSources(const std::string& treeDir, const std::string& dir)
{
    fs::create_directories(dir);
    for (const char* file : {"intersect.cpp", "trace.cpp"}) {
        const std::string from = (fs::path(treeDir) / file).string();
        // Opened without following a link: a submission is its two plain files.
        const int fd = ::open(from.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0) {
            if (errno == ELOOP) return std::string(file) + " is a link: a submission holds two plain files, intersect.cpp and trace.cpp";
            return std::string(file) + " is missing (a submission holds intersect.cpp and trace.cpp)";
        }
        struct stat st {};
        const bool regular = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
        ::close(fd);
        if (!regular) return std::string(file) + " is not a plain file (a folder, a device or a pipe)";
        if (std::size_t(st.st_size) > (std::size_t(1) << 20)) return std::string(file) + " is over 1 MiB";
        std::string text;
        try {
            text = readChildFile(from, std::size_t(1) << 20);
        } catch (const std::exception& e) {
            return std::string(file) + ": " + e.what();
        }
        writeNewFile((fs::path(dir) / file).string(), text, 0644);
    }
    return {};
}

namespace {

// An entry of the cache, held for as long as this lives: `entry`.lock, locked exclusively.
class CacheLock {
public:
    explicit CacheLock(const std::string& entry) : fd_(::open((entry + ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600))
    {
        if (fd_ >= 0) ::flock(fd_, LOCK_EX);
    }
    ~CacheLock()
    {
        if (fd_ >= 0) ::close(fd_);
    }
    CacheLock(const CacheLock&) = delete;
    CacheLock& operator=(const CacheLock&) = delete;

private:
    int fd_;
};

std::string joined(const std::vector<Precision>& items, const char* separator)
{
    std::string out;
    for (const Precision item : items) out += (out.empty() ? "" : separator) + toText(item);
    return out;
}

// The compiler that built the SDK (its libraries and precompiled header) builds the trees too,
// where a child can run it: a compiler under /usr, which every child sees. "" leaves CMake's choice.
std::string treeCompiler()
{
#ifdef RT_GRADE_CXX
    const std::string cxx = RT_GRADE_CXX;
    if (cxx.rfind("/usr/", 0) == 0 && ::access(cxx.c_str(), X_OK) == 0) return cxx;
#endif
    return {};
}

// The object of request.reuse that this build may link instead of compiling its trace.cpp, or "".
std::string reusableTrace(const BuildRequest& request)
{
    if (!request.reuse || request.precisions.size() != 1) return {};
    const auto object = request.reuse->byPrecision.find(request.precisions.front());
    if (object == request.reuse->byPrecision.end()) return {};
    try {
        if (readFile(request.sourceDir + "/trace.cpp") != request.reuse->source) return {};
    } catch (const std::exception&) {
        return {};
    }
    return object->second;
}

// The configure of a trusted tree's build in request.buildDir, as the grader.
ChildSpec trustedConfigure(const BuildRequest& request)
{
    ChildSpec configure;
    configure.argv = {"/usr/bin/cmake", "-S", request.sdkDir + "/tree", "-B", request.buildDir, "-G", "Ninja",
                      "-DCMAKE_BUILD_TYPE=Release", "-DRT_TREE_DIR=" + request.sourceDir,
                      "-DRT_TREE_PRECISIONS=" + joined(request.precisions, ";")};
    if (const std::string cxx = treeCompiler(); !cxx.empty()) configure.argv.push_back("-DCMAKE_CXX_COMPILER=" + cxx);
    if (const std::string trace = reusableTrace(request); !trace.empty())
        configure.argv.push_back("-DRT_TREE_TRACE_OBJECT=" + trace);
    configure.workDir = request.buildDir;
    configure.logPath = request.buildDir + ".configure.log";
    configure.limits.wallSeconds = request.seconds;
    configure.limits.cpuSeconds = request.seconds;
    configure.limits.addressSpace = std::size_t(4) << 30;
    configure.limits.fileSize = std::size_t(512) << 20;
    configure.limits.outputKept = 64 << 10;
    return configure;
}

// A trusted tree: configure and build in buildDir, as the grader.
TreeBuild buildTrusted(const BuildRequest& request)
{
    TreeBuild build;
    const auto start = std::chrono::steady_clock::now();
    fs::create_directories(request.buildDir);
    const ChildSpec configure = trustedConfigure(request);
    const ChildResult configured = runChild(configure);
    if (!configured.ok()) {
        build.log = "configuring the build failed: " + configured.describe() + "\n" + configured.output;
        return build;
    }
    ChildSpec compile = configure;
    compile.argv = {"/usr/bin/ninja", "-C", request.buildDir, "-j2"};
    compile.logPath = request.buildDir + ".build.log";
    compile.limits.wallSeconds = compile.limits.cpuSeconds = std::max(10.0, request.seconds - configured.wallSeconds);
    const ChildResult compiled = runChild(compile);
    build.log = compiled.output;
    build.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!compiled.ok()) {
        if (compiled.timedOut) build.log = "the compiler ran past its time limit\n" + build.log;
        return build;
    }
    build.worker = request.buildDir + "/rt-grade-worker-" + toText(request.precisions.front());
    for (const Precision p : request.precisions)
        if (p == Precision::Double) build.workerDouble = request.buildDir + "/rt-grade-worker-" + toText(p);
    build.ok = fs::exists(build.worker) && (build.workerDouble.empty() || fs::exists(build.workerDouble));
    if (!build.ok) build.log += "\nthe build finished without making the worker";
    return build;
}

// With namespaces a sandboxed build sees the SDK here and builds in /tmp/build, whatever the run:
// one configured build folder then serves every submission (configuredBuild).
constexpr const char* kSdkInside = "/opt/rt-sdk";

// The configure of a sandboxed build, in sh: the SDK in $RT_SDK, the tree in $RT_SRC.
#define RT_CONFIGURE_COMMAND                                                                              \
    "cmake -S \"$RT_SDK/tree\" -B \"$TMPDIR/build\" -G Ninja -DCMAKE_BUILD_TYPE=Release -DRT_TREE_DIR=\"$RT_SRC\" " \
    "-DRT_TREE_PRECISIONS=\"$RT_PRECISIONS\" ${RT_CXX:+\"-DCMAKE_CXX_COMPILER=$RT_CXX\"} "                \
    "${RT_TRACE_OBJECT:+\"-DRT_TREE_TRACE_OBJECT=$RT_TRACE_OBJECT\"} >\"$TMPDIR/configure.log\" 2>&1"
const char* const kConfigureQuiet = RT_CONFIGURE_COMMAND;
const char* const kConfigure =
    RT_CONFIGURE_COMMAND " || { echo 'configuring the build failed:'; cat \"$TMPDIR/configure.log\"; exit 1; }\n";
#undef RT_CONFIGURE_COMMAND

ChildSpec sandboxedChild(const BuildRequest& request, const std::string& script, const std::string& out,
                         const std::string& logPath)
{
    const bool namespaces = request.sandbox->mode() == Isolation::Namespaces;
    ChildSpec child;
    child.argv = {"/bin/sh", "-c", script};
    child.workDir = request.jobDir;
    child.logPath = logPath;
    child.sandbox = request.sandbox;
    child.readOnly = {request.sourceDir, request.jobDir};
    if (namespaces) child.mounts = {{request.sdkDir, kSdkInside}};
    else child.readOnly.push_back(request.sdkDir);
    child.writable = {out};
    child.env = {std::string("RT_SDK=") + (namespaces ? kSdkInside : request.sdkDir), "RT_SRC=" + request.sourceDir,
                 "RT_OUT=" + out, "RT_PRECISIONS=" + toText(request.precisions.front()), "RT_CXX=" + treeCompiler()};
    child.limits.wallSeconds = request.seconds;
    child.limits.cpuSeconds = request.seconds * 2;
    child.limits.addressSpace = std::size_t(4) << 30;
    child.limits.fileSize = std::size_t(256) << 20;
    child.limits.scratchBytes = std::size_t(512) << 20;
    child.limits.outputKept = 64 << 10;
    child.limits.processes = 256;
    return child;
}

// A file in the job folder that the sandboxed child may write.
std::string childOutput(const BuildRequest& request, const char* name)
{
    const std::string path = request.jobDir + "/" + name;
    writeNewFile(path, "", 0600);
    const int jobFd = ::open(request.jobDir.c_str(), O_PATH | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (jobFd < 0) throw std::runtime_error("cannot open " + request.jobDir);
    request.sandbox->giveTo(jobFd, name);
    ::close(jobFd);
    return path;
}

// What a configured build folder depends on: the precisions, the compiler, the SDK's tree build
// and the tools' versions (by their files' times).
std::string configuredKey(const BuildRequest& request)
{
    const std::string compiler = treeCompiler().empty() ? "/usr/bin/c++" : treeCompiler();
    std::string key = joined(request.precisions, ";") + '\0' + compiler;
    for (const char* file : {"/tree/CMakeLists.txt", "/rt-sdk-config.cmake"}) key += '\0' + readFile(request.sdkDir + file);
    for (const std::string& tool : {std::string("/usr/bin/cmake"), compiler}) {
        std::error_code ec;
        key += '\0' + std::to_string(fs::last_write_time(fs::canonical(tool, ec), ec).time_since_epoch().count());
    }
    return hashText(key);
}

// CMake's cache and the results of its compiler probes for the SDK's tree build, made once and
// kept in request.configuredCache: a sandboxed build that starts from a copy configures in about
// 0.07 s instead of 0.6 s. Made by a configure of empty sources (no submission's code, so the
// folder can be trusted) in a sandbox of the same shape, so that its paths are every build's.
// Returns the copy in the job folder, "" when there is none (the build configures from scratch).
std::string configuredBuild(const BuildRequest& request)
{
    if (request.configuredCache.empty() || request.sandbox->mode() != Isolation::Namespaces) return {};
    const std::string kept = request.configuredCache + "/" + configuredKey(request);
    fs::create_directories(request.configuredCache);
    // Graders of a batch share the cache: one configures while the others wait for it.
    const CacheLock lock(kept);
    std::error_code ec;
    if (!fs::exists(kept + "/CMakeCache.txt")) {
        const std::string tar = childOutput(request, "configured.tar");
        const std::string script = std::string("set -e\nexport RT_SRC=\"$TMPDIR/empty\"\nmkdir \"$RT_SRC\"\n"
                                               ": >\"$RT_SRC/intersect.cpp\"\n: >\"$RT_SRC/trace.cpp\"\n") +
                                   kConfigure + "cd \"$TMPDIR/build\"\ntar -cf \"$RT_OUT\" CMakeCache.txt CMakeFiles/[0-9]*\n";
        if (!runChild(sandboxedChild(request, script, tar, request.logsDir + "/configure-template.log")).ok()) return {};
        fs::remove_all(kept + ".new", ec);
        fs::create_directories(kept + ".new");
        ChildSpec unpack;
        unpack.argv = {"/bin/tar", "-xf", tar, "-C", kept + ".new", "--no-same-owner", "--no-same-permissions"};
        unpack.workDir = kept + ".new";
        unpack.logPath = request.logsDir + "/configure-template-unpack.log";
        unpack.limits.wallSeconds = unpack.limits.cpuSeconds = 30;
        unpack.limits.fileSize = std::size_t(64) << 20;
        if (!runChild(unpack).ok() || !fs::exists(kept + ".new/CMakeCache.txt")) return {};
        fs::rename(kept + ".new", kept, ec);
        if (ec) return {};
    }
    // A copy the compile's uid may read: the cache is the grader's own.
    const std::string copy = request.jobDir + "/configured";
    fs::copy(kept, copy, fs::copy_options::recursive, ec);
    if (ec) return {};
    // Readable by the compile's uid whatever the cache's own permissions (Gradescope's
    // run_autograder makes the build folder, the cache inside it, the grader's alone).
    for (const auto& entry : fs::recursive_directory_iterator(copy, ec))
        fs::permissions(entry.path(), entry.is_directory() ? fs::perms(0755) : fs::perms(0644), ec);
    fs::permissions(copy, fs::perms(0755), ec);
    return copy;
}

// The functions and objects the libraries a worker links define for good (strong symbols): the C
// and C++ libraries, libm and libgcc (their dynamic symbols, as the compiler finds them) and the
// framework's and the worker's libraries in the SDK. A tree that defines one of them replaces it
// (an executable's definition comes first): its own clock_gettime or steady_clock::now would time
// itself, its own rt::loadScene would load another scene. Kept in the cache, keyed by the files.
std::set<std::string> librarySymbols(const BuildRequest& request)
{
    std::vector<std::string> dynamic, archives;
    const std::string compiler = treeCompiler().empty() ? "/usr/bin/c++" : treeCompiler();
    for (const char* lib : {"libc.so.6", "libm.so.6", "libstdc++.so.6", "libgcc_s.so.1"}) {
        ChildSpec ask;
        ask.argv = {compiler, std::string("-print-file-name=") + lib};
        ask.workDir = "/";
        ask.logPath = request.logsDir + "/print-file-name.log";
        const ChildResult r = runChild(ask);
        std::string path = readTail(ask.logPath, 4096);
        while (!path.empty() && (path.back() == '\n' || path.back() == ' ')) path.pop_back();
        if (r.ok() && !path.empty() && path[0] == '/') {
            std::error_code ec;
            const std::string real = fs::canonical(path, ec).string();
            if (!ec) dynamic.push_back(real);
        }
    }
    for (const auto& entry : fs::directory_iterator(request.sdkDir + "/lib"))
        if (entry.path().extension() == ".a") archives.push_back(entry.path().string());
    std::sort(archives.begin(), archives.end());
    std::string key = compiler;
    for (const auto& list : {dynamic, archives})
        for (const std::string& f : list) {
            std::error_code ec;
            key += '\0' + f + '\0' + std::to_string(fs::last_write_time(f, ec).time_since_epoch().count());
        }
    const std::string kept = request.symbolCache + "/library-symbols-" + hashText(key);
    std::set<std::string> names;
    std::string text;
    if (fs::exists(kept)) {
        text = readFile(kept);
    } else {
        fs::create_directories(request.symbolCache);
        for (const auto& [list, flag] : {std::make_pair(dynamic, "-D"), std::make_pair(archives, "-A")}) {
            if (list.empty()) continue;
            ChildSpec nm;
            nm.argv = {"/usr/bin/nm", flag, "-P", "--defined-only"};
            nm.argv.insert(nm.argv.end(), list.begin(), list.end());
            nm.workDir = "/";
            nm.logPath = request.logsDir + "/library-symbols.log";
            nm.limits.wallSeconds = nm.limits.cpuSeconds = 60;
            nm.limits.outputKept = std::size_t(64) << 20;
            const ChildResult r = runChild(nm);
            if (!r.ok()) throw GraderFault("nm cannot list the libraries' symbols: " + r.describe());
            text += readFile(nm.logPath);
        }
        std::string strong;
        std::istringstream lines(text);
        for (std::string line; std::getline(lines, line);) {
            // "name type value size", or with -A "file: name type ..."; a version after '@'.
            std::istringstream fields(line);
            std::vector<std::string> f;
            for (std::string w; fields >> w;) f.push_back(w);
            std::size_t at = 0;
            if (!f.empty() && f[0].back() == ':') at = 1;
            if (f.size() < at + 2) continue;
            const std::string& type = f[at + 1];
            if (type != "T" && type != "D" && type != "B" && type != "R" && type != "i") continue;
            std::string name = f[at];
            if (const std::size_t v = name.find('@'); v != std::string::npos) name.resize(v);
            strong += name + "\n";
        }
        writeFile(kept + ".new", strong);
        fs::rename(kept + ".new", kept);
        text = strong;
    }
    std::istringstream in(text);
    for (std::string name; std::getline(in, name);)
        if (!name.empty()) names.insert(name);
    return names;
}

// "" when the tree's objects define nothing of the libraries', else the refusal in words.
std::string refusedSymbols(const BuildRequest& request, const std::string& symbolsFile)
{
    std::string listed;
    try {
        listed = readChildFile(symbolsFile, std::size_t(16) << 20);
    } catch (const std::exception& e) {
        return std::string("the build's list of your symbols: ") + e.what();
    }
    const std::set<std::string> libraries = librarySymbols(request);
    std::vector<std::string> clashes;
    std::istringstream lines(listed);
    for (std::string line; std::getline(lines, line);) {
        std::istringstream fields(line);
        std::string name, type;
        if (!(fields >> name >> type) || name.back() == ':') continue;
        const bool global = type.size() == 1 && (std::isupper(static_cast<unsigned char>(type[0])) || type == "u" || type == "i");
        if (!global || type == "U") continue;
        if (libraries.count(name) && std::find(clashes.begin(), clashes.end(), name) == clashes.end()) clashes.push_back(name);
    }
    if (clashes.empty()) return {};
    std::string text = "refused: your code defines ";
    for (std::size_t i = 0; i < clashes.size() && i < 5; ++i) text += (i ? ", " : "") + cleanLine(clashes[i], 200);
    if (clashes.size() > 5) text += " and " + std::to_string(clashes.size() - 5) + " more";
    return text + ", which the C or C++ library or the framework defines: yours would replace theirs for the whole "
                  "program. Rename it (or put it in an unnamed namespace)";
}

// "" when the compile read only the tree's own files, the SDK and the system's headers (under
// /usr/include and /usr/lib: Debian 13 keeps the kernel's uapi headers in /usr/lib/linux), else the
// refusal in words. What the compiler read is ninja's record of its depfiles (ninja -t deps);
// the list's last line is the compile's $TMPDIR (its build folder is there).
std::string refusedIncludes(const BuildRequest& request, const std::string& depsFile)
{
    std::string listed;
    try {
        listed = readChildFile(depsFile, std::size_t(16) << 20);
    } catch (const std::exception& e) {
        return std::string("the build's list of the files your code read: ") + e.what();
    }
    // ninja -t deps: "TARGET: #deps N, deps mtime T (VALID)", then each file read, indented. Only
    // the tree's two objects count (a newer CMake records the link's inputs too: the system's
    // start files, the SDK's libraries, the kit's trace object).
    std::istringstream lines(listed);
    std::vector<std::string> files;
    bool ours = false;
    auto endsWith = [](const std::string& text, const std::string& tail) {
        return text.size() >= tail.size() && text.compare(text.size() - tail.size(), tail.size(), tail) == 0;
    };
    for (std::string line; std::getline(lines, line);) {
        if (line.empty()) continue;
        if (line[0] == ' ' || line[0] == '\t') {
            if (ours) files.push_back(line.substr(line.find_first_not_of(" \t")));
        } else if (const std::size_t colon = line.find(": #deps"); colon != std::string::npos) {
            const std::string target = line.substr(0, colon);
            ours = endsWith(target, "/intersect.cpp.o") || endsWith(target, "/trace.cpp.o");
        } else if (line.find(':') == std::string::npos) {
            files.push_back(line);  // the last line: the compile's $TMPDIR
        }
    }
    if (files.empty()) return {};
    const std::string tmp = files.back();
    files.pop_back();
    for (std::string& f : files)
        if (!f.empty() && f[0] != '/') f = tmp + "/build/" + f;
    const bool namespaces = request.sandbox->mode() == Isolation::Namespaces;
    const std::vector<std::string> allowed = {
        "/usr/include/", "/usr/lib/", "/usr/local/include/", (namespaces ? std::string(kSdkInside) : request.sdkDir) + "/",
        request.sourceDir + "/", tmp + "/build/"};
    std::vector<std::string> outside;
    for (const std::string& f : files) {
        const std::string path = fs::path(f).lexically_normal().string();
        const bool ok = path.find("/../") == std::string::npos &&
                        std::any_of(allowed.begin(), allowed.end(), [&](const std::string& a) { return path.rfind(a, 0) == 0; });
        if (!ok && std::find(outside.begin(), outside.end(), path) == outside.end()) outside.push_back(path);
    }
    if (outside.empty()) return {};
    std::string text = "refused: your code includes ";
    for (std::size_t i = 0; i < outside.size() && i < 3; ++i) text += (i ? ", " : "") + cleanLine(outside[i], 300);
    if (outside.size() > 3) text += " and " + std::to_string(outside.size() - 3) + " more";
    return text + ", which is neither your two files, the framework's headers nor the system's: a submission is "
                  "intersect.cpp and trace.cpp alone";
}

// A submission: one sandboxed child configures and builds in its own /tmp and copies the worker
// out into the one file it may write. It sees the SDK, its own two files and the system; with
// namespaces its configure starts from the configured build folder.
TreeBuild buildSandboxed(const BuildRequest& request)
{
    TreeBuild build;
    const auto start = std::chrono::steady_clock::now();
    const std::string configured = configuredBuild(request);
    const std::string out = childOutput(request, "worker");
    const std::string trace = reusableTrace(request);
    std::string script = "set -e\n";
    if (!configured.empty()) {
        // Should the copy fail, or CMake refuse the folder, the build configures afresh: neither
        // reads anything of the submission's, so their failure must never be the student's.
        script += std::string("if ! { mkdir \"$TMPDIR/build\" && cp -R \"$RT_CONFIGURED/.\" \"$TMPDIR/build/\" 2>/dev/null && ") +
                  kConfigureQuiet + "; }; then\nrm -rf \"$TMPDIR/build\"\n" + kConfigure + "fi\n";
    } else {
        script += kConfigure;
    }
    if (!trace.empty()) script += "echo \"trace.cpp is the kit's own, byte for byte: the solution's build of it is linked\"\n";
    script += "ninja -C \"$TMPDIR/build\" -j2\n"
              "cat \"$TMPDIR/build/rt-grade-worker-$RT_PRECISIONS\" >\"$RT_OUT\"\n";
    // What the tree's own objects define, for the check below (the kit's trace object is not its own).
    const std::string symbols = request.symbolCache.empty() ? std::string() : childOutput(request, "symbols");
    // And what the compiler read for them (its depfiles): only the tree's two files, the SDK and
    // the system's headers may be (never another checkout of the kit it could read).
    const std::string deps = request.symbolCache.empty() ? std::string() : childOutput(request, "deps");
    if (!symbols.empty())
        script += "find \"$TMPDIR/build/CMakeFiles\" \\( -name intersect.cpp.o -o -name trace.cpp.o \\) -exec "
                  "nm -P --defined-only {} + >\"$RT_SYMBOLS\"\n"
                  "ninja -C \"$TMPDIR/build\" -t deps >\"$RT_DEPS\"\n"
                  "echo \"$TMPDIR\" >>\"$RT_DEPS\"\n";
    ChildSpec compile = sandboxedChild(request, script, out, request.logsDir + "/compile.log");
    if (!symbols.empty()) {
        compile.writable.insert(compile.writable.end(), {symbols, deps});
        compile.env.insert(compile.env.end(), {"RT_SYMBOLS=" + symbols, "RT_DEPS=" + deps});
    }
    if (!configured.empty()) compile.env.push_back("RT_CONFIGURED=" + configured);
    if (!trace.empty()) {
        // A copy in the job folder, which the compile may read and not change.
        const std::string object = request.jobDir + "/kit-trace.o";
        writeNewFile(object, readFile(trace), 0644);
        compile.env.push_back("RT_TRACE_OBJECT=" + object);
    }
    const ChildResult compiled = runChild(compile);
    build.log = compiled.output;
    build.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!compiled.ok()) {
        if (compiled.timedOut) build.log = "the compiler ran past its time limit\n" + build.log;
        else if (!compiled.started) build.log = "the compiler " + compiled.describe() + "\n" + build.log;
        return build;
    }
    build.worker = out;
    build.ok = true;
    if (!symbols.empty()) {
        build.refused = refusedIncludes(request, deps);
        if (build.refused.empty()) build.refused = refusedSymbols(request, symbols);
        if (!build.refused.empty()) {
            build.ok = false;
            build.log += "\n" + build.refused;
        }
    }
    return build;
}

// The trusted builds of a cache take turns in one build folder, `folder`, which this resets to a
// configured build folder of the SDK's tree build (CMake's cache and its compiler probes' results,
// 0.9 s of a trusted build's configure): made once by a configure of empty sources there, and kept
// beside it. CMake's cache names the folder it was made in, so it serves that path alone. False
// when there is none: the build configures from scratch.
bool resetTrustedFolder(const BuildRequest& request, const std::string& folder)
{
    BuildRequest empty = request;
    empty.precisions = {Precision::Float};
    const std::string kept = folder + ".configured-" + configuredKey(empty);
    std::error_code ec;
    if (!fs::exists(kept + "/CMakeCache.txt")) {
        fs::remove_all(folder, ec);
        empty.sourceDir = folder + ".empty";
        empty.buildDir = folder;
        empty.reuse = nullptr;
        fs::create_directories(empty.sourceDir);
        fs::create_directories(folder);
        writeFile(empty.sourceDir + "/intersect.cpp", "");
        writeFile(empty.sourceDir + "/trace.cpp", "");
        ChildSpec configure = trustedConfigure(empty);
        if (!runChild(configure).ok()) return false;
        fs::remove_all(kept + ".new", ec);
        if (!fs::create_directories(kept + ".new/CMakeFiles", ec) ||
            !fs::copy_file(folder + "/CMakeCache.txt", kept + ".new/CMakeCache.txt", ec))
            return false;
        for (const auto& entry : fs::directory_iterator(folder + "/CMakeFiles", ec)) {
            if (!entry.is_directory() || !std::isdigit(static_cast<unsigned char>(entry.path().filename().string()[0]))) continue;
            fs::copy(entry.path(), kept + ".new/CMakeFiles/" + entry.path().filename().string(), fs::copy_options::recursive, ec);
            if (ec) return false;
        }
        if (ec) return false;
        fs::rename(kept + ".new", kept, ec);
        if (ec) return false;
    }
    fs::remove_all(folder, ec);
    fs::copy(kept, folder, fs::copy_options::recursive, ec);
    return !ec;
}

}  // namespace

std::string probeSandbox(const BuildRequest& request)
{
    const std::string out = childOutput(request, "probe");
    writeNewFile(request.jobDir + "/probe-input", "probe\n", 0644);
    const std::string script =
        "set -e\ntest -r \"$RT_SDK/rt-sdk-config.cmake\" || { echo \"the SDK is not readable at $RT_SDK\"; exit 1; }\n"
        "test -r \"$RT_SRC/probe-input\" || { echo \"the job folder is not readable at $RT_SRC\"; exit 1; }\n"
        "echo scratch >\"$TMPDIR/scratch\" || { echo \"$TMPDIR is not writable\"; exit 1; }\n"
        "printf ok >\"$RT_OUT\"\n";
    BuildRequest probe = request;
    probe.sourceDir = request.jobDir;
    ChildSpec child = sandboxedChild(probe, script, out, request.logsDir + "/probe.log");
    child.limits.wallSeconds = child.limits.cpuSeconds = 20;
    ChildResult r;
    try {
        r = runChild(child);
    } catch (const GraderFault& fault) {
        return fault.what();
    }
    if (!r.ok()) return "the probe job " + r.describe() + (r.output.empty() ? "" : ": " + r.output);
    std::string written;
    try {
        written = readChildFile(out, 16);
    } catch (const std::exception& e) {
        return std::string("the probe job's output: ") + e.what();
    }
    if (written != "ok") return "the probe job's output was not written";
    return {};
}

TreeBuild buildTree(const BuildRequest& request)
{
    return request.sandbox ? buildSandboxed(request) : buildTrusted(request);
}

TreeBuild buildCachedTree(const BuildRequest& request, const std::string& cacheDir, const std::string& binDir,
                          const std::string& binName)
{
    // The key: the tree's files, the precisions, and the SDK's build of a tree and libraries.
    std::string key = readFile(request.sourceDir + "/intersect.cpp") + '\0' + readFile(request.sourceDir + "/trace.cpp");
    key += joined(request.precisions, ";");
    for (const char* lib : {"/rt-sdk-config.cmake", "/tree/CMakeLists.txt", "/tree/worker_entry.cpp",
                            "/pch/student.hpp.gch", "/lib/librt_framework_float.a", "/lib/librt_framework_double.a",
                            "/lib/librt_grade_worker_float.a", "/lib/librt_grade_worker_double.a"}) {
        std::error_code ec;
        const auto when = fs::last_write_time(request.sdkDir + lib, ec);
        if (!ec) key += std::to_string(when.time_since_epoch().count());
    }
    const std::string dir = cacheDir + "/" + hashText(key);
    // Graders of a batch share the cache: one builds a tree while the others wait for it.
    fs::create_directories(cacheDir);
    const CacheLock lock(dir);
    TreeBuild build;
    const std::string worker = dir + "/worker", workerDouble = dir + "/worker_double";
    const bool withDouble = request.precisions.size() > 1;
    // A trusted build is used only if it is still the grader's own: its folder and files owned by
    // the grader, writable by nobody else, plain files (a grading whose children once ran as this
    // user could have replaced them). Else it is built again.
    auto ours = [](const std::string& path, bool folder) {
        struct stat st {};
        return ::lstat(path.c_str(), &st) == 0 && st.st_uid == ::geteuid() && (st.st_mode & 022) == 0 &&
               (folder ? S_ISDIR(st.st_mode) : S_ISREG(st.st_mode));
    };
    if (fs::exists(dir) && !(ours(dir, true) && (!fs::exists(worker) || ours(worker, false)) &&
                             (!fs::exists(workerDouble) || ours(workerDouble, false)))) {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
    if (fs::exists(worker) && (!withDouble || fs::exists(workerDouble))) {
        build.ok = true;
        build.cached = true;
    } else {
        BuildRequest here = request;
        std::error_code ec;
        fs::create_directories(dir);
        // In the cache's one configured folder, in turn with the other gradings of a batch; should
        // CMake refuse it, in a folder of the tree's own, configured from scratch.
        const std::string shared = cacheDir + "/build";
        const CacheLock sharedLock(shared);
        if (!request.sandbox && resetTrustedFolder(request, shared)) {
            here.buildDir = shared;
            build = buildTree(here);
        }
        if (!build.ok) {
            here.buildDir = dir + ".build";
            fs::remove_all(here.buildDir, ec);
            build = buildTree(here);
        }
        if (!build.ok) return build;
        fs::copy_file(build.worker, worker, fs::copy_options::overwrite_existing);
        if (withDouble) fs::copy_file(build.workerDouble, workerDouble, fs::copy_options::overwrite_existing);
        // The objects of its trace.cpp, for the submissions whose trace.cpp is the same file.
        for (const Precision p : request.precisions)
            for (const auto& entry :
                 fs::recursive_directory_iterator(here.buildDir + "/CMakeFiles/rt-grade-worker-" + toText(p) + ".dir", ec))
                if (entry.path().filename() == "trace.cpp.o") {
                    // With its hash, which every use checks: a damaged or half-copied object is
                    // compiled afresh, never linked into every later submission.
                    const std::string object = dir + "/trace-" + toText(p) + ".o", bytes = readFile(entry.path().string());
                    writeFile(object + ".hash", hashText(bytes));
                    writeFile(object, bytes);
                }
        fs::remove_all(here.buildDir, ec);
    }
    build.trace.source = readFile(request.sourceDir + "/trace.cpp");
    for (const Precision p : request.precisions) {
        const std::string object = dir + "/trace-" + toText(p) + ".o";
        if (fs::exists(object) && fs::exists(object + ".hash") && hashText(readFile(object)) == readFile(object + ".hash"))
            build.trace.byPrecision[p] = object;
    }
    // A copy per run, in the run's own folder: the sandboxed children cannot see the cache.
    fs::create_directories(binDir);
    build.worker = binDir + "/" + binName;
    fs::copy_file(worker, build.worker, fs::copy_options::overwrite_existing);
    if (withDouble) {
        build.workerDouble = binDir + "/" + binName + "_double";
        fs::copy_file(workerDouble, build.workerDouble, fs::copy_options::overwrite_existing);
    }
    return build;
}

}  // namespace rt::grading
