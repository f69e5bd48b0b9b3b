#pragma once
// grader/rubric.json: what each test and scene is worth, the image thresholds, the limits.
//
// The file is the only source of these numbers: every field must be present, and a field the
// grader does not know (a misspelt one) is refused, so that no value silently falls back.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "rt/compare.hpp"  // Band
#include "vocabulary.hpp"

namespace rt::grading {

struct Rubric {
    std::string path;  // the file it was read from

    float pixelThreshold = 0;
    Band image;                      // by the share of an image's object pixels that differ
    float referenceThreshold = 0;
    double stabilityAllowance = 0;   // a precision scene's shading may differ this many times the float solution's share

    // Per group of test cases (sphere, triangle, robustness, stability): points of a public and of
    // a hidden test case, and of the differential test (sphere and triangle).
    std::map<Group, std::string> groupTitles;  // every group, the scenes and the speed included
    std::map<Group, double> testPoints, hiddenTestPoints, differentialPoints;
    double scenePoints = 0, hiddenScenePoints = 0, variationPoints = 0, stabilityScenePoints = 0;
    // A precision scene's variation: it holds its public scene to the image it draws afresh; its
    // own points (0: a check alone, so that a seed moves no precision scene's points twice).
    double stabilityVariationPoints = 0;
    double stabilityBonus = 0;  // extra points per precision scene, by the share of float's wrong pixels made right
    std::vector<std::string> stabilityScenes;
    std::map<std::string, double> testOverrides, sceneOverrides;

    int variationSize = 0;
    int differentialRays = 0;   // random rays per routine, drawn from the run's seed
    int edgeRays = 0;           // rays just outside a triangle's edges, the same in every run
    Band differential;          // by the share of the clear-cut rays that disagree

    double speedPoints = 0, speedMaxRatio = 0;
    std::string speedScene;     // a scene of grader/speed/, whose fresh variations are timed
    int speedSamples = 0;       // how many variations are timed

    double minAgreement = 0;
    double compileSeconds = 0, renderFactor = 0, renderMinSeconds = 0, querySeconds = 0;
    std::size_t memoryBytes = 0;

    double imageScore(double fraction, double points) const { return image.score(fraction, points); }
    // A fixed public scene: one of groups.stability.scenes, scored against the solution in double.
    bool isStabilityScene(const std::string& scene) const;
    // The points of a fixed public scene: a precision scene's, else its entry of "scenes", else every scene's.
    double publicScenePoints(const std::string& scene) const;
    // The group's points for one test case (an entry of "tests" wins).
    double testCasePoints(const std::string& name, Group group, bool hidden) const;
};

// The groups whose test cases the rubric scores, in the order reports list them.
const std::vector<Group>& testGroups();

// Throws std::runtime_error "FILE: FIELD: what was expected".
Rubric loadRubric(const std::string& path);

}  // namespace rt::grading
