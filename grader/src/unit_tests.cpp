#include "unit_tests.hpp"

// Catch2's runner lives here: rt-grade drives Catch::Session itself (never its main()).
#define CATCH_CONFIG_RUNNER
#include "catch_compat.hpp"

namespace rt::grading {

namespace {

struct Collector {
    RemoteTree* tree = nullptr;
    std::vector<TestCaseResult> results;
};
Collector* gCollector = nullptr;

TestCaseResult describeCase(const Catch::TestCaseInfo& info)
{
    TestCaseResult r;
    r.name = info.name;
    r.hidden = info.lineInfo.file && std::string(info.lineInfo.file).find("/hidden/") != std::string::npos;
    r.group = "other";
    for (const std::string& tag : info.tags) {
        if (tag == "sphere" || tag == "triangle") r.group = tag;
        if (tag == "hit") r.hit = true;
        if (tag == "miss") r.miss = true;
    }
    if (r.name.rfind("intersectSphere", 0) == 0 || r.group == "sphere") r.routine = "intersectSphere";
    if (r.name.rfind("intersectTriangle", 0) == 0 || r.group == "triangle") r.routine = "intersectTriangle";
    // Stability and robustness outrank the routine: those tests score in their own groups.
    for (const std::string& tag : info.tags)
        if (tag == "stability" || tag == "robustness") r.group = tag;
    return r;
}

class Listener : public Catch::TestEventListenerBase {
public:
    using TestEventListenerBase::TestEventListenerBase;

    void testCaseStarting(const Catch::TestCaseInfo& info) override
    {
        if (!gCollector) return;
        gCollector->results.push_back(describeCase(info));
        // A crash or a hang costs this test alone (RemoteTree::nextCase).
        if (gCollector->tree) gCollector->tree->nextCase();
    }

    bool assertionEnded(const Catch::AssertionStats& stats) override
    {
        if (!gCollector || gCollector->results.empty()) return true;
        const Catch::AssertionResult& a = stats.assertionResult;
        if (a.isOk()) return true;
        std::string& out = gCollector->results.back().output;
        if (out.size() > 4000) return true;
        if (a.hasExpression()) {
            out += a.getExpressionInMacro() + "\n";
            if (a.hasExpandedExpression() && a.getExpandedExpression() != a.getExpression())
                out += "  with expansion: " + a.getExpandedExpression() + "\n";
        }
        if (a.hasMessage()) out += "  " + a.getMessage() + "\n";
        for (const Catch::MessageInfo& info : stats.infoMessages) out += "  note: " + info.message + "\n";
        return true;
    }

    void testCaseEnded(const Catch::TestCaseStats& stats) override
    {
        if (!gCollector || gCollector->results.empty()) return;
        TestCaseResult& r = gCollector->results.back();
        r.passed = stats.totals.assertions.failed == 0 && stats.totals.testCases.failed == 0;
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
    if (listOnly) args.push_back("--list-test-names-only");
    if (!filter.empty()) args.push_back(filter);
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    Catch::Session& s = session();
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
    for (const Catch::TestCase& tc : Catch::getAllTestCasesSorted(config)) list.push_back(describeCase(tc));
    return list;
}

}  // namespace rt::grading
