#include "sandbox.hpp"

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <dirent.h>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <grp.h>
#include <poll.h>
#include <pwd.h>
#include <stdexcept>
#include <linux/audit.h>
#include <linux/filter.h>
#include <linux/keyctl.h>
#include <linux/seccomp.h>
#include <sys/file.h>
#include <sys/ipc.h>
#include <sys/msg.h>
#include <sys/sem.h>
#include <sys/shm.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "rt/files.hpp"
#include "text.hpp"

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

bool isRoot() { return ::geteuid() == 0; }

// How many tasks (threads included) run under real uid `uid`: what RLIMIT_NPROC counts.
long tasksOfUid(uid_t uid)
{
    long tasks = 0;
    DIR* proc = ::opendir("/proc");
    if (!proc) return 0;
    while (const dirent* entry = ::readdir(proc)) {
        if (entry->d_name[0] < '1' || entry->d_name[0] > '9') continue;
        std::ifstream status(std::string("/proc/") + entry->d_name + "/status");
        long realUid = -1, threads = 1;
        for (std::string line; std::getline(status, line);) {
            if (line.rfind("Uid:", 0) == 0) realUid = std::strtol(line.c_str() + 4, nullptr, 10);
            if (line.rfind("Threads:", 0) == 0) threads = std::strtol(line.c_str() + 8, nullptr, 10);
        }
        if (realUid == long(uid)) tasks += threads;
    }
    ::closedir(proc);
    return tasks;
}

// Whether a process of `uid` is alive: a zombie runs nothing and no signal reaches it, so it does
// not count (an orphaned bubblewrap waits as one until init reaps it).
bool uidRuns(int uid)
{
    DIR* proc = ::opendir("/proc");
    if (!proc) return false;
    bool runs = false;
    while (const dirent* entry = ::readdir(proc)) {
        if (entry->d_name[0] < '1' || entry->d_name[0] > '9') continue;
        struct stat st {};
        if (::fstatat(::dirfd(proc), entry->d_name, &st, 0) != 0 || int(st.st_uid) != uid) continue;
        // /proc/PID/stat: "pid (comm) S ...", the state after the last ')'.
        std::ifstream stat(std::string("/proc/") + entry->d_name + "/stat");
        const std::string line((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
        const std::size_t close = line.rfind(')');
        const char state = close != std::string::npos && close + 2 < line.size() ? line[close + 2] : '?';
        if (state != 'Z' && state != 'X') {
            runs = true;
            break;
        }
    }
    ::closedir(proc);
    return runs;
}

// The folder of the uid locks: root's own, made once, never a link or writable by others.
std::string leaseFolder()
{
    for (const std::string dir : {"/run/rt-grade", "/var/lib/rt-grade"}) {
        ::mkdir(dir.c_str(), 0700);
        struct stat st {};
        if (::lstat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode) && st.st_uid == 0 && (st.st_mode & 022) == 0)
            return dir;
    }
    throw std::runtime_error("no safe folder for the uid locks (/run/rt-grade or /var/lib/rt-grade must be root's own)");
}

// --- cgroups -------------------------------------------------------------------------------

struct CgroupMounts {
    std::string v2, memory, pids;  // mount points ("" when absent)
};

// Where the hierarchies are mounted: cgroup v2 (/sys/fs/cgroup, or /sys/fs/cgroup/unified on a
// hybrid system), and v1's memory and pids where a hybrid system keeps those controllers there.
const CgroupMounts& cgroupMounts()
{
    static const CgroupMounts mounts = [] {
        CgroupMounts m;
        std::ifstream info("/proc/self/mountinfo");
        for (std::string line; std::getline(info, line);) {
            // "36 25 0:31 / /sys/fs/cgroup/memory rw,relatime shared:14 - cgroup cgroup rw,memory"
            std::istringstream fields(line);
            std::string id, parent, dev, root, point;
            fields >> id >> parent >> dev >> root >> point;
            const std::size_t dash = line.find(" - ");
            if (dash == std::string::npos || root != "/") continue;
            std::istringstream rest(line.substr(dash + 3));
            std::string type, source, options;
            rest >> type >> source >> options;
            if (type == "cgroup2" && m.v2.empty()) m.v2 = point;
            if (type == "cgroup") {
                const std::string opts = "," + options + ",";
                if (opts.find(",memory,") != std::string::npos && m.memory.empty()) m.memory = point;
                if (opts.find(",pids,") != std::string::npos && m.pids.empty()) m.pids = point;
            }
        }
        return m;
    }();
    return mounts;
}

bool writeText(const std::string& path, const std::string& text)
{
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool ok = ::write(fd, text.data(), text.size()) == ssize_t(text.size());
    ::close(fd);
    return ok;
}

std::string readText(const std::string& path)
{
    std::ifstream in(path);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The number after `key ` in a file of "key value" lines (cpu.stat, memory.events), or -1.
long long keyedValue(const std::string& path, const std::string& key)
{
    std::istringstream in(readText(path));
    for (std::string name; in >> name;) {
        long long value = -1;
        in >> value;
        if (name == key) return value;
    }
    return -1;
}

bool controllerEnabled(const std::string& dir, const char* controller)
{
    std::istringstream in(readText(dir + "/cgroup.subtree_control"));
    for (std::string c; in >> c;)
        if (c == controller) return true;
    return false;
}

// Kills every process of a cgroup and removes it (retried while its processes exit).
void removeCgroup(const std::string& dir, bool v2)
{
    for (int round = 0; round < 400; ++round) {
        if (::rmdir(dir.c_str()) == 0 || errno == ENOENT) return;
        if (errno != EBUSY) return;
        if (!(v2 && writeText(dir + "/cgroup.kill", "1"))) {
            std::istringstream procs(readText(dir + "/cgroup.procs"));
            for (long pid; procs >> pid;)
                if (pid > 0) ::kill(pid_t(pid), SIGKILL);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(round < 20 ? 1 : 5));
    }
}

// In the child, before exec. It runs in the grader's memory (vfork: the grader waits until it
// execs or exits), so only plain system calls here, nothing that allocates or writes shared
// state. setgroups, setgid and setuid go straight to the kernel: glibc's wrappers would set the
// ids of every thread of the grader, whose thread list the child shares.
// nproc: the RLIMIT_NPROC to set before exec (0 leaves it alone).
// The kernel's keyrings are no child's business: every sandboxed child starts in a fresh, empty
// session keyring of its own (never the grader's, which may hold an instructor's Kerberos, AFS or
// ecryptfs keys), and a seccomp filter fails add_key, request_key and keyctl with EPERM, so that
// nothing read or stored there can pass from one child (a hidden scene's render) to another (a
// visible one), or outlive the grading in the uid's user keyring. Flatpak and Docker block the
// same calls. The filter is the architecture's own (any other architecture's calls are refused).
#if defined(__x86_64__)
constexpr std::uint32_t kAuditArch = AUDIT_ARCH_X86_64;
constexpr std::uint32_t kX32Bit = 0x40000000u;  // the x32 ABI's calls, which the filter refuses whole
#elif defined(__aarch64__)
constexpr std::uint32_t kAuditArch = AUDIT_ARCH_AARCH64;
constexpr std::uint32_t kX32Bit = 0;
#else
#error "the sandbox's seccomp filter knows x86_64 and aarch64"
#endif

#define RT_DENY_CALL(nr) BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, (nr), 0, 1), BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ERRNO | EPERM)
const sock_filter kKeyringFilter[] = {
    BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, arch)),
    BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, kAuditArch, 1, 0),
    BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ERRNO | EPERM),
    BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(seccomp_data, nr)),
    BPF_JUMP(BPF_JMP | BPF_JGE | BPF_K, kX32Bit ? kX32Bit : 0xffffffffu, 0, 1),
    BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ERRNO | EPERM),
    RT_DENY_CALL(SYS_add_key),
    RT_DENY_CALL(SYS_request_key),
    RT_DENY_CALL(SYS_keyctl),
    BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW),
};
#undef RT_DENY_CALL
const sock_fprog kKeyringProgram = {static_cast<unsigned short>(sizeof kKeyringFilter / sizeof kKeyringFilter[0]),
                                    const_cast<sock_filter*>(kKeyringFilter)};

// The descriptor on which bubblewrap reports the program it set up (--json-status-fd).
constexpr int kStatusFd = 4;

[[noreturn]] void execChild(const ChildSpec& spec, const std::vector<char*>& argv, const std::vector<char*>& envp,
                            rlim_t nproc, int stdinFd, int replyFd, int logFd, int statusFd, int errPipe,
                            const std::vector<int>& cgroupProcs)
{
    // Every descriptor the child keeps is first moved above the numbers it gets (0 to 4), so
    // that placing one never closes another that happened to hold its number.
    errPipe = ::fcntl(errPipe, F_DUPFD_CLOEXEC, 64);
    auto fail = [&](const char* what) {
        const int err = errno;
        char buf[256];
        const int n = std::snprintf(buf, sizeof buf, "%s: %s", what, std::strerror(err));
        if (n > 0 && errPipe >= 0) (void)!::write(errPipe, buf, std::size_t(n));
        ::_exit(127);
    };
    if (errPipe < 0) fail("fcntl");
    // Into the child's cgroups first, as root: everything it starts from now on stays in them.
    for (const int fd : cgroupProcs)
        if (::write(fd, "0", 1) != 1) fail("joining the child's cgroup");
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    for (int s = 1; s < NSIG; ++s) std::signal(s, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);

    auto lift = [&](int fd) {
        if (fd < 0) return -1;
        const int high = ::fcntl(fd, F_DUPFD, 64);
        if (high < 0) fail("fcntl");
        return high;
    };
    const int devnull = ::open("/dev/null", O_RDONLY);
    const int in = lift(stdinFd >= 0 ? stdinFd : devnull), log = lift(logFd), reply = lift(replyFd), status = lift(statusFd);
    // The descriptors: 0 requests (or /dev/null), 1 and 2 the log, 3 replies, 4 bubblewrap's report.
    if (::dup2(in, 0) < 0 || ::dup2(log, 1) < 0 || ::dup2(log, 2) < 0) fail("dup2");
    if (reply >= 0 && ::dup2(reply, 3) < 0) fail("dup2");
    if (status >= 0 && ::dup2(status, kStatusFd) < 0) fail("dup2");
    const int firstToClose = status >= 0 ? kStatusFd + 1 : reply >= 0 ? 4 : 3;
    for (int fd = firstToClose; fd < 1024; ++fd)
        if (fd != errPipe) ::close(fd);
    if (reply < 0 && status >= 0) ::close(3);

    if (const Sandbox* box = spec.sandbox) {
        if (box->uid() >= 0) {
            if (::syscall(SYS_setgroups, 0, nullptr) != 0) fail("setgroups");
            if (::syscall(SYS_setgid, gid_t(box->gid())) != 0) fail("setgid");
            if (::syscall(SYS_setuid, uid_t(box->uid())) != 0) fail("setuid");
        }
        // A new session keyring, the child's uid's own (after setuid), before the filter shuts keyctl.
        if (::syscall(SYS_keyctl, KEYCTL_JOIN_SESSION_KEYRING, nullptr) < 0) fail("keyctl(join a new session keyring)");
        if (::prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0) fail("no_new_privs");
        if (::prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, &kKeyringProgram, 0, 0) != 0) fail("seccomp");
    }
    if (::chdir(spec.workDir.c_str()) != 0) fail("chdir");

    const Limits& l = spec.limits;
    const auto cpu = rlim_t(l.cpuSeconds + 0.999);
    setLimit(RLIMIT_CPU, cpu, cpu + 1);
    setLimit(RLIMIT_AS, l.addressSpace, l.addressSpace);
    setLimit(RLIMIT_FSIZE, l.fileSize, l.fileSize);
    setLimit(RLIMIT_CORE, 0, 0);
    if (nproc > 0) setLimit(RLIMIT_NPROC, nproc, nproc);

    ::execve(argv[0], argv.data(), envp.data());
    fail("exec");
    ::_exit(127);
}

// The sandbox whose layout and cgroups a child gets: its own, or the one it is measured like.
const Sandbox* layoutOf(const ChildSpec& spec) { return spec.sandbox ? spec.sandbox : spec.measuredLike; }

bool inNamespaces(const ChildSpec& spec) { return layoutOf(spec) && layoutOf(spec)->mode() == Isolation::Namespaces; }

// Where bubblewrap's report of a child goes: beside its log, in a folder of the grader's own.
std::string statusPath(const ChildSpec& spec) { return spec.logPath + ".status"; }

struct Prepared {
    std::vector<std::string> argvStrings, envStrings;
    std::vector<char*> argv;
    std::vector<char*> envp;
    rlim_t nproc = 0;  // RLIMIT_NPROC before exec; 0 leaves it alone
};

// RLIMIT_NPROC counts every task of the child's real uid in its user namespace, not the child's
// alone. Set inside the sandbox's own user namespace, or for a uid of the grading's own, that is
// the child's tasks: the child gets `processes`. Set outside for a uid shared with the grader (an
// ordinary user grading under the fallback), it also counts the user's session, other gradings
// and the grader's own children, so the child gets `processes` on top of what that uid runs now:
// a fixed cap would leave a busy user's children unable to start at all.
rlim_t processCap(const ChildSpec& spec, bool insideNamespaces)
{
    const int processes = spec.limits.processes;
    if (processes <= 0) return 0;
    const Sandbox* box = spec.sandbox;
    if (insideNamespaces || (box && box->ownUid())) return rlim_t(processes);
    return rlim_t(processes) + rlim_t(tasksOfUid(::getuid()));
}

Prepared prepare(const ChildSpec& spec)
{
    Prepared p;
    const Sandbox* box = layoutOf(spec);
    const bool namespaces = box && box->mode() == Isolation::Namespaces;
    // With namespaces /tmp is the child's own; in the fallback, the tmp/ of its job folder.
    const std::string home = namespaces ? "/tmp" : spec.workDir + "/tmp";
    p.envStrings = {"PATH=/usr/local/bin:/usr/bin:/bin", "HOME=" + home, "TMPDIR=" + home, "LANG=C", "LC_ALL=C"};
    for (const auto& e : spec.env) p.envStrings.push_back(e);
    // With namespaces the cap is set inside them (by prlimit), where the sandbox's user namespace
    // counts its own tasks, and bubblewrap starts whatever the uid runs outside.
    const bool inside = namespaces && !box->prlimit().empty();
    const rlim_t cap = processCap(spec, inside);
    if (namespaces) p.argvStrings = box->wrap(spec.readOnly, spec.writable, spec.mounts, spec.workDir, spec.limits.scratchBytes);
    if (inside && cap > 0) {
        const std::string n = std::to_string(cap);
        p.argvStrings.insert(p.argvStrings.end(), {box->prlimit(), "--nproc=" + n + ":" + n, "--"});
    } else {
        p.nproc = cap;
    }
    for (const auto& a : spec.argv) p.argvStrings.push_back(a);
    for (auto& a : p.argvStrings) p.argv.push_back(a.data());
    p.argv.push_back(nullptr);
    for (auto& e : p.envStrings) p.envp.push_back(e.data());
    p.envp.push_back(nullptr);
    return p;
}

// Forks and execs; returns the pid, or -1 with result.error set.
int spawn(const ChildSpec& spec, int stdinFd, int replyFd, ChildResult& result, ChildCgroup& cgroup)
{
    if (spec.argv.empty()) {
        result.error = "no program to run";
        return -1;
    }
    const int logFd = ::open(spec.logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (logFd < 0) {
        result.error = "cannot create " + spec.logPath + ": " + std::strerror(errno);
        return -1;
    }
    int statusFd = -1;
    if (inNamespaces(spec)) {
        statusFd = ::open(statusPath(spec).c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0600);
        if (statusFd < 0) {
            ::close(logFd);
            result.error = "cannot create " + statusPath(spec) + ": " + std::strerror(errno);
            return -1;
        }
    }
    int errPipe[2];
    if (::pipe2(errPipe, O_CLOEXEC) != 0) {
        ::close(logFd);
        if (statusFd >= 0) ::close(statusFd);
        result.error = std::string("pipe: ") + std::strerror(errno);
        return -1;
    }
    Prepared p = prepare(spec);
    // A cgroup of its own for a child of the submission, where the grading has them.
    std::vector<int> cgroupProcs;
    if (const Sandbox* box = layoutOf(spec)) {
        cgroup = box->newCgroup();
        for (const std::string& dir : cgroup.dirs) {
            const int fd = ::open((dir + "/cgroup.procs").c_str(), O_WRONLY | O_CLOEXEC);
            if (fd >= 0) cgroupProcs.push_back(fd);
        }
        if (cgroupProcs.size() != cgroup.dirs.size()) {
            for (const int fd : cgroupProcs) ::close(fd);
            ::close(logFd);
            if (statusFd >= 0) ::close(statusFd);
            ::close(errPipe[0]);
            ::close(errPipe[1]);
            result.error = "cannot open the child's cgroup: " + std::string(std::strerror(errno));
            return -1;
        }
    }
    // vfork rather than fork: the grader holds hundreds of megabytes of images, whose page tables
    // fork copied for every child (about 10 ms of CPU a child). Signals are blocked meanwhile,
    // so that none is handled in the child on the grader's memory; the child resets them.
    sigset_t all, before;
    sigfillset(&all);
    ::pthread_sigmask(SIG_SETMASK, &all, &before);
    const pid_t pid = ::vfork();
    if (pid == 0) {
        ::close(errPipe[0]);
        execChild(spec, p.argv, p.envp, p.nproc, stdinFd, replyFd, logFd, statusFd, errPipe[1], cgroupProcs);
    }
    const int forkError = errno;
    for (const int fd : cgroupProcs) ::close(fd);
    ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
    ::close(logFd);
    if (statusFd >= 0) ::close(statusFd);
    ::close(errPipe[1]);
    if (pid < 0) {
        ::close(errPipe[0]);
        result.error = std::string("fork: ") + std::strerror(forkError);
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

// Whether bubblewrap set up the sandbox and ran the program: it writes the program's exit to
// --json-status-fd ({ "exit-code": N }) only then. Its setup failing, or the program not found,
// leave no such line. The child cannot write there: bubblewrap closes the descriptor in it.
bool programRan(const ChildSpec& spec)
{
    std::string report;
    try {
        report = readFile(statusPath(spec));
    } catch (const std::exception&) {
        return false;
    }
    return report.find("\"exit-code\"") != std::string::npos;
}

// After a child: whatever it left in its cgroup is killed, its CPU time and memory events read, and
// the cgroup removed.
void releaseCgroup(ChildCgroup& cgroup, ChildResult& result, std::size_t memoryLimit)
{
    if (cgroup.dirs.empty()) return;
    const bool v2First = cgroupMounts().v2.size() && cgroup.dirs.front().rfind(cgroupMounts().v2, 0) == 0;
    // Killed first (all of it, wherever its processes went), so that the figures below are final.
    if (v2First && !writeText(cgroup.dirs.front() + "/cgroup.kill", "1")) {
        std::istringstream procs(readText(cgroup.dirs.front() + "/cgroup.procs"));
        for (long pid; procs >> pid;)
            if (pid > 0) ::kill(pid_t(pid), SIGKILL);
    }
    for (int round = 0; round < 400 && !readText(cgroup.dirs.front() + "/cgroup.procs").empty(); ++round)
        std::this_thread::sleep_for(std::chrono::milliseconds(round < 20 ? 1 : 5));
    if (!cgroup.cpuStat.empty()) {
        const long long usec = keyedValue(cgroup.cpuStat, "usage_usec");
        if (usec >= 0) {
            result.cpuSeconds = double(usec) * 1e-6;
            result.cpuFromCgroup = true;
        }
    }
    if (!cgroup.memoryEvents.empty()) {
        const long long kills = keyedValue(cgroup.memoryEvents, "oom_kill");
        result.cgroupOutOfMemory = kills > 0;
        result.cgroupMemoryLimit = memoryLimit;
    }
    for (std::size_t i = 0; i < cgroup.dirs.size(); ++i) removeCgroup(cgroup.dirs[i], i == 0 && v2First);
    cgroup = ChildCgroup{};
}

void finish(const ChildSpec& spec, int status, const rusage& usage, ChildResult& result, ChildCgroup& cgroup)
{
    if (WIFEXITED(status)) result.exitCode = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
    // A bubblewrap that exited by itself without running the program: its own messages say why.
    // (One that the grader killed, at a limit, had a program running, or hung in its setup.)
    if (inNamespaces(spec) && WIFEXITED(status) && !result.timedOut && !programRan(spec)) {
        result.sandboxFailed = true;
        result.error = "bubblewrap (" + layoutOf(spec)->bwrap() + ") exited with status " + std::to_string(result.exitCode) +
                       " before the program ran: " + readTail(spec.logPath, 600);
        while (!result.error.empty() && (result.error.back() == '\n' || result.error.back() == ' ')) result.error.pop_back();
    }
    if (inNamespaces(spec)) ::unlink(statusPath(spec).c_str());
    // bubblewrap exits with 128 + the signal that killed the program it ran.
    if (inNamespaces(spec) && result.exitCode > 128 && result.exitCode < 128 + NSIG) {
        result.signal = result.exitCode - 128;
        result.exitCode = -1;
    }
    if (result.signal == SIGXCPU) result.timedOut = true;
    result.cpuSeconds = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                        1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    releaseCgroup(cgroup, result, layoutOf(spec) ? layoutOf(spec)->memoryMax() : 0);
    result.output = readTail(spec.logPath, spec.limits.outputKept, &result.outputBytes);
    result.memoryLimit = spec.limits.addressSpace;
    if (spec.sandbox) spec.sandbox->afterChild();
}

[[noreturn]] void sandboxFault(const ChildSpec& spec, const ChildResult& result)
{
    const std::string what = spec.argv.empty() ? std::string("a child") : spec.argv.front();
    throw GraderFault("the sandbox could not start " + what + ": " + result.error);
}

}  // namespace

std::string toString(Isolation mode) { return mode == Isolation::Namespaces ? "namespaces" : "fallback"; }

IsolationRequest parseIsolation(const std::string& text)
{
    if (text == "auto") return IsolationRequest::Auto;
    if (text == "namespaces") return IsolationRequest::Namespaces;
    if (text == "fallback") return IsolationRequest::Fallback;
    throw std::invalid_argument("--isolation: expected auto, namespaces or fallback, got '" + text + "'");
}

std::unique_ptr<UidLease> UidLease::acquire(int exact, int first, int count)
{
    if (!isRoot()) throw std::runtime_error("only root can give a grading a uid of its own");
    if (exact < 0 || (exact > 0 && uid_t(exact) == ::getuid()))
        throw std::runtime_error("--uid " + std::to_string(exact) + ": a submission never runs as the grader's own user");
    const std::string dir = leaseFolder();
    auto tryUid = [&](int uid, bool wait) -> std::unique_ptr<UidLease> {
        const std::string path = dir + "/" + std::to_string(uid);
        const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0600);
        if (fd < 0) return nullptr;
        if (::flock(fd, wait ? LOCK_EX : LOCK_EX | LOCK_NB) != 0) {
            ::close(fd);
            return nullptr;
        }
        // Held: anything that uid still runs was left by a grading that died. It goes now.
        killProcessesOf(uid);
        return std::unique_ptr<UidLease>(new UidLease(uid, fd));
    };
    if (exact > 0) {
        if (auto lease = tryUid(exact, false)) return lease;
        std::fprintf(stderr, "rt-grade: uid %d is in use by another grading; waiting for it\n", exact);
        if (auto lease = tryUid(exact, true)) return lease;
        throw std::runtime_error("cannot lock uid " + std::to_string(exact));
    }
    for (int uid = first; uid < first + count; ++uid) {
        if (::getpwuid(uid_t(uid))) continue;  // a real user's: never ours to run or to kill
        if (auto lease = tryUid(uid, false)) return lease;
    }
    throw std::runtime_error("every uid from " + std::to_string(first) + " to " + std::to_string(first + count - 1) +
                             " is in use by another grading");
}

UidLease::~UidLease()
{
    killProcessesOf(uid_);
    ::close(fd_);
}

void killProcessesOf(int uid)
{
    if (uid <= 0 || !isRoot() || uid_t(uid) == ::getuid()) return;
    // kill(-1) as that uid reaches every process it may signal: all of its own, wherever they are.
    for (int round = 0; round < 20 && uidRuns(uid); ++round) {
        const pid_t pid = ::fork();
        if (pid == 0) {
            if (::setgid(gid_t(uid)) == 0 && ::setuid(uid_t(uid)) == 0) ::kill(-1, SIGKILL);
            ::_exit(0);
        }
        if (pid > 0) ::waitpid(pid, nullptr, 0);
        if (uidRuns(uid)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
}

namespace {

// An executable file by that name: a path as it is, a bare name on $PATH.
std::string findProgram(const std::string& name)
{
    if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : std::string();
    const char* path = std::getenv("PATH");
    std::string dirs = path && *path ? path : "/usr/local/bin:/usr/bin:/bin";
    for (std::size_t from = 0; from <= dirs.size();) {
        const std::size_t to = std::min(dirs.find(':', from), dirs.size());
        const std::string dir = dirs.substr(from, to - from);
        from = to + 1;
        if (dir.empty() || dir[0] != '/') continue;  // a relative entry of PATH names nothing fixed
        const std::string candidate = dir + "/" + name;
        struct stat st {};
        if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0)
            return candidate;
    }
    return {};
}

}  // namespace

namespace {

// The grading's cgroup in each hierarchy, as root: rt-grade/PID under the hierarchy's root, where
// controllers may be enabled (a cgroup v2 that holds processes may not pass them on). Folders of
// gradings that died are removed on the way (a folder with processes in it stays).
std::vector<std::string> makeGradingCgroups(bool& v2)
{
    const CgroupMounts& m = cgroupMounts();
    std::vector<std::string> bases;
    v2 = false;
    const std::string name = "rt-grade/" + std::to_string(::getpid());
    auto make = [&](const std::string& mount) -> std::string {
        const std::string top = mount + "/rt-grade", dir = mount + "/" + name;
        ::mkdir(top.c_str(), 0755);
        if (DIR* d = ::opendir(top.c_str())) {
            while (const dirent* e = ::readdir(d)) {
                const long pid = std::strtol(e->d_name, nullptr, 10);
                if (pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH) {
                    const std::string stale = top + "/" + e->d_name;
                    if (DIR* inner = ::opendir(stale.c_str())) {
                        while (const dirent* c = ::readdir(inner))
                            if (c->d_name[0] == 'c') ::rmdir((stale + "/" + c->d_name).c_str());
                        ::closedir(inner);
                    }
                    ::rmdir(stale.c_str());
                }
            }
            ::closedir(d);
        }
        if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) return {};
        return dir;
    };
    if (!m.v2.empty()) {
        // cpu.stat is in every v2 cgroup; memory and pids where the controllers can be passed on.
        writeText(m.v2 + "/cgroup.subtree_control", "+memory +pids");
        const std::string dir = make(m.v2);
        if (!dir.empty() && ::access((dir + "/cgroup.procs").c_str(), W_OK) == 0) {
            writeText(m.v2 + "/rt-grade/cgroup.subtree_control", "+memory +pids");
            writeText(dir + "/cgroup.subtree_control", "+memory +pids");
            bases.push_back(dir);
            v2 = true;
        }
    }
    const bool v2Memory = v2 && controllerEnabled(bases.front(), "memory");
    const bool v2Pids = v2 && controllerEnabled(bases.front(), "pids");
    if (!v2Memory && !m.memory.empty())
        if (const std::string dir = make(m.memory); !dir.empty()) bases.push_back(dir);
    if (!v2Pids && !m.pids.empty())
        if (const std::string dir = make(m.pids); !dir.empty()) bases.push_back(dir);
    return bases;
}

}  // namespace

std::unique_ptr<Sandbox> Sandbox::create(IsolationRequest request, int uid, const std::string& bwrap)
{
    std::unique_ptr<Sandbox> box(new Sandbox);
    if (isRoot()) {
        box->lease_ = UidLease::acquire(uid);
        box->uid_ = box->gid_ = box->lease_->uid();
    }
    box->request_ = request;
    box->mode_ = Isolation::Fallback;
    if (isRoot()) box->cgroupBase_ = makeGradingCgroups(box->cgroupV2_);
    if (request == IsolationRequest::Fallback) {
        box->fallbackReason_ = "the fallback was asked for (--isolation fallback)";
        return box;
    }
    std::string wanted = bwrap;
    if (wanted.empty())
        if (const char* env = std::getenv("RT_GRADE_BWRAP"); env && *env) wanted = env;
    const bool named = !wanted.empty();
    if (!named) wanted = "bwrap";
    box->bwrap_ = findProgram(wanted);
    // A bubblewrap named on the command line or in the environment must be absolute: every child
    // runs it from its own folder, as its own uid.
    if (!box->bwrap_.empty() && box->bwrap_[0] != '/') {
        char* real = ::realpath(box->bwrap_.c_str(), nullptr);
        box->bwrap_ = real ? real : "";
        std::free(real);
    }
    for (const char* path : {"/usr/bin/prlimit", "/bin/prlimit"})  // util-linux
        if (::access(path, X_OK) == 0) {
            box->prlimit_ = path;
            break;
        }
    if (box->bwrap_.empty()) {
        box->fallbackReason_ = named ? "the bubblewrap named (" + wanted + ") is not an executable file"
                                     : "bubblewrap (bwrap) is not installed";
        if (named || request == IsolationRequest::Namespaces)
            throw GraderFault((request == IsolationRequest::Namespaces ? "--isolation namespaces: " : std::string()) +
                              box->fallbackReason_);
        return box;
    }
    box->mode_ = Isolation::Namespaces;
    box->tmpfsSize_ = true;
    return box;
}

void Sandbox::limitCgroups(std::size_t memoryBytes, int tasks)
{
    memoryMax_ = cgroups() ? memoryBytes : 0;
    tasksMax_ = cgroups() ? tasks : 0;
}

ChildCgroup Sandbox::newCgroup() const
{
    ChildCgroup c;
    if (cgroupBase_.empty()) return c;
    const std::string leaf = "/c" + std::to_string(++cgroupCount_);
    for (const std::string& base : cgroupBase_) {
        const std::string dir = base + leaf;
        if (::mkdir(dir.c_str(), 0755) != 0) {
            for (const std::string& made : c.dirs) ::rmdir(made.c_str());
            return ChildCgroup{};
        }
        c.dirs.push_back(dir);
    }
    const CgroupMounts& m = cgroupMounts();
    for (const std::string& dir : c.dirs) {
        const bool v2 = cgroupV2_ && dir.rfind(m.v2, 0) == 0;
        if (v2) c.cpuStat = dir + "/cpu.stat";
        const std::string mib = std::to_string(memoryMax_);
        if (memoryMax_ > 0 && v2 && ::access((dir + "/memory.max").c_str(), F_OK) == 0) {
            writeText(dir + "/memory.max", mib);
            writeText(dir + "/memory.swap.max", "0");
            c.memoryEvents = dir + "/memory.events";
        } else if (memoryMax_ > 0 && !m.memory.empty() && dir.rfind(m.memory, 0) == 0) {
            writeText(dir + "/memory.limit_in_bytes", mib);
            writeText(dir + "/memory.memsw.limit_in_bytes", mib);
            c.memoryEvents = dir + "/memory.oom_control";
            c.v1Memory = true;
        }
        if (tasksMax_ > 0 && ::access((dir + "/pids.max").c_str(), F_OK) == 0) writeText(dir + "/pids.max", std::to_string(tasksMax_));
    }
    return c;
}

Sandbox::~Sandbox()
{
    for (const std::string& base : cgroupBase_) ::rmdir(base.c_str());
}

bool Sandbox::probed(bool ran, const std::string& why)
{
    if (ran || mode_ != Isolation::Namespaces) return false;
    if (tmpfsSize_) {
        tmpfsSize_ = false;  // bubblewrap before 0.7 has no --size: once more without it
        return true;
    }
    const std::string reason = "bubblewrap (" + bwrap_ + ") cannot run a job here: " + why;
    if (request_ == IsolationRequest::Namespaces) throw GraderFault("--isolation namespaces: " + reason);
    mode_ = Isolation::Fallback;
    fallbackReason_ = reason;
    return false;
}

std::string Sandbox::describe() const
{
    std::string who = ownUid() ? "uid " + std::to_string(uid_) + " of its own" : "the grader's own uid";
    who += cgroups() ? ", a cgroup per child (its CPU time measured from outside" +
                           (memoryMax_ > 0 ? ", " + std::to_string(memoryMax_ >> 20) + " MiB for all its processes" : std::string()) +
                           (tasksMax_ > 0 ? ", " + std::to_string(tasksMax_) + " tasks" : std::string()) + ")"
                     : ", no cgroups (not root: rlimits per process, CPU time of the processes waited for)";
    if (mode_ == Isolation::Namespaces)
        return "namespaces (bubblewrap: read-only system, no network, own pid/ipc/uts/mount namespaces, " +
               std::string(tmpfsSize_ ? "a size-limited /tmp" : "a private /tmp") + ", " + who + ", rlimits)";
    std::string text = "fallback (" + who + ", file permissions, rlimits, " +
                       (ownUid() ? "the uid's processes killed after each child" : "no kill of strays") + ")";
    if (!fallbackReason_.empty()) text += ": " + fallbackReason_;
    if (!ownUid()) text += "; run as root for a uid of its own";
    return text;
}

namespace {

bool beneath(const std::string& path, const std::string& folder)
{
    return path.size() > folder.size() && path.compare(0, folder.size(), folder) == 0 && path[folder.size()] == '/';
}

// The mounts that show `folder` (at its own path) read-only, with the writable paths beneath it
// writable. A folder holding none is one bind mount. One that holds some is made by bubblewrap
// (--dir), and each of its entries is bound, or recreated as the same link, in it: so no mount is
// ever made beneath another one, whose parent bubblewrap could not be trusted to create or walk
// in every version (0.12 cannot open a 0711 folder's bind to make a mount point in it).
void showFolder(std::vector<std::string>& a, const std::string& folder, const std::vector<std::string>& writable)
{
    const bool holds = std::any_of(writable.begin(), writable.end(), [&](const std::string& w) { return beneath(w, folder); });
    if (!holds) {
        a.insert(a.end(), {"--ro-bind", folder, folder});
        return;
    }
    a.insert(a.end(), {"--dir", folder});
    DIR* d = ::opendir(folder.c_str());
    if (!d) throw GraderFault("cannot list " + folder + " for the sandbox: " + std::strerror(errno));
    std::vector<std::string> names;
    while (const dirent* entry = ::readdir(d))
        if (std::strcmp(entry->d_name, ".") != 0 && std::strcmp(entry->d_name, "..") != 0) names.push_back(entry->d_name);
    ::closedir(d);
    std::sort(names.begin(), names.end());
    for (const std::string& name : names) {
        const std::string path = folder + "/" + name;
        if (std::find(writable.begin(), writable.end(), path) != writable.end()) {
            a.insert(a.end(), {"--bind", path, path});
            continue;
        }
        struct stat st {};
        if (::lstat(path.c_str(), &st) != 0) continue;
        if (S_ISLNK(st.st_mode)) {
            std::string target(4096, '\0');
            const ssize_t n = ::readlink(path.c_str(), target.data(), target.size() - 1);
            if (n > 0) a.insert(a.end(), {"--symlink", target.substr(0, std::size_t(n)), path});
        } else if (S_ISDIR(st.st_mode)) {
            showFolder(a, path, writable);
        } else if (S_ISREG(st.st_mode)) {
            a.insert(a.end(), {"--ro-bind", path, path});
        }
    }
}

}  // namespace

std::vector<std::string> Sandbox::wrap(const std::vector<std::string>& readOnly, const std::vector<std::string>& writable,
                                       const std::vector<std::pair<std::string, std::string>>& mounts,
                                       const std::string& workDir, std::size_t scratchBytes) const
{
    std::vector<std::string> a = {bwrap_, "--unshare-all", "--die-with-parent", "--new-session", "--hostname", "rt-grade",
                                  "--json-status-fd", std::to_string(kStatusFd), "--ro-bind", "/usr", "/usr"};
    // A merged /usr has /bin, /lib, ... as links into it; an older layout has them as folders.
    for (const char* top : {"/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32"}) {
        struct stat st {};
        if (::lstat(top, &st) != 0) continue;
        if (S_ISLNK(st.st_mode)) {
            char target[256];
            const ssize_t n = ::readlink(top, target, sizeof target - 1);
            if (n <= 0) continue;
            a.insert(a.end(), {"--symlink", std::string(target, std::size_t(n)), top});
        } else if (S_ISDIR(st.st_mode)) {
            a.insert(a.end(), {"--ro-bind", top, top});
        }
    }
    // What the dynamic loader and the compiler's alternatives need of /etc, and nothing else.
    for (const char* etc : {"/etc/ld.so.cache", "/etc/ld.so.conf", "/etc/ld.so.conf.d", "/etc/alternatives"})
        a.insert(a.end(), {"--ro-bind-try", etc, etc});
    a.insert(a.end(), {"--proc", "/proc", "--dev", "/dev"});
    if (tmpfsSize_) a.insert(a.end(), {"--size", std::to_string(scratchBytes)});
    a.insert(a.end(), {"--tmpfs", "/tmp"});
    if (tmpfsSize_) a.insert(a.end(), {"--size", std::to_string(std::size_t(1) << 20)});
    a.insert(a.end(), {"--tmpfs", "/dev/shm"});
    // The folders, outermost first; one inside another shown folder is visible through it.
    std::vector<std::string> folders = readOnly;
    std::sort(folders.begin(), folders.end());
    folders.erase(std::unique(folders.begin(), folders.end()), folders.end());
    std::vector<std::string> shown;
    for (const std::string& folder : folders) {
        if (std::any_of(shown.begin(), shown.end(), [&](const std::string& s) { return beneath(folder, s); })) continue;
        showFolder(a, folder, writable);
        shown.push_back(folder);
    }
    for (const auto& [host, inside] : mounts) a.insert(a.end(), {"--ro-bind", host, inside});
    for (const std::string& path : writable)
        if (std::none_of(shown.begin(), shown.end(), [&](const std::string& s) { return beneath(path, s); }))
            a.insert(a.end(), {"--bind", path, path});
    // The root bubblewrap made (a tmpfs holding the mount points) is no scratch space of the
    // child's: it has /tmp, whose size is limited.
    a.insert(a.end(), {"--remount-ro", "/", "--chdir", workDir, "--"});
    return a;
}

void Sandbox::afterChild() const
{
    if (mode_ != Isolation::Fallback || !ownUid()) return;
    killProcessesOf(uid_);
    // Its System V message queues, semaphores and shared memory: what one child stored there (a
    // hidden scene) would wait for the next. Namespaces give each child an IPC namespace of its own.
    for (const char* table : {"/proc/sysvipc/msg", "/proc/sysvipc/sem", "/proc/sysvipc/shm"}) {
        std::ifstream in(table);
        std::string header;
        std::getline(in, header);
        std::istringstream names(header);
        std::vector<std::string> columns;
        for (std::string c; names >> c;) columns.push_back(c);
        const auto column = [&](const char* name) {
            return std::size_t(std::find(columns.begin(), columns.end(), name) - columns.begin());
        };
        const std::size_t idAt = column(std::strcmp(table, "/proc/sysvipc/sem") == 0 ? "semid"
                                        : std::strcmp(table, "/proc/sysvipc/shm") == 0 ? "shmid" : "msqid");
        const std::size_t uidAt = column("uid"), cuidAt = column("cuid");
        for (std::string line; std::getline(in, line);) {
            std::istringstream fields(line);
            std::vector<long> v;
            for (long x; fields >> x;) v.push_back(x);
            if (idAt >= v.size() || uidAt >= v.size() || cuidAt >= v.size()) continue;
            if (v[uidAt] != uid_ && v[cuidAt] != uid_) continue;
            const int id = int(v[idAt]);
            if (std::strcmp(table, "/proc/sysvipc/msg") == 0) ::msgctl(id, IPC_RMID, nullptr);
            else if (std::strcmp(table, "/proc/sysvipc/sem") == 0) ::semctl(id, 0, IPC_RMID);
            else ::shmctl(id, IPC_RMID, nullptr);
        }
    }
    // What it left in the host's shared folders goes too: with its processes gone, nothing of
    // that uid can swap an entry for a link while it is removed. (/tmp/.X11-unix and /dev/mqueue:
    // a socket or a POSIX queue holds data for the next child as a file does.)
    for (const char* dir : {"/tmp", "/var/tmp", "/dev/shm", "/run/lock", "/tmp/.X11-unix", "/tmp/.ICE-unix", "/dev/mqueue"}) {
        DIR* d = ::opendir(dir);
        if (!d) continue;
        while (const dirent* entry = ::readdir(d)) {
            const std::string name = entry->d_name;
            if (name == "." || name == "..") continue;
            struct stat st {};
            if (::fstatat(::dirfd(d), entry->d_name, &st, AT_SYMLINK_NOFOLLOW) != 0 || int(st.st_uid) != uid_) continue;
            std::error_code ec;
            std::filesystem::remove_all(std::string(dir) + "/" + name, ec);
        }
        ::closedir(d);
    }
}

void Sandbox::giveTo(int dirFd, const char* name) const
{
    if (uid_ >= 0 && isRoot())
        if (::fchownat(dirFd, name, uid_t(uid_), gid_t(gid_), AT_SYMLINK_NOFOLLOW) != 0)
            throw std::runtime_error(std::string("cannot give ") + name + " to the submission's uid: " + std::strerror(errno));
}

std::string readTail(const std::string& path, std::size_t bytes, std::size_t* total)
{
    if (total) *total = 0;
    const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return {};
    struct stat st {};
    ::fstat(fd, &st);
    const std::size_t size = S_ISREG(st.st_mode) ? std::size_t(st.st_size) : 0;
    if (total) *total = size;
    const std::size_t from = size > bytes ? size - bytes : 0;
    std::string text(size - from, '\0');
    const ssize_t n = ::pread(fd, text.data(), text.size(), off_t(from));
    ::close(fd);
    text.resize(n > 0 ? std::size_t(n) : 0);
    return cleanText(text, bytes + 64);
}

std::string ChildResult::describe() const
{
    if (!started) return "could not be started: " + error;
    if (cgroupOutOfMemory)
        return "ran out of memory: its processes together passed the grading's limit of " +
               std::to_string(cgroupMemoryLimit >> 20) + " MiB and were stopped";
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
    if (outOfMemory() && memoryLimit > 0)
        return "ran out of memory (an allocation failed under its limit of " + std::to_string(memoryLimit >> 20) + " MiB)";
    if (exitCode != 0) return "exited with status " + std::to_string(exitCode);
    return "finished normally";
}

ChildResult runChild(const ChildSpec& spec)
{
    ChildResult result;
    ChildCgroup cgroup;
    const auto start = Clock::now();
    const int pid = spawn(spec, -1, -1, result, cgroup);
    if (pid < 0) {
        releaseCgroup(cgroup, result, 0);
        if (spec.sandbox) {
            result.sandboxFailed = true;
            sandboxFault(spec, result);
        }
        return result;
    }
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
    finish(spec, status, usage, result, cgroup);
    if (result.sandboxFailed) sandboxFault(spec, result);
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
    pid_ = spawn(spec, request[0], reply[1], result_, cgroup_);
    ::close(request[0]);
    ::close(reply[1]);
    toChild_ = request[1];
    fromChild_ = reply[0];
    if (pid_ < 0) {
        stop();
        releaseCgroup(cgroup_, result_, 0);
        if (spec.sandbox) {
            result_.sandboxFailed = true;
            sandboxFault(spec, result_);
        }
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
                // It closed its input: it died, exited, or its sandbox never started.
                reap(false);
                if (result_.sandboxFailed) sandboxFault(spec_, result_);
                return false;
            }
        }
        if (fds[0].revents & (POLLIN | POLLERR | POLLHUP)) {
            const ssize_t r = ::read(fromChild_, chunk.data(), std::min(chunk.size(), replySize - reply.size()));
            if (r > 0) reply.append(chunk.data(), std::size_t(r));
            else if (r == 0 || errno != EAGAIN) {
                reap(false);  // it closed its end: it died or exited
                if (result_.sandboxFailed) sandboxFault(spec_, result_);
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
    finish(spec_, status, usage, result_, cgroup_);
    pid_ = -1;
}

void ChildProcess::stop()
{
    if (pid_ > 0 || toChild_ >= 0) reap(false);
}

}  // namespace rt::grading
