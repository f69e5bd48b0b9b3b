#include "diagnosis.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <unistd.h>

#include "build.hpp"
#include "compare.hpp"
#include "worker_protocol.hpp"
#ifdef RT_GRADE_HAVE_MISTAKES
#include "mistakes.hpp"
#endif

namespace rt::grading {

namespace fs = std::filesystem;

namespace {

// A mistake's render of a fixed scene (and what each pixel shows), rendered once per worker and
// scene, then kept: the path of the kept image, "" when the mistake renders none (it may crash or
// hang on a scene: no t >= 0 check...).
std::string mistakeRender(const TrustedRun& in, const std::string& worker, const std::string& key, const SceneJob& job)
{
    const std::string cached = in.cacheDir + "/mistake-renders/" + key + "_" + job.contentHash + ".raw";
    if (!fs::exists(cached)) {
        fs::create_directories(in.cacheDir + "/mistake-renders");
        const std::string workDir = in.trustedDir + "/mistake-run";
        fs::remove_all(workDir);
        fs::create_directories(workDir);
        ChildSpec spec;
        spec.argv = {worker, "render", job.path, "image.raw", "--threads", std::to_string(in.threads)};
        spec.workDir = workDir;
        spec.logPath = in.logsDir + "/mistake-run.log";
        spec.limits.wallSeconds = 120;
        spec.limits.cpuSeconds = 120.0 * in.threads;
        spec.limits.addressSpace = in.memoryBytes;
        const ChildResult r = runChild(spec);
        if (!r.ok() || !fs::exists(workDir + "/image.raw")) return {};
        // Gradings that run at once share the cache: each copies to a name of its own and renames,
        // the ids before the image, so that a reader that sees the image sees its ids whole.
        const std::string temp = ".tmp" + std::to_string(::getpid());
        if (fs::exists(workDir + "/image.raw.ids")) {
            fs::copy_file(workDir + "/image.raw.ids", cached + ".ids" + temp, fs::copy_options::overwrite_existing);
            fs::rename(cached + ".ids" + temp, cached + ".ids");
        }
        fs::copy_file(workDir + "/image.raw", cached + temp, fs::copy_options::overwrite_existing);
        fs::rename(cached + temp, cached);
    }
    return cached;
}

bool shows(std::uint8_t kind, Routine routine)
{
    if (routine == Routine::Sphere) return kind == protocol::kSphereKind;
    return kind == protocol::kTriangleKind || kind == protocol::kMeshKind;
}

}  // namespace

ObjectKinds readObjectKinds(const std::string& path, int width, int height)
{
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    if (ec || fs::is_symlink(path, ec) || size != std::uintmax_t(width) * std::uintmax_t(height)) return {};
    std::ifstream in(path, std::ios::binary);
    ObjectKinds kinds(static_cast<std::size_t>(size));
    if (!in.read(reinterpret_cast<char*>(kinds.data()), std::streamsize(size))) return {};
    return kinds;
}

std::map<std::string, bool> cachedTestOutcomes(const TrustedRun& in, const std::vector<TestCaseResult>& cases,
                                               const std::string& worker, const std::string& id)
{
    const std::string key = hashText(readFile(worker));
    std::map<std::string, bool> passed;
    std::string names;
    for (const TestCaseResult& t : cases) names += t.name + "\n";
    const std::string cached = in.cacheDir + "/mistake-tests/" + key + "_" + hashText(names) + ".txt";
    if (fs::exists(cached)) {
        std::ifstream file(cached);
        std::string line;
        while (std::getline(file, line))
            if (line.size() > 2) passed[line.substr(2)] = line[0] == '1';
        if (!passed.empty()) return passed;  // an empty one (kept by an older grader) is run again
    }
    ChildSpec spec;
    const std::string workDir = in.trustedDir + "/mistake-server-" + id;
    fs::create_directories(workDir);
    spec.argv = {worker, "serve"};
    spec.workDir = workDir;
    spec.logPath = in.logsDir + "/mistake-server.log";
    spec.limits.wallSeconds = 1e9;
    spec.limits.cpuSeconds = 60;
    spec.limits.addressSpace = in.memoryBytes;
    RemoteTree tree("the tree '" + id + "'", spec, in.querySeconds);
    std::ostringstream out;
    const std::vector<TestCaseResult> ran = runUnitTests(tree);
    for (const TestCaseResult& t : ran) {
        passed[t.name] = t.passed;
        out << (t.passed ? '1' : '0') << ' ' << t.name << '\n';
    }
    // Kept only when every test case ran: a run that failed (no cases, or fewer than the
    // submission's) would be reused by every later grading as the tree's outcomes.
    if (ran.empty() || ran.size() < cases.size()) return passed;
    fs::create_directories(in.cacheDir + "/mistake-tests");
    writeFile(cached + ".new", out.str());
    fs::rename(cached + ".new", cached);
    return passed;
}

#ifndef RT_GRADE_HAVE_MISTAKES
std::vector<DiagnosisEntry> diagnose(const DiagnosisInput&) { return {}; }
#else
namespace {

// A submission's render of a fixed scene beside the solution's, once per diagnosis.
struct SubmissionScene {
    const Image* sub = nullptr;
    const Image* sol = nullptr;
    const ObjectKinds* subKinds = nullptr;
    const ObjectKinds* solKinds = nullptr;
    std::string solRender;               // the solution's render in the cache ("": not kept)
    std::vector<std::uint32_t> differs;  // ascending: where compareImages(sub, sol) says 2
    std::vector<bool> same;              // per pixel: the two renders hold the same bits

    // The submission is the solution on the 3x3 neighbourhood of pixel i, which is all that
    // pixelVerdict reads: there it judges the submission against a mistake as the solution.
    bool solutionAround(std::uint32_t i) const
    {
        const int w = sol->width(), h = sol->height(), x = int(i % std::uint32_t(w)), y = int(i / std::uint32_t(w));
        for (int ny = std::max(0, y - 1); ny <= std::min(h - 1, y + 1); ++ny)
            for (int nx = std::max(0, x - 1); nx <= std::min(w - 1, x + 1); ++nx)
                if (!same[std::size_t(ny) * std::size_t(w) + std::size_t(nx)]) return false;
        return true;
    }
};

// The pixels where a mistake's render is not the solution's (compareImages's verdict 1 or 2),
// ascending, with their verdicts.
struct Verdicts {
    std::vector<std::uint32_t> pixels;
    std::vector<PixelVerdict> verdicts;

    PixelVerdict at(std::uint32_t i) const
    {
        const auto it = std::lower_bound(pixels.begin(), pixels.end(), i);
        return it != pixels.end() && *it == i ? verdicts[std::size_t(it - pixels.begin())] : PixelVerdict::Same;
    }
};

constexpr std::uint32_t kVerdictsMagic = 0x44565452;  // "RTVD"

// A mistake's verdicts against the solution do not depend on the submission: kept beside the
// mistake's render, for that render of the solution and that threshold.
std::string verdictsFile(const TrustedRun& in, const std::string& render, const SubmissionScene& scene)
{
    if (scene.solRender.empty()) return {};
    return render + ".vs-" + hashText(fs::path(scene.solRender).filename().string() + format("/%.9g", in.threshold));
}

bool readVerdicts(const std::string& file, std::size_t pixelCount, Verdicts& out)
{
    std::ifstream f(file, std::ios::binary);
    std::uint32_t header[2] = {0, 0};
    if (!f.read(reinterpret_cast<char*>(header), sizeof header) || header[0] != kVerdictsMagic || header[1] > pixelCount)
        return false;
    out.pixels.resize(header[1]);
    out.verdicts.resize(header[1]);
    if (!f.read(reinterpret_cast<char*>(out.pixels.data()), std::streamsize(header[1] * sizeof(std::uint32_t))) ||
        !f.read(reinterpret_cast<char*>(out.verdicts.data()), std::streamsize(header[1])))
        return false;
    for (std::size_t k = 0; k < out.pixels.size(); ++k)
        if (out.pixels[k] >= pixelCount || (k > 0 && out.pixels[k] <= out.pixels[k - 1])) return false;
    return true;
}

void keepVerdicts(const std::string& file, const Verdicts& v)
{
    const std::uint32_t header[2] = {kVerdictsMagic, std::uint32_t(v.pixels.size())};
    std::string bytes(reinterpret_cast<const char*>(header), sizeof header);
    bytes.append(reinterpret_cast<const char*>(v.pixels.data()), v.pixels.size() * sizeof(std::uint32_t));
    bytes.append(reinterpret_cast<const char*>(v.verdicts.data()), v.verdicts.size());
    // Gradings that run at once share the cache: written under a name of its own, then renamed.
    const std::string temp = file + ".tmp" + std::to_string(::getpid());
    std::error_code ec;
    writeFile(temp, bytes);
    fs::rename(temp, file, ec);
    if (ec) fs::remove(temp, ec);
}

// One fixed scene's evidence for one candidate mistake.
struct SceneEvidence {
    std::vector<std::uint32_t> pixels;    // of the candidate's kind, where the submission or the mistake differs from the solution
    std::vector<std::uint8_t> flags;      // per pixel: kMistakeDiffers, kAgrees
    std::vector<std::uint32_t> explains;  // ascending, any kind: the mistake differs from the solution, the submission agrees with it
};
constexpr std::uint8_t kMistakeDiffers = 1, kAgrees = 2;

// The evidence of `render` (a mistake's image of `job`): of the pixels the group's routine answers
// for (one of the images shows its kind of object there), where the submission or the mistake
// differs from the solution, and whether the two agree there. False when the mistake's image
// cannot be read. It is read only where the submission is not the solution.
bool sceneEvidence(const TrustedRun& in, const SubmissionScene& scene, const std::string& render, const SceneJob& job,
                   Routine routine, SceneEvidence& ev)
{
    const std::size_t count = std::size_t(job.width) * std::size_t(job.height);
    std::optional<Image> mistake;
    bool unreadable = false;
    const auto image = [&]() -> const Image* {
        if (!mistake && !unreadable) {
            try {
                mistake = readWorkerImage(render, job.width, job.height);
            } catch (const std::exception&) {
                unreadable = true;
            }
        }
        return mistake ? &*mistake : nullptr;
    };
    Verdicts misSol;
    const std::string kept = verdictsFile(in, render, scene);
    if (kept.empty() || !readVerdicts(kept, count, misSol)) {
        const Image* m = image();
        if (!m) return false;
        misSol = {};
        const Comparison c = compareImages(*m, *scene.sol, in.threshold);
        for (std::size_t i = 0; i < c.mask.size(); ++i)
            if (c.mask[i] != PixelVerdict::Same) {
                misSol.pixels.push_back(std::uint32_t(i));
                misSol.verdicts.push_back(c.mask[i]);
            }
        if (!kept.empty()) keepVerdicts(kept, misSol);
    }
    std::vector<std::uint32_t> misDiffers;
    for (std::size_t k = 0; k < misSol.pixels.size(); ++k)
        if (misSol.verdicts[k] == PixelVerdict::Differs) misDiffers.push_back(misSol.pixels[k]);
    std::vector<std::uint32_t> relevant;
    std::set_union(scene.differs.begin(), scene.differs.end(), misDiffers.begin(), misDiffers.end(), std::back_inserter(relevant));

    ObjectKinds misKinds;
    bool kindsRead = false;
    for (const std::uint32_t i : relevant) {
        const bool differs = misSol.at(i) == PixelVerdict::Differs;
        PixelVerdict subMis = PixelVerdict::Same;
        if (scene.solutionAround(i)) {
            subMis = misSol.at(i);  // pixelVerdict is the same either way round
        } else {
            const Image* m = image();
            if (!m) return false;
            subMis = pixelVerdict(*scene.sub, *m, int(i % std::uint32_t(job.width)), int(i / std::uint32_t(job.width)), in.threshold);
        }
        const bool agrees = subMis != PixelVerdict::Differs;
        if (differs && agrees) ev.explains.push_back(i);
        // Left out when some image says what the pixel shows and none shows the group's kind.
        bool known = false, mine = false;
        for (const ObjectKinds* k : {scene.solKinds, scene.subKinds})
            if (k && k->size() == count) {
                known = true;
                mine = mine || shows((*k)[i], routine);
            }
        if (!mine) {
            if (!kindsRead) misKinds = readObjectKinds(render + ".ids", job.width, job.height);
            kindsRead = true;
            if (misKinds.size() == count) {
                known = true;
                mine = shows(misKinds[i], routine);
            }
        }
        if (known && !mine) continue;
        ev.pixels.push_back(i);
        ev.flags.push_back(std::uint8_t((differs ? kMistakeDiffers : 0) | (agrees ? kAgrees : 0)));
    }
    return true;
}

// One candidate mistake and its evidence, per fixed scene (a scene where neither the submission
// nor the mistake differs from the solution has none).
struct Candidate {
    const Mistake* mistake = nullptr;
    Routine routine = Routine::Sphere;
    std::map<std::string, SceneEvidence> scenes;
    int testsRelevant = 0, testsAgreeing = 0;
};

// Of the pixels the group's routine answers for where the submission or the mistake differs from
// the solution, how many there are and how many of them the two agree on. A pixel that `other`
// (the other routine's best mistake) explains, and this mistake does not touch, is the other
// routine's evidence and is left out.
void imageEvidence(const Candidate& c, const Candidate* other, long& relevant, long& agreeing)
{
    relevant = agreeing = 0;
    for (const auto& [tag, ev] : c.scenes) {
        const std::vector<std::uint32_t>* explained = nullptr;
        if (other)
            if (const auto it = other->scenes.find(tag); it != other->scenes.end()) explained = &it->second.explains;
        for (std::size_t k = 0; k < ev.pixels.size(); ++k) {
            if (explained && !(ev.flags[k] & kMistakeDiffers) &&
                std::binary_search(explained->begin(), explained->end(), ev.pixels[k]))
                continue;
            ++relevant;
            if (ev.flags[k] & kAgrees) ++agreeing;
        }
    }
}

DiagnosisEntry entryOf(const Candidate& c, long relevant, long agreeing)
{
    DiagnosisEntry e;
    e.group = groupOf(c.routine);
    e.routine = c.routine;
    e.mistake = c.mistake->id;
    e.title = c.mistake->title;
    e.explanation = c.mistake->explanation;
    if (relevant > 0) e.imageAgreement = double(agreeing) / double(relevant);
    if (c.testsRelevant > 0) e.testAgreement = double(c.testsAgreeing) / double(c.testsRelevant);
    if (e.imageAgreement && e.testAgreement) e.agreement = 0.6 * *e.imageAgreement + 0.4 * *e.testAgreement;
    else if (e.imageAgreement) e.agreement = *e.imageAgreement;
    else if (e.testAgreement) e.agreement = *e.testAgreement;
    return e;
}

// The best candidate per routine; with `others`, each routine's evidence leaves out what the other
// routine's best explains.
std::map<Routine, std::pair<DiagnosisEntry, const Candidate*>> bestPerRoutine(
    const std::vector<Candidate>& candidates, const std::map<Routine, const Candidate*>& others)
{
    std::map<Routine, std::pair<DiagnosisEntry, const Candidate*>> best;
    for (const Candidate& c : candidates) {
        const Candidate* other = nullptr;
        for (const auto& [routine, o] : others)
            if (routine != c.routine) other = o;
        long relevant = 0, agreeing = 0;
        imageEvidence(c, other, relevant, agreeing);
        const DiagnosisEntry e = entryOf(c, relevant, agreeing);
        // Neither the submission nor the mistake differs anywhere we looked: no evidence either way.
        if (!e.imageAgreement && !e.testAgreement) continue;
        if (!best.count(c.routine) || e.agreement > best[c.routine].first.agreement) best[c.routine] = {e, &c};
    }
    return best;
}

}  // namespace

std::vector<DiagnosisEntry> diagnose(const DiagnosisInput& in)
{
    const std::string mistakesDir = in.run.root + "/grader/mistakes";
    if (!fs::exists(mistakesDir) || in.routinesLost.empty()) return {};
    const std::vector<Mistake> mistakes = loadMistakes(mistakesDir);

    std::map<std::string, SubmissionScene> scenes;  // by scene tag
    for (const SceneJob& job : in.scenes) {
        const std::string tag = (job.kind == SceneKind::Hidden ? "hidden_" : "") + job.name;
        if (!in.images.sub.count(tag) || !in.images.sol.count(tag)) continue;
        SubmissionScene& scene = scenes[tag];
        scene.sub = &in.images.sub.at(tag);
        scene.sol = &in.images.sol.at(tag);
        if (in.images.subKinds.count(tag)) scene.subKinds = &in.images.subKinds.at(tag);
        if (in.images.solKinds.count(tag)) scene.solKinds = &in.images.solKinds.at(tag);
        if (in.images.solRenders.count(tag)) scene.solRender = in.images.solRenders.at(tag);
        // The scenes stage compared the two already, with the same threshold.
        const bool scored = in.images.subVsSol.count(tag) > 0;
        const Comparison computed = scored ? Comparison{} : compareImages(*scene.sub, *scene.sol, in.run.threshold);
        const Comparison& c = scored ? in.images.subVsSol.at(tag) : computed;
        if (!c.sizesMatch) {
            scenes.erase(tag);
            continue;
        }
        scene.same.resize(c.mask.size());
        const auto& a = scene.sub->pixels();
        const auto& b = scene.sol->pixels();
        for (std::size_t i = 0; i < c.mask.size(); ++i) {
            if (c.mask[i] == PixelVerdict::Differs) scene.differs.push_back(std::uint32_t(i));
            scene.same[i] = std::memcmp(&a[i], &b[i], sizeof(Color)) == 0;
        }
    }

    std::vector<Candidate> candidates;
    candidates.reserve(mistakes.size());
    for (const Mistake& m : mistakes) {
        // The catalogue names its groups as rubric.json does.
        std::optional<Routine> routine;
        for (const std::string& g : m.groups)
            if (const auto group = groupFromText(g); group && routineOf(*group))
                if (std::find(in.routinesLost.begin(), in.routinesLost.end(), *routineOf(*group)) != in.routinesLost.end())
                    routine = routineOf(*group);
        if (!routine) continue;

        const std::string treeDir = in.run.trustedDir + "/mistake-" + m.id;
        writeMistakeTree(m, mistakesDir, in.run.root + "/solution", treeDir);
        BuildRequest req;
        req.name = "the mistake " + m.id;
        req.sourceDir = treeDir;
        req.sdkDir = in.run.support;
        req.seconds = 300;
        req.reuse = in.run.solutionTrace;
        const TreeBuild build = buildCachedTree(req, in.run.cacheDir + "/trees", in.run.binDir, "mistake-" + m.id);
        if (!build.ok) continue;
        const std::string key = hashText(readFile(build.worker));

        Candidate c;
        c.mistake = &m;
        c.routine = *routine;
        for (const SceneJob& job : in.scenes) {
            const std::string tag = (job.kind == SceneKind::Hidden ? "hidden_" : "") + job.name;
            if (!scenes.count(tag)) continue;
            const std::string render = mistakeRender(in.run, build.worker, key, job);
            if (render.empty()) continue;
            SceneEvidence ev;
            if (sceneEvidence(in.run, scenes.at(tag), render, job, *routine, ev) && !(ev.pixels.empty() && ev.explains.empty()))
                c.scenes[tag] = std::move(ev);
        }
        // Tests of the same routine: of those either fails, the share with the same outcome.
        const auto mistakePassed = cachedTestOutcomes(in.run, in.subTests, build.worker, m.id);
        for (const TestCaseResult& t : in.subTests) {
            if (t.name.rfind(toText(*routine), 0) != 0 || !mistakePassed.count(t.name)) continue;
            const bool mine = t.passed, theirs = mistakePassed.at(t.name);
            if (mine && theirs) continue;
            ++c.testsRelevant;
            if (mine == theirs) ++c.testsAgreeing;
        }
        candidates.push_back(std::move(c));
    }

    // First each routine on all its pixels; then again without the pixels that the other
    // routine's best match explains (a sphere drawn at its far side lets a triangle behind it
    // show: those pixels show a triangle, but are the sphere's doing).
    auto best = bestPerRoutine(candidates, {});
    std::map<Routine, const Candidate*> others;
    for (const auto& [routine, b] : best)
        if (b.first.agreement >= in.run.minAgreement) others[routine] = b.second;
    if (!others.empty()) best = bestPerRoutine(candidates, others);

    std::vector<DiagnosisEntry> out;
    for (const auto& [routine, b] : best)
        if (b.first.agreement >= in.run.minAgreement) out.push_back(b.first);
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.agreement > b.agreement; });
    return out;
}

#endif

}  // namespace rt::grading
