#pragma once
// Comparing two float images the way the grader scores them (docs/grading.md, "Images"): the
// grader, its self-tests and the preview's heat maps all count with this code.
//
// A pixel differs when some channel is off by more than the threshold AND no pixel of the 3x3
// neighbourhood in the other image is within the threshold of it, checked both ways: a
// silhouette moved by one pixel is forgiven, a wrong colour, a missing object or a wrong depth
// order is not. A NaN or infinite pixel always differs. Sizes are checked first.
#include <cstdint>
#include <vector>

#include "rt/image.hpp"

namespace rt::grading {

// What the comparison says of one pixel. Stored a byte each (a verdicts file of the grader's cache
// holds them as such).
enum class PixelVerdict : std::uint8_t { Same = 0, Forgiven = 1, Differs = 2 };

struct Comparison {
    bool sizesMatch = false;
    long differing = 0;  // pixels
    long forgiven = 0;   // over the threshold, but matched by a neighbour
    long nonFinite = 0;  // NaN or infinity in the first image
    long total = 0;
    double maxDifference = 0;  // the largest channel difference, before forgiveness
    std::vector<PixelVerdict> mask;  // per pixel

    double fraction() const { return total > 0 ? double(differing) / double(total) : 1.0; }
};

Comparison compareImages(const Image& image, const Image& truth, float threshold);

// One pixel of compareImages's mask, which depends on the two images' 3x3 neighbourhoods of it
// alone. The same either way round: pixelVerdict(a, b) == pixelVerdict(b, a).
PixelVerdict pixelVerdict(const Image& image, const Image& truth, int x, int y, float threshold);

// Whether a colour is something other than the background (some channel off by more than threshold).
bool offBackground(Color c, Color background, float threshold);

// The pixels where either image shows something other than the background (within threshold).
long foreground(const Image& a, const Image& b, Color background, float threshold);

// The share of the scene's object pixels that differ, as a scene's image is scored: differing
// pixels over the foreground, with a floor of 1% of the image.
double objectFraction(const Comparison& c, const Image& image, const Image& truth, Color background, float threshold);

// A share of failures scored linearly: full points up to fullAt, none from zeroFrom.
struct Band {
    double fullAt = 0, zeroFrom = 0;
    double score(double share, double points) const;
};

// The truth in dim grey, forgiven pixels in blue, differing pixels from red to yellow by how far off.
Image heatMap(const Image& truth, const Comparison& comparison, const Image& image);

}  // namespace rt::grading
