// Stage 6: points per group, and in all.
#include <map>

#include "stages.hpp"

namespace rt::grading {

void totalUp(Run& run)
{
    const Rubric& rubric = run.rubric;
    GradeResult& result = run.result;
    std::map<Group, GroupTotal> totals;
    std::vector<Group> order;
    for (const Group g : kGroups)
        if (g != Group::Speed || rubric.speedPoints > 0) order.push_back(g);
    for (const Group g : order) totals[g] = GroupTotal{g, rubric.groupTitles.at(g)};
    for (const TestEntry& t : result.tests) {
        totals[t.group].score += t.score;
        totals[t.group].maxScore += t.maxScore;
    }
    for (const SceneEntry& s : result.scenes) {
        totals[s.group].score += s.score;
        totals[s.group].maxScore += s.maxScore;
    }
    for (const Group g : order) result.groups.push_back(totals[g]);
    for (const GroupTotal& g : result.groups) {
        result.score += g.score;
        result.maxScore += g.maxScore;
    }

}

}  // namespace rt::grading
