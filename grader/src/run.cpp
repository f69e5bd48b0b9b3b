#include "run.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "build.hpp"

namespace rt::grading {

namespace fs = std::filesystem;

namespace {

void makeDir(const std::string& path, mode_t mode)
{
    if (::mkdir(path.c_str(), mode) != 0) throw std::runtime_error("cannot make " + path + ": " + std::strerror(errno));
    ::chmod(path.c_str(), mode);  // whatever the umask
}

std::string makeTemp(const std::string& parent, const std::string& label)
{
    std::string name = parent + "/" + label + "-XXXXXX";
    if (!::mkdtemp(name.data())) throw std::runtime_error("cannot make a folder in " + parent + ": " + std::strerror(errno));
    return name;
}

// Removes the run folders of gradings that died without removing theirs (killed, say): folders
// of ours in parent whose lock nobody holds.
void removeAbandoned(const std::string& parent)
{
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(parent, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind("rt-grade-", 0) != 0 || !entry.is_directory(ec) || entry.is_symlink(ec)) continue;
        struct stat st {};
        if (::lstat(entry.path().c_str(), &st) != 0 || st.st_uid != ::geteuid()) continue;
        const int lock = ::open((entry.path() / ".lock").c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
        if (lock < 0) continue;
        // A grading locks its folder the moment it makes it: an unlocked one a minute old is abandoned.
        struct stat made {};
        const bool old = ::fstat(lock, &made) == 0 && made.st_mtime < ::time(nullptr) - 60;
        if (old && ::flock(lock, LOCK_EX | LOCK_NB) == 0) fs::remove_all(entry.path(), ec);
        ::close(lock);
    }
}

}  // namespace

RunFolder::RunFolder(int gid)
{
    const char* tmp = std::getenv("TMPDIR");
    std::string parent = tmp && *tmp ? tmp : "/tmp";
    // The parent must not let another user replace what is made in it: /tmp is sticky.
    struct stat st {};
    if (::stat(parent.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || ((st.st_mode & S_IWOTH) && !(st.st_mode & S_ISVTX)))
        parent = "/tmp";
    removeAbandoned(parent);
    root_ = makeTemp(parent, "rt-grade");
    ::chmod(root_.c_str(), 0711);
    // Held while the grading runs: a folder whose lock is free was abandoned.
    lock_ = ::open((root_ + "/.lock").c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (lock_ < 0 || ::flock(lock_, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + root_);
    makeDir(publicDir(), 0755);
    makeDir(binDir(), 0755);
    if (gid >= 0) {
        // A neighbour of a batch (another uid) must not run this grading's worker or read its
        // sources: the folders are root's and this grading's group's alone.
        for (const std::string& dir : {publicDir(), binDir()})
            if (::chown(dir.c_str(), 0, gid_t(gid)) != 0 || ::chmod(dir.c_str(), 0750) != 0)
                throw std::runtime_error("cannot give " + dir + " to the grading's group: " + std::strerror(errno));
    }
    makeDir(trustedDir(), 0700);
    makeDir(logsDir(), 0700);
    makeDir(root_ + "/jobs", 0711);
}

RunFolder::~RunFolder()
{
    std::error_code ec;
    fs::remove_all(root_, ec);
    if (lock_ >= 0) ::close(lock_);
}

std::string RunFolder::newJob(const std::string& label, const Sandbox* sandbox) const
{
    const std::string job = makeTemp(root_ + "/jobs", label);
    ::chmod(job.c_str(), 0711);
    makeDir(job + "/tmp", 0700);
    if (sandbox) {
        const int fd = ::open(job.c_str(), O_PATH | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
        if (fd < 0) throw std::runtime_error("cannot open " + job);
        sandbox->giveTo(fd, "tmp");
        ::close(fd);
    }
    return job;
}

std::string RunFolder::newOutput(const std::string& job, const char* name, const Sandbox* sandbox) const
{
    const std::string path = job + "/" + name;
    writeNewFile(path, "", 0600);
    if (sandbox) {
        const int fd = ::open(job.c_str(), O_PATH | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
        if (fd < 0) throw std::runtime_error("cannot open " + job);
        sandbox->giveTo(fd, name);
        ::close(fd);
    }
    return path;
}

std::string RunFolder::newLog(const std::string& label) const
{
    return logsDir() + "/" + std::to_string(++counter_) + "-" + label + ".log";
}

SceneJobFolder::SceneJobFolder(const RunFolder& folder, const std::string& label, const std::string& scenePath,
                               const Sandbox* sandbox) :
    dir_(folder.newJob(label, sandbox))
{
    writeNewFile(dir_ + "/scene.json", readFile(scenePath), 0644);
    const std::string meshes = folder.publicDir() + "/meshes";
    if (fs::exists(meshes)) fs::create_directory_symlink(meshes, dir_ + "/meshes");
}

SceneJobFolder::~SceneJobFolder()
{
    std::error_code ec;
    fs::remove_all(dir_, ec);
}

void copyTree(const std::string& from, const std::string& to)
{
    makeDir(to, 0755);
    for (const auto& entry : fs::directory_iterator(from)) {
        const std::string name = entry.path().filename().string();
        const auto status = entry.symlink_status();
        if (fs::is_directory(status)) {
            copyTree(entry.path().string(), to + "/" + name);
        } else if (fs::is_regular_file(status)) {
            const bool exec = (status.permissions() & fs::perms::owner_exec) != fs::perms::none;
            // Always a copy, never a hard link: a link is the kit's own file, which a child that
            // runs as the grader's uid (an ordinary user's fallback) could then change for every
            // later grading. The kernel copies it (copy_file_range): the 70 MB precompiled header
            // in about 30 ms.
            const std::string target = to + "/" + name;
            fs::copy_file(entry.path(), target, fs::copy_options::none);
            fs::permissions(target, exec ? fs::perms(0755) : fs::perms(0644));
        }
    }
}

}  // namespace rt::grading
