#pragma once
// grader/rubric.json: what each test and scene is worth, the image thresholds, the limits.
#include <map>
#include <string>
#include <vector>

namespace rt::grading {

struct Rubric {
    float pixelThreshold = 0.02f;
    double fullMarksAtMost = 0.002;  // fraction of differing pixels that still earns full marks
    double zeroMarksFrom = 0.04;     // ... and the fraction from which a scene earns nothing
    float referenceThreshold = 0.004f;
    double stabilityAllowance = 1.25;  // a stability scene may differ this many times the float solution's share

    std::map<std::string, std::string> groupTitles;
    double testPoints[3] = {2, 2, 2};        // sphere, triangle, stability
    double hiddenTestPoints[3] = {2, 2, 2};
    double differentialPoints[2] = {6, 6};   // sphere, triangle
    double scenePoints = 3, hiddenScenePoints = 3, variationPoints = 2, stabilityScenePoints = 3;
    std::vector<std::string> stabilityScenes;
    std::map<std::string, double> testOverrides, sceneOverrides;

    int variationSize = 256;
    int differentialRays = 6000;
    int rendersPerScene = 3;
    double speedPoints = 0, speedMaxRatio = 1.5;
    double minAgreement = 0.9;
    double compileSeconds = 120, renderFactor = 10, renderMinSeconds = 5, querySeconds = 2;
    std::size_t memoryBytes = std::size_t(2048) << 20;

    // Score of an image from its fraction of differing pixels: full up to fullMarksAtMost, none
    // from zeroMarksFrom, linear between.
    double imageScore(double fraction, double points) const;
    double isStabilityScene(const std::string& name) const;
};

// Throws std::runtime_error naming the file and the field.
Rubric loadRubric(const std::string& path);

}  // namespace rt::grading
