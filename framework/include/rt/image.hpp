#pragma once
// A float RGB image, row 0 at the top, as render() fills it.
#include <cstddef>
#include <vector>

#include "rt/math.hpp"

namespace rt {

class Image {
public:
    Image() = default;
    Image(int width, int height, Color fill = Color(0)) :
        width_(width), height_(height), pixels_(std::size_t(width) * std::size_t(height), fill) {}

    int width() const { return width_; }
    int height() const { return height_; }

    void setPixel(int x, int y, Color c) { pixels_[index(x, y)] = c; }
    Color pixel(int x, int y) const { return pixels_[index(x, y)]; }

    const std::vector<Color>& pixels() const { return pixels_; }
    std::vector<Color>& pixels() { return pixels_; }

private:
    std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(width_) + std::size_t(x); }

    int width_ = 0;
    int height_ = 0;
    std::vector<Color> pixels_;
};

}  // namespace rt
