#pragma once
// The preview's views, defined once: kViews is the one list of them. The window's keys, the
// panel's buttons, --view, the labels and the controls' help are all read from it.
#include <array>
#include <optional>
#include <string>

namespace rt::preview {

enum class View { Tree, Solution, Reference, DiffSolution, DiffReference };

// The images a view is made of.
enum class Source { Tree, Solution, Reference };

struct ViewInfo {
    View id;
    char key;              // the key that shows it in the window, '1' to '9'
    const char* name;      // for --view
    const char* button;    // the panel's button, after the key: "1 tree"
    const char* title;     // on the image and in the panel
    const char* shows;     // for the controls' help and the docs
    Source image;          // what it shows; a heat map: the tree's image, against `against`
    std::optional<Source> against;

    bool heatMap() const { return against.has_value(); }
    // The view needs this image (the solution's, the reference image): without it, no view.
    bool uses(Source s) const { return image == s || against == s; }
};

inline constexpr std::array<ViewInfo, 5> kViews{{
    {View::Tree, '1', "tree", "tree", "the tree's image", "the tree's image", Source::Tree, std::nullopt},
    {View::Solution, '2', "solution", "solution", "the solution's image",
     "the solution's image (in double on the precision scenes)", Source::Solution, std::nullopt},
    {View::Reference, '3', "reference", "reference", "the reference image", "the reference image, reference_images/SCENE.png",
     Source::Reference, std::nullopt},
    {View::DiffSolution, '4', "diff", "diff solution", "heat map: tree vs solution", "heat map: the tree against the solution",
     Source::Tree, Source::Solution},
    {View::DiffReference, '5', "diff-reference", "diff reference", "heat map: tree vs reference",
     "heat map: the tree against the reference image", Source::Tree, Source::Reference},
}};

const ViewInfo& viewInfo(View view);
const char* viewName(View view);
const char* viewTitle(View view);  // for the window: "the tree's image", "heat map: tree vs solution", ...
std::optional<View> parseView(const std::string& name);
// The view a key shows ('1' ...; GLFW's codes of the digit keys are their characters), if any.
std::optional<View> viewForKey(int key);
// "tree, solution, reference, diff or diff-reference": for messages about --view.
std::string viewNames();
// One line per view for the controls' help: "  1              the tree's image".
std::string viewHelp();

}  // namespace rt::preview
