#include "scoring.hpp"

#include <algorithm>
#include <cmath>

namespace rt::grading {

PrecisionScore precisionScore(const Comparison& imageVsTruth, const Comparison& floatVsTruth, const Image& image,
                              const Image& floatSolution, const Image& truth, Color background, const Rubric& rubric,
                              double points)
{
    PrecisionScore p;
    if (!imageVsTruth.sizesMatch || !floatVsTruth.sizesMatch) return p;
    long objects = 0, wrong = 0, mended = 0, outline = 0, floatOutline = 0, differ = 0, floatDiffer = 0;
    const float t = rubric.pixelThreshold;
    for (std::size_t i = 0; i < truth.pixels().size(); ++i) {
        const bool mine = offBackground(image.pixels()[i], background, t);
        const bool theirs = offBackground(floatSolution.pixels()[i], background, t);
        const bool truths = offBackground(truth.pixels()[i], background, t);
        if (!mine && !theirs && !truths) continue;
        ++objects;
        if (mine != truths) ++outline;
        if (theirs != truths) ++floatOutline;
        if (imageVsTruth.mask[i] == PixelVerdict::Differs) ++differ;
        if (floatVsTruth.mask[i] == PixelVerdict::Differs) {
            ++floatDiffer;
            ++wrong;
            if (imageVsTruth.mask[i] != PixelVerdict::Differs) ++mended;
        }
    }
    const double denominator = std::max(double(objects), 0.01 * double(imageVsTruth.total));
    p.outline = std::min(1.0, double(outline) / denominator);
    p.floatOutline = std::min(1.0, double(floatOutline) / denominator);
    p.shading = std::min(1.0, double(differ) / denominator);
    p.floatShading = std::min(1.0, double(floatDiffer) / denominator);
    p.score = std::min(rubric.imageScore(std::max(0.0, p.outline - 2 * p.floatOutline), points),
                       rubric.imageScore(std::max(0.0, p.shading - rubric.stabilityAllowance * p.floatShading), points));
    p.floatWrong = wrong;
    // Fewer than a thousandth of the pixels wrong in float: nothing to mend, no bonus to earn.
    if (double(wrong) >= 0.001 * double(imageVsTruth.total)) {
        p.rightWhereFloatWrong = double(mended) / double(wrong);
        // Earned on top of an image that earns its points: an empty image is "right" wherever
        // float draws the sphere a pixel too wide, and must not earn a bonus for it.
        p.bonus = rubric.stabilityBonus * p.rightWhereFloatWrong * (points > 0 ? p.score / points : 0);
    }
    return p;
}

}  // namespace rt::grading
