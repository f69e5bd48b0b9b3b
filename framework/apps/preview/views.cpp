#include "views.hpp"

#include <stdexcept>

namespace rt::preview {

const ViewInfo& viewInfo(View view)
{
    for (const ViewInfo& v : kViews)
        if (v.id == view) return v;
    throw std::logic_error("a view missing from kViews");
}

const char* viewName(View view) { return viewInfo(view).name; }

const char* viewTitle(View view) { return viewInfo(view).title; }

std::optional<View> parseView(const std::string& name)
{
    for (const ViewInfo& v : kViews)
        if (name == v.name) return v.id;
    return std::nullopt;
}

std::optional<View> viewForKey(int key)
{
    for (const ViewInfo& v : kViews)
        if (key == v.key) return v.id;
    return std::nullopt;
}

std::string viewNames()
{
    std::string text;
    for (std::size_t i = 0; i < kViews.size(); ++i)
        text += std::string(i == 0 ? "" : i + 1 == kViews.size() ? " or " : ", ") + kViews[i].name;
    return text;
}

std::string viewHelp()
{
    std::string text;
    for (const ViewInfo& v : kViews) text += std::string("  ") + v.key + "              " + v.shows + "\n";
    return text;
}

}  // namespace rt::preview
