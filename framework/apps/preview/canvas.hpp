#pragma once
// The preview's drawing, shared by the window and --headless: float textures of the rendered
// images, drawn 1:1 with nearest filtering, or the heat map of two of them.
#include <array>

#include "rt/image.hpp"

namespace rt::preview {

enum class Slot { Tree = 0, Solution = 1, Reference = 2 };

class Canvas {
public:
    // Needs a current GL 3.3 core context with glad loaded.
    Canvas();
    ~Canvas();
    Canvas(const Canvas&) = delete;
    Canvas& operator=(const Canvas&) = delete;

    // Gives the slot a texture of the image's size (when it differs) and uploads rows [rowBegin, rowEnd).
    void upload(Slot slot, const Image& image, int rowBegin, int rowEnd);
    void upload(Slot slot, const Image& image) { upload(slot, image, 0, image.height()); }
    bool has(Slot slot) const { return textures_[int(slot)].width > 0; }

    // Draws into the width x height image area at the top left of a framebuffer of framebufferHeight
    // rows: slot a as it is, or with heat on, the heat map of |a - b| in 8-bit levels
    // (black: equal; dark red: one level; yellow to white: far apart).
    void draw(int width, int height, int framebufferHeight, Slot a, bool heat = false, Slot b = Slot::Solution);

    // The image area as the framebuffer holds it (8 bits per channel), row 0 at the top.
    Image readBack(int width, int height, int framebufferHeight) const;

private:
    struct Texture {
        unsigned id = 0;
        int width = 0, height = 0;
    };
    std::array<Texture, 3> textures_{};
    unsigned program_ = 0, vertexArray_ = 0;
    int heatLocation_ = -1;
};

}  // namespace rt::preview
