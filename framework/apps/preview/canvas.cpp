#include "canvas.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <glad/gl.h>

#include "gl_program.hpp"

namespace rt::preview {

namespace {

// One triangle covering the screen; uv runs with the image, row 0 at the top. The uv varying,
// not gl_FragCoord, decides the texel: the same program then samples the same texel in a window,
// in OSMesa's bottom-up buffer and in a framebuffer object.
const char* const kVertexShader = R"(#version 330 core
out vec2 uv;
void main()
{
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    uv = vec2((p.x + 1.0) * 0.5, (1.0 - p.y) * 0.5);
    gl_Position = vec4(p, 0.0, 1.0);
}
)";

// Every colour is rounded to 8 bits exactly as writeImage rounds it (clamp, times 255, round half
// away from zero, as std::lround) before the framebuffer sees it. Left to the framebuffer, the
// rounding of values within a hair of a half level is the driver's: llvmpipe put a few pixels
// per scene one level off the PNG of ./rt render. Given k / 255 it cannot miss, so the window
// shows the very bytes that are graded, and the heat map compares those bytes: a PNG reference
// and a float render of the same pixels are black, and one level of difference shows.
const char* const kFragmentShader = R"(#version 330 core
in vec2 uv;
out vec4 fragColor;
uniform sampler2D imageA;
uniform sampler2D imageB;
uniform sampler2D rowsA;
uniform sampler2D rowsB;
uniform int heat;
vec3 levels(vec3 c)
{
    // Not floor(x + 0.5): x + 0.5 itself rounds up for the float just below 0.5.
    vec3 x = clamp(c, 0.0, 1.0) * 255.0;
    vec3 f = floor(x);
    return f + vec3(greaterThanEqual(x - f, vec3(0.5)));
}
vec4 hatch()
{
    float stripe = mod(floor((gl_FragCoord.x + gl_FragCoord.y) / 6.0), 2.0);
    return vec4(vec3(stripe > 0.5 ? 74.0 : 50.0) / 255.0, 1.0);
}
// 1 to 5 levels (within the grader's threshold of 0.02): blue, brighter with the difference;
// from 6 levels: red to yellow to white on a log scale (white: 255 levels).
vec3 heatColor(float n)
{
    if (n == 0.0) return vec3(0.0);
    if (n <= 5.0) return vec3(0.0, 0.25 + 0.08 * n, 0.55 + 0.09 * n);
    float s = log(n / 5.0) / log(51.0);
    return vec3(0.55 + 0.45 * clamp(3.0 * s, 0.0, 1.0), clamp(3.0 * s - 0.6, 0.0, 1.0), clamp(2.5 * s - 1.5, 0.0, 1.0));
}
void main()
{
    float ra = texture(rowsA, uv).r * 255.0;
    if (heat == 0) {
        fragColor = ra < 0.5 ? hatch() : vec4(levels(texture(imageA, uv).rgb) / 255.0, 1.0);
        return;
    }
    float rb = texture(rowsB, uv).r * 255.0;
    if (ra < 1.5 || rb < 1.5) {
        fragColor = hatch();
        return;
    }
    vec3 d = abs(levels(texture(imageA, uv).rgb) - levels(texture(imageB, uv).rgb));
    fragColor = vec4(floor(heatColor(max(d.r, max(d.g, d.b))) * 255.0 + 0.5) / 255.0, 1.0);
}
)";

// Nearest texels, clamped at the edges: the image's pixels exactly, and its row mask.
void nearestSampling()
{
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

}  // namespace

Canvas::Canvas()
{
    program_ = linkProgram(kVertexShader, kFragmentShader, "the preview's shader");
    glUseProgram(program_);
    glUniform1i(glGetUniformLocation(program_, "imageA"), 0);
    glUniform1i(glGetUniformLocation(program_, "imageB"), 1);
    glUniform1i(glGetUniformLocation(program_, "rowsA"), 2);
    glUniform1i(glGetUniformLocation(program_, "rowsB"), 3);
    heatLocation_ = glGetUniformLocation(program_, "heat");
    // A core context draws nothing without a vertex array, even one with no attributes.
    glGenVertexArrays(1, &vertexArray_);
    for (Texture& t : textures_) {
        glGenTextures(1, &t.id);
        glGenTextures(1, &t.mask);
    }
}

Canvas::~Canvas()
{
    for (Texture& t : textures_) {
        glDeleteTextures(1, &t.id);
        glDeleteTextures(1, &t.mask);
    }
    glDeleteVertexArrays(1, &vertexArray_);
    glDeleteProgram(program_);
}

void Canvas::uploadMask(Texture& t)
{
    glBindTexture(GL_TEXTURE_2D, t.mask);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, 1, std::max(1, t.height), 0, GL_RED, GL_UNSIGNED_BYTE, t.rows.data());
    nearestSampling();
}

void Canvas::forget(Slot slot)
{
    Texture& t = textures_[int(slot)];
    t.rows.assign(t.rows.size(), 0);
    uploadMask(t);
}

void Canvas::markStale(Slot slot)
{
    Texture& t = textures_[int(slot)];
    for (unsigned char& r : t.rows) r = r ? 1 : 0;
    uploadMask(t);
}

void Canvas::upload(Slot slot, const Image& image, int rowBegin, int rowEnd)
{
    Texture& t = textures_[int(slot)];
    glBindTexture(GL_TEXTURE_2D, t.id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (t.width != image.width() || t.height != image.height()) {
        t.width = image.width();
        t.height = image.height();
        // Float texels keep the render's values until the framebuffer rounds them, once, as
        // the window shows them.
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, t.width, t.height, 0, GL_RGB, GL_FLOAT, nullptr);
        nearestSampling();
        rowBegin = 0;
        rowEnd = t.height;
        // A new size: the rows hold the last frame's pixels rescaled, or none at all.
        const bool any = std::any_of(t.rows.begin(), t.rows.end(), [](unsigned char r) { return r != 0; });
        t.rows.assign(std::size_t(t.height), any ? 1 : 0);
        if (slot == Slot::Reference) t.rows.assign(std::size_t(t.height), 2);
        uploadMask(t);
        glBindTexture(GL_TEXTURE_2D, t.id);
        const Color* all = image.pixels().data();
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, t.width, t.height, GL_RGB, GL_FLOAT, all);
        return;
    }
    if (rowEnd <= rowBegin) return;
    const Color* rows = image.pixels().data() + std::size_t(rowBegin) * std::size_t(image.width());
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, rowBegin, t.width, rowEnd - rowBegin, GL_RGB, GL_FLOAT, rows);
    for (int y = rowBegin; y < rowEnd; ++y) t.rows[std::size_t(y)] = 2;
    uploadMask(t);
}

void Canvas::draw(const Area& area, int framebufferHeight, Slot a, bool heat, Slot b)
{
    glViewport(area.x, framebufferHeight - area.y - area.height, area.width, area.height);
    glUseProgram(program_);
    glUniform1i(heatLocation_, heat ? 1 : 0);
    const Texture& ta = textures_[int(a)];
    const Texture& tb = textures_[int(heat ? b : a)];
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, ta.id);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, tb.id);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, ta.mask);
    glActiveTexture(GL_TEXTURE3);
    glBindTexture(GL_TEXTURE_2D, tb.mask);
    glActiveTexture(GL_TEXTURE0);
    glBindVertexArray(vertexArray_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

Image Canvas::offscreen(int width, int height, const std::function<void(const Area&, int)>& drawInto)
{
    GLuint framebuffer = 0, colour = 0;
    glGenFramebuffers(1, &framebuffer);
    glGenRenderbuffers(1, &colour);
    glBindRenderbuffer(GL_RENDERBUFFER, colour);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("cannot draw off-screen: the framebuffer object is incomplete");
    drawInto(Area{0, 0, width, height}, height);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    Image image = readBack(Area{0, 0, width, height}, height);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteRenderbuffers(1, &colour);
    glDeleteFramebuffers(1, &framebuffer);
    return image;
}

Image Canvas::readBack(const Area& area, int framebufferHeight)
{
    const int width = area.width, height = area.height;
    std::vector<unsigned char> bytes(std::size_t(width) * std::size_t(height) * 3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glFinish();
    glReadPixels(area.x, framebufferHeight - area.y - height, width, height, GL_RGB, GL_UNSIGNED_BYTE, bytes.data());
    // GL's rows run bottom-up; an rt::Image's top-down. Bytes / 255 round back to the same bytes
    // in writeImage, so a PNG of this image holds exactly the framebuffer's values.
    Image image(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const unsigned char* p = &bytes[(std::size_t(height - 1 - y) * std::size_t(width) + std::size_t(x)) * 3];
            image.setPixel(x, y, Color(p[0], p[1], p[2]) / 255.0f);
        }
    return image;
}

Color Canvas::heatColor(int levels)
{
    // The shader's heatColor(), for the legend.
    const float n = float(levels);
    Color c(0);
    if (levels <= 0) return c;
    if (levels <= kThresholdLevels) return Color(0.0f, 0.25f + 0.08f * n, 0.55f + 0.09f * n);
    const float s = std::log(n / 5.0f) / std::log(51.0f);
    return Color(0.55f + 0.45f * std::clamp(3.0f * s, 0.0f, 1.0f), std::clamp(3.0f * s - 0.6f, 0.0f, 1.0f),
                 std::clamp(2.5f * s - 1.5f, 0.0f, 1.0f));
}

}  // namespace rt::preview
