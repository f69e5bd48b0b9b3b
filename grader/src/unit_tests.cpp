#include "unit_tests.hpp"

// Catch2's runner lives here: rt-grade drives Catch::Session itself (never its main()). Catch2 2
// compiles its runner into this file; Catch2 3's is its library (Catch2::Catch2).
#define CATCH_CONFIG_RUNNER
#include "catch_compat.hpp"

namespace rt::grading {

namespace {

struct Collector {
    RemoteTree* tree = nullptr;
    std::vector<TestCaseResult> results;
};
Collector* gCollector = nullptr;

// A tag's text: Catch2 2 keeps them as strings, 3 as Catch::Tag.
#if RT_CATCH2_MAJOR >= 3
using ListenerBase = Catch::EventListenerBase;
std::string tagText(const Catch::Tag& tag)
{
    return std::string(tag.original);
}
#else
using ListenerBase = Catch::TestEventListenerBase;
const std::string& tagText(const std::string& tag)
{
    return tag;
}
#endif

TestCaseResult describeCase(const Catch::TestCaseInfo& info)
{
    TestCaseResult r;
    r.name = info.name;
    r.hidden = info.lineInfo.file && std::string(info.lineInfo.file).find("/hidden/") != std::string::npos;
    // A shape's tag ([sphere]) names the routine, as does the name's prefix ("intersectSphere: ...");
    // a test of stability or robustness scores in that group, else in its routine's.
    std::optional<Group> own;
    for (const auto& t : info.tags) {
        const std::string tag = tagText(t);
        if (const auto group = groupFromText(tag)) {
            if (routineOf(*group)) r.routine = routineOf(*group);
            else if (*group == Group::Stability || *group == Group::Robustness) own = group;
        }
        if (tag == "hit") r.hit = true;
        if (tag == "miss") r.miss = true;
        if (const auto kind = rayKindFromText(tag)) r.kinds.push_back(*kind);
    }
    if (const auto routine = routineFromText(r.name.substr(0, r.name.find(':')))) r.routine = routine;
    r.group = own ? *own : r.routine ? groupOf(*r.routine) : Group::Sphere;
    return r;
}

class Listener : public ListenerBase {
public:
    using ListenerBase::ListenerBase;

    void testCaseStarting(const Catch::TestCaseInfo& info) override
    {
        if (!gCollector) return;
        gCollector->results.push_back(describeCase(info));
        // A crash or a hang costs this test alone (RemoteTree::nextCase).
        if (gCollector->tree) gCollector->tree->nextCase();
    }

#if RT_CATCH2_MAJOR >= 3
    void assertionEnded(const Catch::AssertionStats& stats) override { record(stats); }
#else
    bool assertionEnded(const Catch::AssertionStats& stats) override
    {
        record(stats);
        return true;
    }
#endif

    static void record(const Catch::AssertionStats& stats)
    {
        if (!gCollector || gCollector->results.empty()) return;
        const Catch::AssertionResult& a = stats.assertionResult;
        if (a.isOk()) return;
        std::string& out = gCollector->results.back().output;
        if (out.size() > 4000) return;
        if (a.hasExpression()) {
            out += a.getExpressionInMacro() + "\n";
            if (a.hasExpandedExpression() && a.getExpandedExpression() != a.getExpression())
                out += "  with expansion: " + a.getExpandedExpression() + "\n";
        }
        if (a.hasMessage()) out += "  " + a.getMessage() + "\n";
        for (const Catch::MessageInfo& info : stats.infoMessages) out += "  note: " + info.message + "\n";
    }

    void testCaseEnded(const Catch::TestCaseStats& stats) override
    {
        if (!gCollector || gCollector->results.empty()) return;
        TestCaseResult& r = gCollector->results.back();
        r.passed = stats.totals.assertions.failed == 0 && stats.totals.testCases.failed == 0;
        r.assertionsPassed = int(stats.totals.assertions.passed);
        r.assertions = int(stats.totals.assertions.passed + stats.totals.assertions.failed);
        if (RemoteTree* tree = gCollector->tree) {
            if (!tree->failure().empty()) {
                r.processFailed = true;
                r.process = tree->lastResult();
            }
        }
    }
};

CATCH_REGISTER_LISTENER(Listener)

Catch::Session& session()
{
    static Catch::Session s;
    return s;
}

int runSession(const std::string& filter, bool listOnly)
{
    std::vector<std::string> args = {"rt-grade", "--reporter", "compact", "--out", "/dev/null"};
#if RT_CATCH2_MAJOR >= 3
    if (listOnly) args.insert(args.end(), {"--list-tests", "--verbosity", "quiet"});
#else
    if (listOnly) args.push_back("--list-test-names-only");
#endif
    if (!filter.empty()) args.push_back(filter);
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    Catch::Session& s = session();
    // Each run from a fresh configuration: the command line adds to the one before (Catch2 3 keeps
    // every --reporter given, and two writing to one file fail the run; the filters accumulate).
    s.useConfigData(Catch::ConfigData());
    if (s.applyCommandLine(int(argv.size()), argv.data()) != 0) return -1;
    return s.run();
}

}  // namespace

std::vector<TestCaseResult> runUnitTests(RemoteTree& tree, const std::string& filter)
{
    Collector collector;
    collector.tree = &tree;
    gCollector = &collector;
    setCurrentTree(&tree);
    runSession(filter, false);
    setCurrentTree(nullptr);
    gCollector = nullptr;
    tree.stop();
    return collector.results;
}

std::vector<TestCaseResult> listUnitTests()
{
    std::vector<TestCaseResult> list;
    Catch::ConfigData data;
    Catch::Config config(data);
#if RT_CATCH2_MAJOR >= 3
    for (const Catch::TestCaseHandle& tc : Catch::getAllTestCasesSorted(config)) list.push_back(describeCase(tc.getTestCaseInfo()));
#else
    for (const Catch::TestCase& tc : Catch::getAllTestCasesSorted(config)) list.push_back(describeCase(tc));
#endif
    return list;
}

}  // namespace rt::grading
