// The image comparison the scores rest on: what it forgives and what it does not.
#include "catch_compat.hpp"
#include <cmath>

#include "compare.hpp"

using rt::Color;
using rt::Image;
using rt::grading::compareImages;

namespace {

// A disc of radius r at (cx, cy) on a dark background.
Image disc(int size, double cx, double cy, double r, Color color = Color(0.9f, 0.3f, 0.2f))
{
    Image image(size, size, Color(0.1f));
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            if (std::hypot(x - cx, y - cy) <= r) image.setPixel(x, y, color);
    return image;
}

}  // namespace

TEST_CASE("compareImages: identical images have no differing pixel", "[compare]")
{
    const Image a = disc(64, 32, 32, 10);
    const auto c = compareImages(a, a, 0.02f);
    CHECK(c.sizesMatch);
    CHECK(c.differing == 0);
    CHECK(c.fraction() == 0);
}

TEST_CASE("compareImages: a silhouette moved by one pixel is forgiven", "[compare]")
{
    const auto c = compareImages(disc(64, 33, 32, 10), disc(64, 32, 32, 10), 0.02f);
    CHECK(c.differing == 0);
    CHECK(c.forgiven > 0);
}

TEST_CASE("compareImages: a silhouette moved by three pixels is not", "[compare]")
{
    const auto c = compareImages(disc(64, 35, 32, 10), disc(64, 32, 32, 10), 0.02f);
    CHECK(c.differing > 20);
}

TEST_CASE("compareImages: a wrong colour differs everywhere inside", "[compare]")
{
    const auto c = compareImages(disc(64, 32, 32, 10, Color(0.2f, 0.3f, 0.9f)), disc(64, 32, 32, 10), 0.02f);
    CHECK(c.differing > 250);
}

TEST_CASE("compareImages: a missing thin object is not forgiven", "[compare]")
{
    Image truth(64, 64, Color(0.1f));
    for (int y = 0; y < 64; ++y) truth.setPixel(20, y, Color(1.0f));  // a one-pixel line
    const auto c = compareImages(Image(64, 64, Color(0.1f)), truth, 0.02f);
    CHECK(c.differing == 64);
}

TEST_CASE("compareImages: NaN and infinite pixels always differ", "[compare]")
{
    Image image = disc(16, 8, 8, 4);
    image.setPixel(3, 3, Color(NAN, 0, 0));
    image.setPixel(4, 3, Color(INFINITY, 0, 0));
    const auto c = compareImages(image, disc(16, 8, 8, 4), 0.02f);
    CHECK(c.nonFinite == 2);
    CHECK(c.differing == 2);
}

TEST_CASE("compareImages: images of different sizes differ entirely", "[compare]")
{
    const auto c = compareImages(Image(32, 32), Image(64, 64), 0.02f);
    CHECK_FALSE(c.sizesMatch);
    CHECK(c.fraction() == 1.0);
}

TEST_CASE("pixelVerdict: each pixel's verdict is compareImages's, whichever image comes first", "[compare]")
{
    // The diagnosis judges a submission against a mistake pixel by pixel, and where the submission
    // is the solution it takes the mistake's verdict against the solution instead.
    Image a = disc(48, 24, 24, 9), b = disc(48, 25, 23, 9, Color(0.9f, 0.32f, 0.2f));
    for (int x = 0; x < 48; ++x) b.setPixel(x, 40, Color(1.0f));  // a line only b has
    a.setPixel(10, 10, Color(NAN, 0, 0));
    b.setPixel(30, 12, Color(INFINITY, 0, 0));
    a.setPixel(0, 0, Color(0.5f));  // a corner: a neighbourhood cut by the edges
    const auto ab = compareImages(a, b, 0.02f), ba = compareImages(b, a, 0.02f);
    int checked[3] = {0, 0, 0};
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x) {
            const std::size_t i = std::size_t(y) * 48 + std::size_t(x);
            const rt::grading::PixelVerdict v = rt::grading::pixelVerdict(a, b, x, y, 0.02f);
            CHECK(v == ab.mask[i]);
            CHECK(v == ba.mask[i]);
            CHECK(v == rt::grading::pixelVerdict(b, a, x, y, 0.02f));
            ++checked[std::size_t(v)];
        }
    CHECK(checked[1] > 0);  // forgiven pixels (the moved silhouette)
    CHECK(checked[2] > 0);  // differing ones (the line, NaN, infinity)
}
