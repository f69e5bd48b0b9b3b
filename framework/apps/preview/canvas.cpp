#include "canvas.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include <glad/gl.h>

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
uniform int heat;
vec3 levels(vec3 c)
{
    // Not floor(x + 0.5): x + 0.5 itself rounds up for the float just below 0.5.
    vec3 x = clamp(c, 0.0, 1.0) * 255.0;
    vec3 f = floor(x);
    return f + vec3(greaterThanEqual(x - f, vec3(0.5)));
}
void main()
{
    vec3 a = texture(imageA, uv).rgb;
    if (heat == 0) {
        fragColor = vec4(levels(a) / 255.0, 1.0);
        return;
    }
    vec3 d = abs(levels(a) - levels(texture(imageB, uv).rgb));
    float n = max(d.r, max(d.g, d.b));
    if (n == 0.0) {
        fragColor = vec4(0.0, 0.0, 0.0, 1.0);
        return;
    }
    // log scale: 1 level -> 0.125, 255 levels -> 1; then the "hot" ramp red, yellow, white.
    float s = log(1.0 + n) / log(256.0);
    fragColor = vec4(clamp(3.0 * s, 0.0, 1.0), clamp(3.0 * s - 1.0, 0.0, 1.0), clamp(3.0 * s - 2.0, 0.0, 1.0), 1.0);
}
)";

unsigned compile(GLenum type, const char* source)
{
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        throw std::runtime_error(std::string("the preview's shader does not compile: ") + log);
    }
    return shader;
}

}  // namespace

Canvas::Canvas()
{
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program_ = glCreateProgram();
    glAttachShader(program_, vs);
    glAttachShader(program_, fs);
    glLinkProgram(program_);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program_, GL_LINK_STATUS, &ok);
    if (!ok) throw std::runtime_error("the preview's shader program does not link");
    glUseProgram(program_);
    glUniform1i(glGetUniformLocation(program_, "imageA"), 0);
    glUniform1i(glGetUniformLocation(program_, "imageB"), 1);
    heatLocation_ = glGetUniformLocation(program_, "heat");
    // A core context draws nothing without a vertex array, even one with no attributes.
    glGenVertexArrays(1, &vertexArray_);
    for (Texture& t : textures_) glGenTextures(1, &t.id);
}

Canvas::~Canvas()
{
    for (Texture& t : textures_) glDeleteTextures(1, &t.id);
    glDeleteVertexArrays(1, &vertexArray_);
    glDeleteProgram(program_);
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
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        rowBegin = 0;
        rowEnd = t.height;
    }
    if (rowEnd <= rowBegin) return;
    const Color* rows = image.pixels().data() + std::size_t(rowBegin) * std::size_t(image.width());
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, rowBegin, t.width, rowEnd - rowBegin, GL_RGB, GL_FLOAT, rows);
}

void Canvas::draw(int width, int height, int framebufferHeight, Slot a, bool heat, Slot b)
{
    // Only a framebuffer taller than the image has a margin to clear: llvmpipe's clear of the
    // whole image costs as much as the draw that covers it anyway.
    if (framebufferHeight > height) {
        glClearColor(0.2f, 0.2f, 0.2f, 1.0f);
        glViewport(0, 0, width, framebufferHeight);
        glClear(GL_COLOR_BUFFER_BIT);
    }
    glViewport(0, framebufferHeight - height, width, height);
    glUseProgram(program_);
    glUniform1i(heatLocation_, heat ? 1 : 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, textures_[int(a)].id);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, textures_[int(heat ? b : a)].id);
    glActiveTexture(GL_TEXTURE0);
    glBindVertexArray(vertexArray_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
}

Image Canvas::readBack(int width, int height, int framebufferHeight) const
{
    std::vector<unsigned char> bytes(std::size_t(width) * std::size_t(height) * 3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glFinish();
    glReadPixels(0, framebufferHeight - height, width, height, GL_RGB, GL_UNSIGNED_BYTE, bytes.data());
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

}  // namespace rt::preview
