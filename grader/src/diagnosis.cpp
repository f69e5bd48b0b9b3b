#include "diagnosis.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

// A mistake's image of a fixed scene (and what each pixel shows): rendered once per worker and
// scene, then kept.
bool mistakeImage(const DiagnosisInput& in, const std::string& worker, const std::string& key, const SceneJob& job,
                  Image& image, ObjectKinds& kinds)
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
        // A mistake may crash or hang on a scene (no t >= 0 check...): that is its image then, none.
        if (!r.ok() || !fs::exists(workDir + "/image.raw")) return false;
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
    try {
        image = readWorkerImage(cached, job.width, job.height);
        kinds = readObjectKinds(cached + ".ids", job.width, job.height);
        return true;
    } catch (const std::exception&) {
        return false;
    }
}

bool shows(std::uint8_t kind, const std::string& group)
{
    if (group == "sphere") return kind == protocol::kSphereKind;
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

std::map<std::string, bool> cachedTestOutcomes(const DiagnosisInput& in, const std::string& worker, const std::string& id)
{
    const std::string key = hashText(readFile(worker));
    std::map<std::string, bool> passed;
    std::string names;
    for (const TestCaseResult& t : *in.subTests) names += t.name + "\n";
    const std::string cached = in.cacheDir + "/mistake-tests/" + key + "_" + hashText(names) + ".txt";
    if (fs::exists(cached)) {
        std::ifstream file(cached);
        std::string line;
        while (std::getline(file, line))
            if (line.size() > 2) passed[line.substr(2)] = line[0] == '1';
        return passed;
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
    for (const TestCaseResult& t : runUnitTests(tree)) {
        passed[t.name] = t.passed;
        out << (t.passed ? '1' : '0') << ' ' << t.name << '\n';
    }
    fs::create_directories(in.cacheDir + "/mistake-tests");
    writeFile(cached, out.str());
    return passed;
}

#ifndef RT_GRADE_HAVE_MISTAKES
std::vector<DiagnosisEntry> diagnose(const DiagnosisInput&) { return {}; }
#else
namespace {

// One candidate mistake and what it shows, per fixed scene: where it differs from the solution,
// where the submission differs from it, and what each pixel shows in it.
struct Candidate {
    const Mistake* mistake = nullptr;
    std::string group;
    std::map<std::string, Comparison> misSol, subMis;
    std::map<std::string, ObjectKinds> kinds;
    int testsRelevant = 0, testsAgreeing = 0;
};

// Of the pixels the group's routine answers for (one of the images shows its kind of object
// there) where the submission or the mistake differs from the solution, how many there are and
// how many of them the two agree on. A pixel that `other` (the other routine's best mistake)
// explains, and this mistake does not touch, is the other routine's evidence and is left out.
void imageEvidence(const DiagnosisInput& in, const std::map<std::string, Comparison>& subSol, const Candidate& c,
                   const Candidate* other, long& relevant, long& agreeing)
{
    relevant = agreeing = 0;
    for (const auto& [tag, mask] : subSol) {
        if (!c.misSol.count(tag)) continue;
        const Comparison& misSol = c.misSol.at(tag);
        const Comparison& subMis = c.subMis.at(tag);
        if (!mask.sizesMatch || !misSol.sizesMatch || !subMis.sizesMatch) continue;
        const ObjectKinds* kinds[3] = {in.solKinds && in.solKinds->count(tag) ? &in.solKinds->at(tag) : nullptr,
                                       in.subKinds && in.subKinds->count(tag) ? &in.subKinds->at(tag) : nullptr,
                                       &c.kinds.at(tag)};
        const bool otherHere = other && other->misSol.count(tag) && other->misSol.at(tag).sizesMatch;
        for (std::size_t i = 0; i < mask.mask.size(); ++i) {
            if (mask.mask[i] != 2 && misSol.mask[i] != 2) continue;
            bool known = false, mine = false;
            for (const ObjectKinds* k : kinds)
                if (k && k->size() == mask.mask.size()) {
                    known = true;
                    mine = mine || shows((*k)[i], c.group);
                }
            if (known && !mine) continue;
            if (otherHere && misSol.mask[i] != 2 && other->misSol.at(tag).mask[i] == 2 && other->subMis.at(tag).mask[i] != 2)
                continue;
            ++relevant;
            if (subMis.mask[i] != 2) ++agreeing;
        }
    }
}

DiagnosisEntry entryOf(const Candidate& c, long relevant, long agreeing)
{
    DiagnosisEntry e;
    e.group = c.group;
    e.mistake = c.mistake->id;
    e.title = c.mistake->title;
    e.explanation = c.mistake->explanation;
    e.imageAgreement = relevant > 0 ? double(agreeing) / double(relevant) : -1;
    e.testAgreement = c.testsRelevant > 0 ? double(c.testsAgreeing) / double(c.testsRelevant) : -1;
    if (e.imageAgreement >= 0 && e.testAgreement >= 0) e.agreement = 0.6 * e.imageAgreement + 0.4 * e.testAgreement;
    else if (e.imageAgreement >= 0) e.agreement = e.imageAgreement;
    else if (e.testAgreement >= 0) e.agreement = e.testAgreement;
    else e.agreement = -1;  // neither the submission nor the mistake differs anywhere we looked
    return e;
}

// The best candidate per group; with `others`, each group's evidence leaves out what the other
// group's best explains.
std::map<std::string, std::pair<DiagnosisEntry, const Candidate*>> bestPerGroup(
    const DiagnosisInput& in, const std::map<std::string, Comparison>& subSol, const std::vector<Candidate>& candidates,
    const std::map<std::string, const Candidate*>& others)
{
    std::map<std::string, std::pair<DiagnosisEntry, const Candidate*>> best;
    for (const Candidate& c : candidates) {
        const Candidate* other = nullptr;
        for (const auto& [group, o] : others)
            if (group != c.group) other = o;
        long relevant = 0, agreeing = 0;
        imageEvidence(in, subSol, c, other, relevant, agreeing);
        const DiagnosisEntry e = entryOf(c, relevant, agreeing);
        if (e.agreement < 0) continue;
        if (!best.count(c.group) || e.agreement > best[c.group].first.agreement) best[c.group] = {e, &c};
    }
    return best;
}

}  // namespace

std::vector<DiagnosisEntry> diagnose(const DiagnosisInput& in)
{
    const std::string mistakesDir = in.root + "/grader/mistakes";
    if (!fs::exists(mistakesDir) || in.groupsLost.empty()) return {};
    const std::vector<Mistake> mistakes = loadMistakes(mistakesDir);

    std::map<std::string, Comparison> subSol;  // by scene tag
    for (const SceneJob& job : in.scenes) {
        const std::string tag = (job.kind == SceneKind::Hidden ? "hidden_" : "") + job.name;
        if (in.subImages->count(tag) && in.solImages->count(tag))
            subSol[tag] = compareImages(in.subImages->at(tag), in.solImages->at(tag), in.threshold);
    }

    std::vector<Candidate> candidates;
    candidates.reserve(mistakes.size());
    for (const Mistake& m : mistakes) {
        std::string group;
        for (const std::string& g : m.groups)
            if (std::find(in.groupsLost.begin(), in.groupsLost.end(), g) != in.groupsLost.end()) group = g;
        if (group.empty()) continue;

        const std::string treeDir = in.trustedDir + "/mistake-" + m.id;
        writeMistakeTree(m, mistakesDir, in.root + "/solution", treeDir);
        BuildRequest req;
        req.name = "the mistake " + m.id;
        req.sourceDir = treeDir;
        req.sdkDir = in.support;
        req.seconds = 300;
        const TreeBuild build = buildCachedTree(req, in.cacheDir + "/trees", in.binDir, "mistake-" + m.id);
        if (!build.ok) continue;
        const std::string key = hashText(readFile(build.worker));

        Candidate c;
        c.mistake = &m;
        c.group = group;
        for (const SceneJob& job : in.scenes) {
            const std::string tag = (job.kind == SceneKind::Hidden ? "hidden_" : "") + job.name;
            if (!subSol.count(tag)) continue;
            Image image;
            ObjectKinds kinds;
            if (!mistakeImage(in, build.worker, key, job, image, kinds)) continue;
            c.misSol[tag] = compareImages(image, in.solImages->at(tag), in.threshold);
            c.subMis[tag] = compareImages(in.subImages->at(tag), image, in.threshold);
            c.kinds[tag] = std::move(kinds);
        }
        // Tests of the same routine: of those either fails, the share with the same outcome.
        const std::string routine = group == "sphere" ? "intersectSphere" : "intersectTriangle";
        const auto mistakePassed = cachedTestOutcomes(in, build.worker, m.id);
        for (const TestCaseResult& t : *in.subTests) {
            if (t.name.rfind(routine, 0) != 0 || !mistakePassed.count(t.name)) continue;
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
    auto best = bestPerGroup(in, subSol, candidates, {});
    std::map<std::string, const Candidate*> others;
    for (const auto& [group, b] : best)
        if (b.first.agreement >= in.minAgreement) others[group] = b.second;
    if (!others.empty()) best = bestPerGroup(in, subSol, candidates, others);

    std::vector<DiagnosisEntry> out;
    for (const auto& [group, b] : best)
        if (b.first.agreement >= in.minAgreement) out.push_back(b.first);
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.agreement > b.agreement; });
    return out;
}

#endif

}  // namespace rt::grading
