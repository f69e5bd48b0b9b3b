// Stage 6: the points per group, in the rubric's order, and in all.
#include <map>

#include "stages.hpp"

namespace rt::grading {

Totals totalUp(const Rubric& rubric, const std::vector<TestEntry>& tests, const std::vector<SceneEntry>& scenes)
{
    std::map<Group, GroupTotal> totals;
    std::vector<Group> order;
    for (const Group g : kGroups)
        if (g != Group::Speed || rubric.speedPoints > 0) order.push_back(g);
    for (const Group g : order) totals[g] = GroupTotal{g, rubric.groupTitles.at(g)};
    for (const TestEntry& t : tests) {
        totals[t.group].score += t.score;
        totals[t.group].maxScore += t.maxScore;
    }
    for (const SceneEntry& s : scenes) {
        totals[s.group].score += s.score;
        totals[s.group].maxScore += s.maxScore;
    }
    Totals out;
    for (const Group g : order) out.groups.push_back(totals[g]);
    for (const GroupTotal& g : out.groups) {
        out.score += g.score;
        out.maxScore += g.maxScore;
    }
    return out;
}

}  // namespace rt::grading
