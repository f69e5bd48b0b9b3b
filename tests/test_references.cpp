// reference_images/ holds the solution's renders: a fresh render must match them.
//
// The tolerance: every channel within 1/255 of the committed PNG, except at most 0.05% of the
// pixels (131 of 512 x 512). A render on the same machine and compiler is bit-exact; another
// compiler or CPU may round a product differently (contraction into FMA, another libm's tan),
// which moves a value across an 8-bit rounding boundary (1/255), or flips a few silhouette pixels
// whose rays graze an edge — and the precision scenes are made of such pixels. A wrong change to
// the solution, the camera or the shading moves far more than that.
#include "catch_compat.hpp"

#include <cmath>
#include <filesystem>

#include "rt/image_io.hpp"
#include "rt/schedule.hpp"
#include "rt/trace.hpp"
#include "scene_files.hpp"

using namespace rt;

TEST_CASE("References, a fresh render of every scene matches reference_images/", "[references]")
{
    for (const std::string& path : rt::test::fixedScenes()) {
        const Scene scene = loadScene(path);
        const std::string reference = rt::test::sourcePath("reference_images/" + scene.name + ".png");
        INFO(path << " against " << reference << " (./rt references regenerates them)");
        REQUIRE(std::filesystem::exists(reference));
        const Image expected = readImage(reference);
        REQUIRE(expected.width() == scene.width);
        REQUIRE(expected.height() == scene.height);

        Image image(scene.width, scene.height);
        forEachBand(scene.height, {}, [&](int b, int e) { render(scene, image, b, e); });
        std::size_t off = 0;
        float worst = 0;
        for (std::size_t i = 0; i < image.pixels().size(); ++i) {
            float d = 0;
            for (int c = 0; c < 3; ++c) {
                const float v = std::round(std::clamp(image.pixels()[i][c], 0.0f, 1.0f) * 255.0f) / 255.0f;
                d = std::max(d, std::abs(v - expected.pixels()[i][c]));
            }
            worst = std::max(worst, d);
            off += d > 1.0f / 255 + 1e-6f;
        }
        INFO(off << " pixels differ by more than 1/255 (largest difference " << worst * 255 << "/255)");
        CHECK(off <= image.pixels().size() / 2000);
    }
}
