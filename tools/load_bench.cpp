// rt-load-bench: how fast the scene loader reads large and hostile scene files, and how much
// memory it takes, on files it writes itself into a temporary folder.
//
//   rt-load-bench [--spheres N] [--numbers-mb M] [--keep]
//
// Each file is loaded in a child process of its own, so that the peak resident memory and the CPU
// time reported are that load's alone (the child's ru_maxrss, which includes the file's text, and
// its user + system time). Wall-clock seconds depend on the machine's load, printed beside them.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "rt/scene.hpp"

namespace fs = std::filesystem;

namespace {

struct Case {
    std::string name;
    std::string what;
    fs::path file;
};

const char* kHeader =
    "{\n \"image\": {\"width\": 64, \"height\": 64},\n"
    " \"camera\": {\"eye\": [0, 0, 40], \"target\": [0, 0, 0], \"up\": [0, 1, 0], \"half_angle\": 30},\n"
    " \"light\": {\"position\": [3, 4, 5]},\n \"background\": [0.1, 0.1, 0.15]";

// Writes with a small buffer, so that this process stays small for the children it forks.
class Writer {
public:
    explicit Writer(const fs::path& path) : f_(std::fopen(path.c_str(), "wb"))
    {
        if (!f_) throw std::runtime_error(path.string() + ": cannot write");
    }
    ~Writer() { std::fclose(f_); }
    void put(const std::string& s) { std::fwrite(s.data(), 1, s.size(), f_); }
    void repeat(const std::string& s, long n) { for (long i = 0; i < n; ++i) put(s); }
    std::FILE* file() { return f_; }

private:
    std::FILE* f_;
};

// A fixed-seed generator, so that every run writes the same files.
struct Lcg {
    unsigned long long s = 1;
    double next() { s = s * 6364136223846793005ULL + 1442695040888963407ULL; return double(s >> 11) / double(1ULL << 53); }
};

std::vector<Case> writeCases(const fs::path& dir, long spheres, long numbersMb)
{
    std::vector<Case> cases;
    {
        const fs::path f = dir / "spheres.json";
        Writer w(f);
        w.put(kHeader);
        w.put(",\n \"spheres\": [\n");
        Lcg rng;
        for (long i = 0; i < spheres; ++i)
            std::fprintf(w.file(), "  {\"center\": [%.6f, %.6f, %.6f], \"radius\": %.4f, \"color\": [%.3f, %.3f, %.3f]}%s\n",
                         rng.next() * 20 - 10, rng.next() * 20 - 10, rng.next() * 20 - 10, 0.01 + 0.09 * rng.next(),
                         rng.next(), rng.next(), rng.next(), i + 1 < spheres ? "," : "");
        w.put(" ]\n}\n");
        cases.push_back({"spheres", std::to_string(spheres) + " valid spheres", f});
    }
    {
        // The deepest shape a scene has: triangles[i].vertices[j][k], 5 levels.
        const fs::path f = dir / "triangles.json";
        Writer w(f);
        w.put(kHeader);
        w.put(",\n \"triangles\": [\n");
        Lcg rng;
        const long n = spheres / 5;
        for (long i = 0; i < n; ++i) {
            const double x = rng.next() * 20 - 10, y = rng.next() * 20 - 10, z = rng.next() * 20 - 10;
            std::fprintf(w.file(), "  {\"vertices\": [[%.5f, %.5f, %.5f], [%.5f, %.5f, %.5f], [%.5f, %.5f, %.5f]], \"color\": [1, 1, 1]}%s\n",
                         x, y, z, x + 0.1, y, z, x, y + 0.1, z, i + 1 < n ? "," : "");
        }
        w.put(" ]\n}\n");
        cases.push_back({"triangles", std::to_string(n) + " valid triangles", f});
    }
    {
        const fs::path f = dir / "arrays-top.json";
        Writer w(f);
        w.repeat("[", 100000);
        w.repeat("]", 100000);
        cases.push_back({"arrays-top", "100,000 nested arrays as the whole file", f});
    }
    {
        const fs::path f = dir / "arrays-in-spheres.json";
        Writer w(f);
        w.put("{\"spheres\": ");
        w.repeat("[", 100000);
        w.repeat("]", 100000);
        w.put("}\n");
        cases.push_back({"arrays-in-spheres", "100,000 nested arrays as spheres", f});
    }
    {
        const fs::path f = dir / "objects.json";
        Writer w(f);
        w.put("{\"camera\": ");
        w.repeat("{\"eye\": ", 10000);
        w.put("0");
        w.repeat("}", 10000);
        w.put("}\n");
        cases.push_back({"objects", "10,000 nested objects as the camera", f});
    }
    const long numbers = numbersMb * 1000000 / 10;  // "0.123456, " is 10 bytes
    auto numberList = [&](Writer& w) {
        Lcg rng;
        for (long i = 0; i < numbers; ++i) std::fprintf(w.file(), "%.6f%s", rng.next(), i + 1 < numbers ? ", " : "");
    };
    const std::string mb = std::to_string(numbersMb) + " MB";
    // The long list of numbers between `before` and `after`, as the file dir/<name>.json.
    auto numbersCase = [&](const std::string& name, const std::string& what, const std::string& before,
                           const std::string& after) {
        const fs::path f = dir / (name + ".json");
        Writer w(f);
        w.put(before);
        numberList(w);
        w.put(after);
        cases.push_back({name, mb + " array of numbers as " + what, f});
    };
    numbersCase("numbers-top", "the whole file", "[", "]\n");
    numbersCase("numbers-in-spheres", "spheres", std::string(kHeader) + ",\n \"spheres\": [", "]\n}\n");
    numbersCase("numbers-in-field", "light.position", "{\"light\": {\"position\": [", "]}}\n");
    return cases;
}

struct Result {
    double seconds = 0;
    double cpuSeconds = 0;  // user and system time of the whole child: the load's work, whatever the machine's load
    double peakMb = 0;
    std::string outcome;
};

// Loads in a child: its time comes back through a pipe, its peak memory through wait4.
Result loadInChild(const fs::path& file)
{
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
        ::close(fds[0]);
        const auto t0 = std::chrono::steady_clock::now();
        std::string outcome;
        try {
            const rt::Scene s = rt::loadScene(file.string());
            outcome = "loaded, " + std::to_string(s.spheres.size()) + " spheres, " + std::to_string(s.triangles.size()) +
                      " triangles";
        } catch (const rt::SceneError& e) {
            outcome = std::string("refused: ") + e.what();
        }
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const std::string line = std::to_string(seconds) + " " + outcome;
        if (::write(fds[1], line.data(), line.size()) < 0) ::_exit(2);
        ::_exit(0);
    }
    ::close(fds[1]);
    std::string line;
    char buf[4096];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) line.append(buf, std::size_t(n));
    ::close(fds[0]);
    int status = 0;
    rusage usage{};
    ::wait4(pid, &status, 0, &usage);
    Result r;
    r.peakMb = double(usage.ru_maxrss) / 1024.0;
    r.cpuSeconds = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) + 1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        r.outcome = "the load crashed (status " + std::to_string(status) + ")";
        return r;
    }
    const auto space = line.find(' ');
    r.seconds = std::stod(line.substr(0, space));
    r.outcome = line.substr(space + 1);
    return r;
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"Load times and peak memory of the scene loader on large and hostile files it writes itself"};
    long spheres = 1000000, numbersMb = 50;
    bool keep = false;
    app.add_option("--spheres", spheres, "spheres in the valid scene")->check(CLI::Range(1L, 100000000L));
    app.add_option("--numbers-mb", numbersMb, "size of the arrays of numbers, in MB")->check(CLI::Range(1L, 10000L));
    app.add_flag("--keep", keep, "keep the generated files (their folder is printed)");
    CLI11_PARSE(app, argc, argv);

    std::string pattern = (fs::temp_directory_path() / "rt-load-bench-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) {
        std::fprintf(stderr, "rt-load-bench: cannot make a folder in %s\n", fs::temp_directory_path().c_str());
        return 1;
    }
    const fs::path dir = pattern;
    int rc = 0;
    try {
        std::fprintf(stderr, "rt-load-bench: writing the files into %s\n", dir.c_str());
        const std::vector<Case> cases = writeCases(dir, spheres, numbersMb);
        double load[3] = {0, 0, 0};
        ::getloadavg(load, 3);
        std::printf("load average %.2f %.2f %.2f; %ld hardware threads\n", load[0], load[1], load[2],
                    long(::sysconf(_SC_NPROCESSORS_ONLN)));
        const Result idle = loadInChild("/nonexistent/rt-load-bench.json");
        std::printf("a child that loads nothing peaks at %.1f MB\n\n", idle.peakMb);
        std::printf("%-20s %-44s %7s %9s %9s %9s  %s\n", "case", "file", "MB", "seconds", "cpu s", "peak MB", "outcome");
        for (const Case& c : cases) {
            const Result r = loadInChild(c.file);
            std::string outcome = r.outcome;
            if (const auto at = outcome.find(c.file.string()); at != std::string::npos)
                outcome.replace(at, c.file.string().size(), c.file.filename().string());
            if (outcome.size() > 100) outcome = outcome.substr(0, 97) + "...";
            std::printf("%-20s %-44s %7.1f %9.3f %9.3f %9.1f  %s\n", c.name.c_str(), c.what.c_str(),
                        double(fs::file_size(c.file)) / 1e6, r.seconds, r.cpuSeconds, r.peakMb, outcome.c_str());
            std::fflush(stdout);
        }
        ::getloadavg(load, 3);
        std::printf("\nload average at the end %.2f %.2f %.2f\n", load[0], load[1], load[2]);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rt-load-bench: %s\n", e.what());
        rc = 1;
    }
    if (keep) std::fprintf(stderr, "rt-load-bench: the files are in %s\n", dir.c_str());
    else fs::remove_all(dir);
    return rc;
}
