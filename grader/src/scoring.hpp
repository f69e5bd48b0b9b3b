#pragma once
// How the grader scores a scene's image: the share of object pixels that differ
// (objectFraction, rt/compare.hpp) on the rubric's band (Rubric::imageScore), and on the precision
// scenes, against the solution in double, precisionScore below. rt-grade and the preview both
// score with these.
#include "rt/compare.hpp"
#include "rt/image.hpp"
#include "rubric.hpp"

namespace rt::grading {

// A precision scene (small_sphere_far_away, far_from_origin), against the solution in double.
// Float's rounding there speckles the shading of an object wherever any float formula puts it,
// but leaves its outline in place; a mistake moves the outline (r not squared) or spoils the
// shading far beyond the speckles (the farther root). So the points are the lower of two scores:
// the outline (the share of object pixels where one image shows an object and the other the
// background, beyond twice the float solution's own share), and the shading (the share of object
// pixels that differ, beyond the rubric's allowance times the float solution's own share). The
// bonus: the share of the pixels the float solution gets wrong that this image gets right (a
// numerically stable routine earns it), times the share of the points the image earns.
struct PrecisionScore {
    double score = 0, bonus = 0;
    double outline = 0, floatOutline = 0;  // shares of the object pixels with an object in one image only
    double shading = 0, floatShading = 0;  // shares of the object pixels whose colour differs (this, the float solution)
    double rightWhereFloatWrong = 0;       // of the object pixels float gets wrong, the share this gets right
    long floatWrong = 0;                   // how many pixels that is
};
PrecisionScore precisionScore(const Comparison& imageVsTruth, const Comparison& floatVsTruth, const Image& image,
                              const Image& floatSolution, const Image& truth, Color background, const Rubric& rubric,
                              double points);

}  // namespace rt::grading
