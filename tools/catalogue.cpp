// rt-catalogue (./rt catalogue): measures what each catalogued mistake does to the public scenes,
// as the grader counts, and writes it where the kit keeps it.
//
//   rt-catalogue --root KIT --build BUILD [--check] [--jobs N]
//
// Every mistake of grader/mistakes/ is materialised (rt::grading::writeMistakeTree) and built
// against the kit's build (tools/catalogue/CMakeLists.txt, in BUILD/catalogue/build); every
// public scene of scenes/ is rendered with it, with the solution in float and, on the precision
// scenes, with the solution in double; and each image is scored as rt-grade scores a submission's
// (rt::grading: compareImages, objectFraction, the rubric's band, precisionScore). It writes
//   - each mistake's "scenes": the public scenes on which its image loses points, that is, whose
//     image score is below the scene's points by more than half a thousandth of a point (the
//     precision of results.json's scores): on an ordinary scene, a share of differing object
//     pixels above the rubric's comparison.full_marks_at_most; on a precision scene, a
//     precisionScore (with its bonus) below the scene's points;
//   - the instructor guide's table of which scenes each mistake changes, between the lines
//     kBeginMark and kEndMark (below) of docs/instructor-guide.md, nothing else of the file.
// A name of a hidden scene in a mistake's "scenes" is kept as it is: hidden scenes are not measured.
// --check writes none of the kit's files (it builds and renders into BUILD/catalogue/ alone) and
// exits 1 naming what is stale.
//
// Renders are cached by content in BUILD/catalogue/renders/: the key is a hash of the render
// program's bytes (the tree and the framework it was linked with), the scene file's and those of
// the files of the scene folder's meshes/. A second run renders only what changed; scores are
// cached beside (scores.json) by the images' keys, the rubric and rt-catalogue's own bytes.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "mistakes.hpp"
#include "rt/compare.hpp"
#include "rt/files.hpp"
#include "rt/image_io.hpp"
#include "rt/scene.hpp"
#include "rubric.hpp"
#include "scoring.hpp"

extern char** environ;

namespace fs = std::filesystem;
using namespace rt;
using namespace rt::grading;

namespace {

const char* const kBeginMark = "<!-- BEGIN ./rt catalogue: the table below is measured; edit the mistakes, not the table -->";
const char* const kEndMark = "<!-- END ./rt catalogue -->";
const char* const kGuide = "docs/instructor-guide.md";

// A points loss the grader's results show (they round scores to a thousandth).
const double kLostPoints = 0.0005;

struct Failure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// FNV-1a, 64 bits: a cache key, not a defence.
struct Hash {
    std::uint64_t h = 1469598103934665603ull;
    void add(const std::string& bytes)
    {
        for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
        h = (h ^ 0xff) * 1099511628211ull;  // a separator: ("ab", "c") is not ("a", "bc")
    }
    std::string hex() const { return format("%016llx", static_cast<unsigned long long>(h)); }
};

std::string hashFile(const fs::path& path)
{
    Hash h;
    h.add(readFile(path));
    return h.hex();
}

// Runs argv, its output into logPath; returns the exit status (128 + signal when it died of one).
struct Child {
    pid_t pid = -1;
};
Child start(const std::vector<std::string>& argv, const fs::path& logPath)
{
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    Child c;
    const int err = posix_spawnp(&c.pid, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (err != 0) throw Failure(argv[0] + ": cannot be run (" + std::strerror(err) + ")");
    return c;
}
int finish(Child c)
{
    int status = 0;
    while (::waitpid(c.pid, &status, 0) < 0)
        if (errno != EINTR) return 127;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}
int run(const std::vector<std::string>& argv, const fs::path& logPath) { return finish(start(argv, logPath)); }

std::string tail(const fs::path& log, std::size_t n = 3000)
{
    std::string text;
    try {
        text = readFile(log);
    } catch (const std::exception&) {
    }
    return text.size() > n ? "..." + text.substr(text.size() - n) : text;
}

// Writes a file only when its text changes, so that the trees' build stays up to date.
void writeIfChanged(const fs::path& path, const std::string& text)
{
    std::error_code ec;
    if (fs::exists(path, ec)) {
        try {
            if (readFile(path) == text) return;
        } catch (const std::exception&) {
        }
    }
    writeFile(path, text);
}

struct Options {
    fs::path root, build;
    bool check = false;
    int jobs = 2;
};

struct SceneFile {
    std::string name;  // the file's stem
    fs::path path;
    std::string key;   // its content (and its meshes')
    Color background;
    bool precision = false;
    double points = 0;
};

struct Scored {
    bool rendered = false;
    bool changes = false;   // some pixel differs from the float solution's (the 3x3 rule)
    double share = 0;       // the share of object pixels that differ from the truth, as the grader reports it
    double score = 0, points = 0;
    bool losesPoints() const { return score < points - kLostPoints; }
};

std::vector<SceneFile> publicScenes(const Options& o, const Rubric& rubric)
{
    const fs::path folder = o.root / "scenes";
    if (!fs::is_directory(folder)) throw Failure(folder.string() + ": expected the folder of the public scenes");
    // The meshes a scene may load: every file of scenes/meshes/ is part of each scene's key.
    Hash meshes;
    std::vector<fs::path> meshFiles;
    if (fs::is_directory(folder / "meshes"))
        for (const auto& e : fs::recursive_directory_iterator(folder / "meshes"))
            if (e.is_regular_file()) meshFiles.push_back(e.path());
    std::sort(meshFiles.begin(), meshFiles.end());
    for (const auto& f : meshFiles) {
        meshes.add(f.lexically_relative(folder).string());
        meshes.add(readFile(f));
    }
    std::vector<SceneFile> scenes;
    for (const auto& e : fs::directory_iterator(folder)) {
        if (!e.is_regular_file() || e.path().extension() != ".json") continue;
        SceneFile s;
        s.path = e.path();
        s.name = e.path().stem().string();
        Hash h;
        h.add(readFile(s.path));
        h.add(meshes.hex());
        s.key = h.hex();
        try {
            s.background = Color(loadScene(s.path.string()).background);
        } catch (const std::exception& ex) {
            throw Failure(std::string("a public scene cannot be loaded: ") + ex.what());
        }
        s.precision = rubric.isStabilityScene(s.name);
        s.points = rubric.publicScenePoints(s.name);
        scenes.push_back(s);
    }
    std::sort(scenes.begin(), scenes.end(), [](const SceneFile& a, const SceneFile& b) { return a.name < b.name; });
    if (scenes.empty()) throw Failure(folder.string() + ": expected public scenes (*.json)");
    for (const std::string& name : rubric.stabilityScenes)
        if (!std::any_of(scenes.begin(), scenes.end(), [&](const SceneFile& s) { return s.name == name; }))
            throw Failure(rubric.path + ": groups.stability.scenes names '" + name + "', which is not a scene of scenes/");
    return scenes;
}

// Materialises every mistake into BUILD/catalogue/trees/<id> and builds them all; returns the
// render program of each.
std::map<std::string, fs::path> buildTrees(const Options& o, const std::vector<Mistake>& mistakes)
{
    const fs::path base = o.build / "catalogue";
    const fs::path trees = base / "trees", build = base / "build", scratch = base / "scratch";
    fs::create_directories(trees);
    fs::create_directories(scratch);
    std::set<std::string> ids;
    for (const Mistake& m : mistakes) {
        ids.insert(m.id);
        // Written beside, then copied in only where it changed: an unchanged tree is not rebuilt.
        const fs::path fresh = scratch / m.id;
        writeMistakeTree(m, (o.root / "grader/mistakes").string(), (o.root / "solution").string(), fresh.string());
        fs::create_directories(trees / m.id);
        for (const char* f : {"intersect.cpp", "trace.cpp"}) writeIfChanged(trees / m.id / f, readFile(fresh / f));
    }
    for (const auto& e : fs::directory_iterator(trees))  // a mistake that left the catalogue
        if (!ids.count(e.path().filename().string())) fs::remove_all(e.path());

    const fs::path log = base / "build.log";
    if (!fs::exists(build / "build.ninja")) {
        const int rc = run({"cmake", "-S", (o.root / "tools/catalogue").string(), "-B", build.string(), "-G", "Ninja",
                            "-DRT_FRAMEWORK_BUILD=" + o.build.string(), "-DRT_CATALOGUE_TREES=" + trees.string()},
                           log);
        if (rc != 0) {
            fs::remove(build / "build.ninja");
            throw Failure("configuring the mistakes' trees failed (" + log.string() + "):\n" + tail(log));
        }
    }
    const int rc = run({"cmake", "--build", build.string(), "-j", std::to_string(o.jobs)}, log);
    if (rc != 0) throw Failure("building the mistakes' trees failed (" + log.string() + "):\n" + tail(log));
    std::map<std::string, fs::path> programs;
    for (const Mistake& m : mistakes) programs[m.id] = build / ("rt-render-" + m.id);
    return programs;
}

struct RenderJob {
    std::string who;  // "the solution", "mistake farther_root"
    fs::path program;
    const SceneFile* scene = nullptr;
    fs::path image;   // the cache file
};

// Renders what the cache lacks, o.jobs at a time; a render that fails leaves no image (scored as
// the grader scores a missing image: no points).
void renderAll(const Options& o, std::vector<RenderJob>& jobs, int& rendered)
{
    const fs::path logs = o.build / "catalogue/logs";
    fs::create_directories(logs);
    std::vector<RenderJob*> todo;
    for (RenderJob& j : jobs)
        if (!fs::exists(j.image)) todo.push_back(&j);
    rendered = int(todo.size());
    std::vector<std::pair<Child, RenderJob*>> running;
    std::size_t next = 0;
    auto reap = [&](std::pair<Child, RenderJob*> r) {
        RenderJob& j = *r.second;
        const fs::path temp = j.image.string() + ".part.exr", log = logs / (j.image.stem().string() + ".log");
        const int rc = finish(r.first);
        if (rc == 0 && fs::exists(temp)) {
            fs::rename(temp, j.image);
        } else {
            std::error_code ec;
            fs::remove(temp, ec);
            std::fprintf(stderr, "rt-catalogue: %s does not render %s (exit %d): %s\n", j.who.c_str(),
                         j.scene->name.c_str(), rc, tail(log, 400).c_str());
        }
    };
    while (next < todo.size() || !running.empty()) {
        while (next < todo.size() && int(running.size()) < o.jobs) {
            RenderJob& j = *todo[next++];
            const fs::path temp = j.image.string() + ".part.exr", log = logs / (j.image.stem().string() + ".log");
            running.push_back({start({j.program.string(), j.scene->path.string(), "-o", temp.string(), "-q",
                                      "--threads", "1", "--seconds", "120"},
                                     log),
                               &j});
        }
        reap(running.front());
        running.erase(running.begin());
    }
}

std::string percent(double share)
{
    const double p = 100 * share;
    if (p >= 99.95 && share < 1) return "99.9%";
    if (p >= 0.995 || p == 0) return format("%.1f%%", p);
    return format("%.2f%%", p);
}

std::string joinScenes(const std::vector<std::pair<std::string, const Scored*>>& entries)
{
    std::string out;
    for (const auto& [name, s] : entries) {
        if (!out.empty()) out += ", ";
        out += name + " " + (s->rendered ? percent(s->share) : std::string("no image"));
    }
    return out.empty() ? "none" : out;
}

std::string tableOf(const std::vector<Mistake>& mistakes, const std::vector<SceneFile>& scenes,
                    const std::map<std::string, std::map<std::string, Scored>>& scored, const Rubric& rubric)
{
    std::vector<const Mistake*> order;
    for (const Mistake& m : mistakes) order.push_back(&m);
    std::stable_sort(order.begin(), order.end(), [](const Mistake* a, const Mistake* b) { return a->groups < b->groups; });
    std::string precisionNames;
    for (const SceneFile& s : scenes)
        if (s.precision) precisionNames += (precisionNames.empty() ? "" : ", ") + s.name;
    std::string t;
    t += std::string(kBeginMark) + "\n\n";
    t += "| mistake | scenes where it loses points: the share of the object pixels that differ | scenes it changes within "
         "full marks (" + percent(rubric.image.fullAt) + " at most) |\n";
    t += "|---|---|---|\n";
    for (const Mistake* m : order) {
        std::vector<std::pair<std::string, const Scored*>> loses, within;
        for (const SceneFile& s : scenes) {
            const Scored& r = scored.at(m->id).at(s.name);
            if (r.losesPoints()) loses.push_back({s.name, &r});
            else if (r.changes) within.push_back({s.name, &r});
        }
        auto byShare = [](const auto& a, const auto& b) { return a.second->share > b.second->share; };
        std::stable_sort(loses.begin(), loses.end(), byShare);
        std::stable_sort(within.begin(), within.end(), byShare);
        t += "| " + m->id + " | " + joinScenes(loses) + " | " + joinScenes(within) + " |\n";
    }
    t += "\n";
    if (!precisionNames.empty())
        t += "On the precision scenes (" + precisionNames +
             ") the share is against the solution in double, and the points follow the outline and the shading beyond "
             "the float solution's own (docs/grading.md).\n\n";
    t += kEndMark;
    return t;
}

std::string scenesJson(const fs::path& file, const std::vector<std::string>& scenes)
{
    nlohmann::ordered_json j;
    try {
        j = nlohmann::ordered_json::parse(readFile(file));
    } catch (const nlohmann::json::parse_error& e) {
        throw Failure(file.string() + ": not valid JSON (" + e.what() + ")");
    }
    j["scenes"] = scenes;
    return j.dump(2) + "\n";
}

// The guide with its measured block replaced; throws naming the file when the markers are not
// there once each, in order.
std::string guideWith(const fs::path& file, const std::string& text, const std::string& block)
{
    const std::size_t b = text.find(kBeginMark), e = text.find(kEndMark);
    if (b == std::string::npos || e == std::string::npos || e < b || text.find(kBeginMark, b + 1) != std::string::npos ||
        text.find(kEndMark, e + 1) != std::string::npos)
        throw Failure(file.string() + ": expected the lines\n  " + kBeginMark + "\n  " + kEndMark +
                      "\nonce each, in that order, around the table of which scenes each mistake changes");
    return text.substr(0, b) + block + text.substr(e + std::strlen(kEndMark));
}

std::string joined(const std::vector<std::string>& v)
{
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
    return "[" + out + "]";
}

int usage(int rc)
{
    std::fprintf(rc == 0 ? stdout : stderr,
                 "usage: rt-catalogue --root KIT --build BUILD [--check] [--jobs N]\n"
                 "  measures each mistake of KIT/grader/mistakes on the public scenes as the grader scores them and\n"
                 "  writes its \"scenes\" and the table of %s; --check writes nothing and fails naming what is stale\n",
                 kGuide);
    return rc;
}

int catalogue(const Options& o)
{
    // One at a time per build (./rt catalogue beside the suite's check): they share the trees' build and the cache.
    fs::create_directories(o.build / "catalogue");
    const int lock = ::open((o.build / "catalogue/lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (lock < 0 || ::flock(lock, LOCK_EX) != 0)
        throw Failure((o.build / "catalogue/lock").string() + ": cannot be locked (" + std::strerror(errno) + ")");
    const Rubric rubric = loadRubric((o.root / "grader/rubric.json").string());
    const std::vector<Mistake> mistakes = loadMistakes((o.root / "grader/mistakes").string());
    const std::vector<SceneFile> scenes = publicScenes(o, rubric);
    const fs::path guideFile = o.root / kGuide;
    const std::string guide = readFile(guideFile);
    guideWith(guideFile, guide, "");  // the markers, before minutes of work

    const std::map<std::string, fs::path> programs = buildTrees(o, mistakes);
    const fs::path solution = o.build / "rt-render-solution", solutionDouble = o.build / "rt-render-solution_double";
    for (const fs::path& p : {solution, solutionDouble})
        if (!fs::exists(p)) throw Failure(p.string() + ": not built (expected the kit's build: ninja -C " + o.build.string() + ")");

    const fs::path cache = o.build / "catalogue/renders";
    fs::create_directories(cache);
    std::map<fs::path, std::string> programKeys;
    auto keyOf = [&](const fs::path& p) {
        auto it = programKeys.find(p);
        if (it == programKeys.end()) it = programKeys.emplace(p, hashFile(p)).first;
        return it->second;
    };
    std::vector<RenderJob> jobs;
    auto job = [&](const std::string& who, const fs::path& program, const SceneFile& s) {
        Hash h;
        h.add(keyOf(program));
        h.add(s.key);
        jobs.push_back({who, program, &s, cache / (s.name + "-" + h.hex() + ".exr")});
        return jobs.size() - 1;
    };
    // Indices into jobs: [scene] for the solution, [scene] double, [mistake][scene].
    std::map<std::string, std::size_t> solJob, dblJob;
    std::map<std::string, std::map<std::string, std::size_t>> mistakeJob;
    for (const SceneFile& s : scenes) {
        solJob[s.name] = job("the solution", solution, s);
        if (s.precision) dblJob[s.name] = job("the solution in double", solutionDouble, s);
        for (const Mistake& m : mistakes) mistakeJob[m.id][s.name] = job("mistake " + m.id, programs.at(m.id), s);
    }
    int rendered = 0;
    renderAll(o, jobs, rendered);
    // Renders no job asks for any more (an edited scene, a rebuilt tree) leave the cache.
    std::set<fs::path> wanted;
    for (const RenderJob& j : jobs) wanted.insert(j.image);
    for (const auto& e : fs::directory_iterator(cache))
        if (!wanted.count(e.path())) fs::remove(e.path());

    // Scores are cached too, by the images' keys, the rubric's bytes and this program's own (the
    // scoring it was linked with): a run where nothing changed reads no image.
    const fs::path scoreFile = o.build / "catalogue/scores.json";
    nlohmann::json oldScores = nlohmann::json::object(), newScores = nlohmann::json::object();
    try {
        if (fs::exists(scoreFile)) oldScores = nlohmann::json::parse(readFile(scoreFile));
    } catch (const std::exception&) {
        oldScores = nlohmann::json::object();  // a damaged cache is measured again
    }
    Hash scoring;
    scoring.add(hashFile("/proc/self/exe"));
    scoring.add(readFile(rubric.path));
    const std::string scoringKey = scoring.hex();

    const float threshold = rubric.pixelThreshold;
    std::map<std::string, std::map<std::string, Scored>> scored;
    for (const SceneFile& s : scenes) {
        const RenderJob& sj = jobs[solJob.at(s.name)];
        if (!fs::exists(sj.image)) throw Failure("the solution does not render " + s.path.string() + " (see above)");
        const RenderJob* dj = s.precision ? &jobs[dblJob.at(s.name)] : nullptr;
        if (dj && !fs::exists(dj->image))
            throw Failure("the solution in double does not render " + s.path.string() + " (see above)");
        std::map<std::string, std::string> keys;  // mistake -> its score's key
        std::vector<const Mistake*> toScore;
        for (const Mistake& m : mistakes) {
            const RenderJob& mj = jobs[mistakeJob.at(m.id).at(s.name)];
            Hash h;
            for (const std::string& part : {scoringKey, mj.image.filename().string(), sj.image.filename().string(),
                                            dj ? dj->image.filename().string() : std::string(),
                                            std::string(fs::exists(mj.image) ? "rendered" : "no image")})
                h.add(part);
            keys[m.id] = h.hex();
            Scored& r = scored[m.id][s.name];
            r.points = s.points;
            const auto it = oldScores.find(keys[m.id]);
            if (it != oldScores.end() && it->is_object()) {
                try {
                    r.rendered = it->at("rendered").get<bool>();
                    r.changes = it->at("changes").get<bool>();
                    r.share = it->at("share").get<double>();
                    r.score = it->at("score").get<double>();
                    continue;
                } catch (const std::exception&) {
                }
            }
            toScore.push_back(&m);
        }
        if (!toScore.empty()) {
            const Image sol = readImage(sj.image.string());
            const Image truth = dj ? readImage(dj->image.string()) : sol;
            const Comparison floatVsTruth = dj ? compareImages(sol, truth, threshold) : Comparison{};
            for (const Mistake* m : toScore) {
                Scored& r = scored[m->id][s.name];
                const RenderJob& mj = jobs[mistakeJob.at(m->id).at(s.name)];
                if (!fs::exists(mj.image)) {  // no image: no points, every pixel lost
                    r.rendered = false;
                    r.share = 1;
                    r.changes = true;
                    r.score = 0;
                    continue;
                }
                r.rendered = true;
                const Image image = readImage(mj.image.string());
                const Comparison c = compareImages(image, truth, threshold);
                r.changes = (dj ? compareImages(image, sol, threshold) : c).differing > 0;
                r.share = objectFraction(c, image, truth, s.background, threshold);
                if (dj) {
                    const PrecisionScore p = precisionScore(c, floatVsTruth, image, sol, truth, s.background, rubric, s.points);
                    r.score = p.score + p.bonus;
                } else {
                    r.score = rubric.imageScore(r.share, s.points);
                }
            }
        }
        for (const Mistake& m : mistakes) {
            const Scored& r = scored[m.id][s.name];
            newScores[keys[m.id]] = {{"rendered", r.rendered}, {"changes", r.changes}, {"share", r.share}, {"score", r.score}};
        }
    }
    writeFile(scoreFile, newScores.dump(1) + "\n");

    // What the files should say, against what they say.
    std::vector<std::string> stale, wrote;
    std::map<fs::path, std::string> writes;
    // A name of a hidden scene (grader/hidden/scenes/) stays as it is: the catalogue measures the
    // public scenes. The public ones keep their order; those it gains come after, in scene order.
    auto isPublic = [&](const std::string& name) {
        return std::any_of(scenes.begin(), scenes.end(), [&](const SceneFile& s) { return s.name == name; });
    };
    for (const Mistake& m : mistakes) {
        const fs::path file = o.root / "grader/mistakes" / (m.id + ".json");
        std::vector<std::string> want;
        for (const std::string& name : m.scenes) {
            if (isPublic(name)) {
                if (scored[m.id][name].losesPoints()) want.push_back(name);
            } else if (fs::exists(o.root / "grader/hidden/scenes" / (name + ".json"))) {
                want.push_back(name);
            } else {
                throw Failure(file.string() + ": \"scenes\" names '" + name +
                              "', expected the name of a scene of scenes/ or grader/hidden/scenes/");
            }
        }
        for (const SceneFile& s : scenes)
            if (scored[m.id][s.name].losesPoints() && std::find(want.begin(), want.end(), s.name) == want.end())
                want.push_back(s.name);
        if (want == m.scenes) continue;
        stale.push_back("grader/mistakes/" + m.id + ".json: \"scenes\" is " + joined(m.scenes) + ", measured " + joined(want));
        writes[file] = scenesJson(file, want);
    }
    const std::string newGuide = guideWith(guideFile, guide, tableOf(mistakes, scenes, scored, rubric));
    if (newGuide != guide) {
        stale.push_back(std::string(kGuide) + ": the table of which scenes each mistake changes differs from the measured one");
        writes[guideFile] = newGuide;
    }
    const std::string measured = format("%zu mistakes on %zu public scenes (%d renders of %zu made, the rest cached)",
                                        mistakes.size(), scenes.size(), rendered, jobs.size());
    if (o.check) {
        if (stale.empty()) {
            std::printf("rt-catalogue: the mistakes' scenes and the table of %s are up to date: %s\n", kGuide, measured.c_str());
            return 0;
        }
        std::fprintf(stderr, "rt-catalogue: stale (./rt catalogue rewrites them; measured %s):\n", measured.c_str());
        for (const auto& s : stale) std::fprintf(stderr, "  %s\n", s.c_str());
        return 1;
    }
    for (const auto& [file, text] : writes) {
        writeFile(file, text);
        wrote.push_back(file.lexically_relative(o.root).string());
    }
    std::printf("rt-catalogue: measured %s\n", measured.c_str());
    if (wrote.empty()) std::printf("rt-catalogue: wrote nothing: the mistakes' scenes and the table of %s were up to date\n", kGuide);
    for (const auto& s : stale) std::printf("rt-catalogue: wrote %s\n", s.c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "rt-catalogue: %s needs a value\n", a.c_str());
                std::exit(usage(2));
            }
            return argv[++i];
        };
        if (a == "--root") o.root = value();
        else if (a == "--build") o.build = value();
        else if (a == "--check") o.check = true;
        else if (a == "--jobs" || a == "-j") {
            const std::string v = value();
            char* end = nullptr;
            const long n = std::strtol(v.c_str(), &end, 10);
            if (end == v.c_str() || *end != '\0' || n < 1 || n > 64) {
                std::fprintf(stderr, "rt-catalogue: --jobs: expected a number from 1 to 64, not '%s'\n", v.c_str());
                return 2;
            }
            o.jobs = int(n);
        } else if (a == "-h" || a == "--help") return usage(0);
        else {
            std::fprintf(stderr, "rt-catalogue: unknown argument '%s'\n", a.c_str());
            return usage(2);
        }
    }
    if (o.root.empty() || o.build.empty()) return usage(2);
    try {
        o.root = fs::absolute(o.root).lexically_normal();
        o.build = fs::absolute(o.build).lexically_normal();
        return catalogue(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rt-catalogue: %s\n", e.what());
        return 1;
    }
}
