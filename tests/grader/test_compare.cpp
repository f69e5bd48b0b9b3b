// The image comparison the scores rest on: what it forgives and what it does not.
#include <catch2/catch.hpp>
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

TEST_CASE("agreement: a submission equal to a mistake agrees with it on every pixel that differs", "[compare]")
{
    const Image truth = disc(64, 32, 32, 10), mistake = disc(64, 32, 32, 14);
    const auto subVsTruth = compareImages(mistake, truth, 0.02f);
    long relevant = 0;
    CHECK(rt::grading::agreement(subVsTruth, subVsTruth, compareImages(mistake, mistake, 0.02f), relevant) == 1.0);
    CHECK(relevant > 0);
    const auto other = compareImages(disc(64, 20, 32, 10), truth, 0.02f);
    CHECK(rt::grading::agreement(other, subVsTruth, compareImages(disc(64, 20, 32, 10), mistake, 0.02f), relevant) < 0.5);
}
