#include "sandbox.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <grp.h>
#include <poll.h>
#include <pwd.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace rt::grading {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start)
{
    return std::chrono::duration<double>(Clock::now() - start).count();
}

void setLimit(int resource, rlim_t soft, rlim_t hard)
{
    const rlimit limit{soft, hard};
    ::setrlimit(resource, &limit);
}

// In the forked child, before exec: only async-signal-safe calls and plain system calls here.
[[noreturn]] void execChild(const ChildSpec& spec, const std::vector<char*>& argv, const std::vector<char*>& envp,
                            int stdinFd, int replyFd, int logFd, int errPipe)
{
    auto fail = [&](const char* what) {
        const int err = errno;
        char buf[256];
        const int n = std::snprintf(buf, sizeof buf, "%s: %s", what, std::strerror(err));
        if (n > 0) (void)!::write(errPipe, buf, std::size_t(n));
        ::_exit(127);
    };
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    for (int s = 1; s < NSIG; ++s) std::signal(s, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);

    // The descriptors: 0 requests (or /dev/null), 1 and 2 the log, 3 replies.
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (::dup2(stdinFd >= 0 ? stdinFd : devnull, 0) < 0) fail("dup2");
    if (::dup2(logFd, 1) < 0 || ::dup2(logFd, 2) < 0) fail("dup2");
    if (replyFd >= 0) {
        if (::dup2(replyFd, 3) < 0) fail("dup2");
    }
    const int firstToClose = replyFd >= 0 ? 4 : 3;
    for (int fd = firstToClose; fd < 1024; ++fd)
        if (fd != errPipe) ::close(fd);

    const Identity& id = spec.identity;
    if (id.uid >= 0) {
        // Cover what the submission must not read. Without the right to make a mount namespace
        // (some containers), the folders' permissions are all that protects them.
        if (!id.hiddenPaths.empty() && ::unshare(CLONE_NEWNS) == 0) {
            ::mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr);
            const std::string& keep = id.privateTmpKeeping;
            if (!keep.empty() && keep.rfind("/tmp/", 0) == 0 && keep.find('/', 5) == std::string::npos) {
                // Open what must stay visible before the empty /tmp hides it.
                std::vector<std::pair<std::string, int>> kept;
                kept.emplace_back(keep, ::open(keep.c_str(), O_PATH | O_DIRECTORY));
                for (const std::string& path : id.keptThroughTmp)
                    if (path.rfind("/tmp/", 0) == 0) kept.emplace_back(path, ::open(path.c_str(), O_PATH | O_DIRECTORY));
                if (kept[0].second >= 0 && ::mount("tmpfs", "/tmp", "tmpfs", MS_NOSUID | MS_NODEV, "size=64m,mode=1777") == 0) {
                    for (const auto& [path, fd] : kept) {
                        if (fd < 0) continue;
                        // The folders above it, in the new /tmp, then the folder itself bound back.
                        for (std::size_t slash = path.find('/', 5); slash != std::string::npos; slash = path.find('/', slash + 1))
                            ::mkdir(path.substr(0, slash).c_str(), 0755);
                        ::mkdir(path.c_str(), 0711);
                        char from[64];
                        std::snprintf(from, sizeof from, "/proc/self/fd/%d", fd);
                        if (::mount(from, path.c_str(), nullptr, MS_BIND | MS_REC, nullptr) != 0) fail("keeping a folder visible");
                    }
                }
                for (const auto& entry : kept)
                    if (entry.second >= 0) ::close(entry.second);
                ::mount("tmpfs", "/var/tmp", "tmpfs", MS_NOSUID | MS_NODEV, "size=16m,mode=1777");
                ::mount("tmpfs", "/dev/shm", "tmpfs", MS_NOSUID | MS_NODEV, "size=16m,mode=1777");
            }
            // Covered after /tmp is replaced, so that a kit kept visible in /tmp is covered too.
            for (const std::string& path : id.hiddenPaths)
                ::mount("tmpfs", path.c_str(), "tmpfs", MS_RDONLY | MS_NOSUID | MS_NODEV | MS_NOEXEC, "size=4k,mode=000");
        }
        if (::setgroups(0, nullptr) != 0) fail("setgroups");
        if (::setgid(gid_t(id.gid)) != 0) fail("setgid");
        if (::setuid(uid_t(id.uid)) != 0) fail("setuid");
    }
    if (::chdir(spec.workDir.c_str()) != 0) fail("chdir");

    const Limits& l = spec.limits;
    const auto cpu = rlim_t(l.cpuSeconds + 0.999);
    setLimit(RLIMIT_CPU, cpu, cpu + 1);
    setLimit(RLIMIT_AS, l.addressSpace, l.addressSpace);
    setLimit(RLIMIT_FSIZE, l.fileSize, l.fileSize);
    setLimit(RLIMIT_CORE, 0, 0);
    if (l.processes > 0) setLimit(RLIMIT_NPROC, rlim_t(l.processes), rlim_t(l.processes));

    ::execve(argv[0], argv.data(), envp.data());
    fail("exec");
    ::_exit(127);
}

struct Prepared {
    std::vector<std::string> envStrings;
    std::vector<char*> argv;
    std::vector<char*> envp;
};

Prepared prepare(const ChildSpec& spec)
{
    Prepared p;
    p.envStrings = {"PATH=/usr/local/bin:/usr/bin:/bin", "HOME=" + spec.workDir, "LANG=C", "LC_ALL=C"};
    for (const auto& e : spec.env) p.envStrings.push_back(e);
    for (const auto& a : spec.argv) p.argv.push_back(const_cast<char*>(a.c_str()));
    p.argv.push_back(nullptr);
    for (auto& e : p.envStrings) p.envp.push_back(e.data());
    p.envp.push_back(nullptr);
    return p;
}

// Forks and execs; returns the pid, or -1 with result.error set.
int spawn(const ChildSpec& spec, int stdinFd, int replyFd, ChildResult& result)
{
    if (spec.argv.empty()) {
        result.error = "no program to run";
        return -1;
    }
    const int logFd = ::open(spec.logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (logFd < 0) {
        result.error = "cannot create " + spec.logPath + ": " + std::strerror(errno);
        return -1;
    }
    int errPipe[2];
    if (::pipe2(errPipe, O_CLOEXEC) != 0) {
        ::close(logFd);
        result.error = std::string("pipe: ") + std::strerror(errno);
        return -1;
    }
    Prepared p = prepare(spec);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::close(errPipe[0]);
        execChild(spec, p.argv, p.envp, stdinFd, replyFd, logFd, errPipe[1]);
    }
    ::close(logFd);
    ::close(errPipe[1]);
    if (pid < 0) {
        ::close(errPipe[0]);
        result.error = std::string("fork: ") + std::strerror(errno);
        return -1;
    }
    ::setpgid(pid, pid);  // also here, so that a kill right after the fork reaches the group
    // exec succeeded when the close-on-exec pipe closes with nothing written.
    char buf[256];
    ssize_t n;
    do n = ::read(errPipe[0], buf, sizeof buf); while (n < 0 && errno == EINTR);
    ::close(errPipe[0]);
    if (n > 0) {
        result.error = std::string(buf, std::size_t(n));
        ::waitpid(pid, nullptr, 0);
        return -1;
    }
    result.started = true;
    return pid;
}

void finish(const ChildSpec& spec, int status, const rusage& usage, ChildResult& result)
{
    if (WIFEXITED(status)) result.exitCode = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
    result.cpuSeconds = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                        1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    if (result.signal == SIGXCPU) result.timedOut = true;
    result.output = readTail(spec.logPath, spec.limits.outputKept);
    result.memoryLimit = spec.limits.addressSpace;
    if (spec.identity.sweep && spec.identity.uid >= 0) sweepUid(spec.identity.uid);
}

}  // namespace

std::string readTail(const std::string& path, std::size_t bytes)
{
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) return {};
    const std::streamoff size = in.tellg();
    const std::streamoff from = size > std::streamoff(bytes) ? size - std::streamoff(bytes) : 0;
    in.seekg(from);
    std::string text(std::size_t(size - from), '\0');
    in.read(text.data(), std::streamsize(text.size()));
    if (from > 0) text = "[... " + std::to_string(from) + " bytes left out ...]\n" + text;
    return text;
}

std::string ChildResult::describe() const
{
    if (!started) return "could not be started: " + error;
    if (timedOut) return "ran past its time limit and was stopped (an endless loop, or far too slow)";
    if (signal != 0) {
        switch (signal) {
        case SIGSEGV: return "crashed with SIGSEGV (a segmentation fault: a bad pointer, or an index out of bounds)";
        case SIGBUS: return "crashed with SIGBUS (a bad memory access)";
        case SIGFPE: return "crashed with SIGFPE (an integer division by zero)";
        case SIGABRT: return "aborted (SIGABRT: an uncaught exception, a failed assert, or out of memory)";
        case SIGILL: return "crashed with SIGILL (an illegal instruction, often undefined behaviour)";
        case SIGXFSZ: return "wrote more than the file size limit allows and was stopped";
        case SIGKILL: return "was killed (SIGKILL: it ran out of time or memory)";
        default: return std::string("was killed by signal ") + std::to_string(signal) + " (" + ::strsignal(signal) + ")";
        }
    }
    // 5 is the worker's own "an allocation failed" (worker_protocol.hpp).
    if (exitCode == 5 && memoryLimit > 0)
        return "ran out of memory (an allocation failed under its limit of " + std::to_string(memoryLimit >> 20) + " MiB)";
    if (exitCode != 0) return "exited with status " + std::to_string(exitCode);
    return "finished normally";
}

Identity unprivilegedIdentity(int uidOverride)
{
    Identity id;
    if (::geteuid() != 0) return id;
    const passwd* nobody = ::getpwnam("nobody");
    id.uid = nobody ? int(nobody->pw_uid) : 65534;
    id.gid = nobody ? int(nobody->pw_gid) : 65534;
    if (uidOverride > 0) {
        // A uid of its own per submission (batch): a sweep then kills that submission's strays only.
        id.uid = uidOverride;
        id.sweep = true;
    }
    return id;
}

bool mountNamespacesWork()
{
    const pid_t pid = ::fork();
    if (pid == 0) ::_exit(::unshare(CLONE_NEWNS) == 0 ? 0 : 1);
    int status = 0;
    if (pid < 0 || ::waitpid(pid, &status, 0) != pid) return false;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

void sweepUid(int uid)
{
    if (uid <= 0 || ::geteuid() != 0) return;
    const pid_t pid = ::fork();
    if (pid == 0) {
        if (::setuid(uid_t(uid)) == 0) ::kill(-1, SIGKILL);  // every process of that uid, not ours
        ::_exit(0);
    }
    if (pid > 0) ::waitpid(pid, nullptr, 0);
}

ChildResult runChild(const ChildSpec& spec)
{
    ChildResult result;
    const auto start = Clock::now();
    const int pid = spawn(spec, -1, -1, result);
    if (pid < 0) return result;
    int status = 0;
    rusage usage{};
    auto pause = std::chrono::microseconds(200);
    for (;;) {
        const pid_t done = ::wait4(pid, &status, WNOHANG, &usage);
        if (done == pid) break;
        if (secondsSince(start) > spec.limits.wallSeconds) {
            ::kill(-pid, SIGKILL);
            ::wait4(pid, &status, 0, &usage);
            result.timedOut = true;
            break;
        }
        std::this_thread::sleep_for(pause);
        pause = std::min(pause * 2, std::chrono::microseconds(5000));
    }
    result.wallSeconds = secondsSince(start);
    ::kill(-pid, SIGKILL);  // whatever it forked into its group
    finish(spec, status, usage, result);
    return result;
}

ChildProcess::~ChildProcess() { stop(); }

bool ChildProcess::start(const ChildSpec& spec)
{
    stop();
    spec_ = spec;
    result_ = ChildResult{};
    int request[2], reply[2];
    if (::pipe2(request, O_CLOEXEC) != 0) return false;
    if (::pipe2(reply, O_CLOEXEC) != 0) {
        ::close(request[0]);
        ::close(request[1]);
        return false;
    }
    pid_ = spawn(spec, request[0], reply[1], result_);
    ::close(request[0]);
    ::close(reply[1]);
    toChild_ = request[1];
    fromChild_ = reply[0];
    if (pid_ < 0) {
        stop();
        return false;
    }
    ::fcntl(toChild_, F_SETFL, O_NONBLOCK);
    ::fcntl(fromChild_, F_SETFL, O_NONBLOCK);
    return true;
}

bool ChildProcess::exchange(const std::string& request, std::string& reply, std::size_t replySize, double seconds)
{
    if (pid_ <= 0) return false;
    const auto start = Clock::now();
    std::size_t sent = 0;
    reply.clear();
    std::string chunk(65536, '\0');
    while (reply.size() < replySize) {
        const double left = seconds - secondsSince(start);
        if (left <= 0) {
            result_.timedOut = true;
            reap(true);
            return false;
        }
        pollfd fds[2] = {{fromChild_, POLLIN, 0}, {sent < request.size() ? toChild_ : -1, POLLOUT, 0}};
        const int n = ::poll(fds, 2, int(left * 1000) + 1);
        if (n < 0 && errno == EINTR) continue;
        if (fds[1].revents & (POLLOUT | POLLERR | POLLHUP)) {
            const ssize_t w = ::write(toChild_, request.data() + sent, request.size() - sent);
            if (w > 0) sent += std::size_t(w);
            else if (w < 0 && errno != EAGAIN) {
                reap(true);
                return false;
            }
        }
        if (fds[0].revents & (POLLIN | POLLERR | POLLHUP)) {
            const ssize_t r = ::read(fromChild_, chunk.data(), std::min(chunk.size(), replySize - reply.size()));
            if (r > 0) reply.append(chunk.data(), std::size_t(r));
            else if (r == 0 || errno != EAGAIN) {
                reap(false);  // it closed its end: it died or exited
                return false;
            }
        }
    }
    return true;
}

void ChildProcess::reap(bool kill)
{
    if (toChild_ >= 0) ::close(toChild_);
    if (fromChild_ >= 0) ::close(fromChild_);
    toChild_ = fromChild_ = -1;
    if (pid_ <= 0) return;
    if (kill) ::kill(-pid_, SIGKILL);
    int status = 0;
    rusage usage{};
    // Closing its input ends a healthy server; give it a moment, then stop it.
    const auto start = Clock::now();
    while (::wait4(pid_, &status, WNOHANG, &usage) != pid_) {
        if (secondsSince(start) > 1.0) {
            ::kill(-pid_, SIGKILL);
            ::wait4(pid_, &status, 0, &usage);
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ::kill(-pid_, SIGKILL);
    finish(spec_, status, usage, result_);
    pid_ = -1;
}

void ChildProcess::stop()
{
    if (pid_ > 0 || toChild_ >= 0) reap(false);
}

}  // namespace rt::grading
