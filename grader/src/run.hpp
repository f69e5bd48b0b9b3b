#pragma once
// One grading run's context, shared by its stages (stages.hpp): the options, the rubric, the
// sandbox, and the run's folder.
//
// The run's folder is made with mkdtemp and is root's (the grader's) own: nothing in it is
// writable by the submission but the output files made for it, one per child, and in the
// fallback the tmp/ folder of its job. Its layout:
//   public/   (0755, or 0750 and the grading's own group) what its children may read: the SDK,
//             the meshes, the submission's sources
//   bin/      (0755, or 0750 and the grading's own group) the submission's worker
//   trusted/  (0700) the solution's sources and workers, the scene files, the hidden scenes
//   logs/     (0700) every child's output
//   jobs/     (0711) one folder per child, made with mkdtemp, removed after it
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "grade.hpp"
#include "rubric.hpp"
#include "sandbox.hpp"

namespace rt::grading {

class RunFolder {
public:
    // Throws std::runtime_error when it cannot be made. Removes the folders of gradings that
    // died before removing theirs. `gid` >= 0 (a uid of the grading's own): public/ and bin/ are
    // that group's alone (0750), so that no other grading's children read or run them.
    explicit RunFolder(int gid = -1);
    ~RunFolder();  // removes it all
    RunFolder(const RunFolder&) = delete;
    RunFolder& operator=(const RunFolder&) = delete;

    const std::string& root() const { return root_; }
    std::string publicDir() const { return root_ + "/public"; }
    std::string binDir() const { return root_ + "/bin"; }
    std::string trustedDir() const { return root_ + "/trusted"; }
    std::string logsDir() const { return root_ + "/logs"; }
    std::string scenesDir() const { return root_ + "/trusted/scenes"; }
    // A fresh folder for one child (root's, 0711) with a tmp/ in it that is the sandbox's.
    std::string newJob(const std::string& label, const Sandbox* sandbox) const;
    // An empty file in a job's folder that only the child (the sandbox's uid) may write.
    std::string newOutput(const std::string& job, const char* name, const Sandbox* sandbox) const;
    // A log path of its own, in logs/.
    std::string newLog(const std::string& label) const;

private:
    std::string root_;
    int lock_ = -1;
    mutable int counter_ = 0;
};

// A child's job folder holding a copy of one scene file and a link to the public meshes, for a
// render or a timing; removed with everything in it when it goes.
class SceneJobFolder {
public:
    SceneJobFolder(const RunFolder& folder, const std::string& label, const std::string& scenePath, const Sandbox* sandbox);
    ~SceneJobFolder();
    SceneJobFolder(const SceneJobFolder&) = delete;
    SceneJobFolder& operator=(const SceneJobFolder&) = delete;
    const std::string& path() const { return dir_; }

private:
    std::string dir_;
};

// Copies a folder tree (folders 0755, files 0644 or 0755), never following a link, never linking a file.
void copyTree(const std::string& from, const std::string& to);

// A grading's context, which prepare() makes and every later stage reads (stages.hpp).
struct Run {
    Options opts;
    Rubric rubric;
    std::string root, fwBuild, solutionDir, cacheDir;
    // Who is graded, with which seed, and where the reports go.
    std::string treeDir, treeName, outDir;
    std::uint64_t seed = 0;
    // What protects the host, in words and as a mode.
    std::string isolation;
    Isolation isolationMode = Isolation::Fallback;
    // Declared in this order so that the sandbox goes first (killing whatever its uid still
    // runs), then the folder.
    std::unique_ptr<RunFolder> folder;
    std::unique_ptr<Sandbox> sandbox;
    std::string sdkDir;  // the run's copy of the SDK, in public/
    int threads = 1;
};

// An event of a stage's own, for its outcome's list.
inline void addEvent(std::vector<Event>& events, EventKind kind, const std::string& where, const std::string& detail,
                     bool hidden = false)
{
    events.push_back({kind, where, detail, hidden});
}

}  // namespace rt::grading
