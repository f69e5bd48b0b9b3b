// rt-grade: grades a submission (a tree like starter/) against the solution; see docs/grading.md.
//
//   rt-grade grade [TREE] [options]     grade one tree (default starter/); "rt-grade TREE" is short for it
//   rt-grade batch FOLDER --out DIR     grade every sub-folder, in parallel, into DIR/grades.csv
//   rt-grade seeds TREE [--seeds N]     only what a run's seed changes (variations, differential
//       tests), for N seeds; prints the points per seed and their spread; exit status 3 when the
//       spread exceeds --max-spread. With --out, the first seed is graded in full into DIR
//   rt-grade prepare                    fill the cache with all that does not depend on a submission
//   rt-grade gradescope [--out FILE]    the Gradescope autograder zip (grader/package/)
//   rt-grade handout [--out FILE]       the students' handout zip
// `rt-grade SUBCOMMAND --help` lists each one's options. "--batch FOLDER" stands for "batch FOLDER".
//
// Exit status: 0 when grading completed, whatever the score; 1 on a bad command line; 2 when the
// grader could not grade (a fault of the grader or the kit, never the submission's: the reason on
// stderr, and, once the output folder is known, in summary.txt, results.json and report.html,
// which then hold no score). A batch exits 2 when any of its gradings did.
#include <CLI/CLI.hpp>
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

std::string selfPath()
{
    std::error_code ec;
    const auto p = fs::read_symlink("/proc/self/exe", ec);
    return ec ? "rt-grade" : p.string();
}

// The packaging scripts (grader/package/): rt-grade only hands over, naming its own build folder
// (where the handout's script finds rt-make-starter) unless RT_BUILD_DIR already names one.
int package(const std::string& what, const std::vector<std::string>& rest)
{
    const std::string dir = repoRoot() + "/grader/package/";
    ::setenv("RT_BUILD_DIR", fs::path(selfPath()).parent_path().c_str(), 0);
    for (const std::string& name : {what, what + ".sh", what + ".py"}) {
        const std::string path = dir + name;
        if (::access(path.c_str(), X_OK) != 0) continue;
        std::vector<char*> args;
        args.push_back(const_cast<char*>(path.c_str()));
        for (const std::string& a : rest) args.push_back(const_cast<char*>(a.c_str()));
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
        auto group = [&](Group g) {
            const std::string key = toText(g);
            return x["groups"].contains(key) ? x["groups"][key]["score"].dump() : std::string();
        };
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
        csv << csvField(name) << "," << j["score"].dump() << "," << x["max_score"].dump() << ","
            << group(Group::Sphere) << "," << group(Group::Triangle) << "," << group(Group::Scenes) << ","
            << group(Group::Stability) << ","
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

// The options a grading takes, for `grade`, `seeds` and `prepare`; `batch` passes the ones that
// concern its gradings on.
void addGradeOptions(CLI::App& cmd, Options& opts, bool batchOnly = false)
{
    cmd.add_option("-o,--out", opts.out, batchOnly ? "the folder of grades.csv and each submission's reports (required)"
                                                   : "the reports' folder (default: build/grades/TREE in the kit)");
    cmd.add_option("--seed", opts.seed, "the seed of the variations and random rays (default: drawn anew)")
        ->each([&opts](const std::string&) { opts.seedGiven = true; });
    cmd.add_option("-j,--jobs", opts.jobs, batchOnly ? "gradings at once (default: the cores)" : "render threads (default: the cores)")
        ->check(CLI::Range(1, 1024));
    cmd.add_option_function<std::string>(
           "--isolation", [&opts](const std::string& text) { opts.isolation = parseIsolation(text); },
           "auto (namespaces where they work, else the fallback), namespaces or fallback")
        ->check(CLI::IsMember({"auto", "namespaces", "fallback"}));
    cmd.add_option("--bwrap", opts.bwrap, "the bubblewrap to run (default: $RT_GRADE_BWRAP, else bwrap on PATH)");
    cmd.add_flag("--trusted-submissions", opts.trustedSubmissions,
                 "grade where nothing separates a submission from the grader's user (no namespaces, no uid of its own)");
    cmd.add_option("--memory", opts.memoryMiB, "MiB every child of the submission may hold, all its processes together")
        ->check(CLI::Range(std::size_t(64), std::size_t(1) << 30));
    if (batchOnly) return;
    cmd.add_option("--solution", opts.solution, "the solution to compare with (default: the kit's solution/)");
    cmd.add_option_function<std::string>(
           "--precision", [&opts](const std::string& text) { opts.precision = *precisionFromText(text); },
           "the submission's rt::real: float or double")
        ->check(CLI::IsMember({toText(Precision::Float), toText(Precision::Double)}));
    cmd.add_option("--uid", opts.uid, "run the submission as exactly this uid (root only; default: lease one)")
        ->check(CLI::Range(1, 1 << 30));
    cmd.add_flag("-q,--quiet", opts.quiet, "print no summary");
}

// `rt-grade TREE ...` is `rt-grade grade TREE ...`, and `--batch FOLDER` is `batch FOLDER`.
std::vector<std::string> withSubcommand(int argc, char** argv)
{
    std::vector<std::string> args(argv + 1, argv + argc);
    static const std::vector<std::string> names = {"grade", "batch", "seeds", "prepare", "gradescope", "handout"};
    const auto batchFlag = std::find(args.begin(), args.end(), "--batch");
    if (batchFlag != args.end() && (args.empty() || std::find(names.begin(), names.end(), args[0]) == names.end())) {
        args.erase(batchFlag);
        args.insert(args.begin(), "batch");
    } else if (args.empty() || (std::find(names.begin(), names.end(), args[0]) == names.end() && args[0] != "--help" &&
                                args[0] != "-h" && args[0] != "--help-all")) {
        args.insert(args.begin(), "grade");
    }
    return args;
}

int prepare(const Options& opts)
{
    const auto start = std::chrono::steady_clock::now();
    prepareCache(opts);
    std::cerr << "rt-grade: the cache holds the solution's builds and renders and the starter's outcomes ("
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s)\n";
    return 0;
}

int seeds(Options opts, double maxSpread)
{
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
        std::printf("seed %llu: %.2f of %.0f points\n", static_cast<unsigned long long>(seed), points, result.seededMaxScore);
        lo = std::min(lo, points);
        hi = std::max(hi, points);
    }
    std::printf("%s: spread %.2f points over %d seeds (%.2f to %.2f)\n", result.treeName.c_str(), hi - lo, opts.seeds, lo, hi);
    if (opts.fullFirstSeed)
        std::printf("seed %llu graded in full: %.1f/%.1f; report: %s/report.html\n", static_cast<unsigned long long>(opts.seed),
                    result.score, result.maxScore, result.outDir.c_str());
    return maxSpread >= 0 && hi - lo > maxSpread ? 3 : 0;
}

int gradeOne(const Options& opts)
{
    const GradeResult result = grade(opts);
    writeReports(result);
    if (!result.graderFault.empty()) {
        std::cerr << "rt-grade: " << graderFaultText(result.graderFault) << "\n"
                  << "rt-grade: no score was given (written to " << cleanLine(result.outDir) << "/summary.txt)\n";
        return 2;
    }
    if (!opts.quiet) std::cout << summaryText(result);
    return 0;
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

    Options opts;
    if (const char* env = std::getenv("RT_GRADE_ISOLATION"); env && *env) {
        try {
            opts.isolation = parseIsolation(env);
        } catch (const std::exception& e) {
            std::cerr << "rt-grade: RT_GRADE_ISOLATION" << e.what() << "\n";
            return 1;
        }
    }
    CLI::App app{"Grades a submission (a tree like starter/) against the solution: docs/grading.md", "rt-grade"};
    app.require_subcommand(1);
    std::string tree, folder;
    double maxSpread = -1;

    CLI::App* gradeCmd = app.add_subcommand("grade", "grade one tree (\"rt-grade TREE\" is short for \"rt-grade grade TREE\")");
    gradeCmd->add_option("TREE", tree, "the submission: a folder holding intersect.cpp and trace.cpp (default: starter/)");
    addGradeOptions(*gradeCmd, opts);

    CLI::App* batchCmd = app.add_subcommand("batch", "grade every sub-folder of FOLDER, in parallel, into DIR/grades.csv");
    batchCmd->add_option("FOLDER", folder, "a folder of submissions, one sub-folder each")->required();
    addGradeOptions(*batchCmd, opts, true);
    batchCmd->get_option("--out")->required();

    CLI::App* seedsCmd = app.add_subcommand("seeds", "grade what a run's seed changes, for several seeds, and print the spread");
    seedsCmd->add_option("TREE", tree, "the submission (default: starter/)");
    opts.seeds = 10;
    seedsCmd->add_option("--seeds", opts.seeds, "how many seeds, from --seed on (default 10)")->check(CLI::Range(1, 1000));
    seedsCmd->add_option("--max-spread", maxSpread, "exit 3 when the points spread by more than this");
    addGradeOptions(*seedsCmd, opts);

    CLI::App* prepareCmd = app.add_subcommand("prepare", "fill the cache with all that does not depend on a submission");
    addGradeOptions(*prepareCmd, opts);

    std::vector<std::string> packageArgs;
    for (const char* name : {"gradescope", "handout"}) {
        CLI::App* cmd = app.add_subcommand(name, std::string(name) == "gradescope" ? "write the Gradescope autograder zip "
                                                                                   "([--out FILE], grader/package/)"
                                                                                 : "write the students' handout zip ([--out FILE])");
        cmd->prefix_command();  // what follows is the packaging script's
    }

    std::vector<std::string> args = withSubcommand(argc, argv);
    try {
        std::vector<std::string> reversed(args.rbegin(), args.rend());
        app.parse(reversed);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "rt-grade: " << e.what() << "\nrun rt-grade --help, or rt-grade SUBCOMMAND --help\n";
        return 1;
    } catch (const std::exception& e) {  // an option's own check (parseIsolation) names what was expected
        std::cerr << "rt-grade: " << e.what() << "\nrun rt-grade --help, or rt-grade SUBCOMMAND --help\n";
        return 1;
    }
    for (const char* name : {"gradescope", "handout"})
        if (app.got_subcommand(name)) return package(name, app.get_subcommand(name)->remaining());
    if (tree.empty()) {
        std::error_code ec;  // a folder the user may not search holds no starter of theirs
        opts.tree = fs::exists("starter", ec) ? "starter" : repoRoot() + "/starter";
    } else {
        opts.tree = tree;
    }

    try {
        if (app.got_subcommand(prepareCmd)) return prepare(opts);
        if (app.got_subcommand(batchCmd)) return batch(folder, opts.out, opts);
        if (app.got_subcommand(seedsCmd)) return seeds(opts, maxSpread);
        opts.seeds = 0;
        return gradeOne(opts);
    } catch (const GraderFault& fault) {
        std::cerr << "rt-grade: " << graderFaultText(fault.what()) << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "rt-grade: " << graderFaultText(e.what()) << "\n";
        return 2;
    }
}
