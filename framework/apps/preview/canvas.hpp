#pragma once
// The preview's drawing of images, shared by the window and --headless: float textures of the
// rendered images, drawn with nearest filtering, or the heat map of two of them. Rows that the
// frame on its way has not rendered yet are hatched grey in a heat map (and where an image has
// no pixels at all), so that they never read as "identical".
#include <array>
#include <functional>
#include <vector>

#include "rt/image.hpp"

namespace rt::preview {

enum class Slot { Tree = 0, Solution = 1, Reference = 2 };

class Canvas {
public:
    // Where an image goes: in framebuffer pixels, from the top left.
    struct Area {
        int x = 0, y = 0, width = 0, height = 0;
    };

    // Needs a current GL 3.3 core context with glad loaded.
    Canvas();
    ~Canvas();
    Canvas(const Canvas&) = delete;
    Canvas& operator=(const Canvas&) = delete;

    // Gives the slot a texture of the image's size (when it differs) and uploads rows
    // [rowBegin, rowEnd), which count as rendered from then on.
    void upload(Slot slot, const Image& image, int rowBegin, int rowEnd);
    void upload(Slot slot, const Image& image) { upload(slot, image, 0, image.height()); }
    // Every row of the slot is of an earlier frame now (a new frame has started).
    void markStale(Slot slot);
    // The slot has no pixels at all (a new scene): hatched until its rows come.
    void forget(Slot slot);
    bool has(Slot slot) const { return textures_[int(slot)].width > 0; }

    // Draws into the area of a framebuffer of framebufferHeight rows: slot a as it is, or with
    // heat on, the heat map of the largest channel difference in 8-bit levels (legend():
    // black equal, blue under the grader's threshold, red to yellow to white above it).
    void draw(const Area& area, int framebufferHeight, Slot a, bool heat = false, Slot b = Slot::Solution);

    // Draws through `draw` at 1:1 into a framebuffer object of width x height and reads it
    // back (8 bits per channel): the same pixels in a window and in OSMesa.
    Image offscreen(int width, int height, const std::function<void(const Area&, int)>& draw);

    // The framebuffer's area as it holds it (8 bits per channel), row 0 at the top.
    static Image readBack(const Area& area, int framebufferHeight);

    // The heat map's colour for a difference of `levels` (0..255), as the shader draws it.
    static Color heatColor(int levels);
    static constexpr int kThresholdLevels = 5;  // 0.02 of 255: the grader's pixel threshold

private:
    struct Texture {
        unsigned id = 0, mask = 0;
        int width = 0, height = 0;
        std::vector<unsigned char> rows;  // per row: 0 no pixels, 1 of an earlier frame, 2 of this one
    };
    void uploadMask(Texture& t);
    std::array<Texture, 3> textures_{};
    unsigned program_ = 0, vertexArray_ = 0;
    int heatLocation_ = -1;
};

}  // namespace rt::preview
