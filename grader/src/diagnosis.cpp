#include "diagnosis.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "build.hpp"
#include "compare.hpp"
#ifdef RT_GRADE_HAVE_MISTAKES
#include "mistakes.hpp"
#endif

namespace rt::grading {

namespace fs = std::filesystem;

namespace {

// A mistake's image of a fixed scene: rendered once per worker and scene, then kept.
bool mistakeImage(const DiagnosisInput& in, const std::string& worker, const std::string& key, const SceneJob& job,
                  Image& image)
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
        fs::copy_file(workDir + "/image.raw", cached + ".tmp", fs::copy_options::overwrite_existing);
        fs::rename(cached + ".tmp", cached);
    }
    try {
        image = readWorkerImage(cached, job.width, job.height);
        return true;
    } catch (const std::exception&) {
        return false;
    }
}

}  // namespace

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
std::vector<DiagnosisEntry> diagnose(const DiagnosisInput& in)
{
    const std::string mistakesDir = in.root + "/grader/mistakes";
    if (!fs::exists(mistakesDir) || in.groupsLost.empty()) return {};
    const std::vector<Mistake> mistakes = loadMistakes(mistakesDir);
    std::map<std::string, DiagnosisEntry> best;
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

        // Images: of the pixels where the submission or the mistake is off, the share where they agree.
        long relevant = 0, agreeing = 0;
        for (const SceneJob& job : in.scenes) {
            const std::string tag = (job.kind == SceneKind::Hidden ? "hidden_" : "") + job.name;
            if (!in.subImages->count(tag) || !in.solImages->count(tag)) continue;
            Image mistake;
            if (!mistakeImage(in, build.worker, key, job, mistake)) continue;
            const Image& sub = in.subImages->at(tag);
            const Image& sol = in.solImages->at(tag);
            const Comparison subSol = compareImages(sub, sol, in.threshold);
            const Comparison misSol = compareImages(mistake, sol, in.threshold);
            const Comparison subMis = compareImages(sub, mistake, in.threshold);
            long n = 0;
            const double a = agreement(subSol, misSol, subMis, n);
            relevant += n;
            agreeing += long(a * double(n) + 0.5);
        }
        // Tests of the same routine: of those either fails, the share with the same outcome.
        const std::string routine = group == "sphere" ? "intersectSphere" : "intersectTriangle";
        const auto mistakePassed = cachedTestOutcomes(in, build.worker, m.id);
        int testsRelevant = 0, testsAgreeing = 0;
        for (const TestCaseResult& t : *in.subTests) {
            if (t.name.rfind(routine, 0) != 0 || !mistakePassed.count(t.name)) continue;
            const bool mine = t.passed, theirs = mistakePassed.at(t.name);
            if (mine && theirs) continue;
            ++testsRelevant;
            if (mine == theirs) ++testsAgreeing;
        }
        DiagnosisEntry e;
        e.group = group;
        e.mistake = m.id;
        e.title = m.title;
        e.explanation = m.explanation;
        e.imageAgreement = relevant > 0 ? double(agreeing) / double(relevant) : -1;
        e.testAgreement = testsRelevant > 0 ? double(testsAgreeing) / double(testsRelevant) : -1;
        if (e.imageAgreement >= 0 && e.testAgreement >= 0) e.agreement = 0.6 * e.imageAgreement + 0.4 * e.testAgreement;
        else if (e.imageAgreement >= 0) e.agreement = e.imageAgreement;
        else if (e.testAgreement >= 0) e.agreement = e.testAgreement;
        else continue;  // neither the submission nor the mistake differs anywhere we looked
        if (!best.count(group) || e.agreement > best[group].agreement) best[group] = e;
    }
    std::vector<DiagnosisEntry> out;
    for (auto& [group, e] : best)
        if (e.agreement >= in.minAgreement) out.push_back(e);
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.agreement > b.agreement; });
    return out;
}

#endif

}  // namespace rt::grading
