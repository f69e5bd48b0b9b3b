#include "account.hpp"

#include <algorithm>
#include <sstream>

#include "text.hpp"

namespace rt::grading {

namespace {

// A kind counts as failing when at least this share of its rays is wrong (and a few rays are).
constexpr double kFailingShare = 0.02;
constexpr long kFailingRays = 3;

std::string outcomes(const RayTally& t)
{
    std::vector<std::string> parts;
    if (long n = t.outcomes[std::size_t(RayTally::Outcome::MissedHit)]) parts.push_back(std::to_string(n) + " where a hit was expected and none given");
    if (long n = t.outcomes[std::size_t(RayTally::Outcome::FalseHit)]) parts.push_back(std::to_string(n) + " hit where there is nothing to hit");
    if (long n = t.outcomes[std::size_t(RayTally::Outcome::WrongT)]) parts.push_back(std::to_string(n) + " with t off");
    std::string out;
    for (std::size_t i = 0; i < parts.size(); ++i) out += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
    return out;
}

const RayTally* find(const std::vector<RayTally>& tallies, RayKind kind)
{
    for (const RayTally& t : tallies)
        if (t.kind == kind) return &t;
    return nullptr;
}

void addKind(std::vector<RayKind>& kinds, RayKind kind)
{
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(kind);
}

// The scenes with a routine's shape (none: any scene) that lost points, as a student may see them named.
std::vector<std::string> lostScenes(const std::vector<SceneEntry>& scenes, const std::vector<SceneJob>& jobs,
                                    std::optional<Routine> shape)
{
    std::vector<std::string> names;
    for (const SceneEntry& s : scenes) {
        if (!(s.score < s.maxScore - 1e-9) || s.kind == SceneKind::Variation) continue;
        for (const SceneJob& j : jobs)
            if (j.name == s.name && j.kind == s.kind &&
                (!shape || (*shape == Routine::Sphere ? j.hasSpheres : j.hasTriangles))) {
                names.push_back(s.kind == SceneKind::Hidden ? "hidden scene " + std::to_string(s.hiddenNumber)
                                                            : s.name + " (" + percent(s.fraction) + " of its object pixels differ)");
                break;
            }
    }
    return names;
}

std::string listed(const std::vector<std::string>& items, std::size_t most = 6)
{
    std::string out;
    for (std::size_t i = 0; i < items.size() && i < most; ++i) out += (i ? "; " : "") + items[i];
    if (items.size() > most) out += "; and " + std::to_string(items.size() - most) + " more";
    return out;
}

std::string kindsInWords(const std::vector<RayKind>& kinds)
{
    std::string out;
    for (std::size_t i = 0; i < kinds.size() && i < 2; ++i) out += (i ? ", and on rays " : "") + describe(kinds[i]);
    return out;
}

// The account of one routine, or nothing when none of its tests fails.
std::optional<DiagnosisEntry> routineAccount(const AccountEvidence& in, Routine routine)
{
    std::vector<std::string> failedTests;
    int hiddenFailed = 0, stopped = 0;
    std::string stoppedHow;  // the first crash's or hang's own words ("your intersectTriangle crashed with ...")
    std::vector<RayKind> testKinds;
    for (const TestCaseResult& c : in.cases) {
        if (c.routine != routine || c.passed) continue;
        // A test whose process crashed or hung says nothing of the routine's arithmetic: counted,
        // with what stopped it.
        if (c.processFailed) {
            if (stopped++ == 0) {
                const std::size_t at = c.output.find("your " + toText(routine));
                stoppedHow = at == std::string::npos ? "" : c.output.substr(at, c.output.find('\n', at) - at);
            }
            continue;
        }
        // A hidden test is counted, never described: its kinds would say what it asks.
        if (c.hidden) {
            ++hiddenFailed;
            continue;
        }
        for (RayKind k : c.kinds) addKind(testKinds, k);
        failedTests.push_back(c.name);
    }
    const RoutineRays* rays = nullptr;
    for (const RoutineRays& r : in.rays)
        if (r.routine == routine) rays = &r;
    long counted = 0, wrong = 0;
    if (rays)
        for (const RayTally& t : rays->kinds) {
            counted += t.counted;
            wrong += t.wrong;
        }
    if (failedTests.empty() && hiddenFailed == 0 && wrong == 0 && stopped == 0) return std::nullopt;

    DiagnosisEntry e;
    e.routine = routine;
    e.group = groupOf(routine);
    std::ostringstream why;
    // The title names what explains the failures best: a trait that explains them alone, else the
    // differential test's worst kinds, else the kinds of the failing unit tests.
    std::vector<RayKind> titleKinds;
    if (rays && wrong > 0) {
        // A trait that explains the failures: its rays fail, the others (nearly) never do.
        for (const RayTally& with : rays->withTrait) {
            const RayTally* without = find(rays->withoutTrait, with.kind);
            const double other = without ? without->share() : 0;
            // ... and enough of the others were asked for their silence to say something.
            if (with.wrong >= kFailingRays && with.share() >= kFailingShare && without && without->counted >= 100 &&
                other < 0.25 * with.share()) {
                addKind(e.rayKinds, with.kind);
                addKind(titleKinds, with.kind);
                why << "Only on rays " << describe(with.kind) << ": " << with.wrong << " of " << with.counted << " wrong ("
                    << percent(with.share()) << "), against " << (without ? without->wrong : 0) << " of "
                    << (without ? without->counted : 0) << " of the others (" << percent(other) << ").\n";
            }
        }
        std::vector<const RayTally*> failing;
        for (const RayTally& t : rays->kinds)
            if (t.wrong >= kFailingRays && t.share() >= kFailingShare) failing.push_back(&t);
        // A few wrong rays that no kind holds enough of still name their kind.
        if (failing.empty())
            for (const RayTally& t : rays->kinds)
                if (t.wrong > 0) failing.push_back(&t);
        std::sort(failing.begin(), failing.end(), [](const RayTally* a, const RayTally* b) { return a->share() > b->share(); });
        why << "Its differential test gets " << wrong << " of " << counted << " clear-cut rays wrong:\n";
        const bool traitExplains = !titleKinds.empty();
        for (const RayTally* t : failing) {
            addKind(e.rayKinds, t->kind);
            if (!traitExplains && titleKinds.size() < 2) addKind(titleKinds, t->kind);
            why << "- rays " << describe(t->kind) << ": " << t->wrong << " of " << t->counted << " wrong (" << percent(t->share())
                << "): " << outcomes(*t) << ". The one with the smallest numbers: " << t->smallest << ".\n";
        }
    }
    for (RayKind k : testKinds) {
        addKind(e.rayKinds, k);
        if (titleKinds.size() < (wrong > 0 ? 0u : 2u)) addKind(titleKinds, k);
    }
    if (!failedTests.empty() || hiddenFailed > 0) {
        why << "Its unit tests that fail: " << listed(failedTests);
        if (hiddenFailed > 0) why << (failedTests.empty() ? "" : "; and ") << hiddenFailed << " hidden";
        why << ".";
        if (!testKinds.empty()) {
            std::string tags;
            for (RayKind k : testKinds) tags += (tags.empty() ? "" : ", ") + toText(k);
            why << " They ask about rays of the kinds " << tags << ".";
        }
        why << "\n";
    }
    const std::vector<std::string> scenes = lostScenes(in.scenes, in.jobs, routine);
    if (!scenes.empty()) why << "Scenes with " << shapesOf(routine) << " that lost points: " << listed(scenes) << ".\n";
    std::vector<std::string> slides;
    for (RayKind k : titleKinds.empty() ? e.rayKinds : titleKinds)
        if (!slideOf(k).empty() && slides.size() < 2) slides.push_back(slideOf(k));
    if (!slides.empty()) why << "Read again the slides " << listed(slides) << ".\n";
    else if (!e.rayKinds.empty())
        why << "The slides do not cover these inputs: docs/student-guide.md (\"Beyond the slides\") says what to write.\n";
    e.title = toText(routine) + (titleKinds.empty() ? std::string(" fails its tests") : " is wrong on rays " + kindsInWords(titleKinds));
    e.explanation = why.str();
    if (stopped > 0) {
        e.title = toText(routine) + " crashes or hangs" + (titleKinds.empty() ? "" : ", and is wrong on rays " + kindsInWords(titleKinds));
        e.explanation = "It stopped in " + std::to_string(stopped) + " of its tests" +
                        (stoppedHow.empty() ? std::string(".") : ", the first time so: " + stoppedHow + ".") +
                        " The report's \"What happened\" lists each.\n" + e.explanation;
    }
    return e;
}

}  // namespace

std::vector<DiagnosisEntry> accountsOf(const AccountEvidence& in)
{
    std::vector<DiagnosisEntry> out;
    for (const Routine routine : kRoutines)
        if (auto e = routineAccount(in, routine)) out.push_back(*e);
    const std::vector<std::string> scenes = lostScenes(in.scenes, in.jobs, std::nullopt);
    if (in.traceChanged && !scenes.empty()) {
        DiagnosisEntry e;
        e.trace = true;
        e.group = Group::Scenes;
        e.title = out.empty() ? "trace.cpp differs from the kit's, and your images differ while your routines pass every test"
                              : "trace.cpp differs from the kit's";
        e.explanation = "trace.cpp is the framework every student is given (render(), traceRay(), shadePixel(): the "
                        "camera, the closest hit, the normal and the shading). Yours differs from the kit's:\n" +
                        in.traceDiff + "Scenes that lost points: " + listed(scenes) + ".\n";
        out.push_back(e);
    } else if (out.empty() && !scenes.empty()) {
        DiagnosisEntry e;
        e.group = Group::Scenes;
        e.title = "your images differ, though your routines pass every test";
        e.explanation = "Scenes that lost points: " + listed(scenes) +
                        ". The heat maps below show where: a ray there meets the object differently than in the "
                        "solution's render.\n";
        out.push_back(e);
    }
    return out;
}

}  // namespace rt::grading
