// The only file of the kit that includes OpenImageIO. Written against the API of OpenImageIO 2.2,
// which is what Ubuntu 22.04 (Gradescope's image) ships.
#include "rt/image_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <system_error>
#include <unistd.h>

#include <OpenImageIO/imageio.h>

namespace rt {

namespace {

namespace fs = std::filesystem;

std::string lowerExtension(const std::string& path)
{
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

}  // namespace

void writeImage(const std::string& path, const Image& image)
{
    const std::string ext = lowerExtension(path);
    const bool png = ext == ".png";
    if (!png && ext != ".exr") throw ImageError(path + ": unknown image type '" + ext + "' (expected .png or .exr)");
    if (image.width() <= 0 || image.height() <= 0) throw ImageError(path + ": the image is empty");

    const fs::path target(path);
    std::error_code dirError;
    const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    if (!fs::is_directory(folder, dirError))
        throw ImageError(path + ": cannot write the image: the folder " + folder.string() + " does not exist");
    const fs::path temp = target.parent_path() / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) + ext);

    using OIIO::TypeDesc;
    auto out = OIIO::ImageOutput::create(temp.string());
    if (!out) throw ImageError(path + ": cannot write images of type '" + ext + "': " + OIIO::geterror());
    OIIO::ImageSpec spec(image.width(), image.height(), 3, png ? TypeDesc::UINT8 : TypeDesc::FLOAT);
    // zlib level 3 rather than 6: a rendered image writes in two thirds of the time, for files
    // about a third larger (the grader writes three images a scene).
    if (png) spec.attribute("png:compressionLevel", 3);
    bool ok = out->open(temp.string(), spec);
    if (ok) {
        if (png) {
            // Linear values straight to 8 bits (no gamma): the grader compares these numbers.
            std::vector<std::uint8_t> bytes(image.pixels().size() * 3);
            for (std::size_t i = 0; i < image.pixels().size(); ++i)
                for (int c = 0; c < 3; ++c) {
                    const float v = image.pixels()[i][c];
                    const float clamped = std::isnan(v) ? 0.0f : std::clamp(v, 0.0f, 1.0f);
                    bytes[3 * i + std::size_t(c)] = std::uint8_t(std::lround(clamped * 255.0f));
                }
            ok = out->write_image(TypeDesc::UINT8, bytes.data());
        } else {
            ok = out->write_image(TypeDesc::FLOAT, image.pixels().data());
        }
    }
    const std::string error = ok ? std::string() : out->geterror();
    ok = out->close() && ok;
    std::error_code ec;
    if (!ok) {
        fs::remove(temp, ec);
        throw ImageError(path + ": cannot write the image: " + (error.empty() ? std::string("unknown error") : error));
    }
    fs::rename(temp, target, ec);
    if (ec) {
        fs::remove(temp, ec);
        throw ImageError(path + ": cannot write the image: " + ec.message());
    }
}

Image readImage(const std::string& path)
{
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        std::string why = OIIO::geterror();
        if (why.empty()) why = "cannot open";
        throw ImageError(path + ": cannot read the image: " + why);
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1)
        throw ImageError(path + ": expected a 2D image");
    const int channels = spec.nchannels;
    std::vector<float> data(std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(channels));
    if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, data.data())) throw ImageError(path + ": cannot read the image: " + in->geterror());
    in->close();

    Image image(spec.width, spec.height);
    for (std::size_t i = 0; i < image.pixels().size(); ++i) {
        const float* px = &data[i * std::size_t(channels)];
        image.pixels()[i] = channels >= 3 ? Color(px[0], px[1], px[2]) : Color(px[0]);
    }
    return image;
}

}  // namespace rt
