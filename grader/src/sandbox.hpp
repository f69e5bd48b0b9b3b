#pragma once
// Isolation for everything a submission runs: its compile, each render, its query server.
//
// A child is fork+exec'd in its own process group and working folder, with limits on CPU time,
// address space, file size and processes, no core dumps, a wall-clock timeout (the whole group
// is killed), its output captured to a capped log, and, when the grader is root, as an
// unprivileged user inside a mount namespace where the solution, the rubric, the hidden scenes
// and the grader's own output are covered by empty, unreadable folders.
#include <cstddef>
#include <string>
#include <vector>

namespace rt::grading {

struct Limits {
    double wallSeconds = 10;
    double cpuSeconds = 10;
    std::size_t addressSpace = std::size_t(2) << 30;
    std::size_t fileSize = std::size_t(64) << 20;
    std::size_t outputKept = 16 << 10;  // bytes of the log's tail kept for the report
    int processes = 0;                  // RLIMIT_NPROC; 0 leaves it alone
};

// Who a child runs as. uid < 0: as the grader itself (the trusted solution, or when not root).
struct Identity {
    int uid = -1;
    int gid = -1;
    std::vector<std::string> hiddenPaths;  // covered inside the child's mount namespace
    bool sweep = false;                    // after each child, kill whatever that uid left running
    // A private, empty /tmp (and /var/tmp, /dev/shm) in the child, with this folder (which lies in
    // /tmp) kept visible through it: what the child writes there vanishes with it.
    std::string privateTmpKeeping;
    // Folders that lie in /tmp and must stay visible through the private /tmp all the same: the
    // kit and the framework build when the kit itself was cloned into /tmp (the compiler needs
    // them; hiddenPaths still covers their secret parts).
    std::vector<std::string> keptThroughTmp;
};

struct ChildSpec {
    std::vector<std::string> argv;
    std::string workDir;
    std::string logPath;  // the child's stdout and stderr
    Limits limits;
    Identity identity;
    std::vector<std::string> env;  // KEY=VALUE; PATH, HOME and LANG are always set
};

struct ChildResult {
    bool started = false;
    int exitCode = -1;   // when it exited
    int signal = 0;      // when a signal killed it
    bool timedOut = false;
    double wallSeconds = 0;
    double cpuSeconds = 0;
    std::string output;  // the tail of its log (untrusted text)
    std::string error;   // why it could not be started
    std::size_t memoryLimit = 0;  // the address-space limit it ran under

    bool ok() const { return started && !timedOut && signal == 0 && exitCode == 0; }
    // "crashed with SIGSEGV (a segmentation fault: a bad pointer or index)", "ran past its 4.0 s limit", ...
    std::string describe() const;
};

ChildResult runChild(const ChildSpec& spec);

// The uid and gid of `nobody`, or -1 when the grader is not root (then children run as the grader).
Identity unprivilegedIdentity(int uidOverride);

// Whether a child can make a mount namespace here (containers may forbid it).
bool mountNamespacesWork();

// Kills every process of uid (after a child, so that nothing it forked keeps running).
void sweepUid(int uid);

// A long-lived child that answers requests on a pipe: the query server of a tree.
class ChildProcess {
public:
    ChildProcess() = default;
    ~ChildProcess();
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    // Starts spec.argv with fd 0 = requests and fd 3 = replies.
    bool start(const ChildSpec& spec);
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
    ChildResult result_;
};

std::string readTail(const std::string& path, std::size_t bytes);

}  // namespace rt::grading
