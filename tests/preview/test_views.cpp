// The views' table (views.hpp): the one list the keys, --view, the panel's buttons, the labels
// and the help are read from, checked for what a person relies on: every view has a key and a
// name of its own that lead to it, and a title that tells it from the others.
#include <set>
#include <string>

#include "catch_compat.hpp"

#include "views.hpp"

using namespace rt::preview;

TEST_CASE("views: every view is reachable by its key and by its --view name, and its title is its own", "[preview][views]")
{
    std::set<char> keys;
    std::set<std::string> names, titles, buttons;
    for (std::size_t i = 0; i < kViews.size(); ++i) {
        const ViewInfo& v = kViews[i];
        INFO("view " << v.name);
        CHECK(int(v.id) == int(i));  // the table in the enum's order: viewInfo finds each one
        CHECK(&viewInfo(v.id) == &v);
        REQUIRE(viewForKey(v.key) == v.id);
        REQUIRE(parseView(v.name) == v.id);
        CHECK(std::string(viewName(v.id)) == v.name);
        CHECK(std::string(viewTitle(v.id)) == v.title);
        CHECK(v.key >= '1');
        CHECK(v.key <= '9');
        CHECK(keys.insert(v.key).second);
        CHECK(names.insert(v.name).second);
        CHECK(titles.insert(v.title).second);
        CHECK(buttons.insert(v.button).second);
        CHECK(std::string(v.shows).size() > 0);
        // The help has the view's line, and --view's messages its name.
        CHECK(viewHelp().find(std::string("  ") + v.key + " ") != std::string::npos);
        CHECK(viewHelp().find(v.shows) != std::string::npos);
        CHECK(viewNames().find(v.name) != std::string::npos);
        // A heat map compares the tree's image with another.
        if (v.heatMap()) {
            CHECK(v.image == Source::Tree);
            CHECK(*v.against != Source::Tree);
        }
    }
    CHECK(viewInfo(View::DiffSolution).uses(Source::Solution));
    CHECK_FALSE(viewInfo(View::Tree).uses(Source::Solution));
    CHECK(viewInfo(View::DiffReference).uses(Source::Reference));
    CHECK(viewNames() == "tree, solution, reference, diff or diff-reference");
}

TEST_CASE("views: a key or a name of no view leads nowhere", "[preview][views]")
{
    CHECK_FALSE(viewForKey('0'));
    CHECK_FALSE(viewForKey('9'));
    CHECK_FALSE(viewForKey('h'));
    CHECK_FALSE(parseView(""));
    CHECK_FALSE(parseView("Tree"));
    CHECK_FALSE(parseView("diff solution"));
}
