#include "rt/compare.hpp"

#include <algorithm>
#include <cmath>

namespace rt::grading {

namespace {

bool finite(Color c) { return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b); }

float channelDifference(Color a, Color b)
{
    const float d = std::max({std::fabs(a.r - b.r), std::fabs(a.g - b.g), std::fabs(a.b - b.b)});
    return std::isnan(d) ? INFINITY : d;
}

// Does some pixel of the 3x3 neighbourhood of (x, y) in `other` match `c` within the threshold?
bool neighbourMatches(const Image& other, int x, int y, Color c, float threshold)
{
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= other.width() || ny >= other.height()) continue;
            if (channelDifference(c, other.pixel(nx, ny)) <= threshold) return true;
        }
    return false;
}

// A pixel's verdict, its largest channel difference in `d`, and whether the first image's pixel
// is NaN or infinite.
inline PixelVerdict verdictAt(const Image& image, const Image& truth, int x, int y, float threshold, float& d,
                              bool& nonFinite)
{
    const Color a = image.pixel(x, y), b = truth.pixel(x, y);
    nonFinite = !finite(a);
    if (nonFinite) {
        d = INFINITY;
        return PixelVerdict::Differs;
    }
    d = channelDifference(a, b);
    if (d <= threshold) return PixelVerdict::Same;
    return neighbourMatches(truth, x, y, a, threshold) && neighbourMatches(image, x, y, b, threshold) ? PixelVerdict::Forgiven
                                                                                                    : PixelVerdict::Differs;
}

}  // namespace

PixelVerdict pixelVerdict(const Image& image, const Image& truth, int x, int y, float threshold)
{
    float d = 0;
    bool nonFinite = false;
    return verdictAt(image, truth, x, y, threshold, d, nonFinite);
}

Comparison compareImages(const Image& image, const Image& truth, float threshold)
{
    Comparison result;
    result.sizesMatch = image.width() == truth.width() && image.height() == truth.height();
    result.total = long(truth.width()) * long(truth.height());
    if (!result.sizesMatch) {
        result.differing = result.total;
        return result;
    }
    result.mask.assign(std::size_t(result.total), PixelVerdict::Same);
    for (int y = 0; y < truth.height(); ++y)
        for (int x = 0; x < truth.width(); ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(truth.width()) + std::size_t(x);
            float d = 0;
            bool nonFinite = false;
            const PixelVerdict v = verdictAt(image, truth, x, y, threshold, d, nonFinite);
            result.maxDifference = std::max(result.maxDifference, double(d));
            if (nonFinite) ++result.nonFinite;
            if (v == PixelVerdict::Forgiven) ++result.forgiven;
            if (v == PixelVerdict::Differs) ++result.differing;
            result.mask[i] = v;
        }
    return result;
}

bool offBackground(Color c, Color background, float threshold)
{
    return !(std::fabs(c.r - background.r) <= threshold && std::fabs(c.g - background.g) <= threshold &&
             std::fabs(c.b - background.b) <= threshold);
}

// Foreground: the pixels where either image shows something other than the background.
long foreground(const Image& a, const Image& b, Color background, float threshold)
{
    long n = 0;
    for (std::size_t i = 0; i < a.pixels().size() && i < b.pixels().size(); ++i)
        if (offBackground(a.pixels()[i], background, threshold) || offBackground(b.pixels()[i], background, threshold)) ++n;
    return n;
}

// The share of the scene's object pixels that differ: a small object missing costs as much as a
// large one (a floor of 1% of the image keeps a few stray pixels from counting for everything).
double objectFraction(const Comparison& c, const Image& image, const Image& truth, Color background, float threshold)
{
    if (!c.sizesMatch) return 1;
    const long fg = foreground(image, truth, background, threshold);
    const double denominator = std::max(double(fg), 0.01 * double(c.total));
    return std::min(1.0, double(c.differing) / denominator);
}

double Band::score(double share, double points) const
{
    if (share <= fullAt) return points;
    if (share >= zeroFrom) return 0;
    return points * (zeroFrom - share) / (zeroFrom - fullAt);
}

Image heatMap(const Image& truth, const Comparison& comparison, const Image& image)
{
    Image map(truth.width(), truth.height());
    if (!comparison.sizesMatch) return Image(truth.width(), truth.height(), Color(1, 0, 0.6f));
    for (int y = 0; y < truth.height(); ++y)
        for (int x = 0; x < truth.width(); ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(truth.width()) + std::size_t(x);
            const Color t = truth.pixel(x, y);
            const float grey = 0.25f * std::clamp((t.r + t.g + t.b) / 3.0f, 0.0f, 1.0f);
            Color c(grey);
            if (comparison.mask[i] == PixelVerdict::Forgiven) c = Color(0.1f, 0.3f, 0.9f);
            if (comparison.mask[i] == PixelVerdict::Differs) {
                const float d = std::min(1.0f, channelDifference(image.pixel(x, y), t));
                c = Color(1.0f, d, 0.0f);  // red when barely off, yellow when far off (or NaN)
            }
            map.setPixel(x, y, c);
        }
    return map;
}

}  // namespace rt::grading
