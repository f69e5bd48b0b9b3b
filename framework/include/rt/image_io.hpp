#pragma once
// Image files. The only part of the framework that uses OpenImageIO: link rt::imageio only where
// files are read or written (each process that loads OpenImageIO pays about 0.2 s at start).
#include <stdexcept>
#include <string>

#include "rt/image.hpp"

namespace rt {

class ImageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Writes PNG (8 bits per channel, values clamped to [0, 1] and rounded) or EXR (32-bit float)
// by the file's extension. Writes to a temporary file beside `path` and renames it, so that a
// failed write never leaves a partial image. Throws ImageError.
void writeImage(const std::string& path, const Image& image);

// Reads any format OpenImageIO reads, as float RGB (alpha dropped, grey spread to RGB).
Image readImage(const std::string& path);

}  // namespace rt
