#pragma once
// Isolation for everything a submission runs: its compile, each render, its query server.
//
// A Sandbox is chosen once per grading. With namespaces (bubblewrap), every child sees a
// read-only system, the folders its spec names and nothing else of the host; it gets its own
// pid, network, ipc, uts and mount namespaces, a size-limited /tmp, a new session, no
// capabilities, and dies with the grader. When the grader is root it also runs under a uid of
// its own, leased for this grading alone. Where namespaces cannot be made (some containers) the
// fallback keeps what can be had there: the leased uid, file permissions, rlimits, and a kill of
// that uid's processes after each child. Either way each child has rlimits and a wall-clock
// limit, and its output is captured to a capped log.
//
// The mount layout holds with every bubblewrap the kit meets (0.6 to 0.12): no bind mount is made
// beneath another. A folder that holds a writable path is made by bubblewrap itself and its
// entries bound one by one, so that no version's handling of a parent it cannot read (a job
// folder is 0711) decides whether a child starts. The root that bubblewrap builds is made
// read-only once every mount is in place.
//
// A failure of the sandbox is never the child's: bubblewrap reports on --json-status-fd the exit
// of a program it set up and started, so a child whose bubblewrap exited without that report
// never ran, and runChild() throws GraderFault.
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace rt::grading {

// The grader or the kit failed, not the submission: the sandbox could not be set up, a trusted
// build broke. Deliberately not a std::exception, so that no stage's handler of the child's
// errors takes it for the submission's: it ends the grading (rt-grade exits 2, no score).
class GraderFault {
public:
    explicit GraderFault(std::string what) : what_(std::move(what)) {}
    const std::string& what() const { return what_; }

private:
    std::string what_;
};

enum class Isolation { Namespaces, Fallback };
enum class IsolationRequest { Auto, Namespaces, Fallback };

std::string toString(Isolation mode);
// "auto", "namespaces" or "fallback"; throws std::invalid_argument naming what was expected.
IsolationRequest parseIsolation(const std::string& text);

// A uid held by one grading alone: a lock file per uid under a root-owned folder, held while the
// grading runs. Whatever that uid still runs is killed when the lease starts and when it ends.
class UidLease {
public:
    // The first free uid from `first` on (or exactly `exact` when > 0). Throws when none is free.
    static std::unique_ptr<UidLease> acquire(int exact, int first = 61000, int count = 2000);
    ~UidLease();
    UidLease(const UidLease&) = delete;
    UidLease& operator=(const UidLease&) = delete;
    int uid() const { return uid_; }

private:
    UidLease(int uid, int fd) : uid_(uid), fd_(fd) {}
    int uid_;
    int fd_;
};

// Kills every process of uid (root only; never the caller's own uid).
void killProcessesOf(int uid);

struct Limits {
    double wallSeconds = 10;
    double cpuSeconds = 10;
    std::size_t addressSpace = std::size_t(2) << 30;
    std::size_t fileSize = std::size_t(64) << 20;
    std::size_t scratchBytes = std::size_t(64) << 20;  // the child's /tmp (with namespaces)
    std::size_t outputKept = 16 << 10;                 // bytes of the log's tail kept for the report
    // Tasks (threads included) the child may run, by RLIMIT_NPROC; 0 leaves it alone. Outside
    // namespaces under a uid shared with the grader, on top of what that uid runs when it starts.
    int processes = 0;
};

// The cgroup of one child of the submission, under its grading's (Sandbox): every process the child
// starts (a fork, a clone that shares its memory, a daemon) is in it, so its CPU time is measured
// from outside (cpu.stat), its memory and its tasks are limited together, and all of it is killed
// when the child ends. cgroup v2, with memory and pids from v1 where a hybrid system keeps them.
struct ChildCgroup {
    std::vector<std::string> dirs;  // one per hierarchy; empty: none
    std::string cpuStat;            // v2's cpu.stat, or v1's cpuacct.usage
    std::string memoryEvents;       // v2's memory.events, or v1's memory.failcnt
    bool v1Memory = false;
};

class Sandbox {
public:
    // Chooses the isolation for one grading: namespaces when bubblewrap is installed, else the
    // fallback; `request` can force either. A uid of its own when root. `bwrap`: the bubblewrap
    // to run ("" : $RT_GRADE_BWRAP, else `bwrap` on PATH). Whether namespaces work here is
    // known only from a child of a job's real shape: see probed().
    static std::unique_ptr<Sandbox> create(IsolationRequest request, int uid, const std::string& bwrap = "");
    // The outcome of the probe job (a compile's shape, run by the caller before the first child):
    // `ran` says whether it did its work. With namespaces that failed, a retry without --size
    // (bubblewrap before 0.7) is asked for by returning true once; then, under
    // IsolationRequest::Auto, the fallback is taken with `why` as its reason, and under
    // IsolationRequest::Namespaces GraderFault is thrown.
    bool probed(bool ran, const std::string& why);
    const std::string& bwrap() const { return bwrap_; }
    Isolation mode() const { return mode_; }
    int uid() const { return uid_; }
    int gid() const { return gid_; }
    bool ownUid() const { return lease_ != nullptr; }
    // One line for the summary: what protects the grader and the host.
    std::string describe() const;
    // Why namespaces were not used ("" when they were).
    const std::string& fallbackReason() const { return fallbackReason_; }
    // The argv prefix that runs a command inside the namespaces (empty in the fallback).
    std::vector<std::string> wrap(const std::vector<std::string>& readOnly, const std::vector<std::string>& writable,
                                  const std::vector<std::pair<std::string, std::string>>& mounts,
                                  const std::string& workDir, std::size_t scratchBytes) const;
    // prlimit(1), which sets the process cap inside the namespaces ("" when it is missing).
    const std::string& prlimit() const { return prlimit_; }
    // After a child: in the fallback, whatever the uid left running is killed.
    void afterChild() const;
    // Makes a path the grader created (a folder or a file) the children's own.
    void giveTo(int dirFd, const char* name) const;
    // Whether each child gets a cgroup of its own (root, where cgroup v2 or v1's controllers are
    // mounted and writable), and the whole grading's memory and task limits in it.
    bool cgroups() const { return !cgroupBase_.empty(); }
    std::size_t memoryMax() const { return memoryMax_; }
    // Limits every child's cgroup: memory of all its processes together, and its tasks.
    void limitCgroups(std::size_t memoryBytes, int tasks);
    // A fresh cgroup for one child ({} when cgroups() is false); removed by releaseCgroup.
    ChildCgroup newCgroup() const;
    ~Sandbox();

private:
    Sandbox() = default;
    Isolation mode_ = Isolation::Fallback;
    int uid_ = -1, gid_ = -1;  // -1: the grader's own
    std::unique_ptr<UidLease> lease_;
    IsolationRequest request_ = IsolationRequest::Auto;
    std::vector<std::string> cgroupBase_;  // the grading's cgroup in each hierarchy
    bool cgroupV2_ = false;
    std::size_t memoryMax_ = 0;
    int tasksMax_ = 0;
    mutable int cgroupCount_ = 0;
    std::string bwrap_, prlimit_;
    bool tmpfsSize_ = false;
    std::string fallbackReason_;
};

struct ChildSpec {
    std::vector<std::string> argv;
    std::string workDir;
    std::string logPath;  // the child's stdout and stderr, in a folder of the grader's own
    Limits limits;
    // nullptr: a trusted child (the solution, a mistake), run as the grader with limits only.
    const Sandbox* sandbox = nullptr;
    // A trusted child measured as the submission's are (the solution's timed renders): wrapped in
    // the same bubblewrap layout and put in a cgroup of this sandbox's, still as the grader's uid.
    const Sandbox* measuredLike = nullptr;
    // With namespaces, the host paths the child sees (at the same path), read-only or writable;
    // workDir must be one of them. In the fallback, file permissions decide.
    std::vector<std::string> readOnly, writable;
    // With namespaces, host folders the child sees read-only at a path of the sandbox's own:
    // {host path, path inside}. Ignored in the fallback.
    std::vector<std::pair<std::string, std::string>> mounts;
    std::vector<std::string> env;  // KEY=VALUE; PATH, HOME, TMPDIR and LANG are always set
};

struct ChildResult {
    bool started = false;
    int exitCode = -1;   // when it exited
    int signal = 0;      // when a signal killed it
    bool timedOut = false;
    double wallSeconds = 0;
    double cpuSeconds = 0;
    std::string output;         // the tail of its log, cleaned of control characters
    std::size_t outputBytes = 0;  // how many bytes it printed in all
    std::string error;          // why it could not be started
    std::size_t memoryLimit = 0;  // the address-space limit it ran under
    // From its cgroup, when it had one: CPU time of every process it started, measured from
    // outside (cpuSeconds then holds it), and whether the cgroup's memory limit killed some of it.
    bool cpuFromCgroup = false;
    bool cgroupOutOfMemory = false;
    std::size_t cgroupMemoryLimit = 0;
    // A sandboxed child whose sandbox was never set up (bubblewrap gave up before the program
    // ran), or that could not be started at all: the grader's fault. `error` says why.
    bool sandboxFailed = false;

    bool ok() const { return started && !timedOut && signal == 0 && exitCode == 0; }
    bool outOfMemory() const
    {
        return started && !timedOut && (cgroupOutOfMemory || (signal == 0 && exitCode == kOutOfMemoryExit));
    }
    // "crashed with SIGSEGV (a segmentation fault: a bad pointer or index)", "ran past its 4.0 s limit", ...
    std::string describe() const;
    // The worker's own exit status for a failed allocation (worker_protocol.hpp).
    static constexpr int kOutOfMemoryExit = 5;
};

// Throws GraderFault when a sandboxed child's sandbox failed (ChildResult::sandboxFailed);
// ChildProcess::start and exchange do the same.
ChildResult runChild(const ChildSpec& spec);

// A long-lived child that answers requests on a pipe: the query server of a tree.
class ChildProcess {
public:
    ChildProcess() = default;
    ~ChildProcess();
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    // Starts spec.argv with fd 0 = requests and fd 3 = replies.
    bool start(const ChildSpec& spec);
    // exchange() and start() throw GraderFault when the sandbox failed.
    bool running() const { return pid_ > 0; }
    // Sends `request` and reads exactly `replySize` bytes within `seconds`; false when the child
    // died, timed out or answered short; then the child is stopped and why() says what happened.
    bool exchange(const std::string& request, std::string& reply, std::size_t replySize, double seconds);
    void stop();
    const ChildResult& result() const { return result_; }
    std::string why() const { return result_.describe(); }

private:
    void reap(bool kill);

    int pid_ = -1;
    int toChild_ = -1;
    int fromChild_ = -1;
    ChildSpec spec_;
    ChildCgroup cgroup_;
    ChildResult result_;
};

// The last `bytes` of a log, cleaned; *total (if given) is the log's whole size.
std::string readTail(const std::string& path, std::size_t bytes, std::size_t* total = nullptr);

}  // namespace rt::grading
