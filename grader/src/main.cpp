// rt-grade: grades a submission (a tree like starter/) against the solution; see docs/grading.md.
//
//   rt-grade [TREE] [--out DIR] [--seed N] [--jobs N] [--solution DIR] [--precision float|double]
//            [--isolation auto|namespaces|fallback] [--uid N] [--bwrap PATH] [--trusted-submissions]
//            [--memory MIB]
//   rt-grade --batch FOLDER --out DIR [--seed N] [--jobs N]
//   rt-grade prepare                     fill the cache with all that does not depend on a submission
//   rt-grade gradescope [--out FILE]     rt-grade handout [--out FILE]
//   rt-grade seeds TREE [--seeds N] [--seed FIRST] [--max-spread P] [--out DIR]
//       only what a run's seed changes (variations, differential tests), for N seeds; prints the
//       points per seed and their spread; exit status 3 when the spread exceeds P. With --out, the
//       first seed is graded in full and its reports written to DIR
//
// Exit status: 0 when grading completed, whatever the score; 1 on a bad command line; 2 when the
// grader could not grade (a fault of the grader or the kit, never the submission's: the reason on
// stderr, and, once the output folder is known, in summary.txt, results.json and report.html,
// which then hold no score). A batch exits 2 when any of its gradings did.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <malloc.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "build.hpp"
#include "grade.hpp"
#include "report.hpp"
#include "text.hpp"
#include "rt/progress.hpp"
#include "rt/schedule.hpp"

namespace fs = std::filesystem;
using namespace rt::grading;

namespace {

int usage(const std::string& problem)
{
    if (!problem.empty()) std::cerr << "rt-grade: " << problem << "\n";
    std::cerr << "usage: rt-grade [TREE] [--out DIR] [--seed N] [--jobs N] [--solution DIR] [--precision float|double]\n"
                 "                [--isolation auto|namespaces|fallback] [--uid N] [--bwrap PATH] [--trusted-submissions]\n"
                 "                [--memory MIB]\n"
                 "       rt-grade --batch FOLDER --out DIR [--seed N] [--jobs N]\n"
                 "       rt-grade prepare\n"
                 "       rt-grade gradescope [--out FILE] | rt-grade handout [--out FILE]\n"
                 "       rt-grade seeds TREE [--seeds N] [--seed FIRST] [--max-spread P] [--out DIR]\n";
    return 1;
}

std::string selfPath()
{
    std::error_code ec;
    const auto p = fs::read_symlink("/proc/self/exe", ec);
    return ec ? "rt-grade" : p.string();
}

// The packaging scripts (grader/package/): rt-grade only hands over, naming its own build folder
// (where the handout's script finds rt-make-starter) unless RT_BUILD_DIR already names one.
int package(const std::string& what, int argc, char** argv)
{
    const std::string dir = repoRoot() + "/grader/package/";
    ::setenv("RT_BUILD_DIR", fs::path(selfPath()).parent_path().c_str(), 0);
    for (const std::string& name : {what, what + ".sh", what + ".py"}) {
        const std::string path = dir + name;
        if (::access(path.c_str(), X_OK) != 0) continue;
        std::vector<char*> args;
        args.push_back(const_cast<char*>(path.c_str()));
        for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
        args.push_back(nullptr);
        ::execv(path.c_str(), args.data());
        std::cerr << "rt-grade: cannot run " << path << ": " << std::strerror(errno) << "\n";
        return 2;
    }
    std::cerr << "rt-grade: no " << what << " script in " << dir << " (is grader/package/ part of this checkout?)\n";
    return 2;
}

// A cell of grades.csv: cleaned (a folder's name is the upload's), quoted where it must be, and a
// cell a spreadsheet would take for a formula (=, +, -, @ first) kept as text behind a quote mark.
std::string csvField(const std::string& text)
{
    std::string s = cleanLine(text, 4000);
    if (!s.empty() && (s[0] == '=' || s[0] == '+' || s[0] == '-' || s[0] == '@')) s = "'" + s;
    if (s.find_first_of(",\"'") == std::string::npos) return s;
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

std::string isolationName(const Options& o)
{
    return o.isolation == IsolationRequest::Namespaces ? "namespaces" : o.isolation == IsolationRequest::Fallback ? "fallback" : "auto";
}

int batch(const std::string& folder, const std::string& out, const Options& base)
{
    if (!fs::is_directory(folder)) {
        std::cerr << "rt-grade: --batch " << folder << ": not a folder\n";
        return 2;
    }
    // Each sub-folder is a submission. A link is never followed: it could name a neighbour's
    // folder or the kit's solution/, and be graded as theirs. It is listed as refused.
    std::vector<fs::path> subs, links;
    for (const auto& entry : fs::directory_iterator(folder)) {
        if (entry.is_symlink()) links.push_back(entry.path());
        else if (entry.is_directory()) subs.push_back(entry.path());
    }
    // A sub-folder named like the batch's own files (grades.csv, logs/) would take their place.
    std::vector<fs::path> clashes;
    for (auto it = subs.begin(); it != subs.end();) {
        const std::string name = it->filename().string();
        if (name == "grades.csv" || name == "logs") {
            clashes.push_back(*it);
            it = subs.erase(it);
        } else {
            ++it;
        }
    }
    std::sort(subs.begin(), subs.end());
    std::sort(links.begin(), links.end());
    for (const fs::path& link : links)
        std::cerr << "rt-grade: " << cleanLine(link.string())
                  << ": a link, not graded (a submission is a folder of its own; copy it in)\n";
    fs::create_directories(out + "/logs");
    const int parallel = std::max(1, base.jobs > 0 ? base.jobs : rt::hardwareThreads());
    const std::uint64_t seed = base.seedGiven ? base.seed : (std::uint64_t(::getpid()) << 20) ^ std::uint64_t(::time(nullptr));
    std::cerr << "rt-grade: grading " << subs.size() << " submissions, " << parallel << " at a time, seed " << seed << "\n";
    rt::Progress progress("grading", long(subs.size()), true);
    std::vector<int> status(subs.size(), -1);
    std::map<pid_t, std::size_t> which;
    std::size_t next = 0, done = 0;
    const std::string self = selfPath();
    while (done < subs.size()) {
        while (next < subs.size() && int(which.size()) < parallel) {
            // Each grading leases a uid of its own: no two share one, in this batch or another.
            const std::string name = subs[next].filename().string();
            std::vector<std::string> args = {self, subs[next].string(), "--out", out + "/" + name, "--seed",
                                             std::to_string(seed), "--jobs", "1", "--isolation", isolationName(base),
                                             "--quiet"};
            if (!base.bwrap.empty()) args.insert(args.end(), {"--bwrap", base.bwrap});
            if (base.trustedSubmissions) args.push_back("--trusted-submissions");
            if (base.memoryMiB > 0) args.insert(args.end(), {"--memory", std::to_string(base.memoryMiB)});
            const std::string log = out + "/logs/" + name + ".log";  // never beside a folder named NAME.log
            const pid_t pid = ::fork();
            if (pid == 0) {
                std::FILE* f = std::freopen(log.c_str(), "w", stderr);
                (void)f;
                std::vector<char*> argv;
                for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
                argv.push_back(nullptr);
                ::execv(self.c_str(), argv.data());
                ::_exit(127);
            }
            which[pid] = next;
            ++next;
        }
        int st = 0;
        const pid_t pid = ::wait(&st);
        if (pid < 0) break;
        if (!which.count(pid)) continue;
        status[which[pid]] = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        which.erase(pid);
        ++done;
        progress.advance();
    }
    progress.finish();

    std::ofstream csv(out + "/grades.csv");
    csv << "submission,score,max_score,sphere,triangle,scenes,stability,build_ok,speed_ratio,diagnosis,error\n";
    int failed = 0;
    for (std::size_t i = 0; i < subs.size(); ++i) {
        const std::string name = subs[i].filename().string();
        std::ifstream in(out + "/" + name + "/results.json");
        nlohmann::json j;
        const bool read = in && (in >> j);
        if (status[i] != 0 || !read || !j.contains("score")) {
            ++failed;
            std::string why = read && j.contains("extra_data") && j["extra_data"].contains("grader_error")
                                  ? j["extra_data"]["grader_error"].get<std::string>()
                                  : "the grader failed: " + readTail(out + "/logs/" + name + ".log", 300);
            csv << csvField(name) << ",,,,,,,,,," << csvField(why) << "\n";
            continue;
        }
        const auto& x = j["extra_data"];
        auto group = [&](const char* g) { return x["groups"].contains(g) ? x["groups"][g]["score"].dump() : std::string(); };
        std::string diag;
        // A catalogued mistake by its id; an account by its routine and the kinds of rays it gets
        // wrong: "intersectSphere:from-inside,far".
        for (const auto& d : x["diagnosis"]) {
            std::string item = d["mistake"].get<std::string>();
            if (item.empty() && d.contains("routine")) {
                item = d["routine"].get<std::string>();
                std::string kinds;
                for (const auto& k : d["ray_kinds"]) kinds += (kinds.empty() ? "" : ",") + k.get<std::string>();
                if (!kinds.empty()) item += ":" + kinds;
            }
            if (!item.empty()) diag += (diag.empty() ? "" : " ") + item;
        }
        csv << csvField(name) << "," << j["score"].dump() << "," << x["max_score"].dump() << "," << group("sphere") << ","
            << group("triangle") << "," << group("scenes") << "," << group("stability") << ","
            << (x["build"]["ok"].get<bool>() ? "yes" : "no") << "," << x["speed_ratio"].dump() << "," << csvField(diag) << ",\n";
    }
    for (const fs::path& link : links)
        csv << csvField(link.filename().string()) << ",,,,,,,,,,"
            << csvField("not graded: a link, not a folder (a submission is a folder of its own)") << "\n";
    for (const fs::path& clash : clashes)
        csv << csvField(clash.filename().string()) << ",,,,,,,,,,"
            << csvField("not graded: its name is one of the batch's own files (grades.csv, logs): rename the folder") << "\n";
    std::cerr << "rt-grade: wrote " << out << "/grades.csv (" << subs.size() - std::size_t(failed) << " graded"
              << (failed ? ", " + std::to_string(failed) + " could not be graded: the grader's fault, see logs/NAME.log" : std::string())
              << ")\n";
    return failed ? 2 : 0;
}

}  // namespace

int main(int argc, char** argv)
{
    std::signal(SIGPIPE, SIG_IGN);
    // A grading makes and drops hundreds of images of a few MiB. Above glibc's threshold each came
    // from mmap and went back to the kernel when freed, to be faulted in page by page the next
    // time: a sixth of rt-grade's own CPU. Kept in the heap instead, they are reused.
    ::mallopt(M_MMAP_THRESHOLD, 64 << 20);
    ::mallopt(M_TRIM_THRESHOLD, 512 << 20);
    if (argc >= 2 && (std::strcmp(argv[1], "gradescope") == 0 || std::strcmp(argv[1], "handout") == 0))
        return package(argv[1], argc, argv);
    const bool warm = argc >= 2 && std::strcmp(argv[1], "prepare") == 0;

    Options opts;
    std::string batchFolder;
    bool treeGiven = false;
    const bool seedsMode = argc >= 2 && std::strcmp(argv[1], "seeds") == 0;
    double maxSpread = -1;
    if (seedsMode) opts.seeds = 10;
    if (const char* env = std::getenv("RT_GRADE_ISOLATION"); env && *env) {
        try {
            opts.isolation = parseIsolation(env);
        } catch (const std::exception& e) {
            return usage(std::string("RT_GRADE_ISOLATION") + e.what());
        }
    }
    try {
        for (int i = warm || seedsMode ? 2 : 1; i < argc; ++i) {
            const std::string a = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
                return argv[++i];
            };
            if (a == "--out" || a == "-o") opts.out = value();
            else if (a == "--seed") {
                opts.seed = std::stoull(value());
                opts.seedGiven = true;
            } else if (a == "--jobs" || a == "-j") opts.jobs = std::stoi(value());
            else if (a == "--solution") opts.solution = value();
            else if (a == "--precision") {
                opts.precision = value();
                if (opts.precision != "float" && opts.precision != "double")
                    throw std::invalid_argument("--precision: expected float or double, got " + opts.precision);
            } else if (a == "--uid") {
                opts.uid = std::stoi(value());
                if (opts.uid <= 0) throw std::invalid_argument("--uid: expected a uid above 0 (not root's)");
            }
            else if (a == "--isolation") opts.isolation = parseIsolation(value());
            else if (a == "--bwrap") opts.bwrap = value();
            else if (a == "--trusted-submissions") opts.trustedSubmissions = true;
            else if (a == "--memory") {
                const long mib = std::stol(value());
                if (mib < 64) throw std::invalid_argument("--memory: expected MiB, at least 64");
                opts.memoryMiB = std::size_t(mib);
            }
            else if (a == "--batch") batchFolder = value();
            else if (seedsMode && a == "--seeds") opts.seeds = std::max(1, std::stoi(value()));
            else if (seedsMode && a == "--max-spread") maxSpread = std::stod(value());
            else if (a == "--quiet" || a == "-q") opts.quiet = true;
            else if (a == "--help" || a == "-h") return usage(""), 0;
            else if (!a.empty() && a[0] == '-') throw std::invalid_argument("unknown option " + a);
            else if (treeGiven) throw std::invalid_argument("more than one tree given (" + opts.tree + ", " + a + ")");
            else {
                opts.tree = a;
                treeGiven = true;
            }
        }
    } catch (const std::exception& e) {
        return usage(e.what());
    }
    if (!treeGiven && batchFolder.empty()) {
        std::error_code ec;  // a folder the user may not search holds no starter of theirs
        opts.tree = fs::exists("starter", ec) ? "starter" : repoRoot() + "/starter";
    }
    if (opts.jobs < 0) return usage("--jobs must be at least 1");

    try {
        if (warm) {
            const auto start = std::chrono::steady_clock::now();
            prepareCache(opts);
            std::cerr << "rt-grade: the cache holds the solution's builds and renders and the starter's outcomes ("
                      << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s)\n";
            return 0;
        }
        if (!batchFolder.empty()) {
            if (opts.out.empty()) return usage("--batch needs --out DIR");
            return batch(batchFolder, opts.out, opts);
        }
        if (seedsMode) {
            if (!opts.seedGiven) {
                opts.seed = 1;
                opts.seedGiven = true;
            }
            opts.quiet = true;
            opts.fullFirstSeed = !opts.out.empty();
            const GradeResult result = grade(opts);
            if (opts.fullFirstSeed) writeReports(result);
            if (!result.graderFault.empty()) {
                std::cerr << "rt-grade: " << graderFaultText(result.graderFault) << "\n";
                return 2;
            }
            double lo = 1e300, hi = -1e300;
            for (const auto& [seed, points] : result.seedScores) {
                std::printf("seed %llu: %.2f of %.0f points\n", static_cast<unsigned long long>(seed), points,
                            result.seededMaxScore);
                lo = std::min(lo, points);
                hi = std::max(hi, points);
            }
            std::printf("%s: spread %.2f points over %d seeds (%.2f to %.2f)\n", result.treeName.c_str(), hi - lo,
                        opts.seeds, lo, hi);
            if (opts.fullFirstSeed)
                std::printf("seed %llu graded in full: %.1f/%.1f; report: %s/report.html\n",
                            static_cast<unsigned long long>(opts.seed), result.score, result.maxScore, result.outDir.c_str());
            return maxSpread >= 0 && hi - lo > maxSpread ? 3 : 0;
        }
        const GradeResult result = grade(opts);
        writeReports(result);
        if (!result.graderFault.empty()) {
            std::cerr << "rt-grade: " << graderFaultText(result.graderFault) << "\n"
                      << "rt-grade: no score was given (written to " << cleanLine(result.outDir) << "/summary.txt)\n";
            return 2;
        }
        if (!opts.quiet) std::cout << summaryText(result);
        return 0;
    } catch (const GraderFault& fault) {
        std::cerr << "rt-grade: " << graderFaultText(fault.what()) << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "rt-grade: " << graderFaultText(e.what()) << "\n";
        return 2;
    }
}
