// Image files: what is written is read back, and a failed write leaves nothing behind.
#include "catch_compat.hpp"

#include <filesystem>
#include <unistd.h>

#include "rt/image_io.hpp"

using namespace rt;
namespace fs = std::filesystem;

namespace {

fs::path tempDir()
{
    const fs::path p = fs::temp_directory_path() / ("rt-image-test-" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
}

Image gradient()
{
    Image im(7, 5);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) im.setPixel(x, y, Color(x / 6.0f, y / 4.0f, 0.3f));
    return im;
}

}  // namespace

TEST_CASE("ImageIo, EXR keeps floats exactly", "[image]")
{
    const fs::path dir = tempDir();
    const Image im = gradient();
    writeImage((dir / "a.exr").string(), im);
    const Image back = readImage((dir / "a.exr").string());
    CHECK(back.width() == 7);
    CHECK(back.height() == 5);
    CHECK(back.pixels() == im.pixels());
    fs::remove_all(dir);
}

TEST_CASE("ImageIo, PNG rounds to 8 bits, clamps, and keeps row 0 at the top", "[image]")
{
    const fs::path dir = tempDir();
    Image im = gradient();
    im.setPixel(0, 0, Color(2.0f, -1.0f, 0.5f));
    writeImage((dir / "a.png").string(), im);
    const Image back = readImage((dir / "a.png").string());
    REQUIRE(back.width() == 7);
    CHECK(back.pixel(0, 0) == Color(1.0f, 0.0f, 128 / 255.0f));
    for (int y = 0; y < 5; ++y)
        for (int x = 1; x < 7; ++x)
            for (int c = 0; c < 3; ++c) CHECK(std::abs(back.pixel(x, y)[c] - im.pixel(x, y)[c]) <= 0.5f / 255 + 1e-6f);
    fs::remove_all(dir);
}

TEST_CASE("ImageIo, errors name the file and leave nothing half-written", "[image]")
{
    const fs::path dir = tempDir();
    CHECK_THROWS_WITH(writeImage((dir / "a.bmpx").string(), gradient()), Catch::Matchers::Contains("expected .png or .exr"));
    CHECK_THROWS_WITH(writeImage((dir / "missing" / "a.png").string(), gradient()), Catch::Matchers::Contains("missing/a.png"));
    CHECK_THROWS_WITH(readImage((dir / "none.png").string()), Catch::Matchers::Contains("none.png: cannot read"));
    CHECK(fs::is_empty(dir));
    fs::remove_all(dir);
}
