#include "gl_program.hpp"

#include <stdexcept>

#include <glad/gl.h>

namespace rt::preview {

namespace {

GLuint compile(GLenum type, const char* source, const std::string& what)
{
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        glDeleteShader(shader);
        throw std::runtime_error(what + " does not compile: " + log);
    }
    return shader;
}

}  // namespace

unsigned linkProgram(const char* vertexSource, const char* fragmentSource, const std::string& what)
{
    const GLuint vs = compile(GL_VERTEX_SHADER, vertexSource, what);
    GLuint fs = 0;
    try {
        fs = compile(GL_FRAGMENT_SHADER, fragmentSource, what);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    const GLuint program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048];
        glGetProgramInfoLog(program, sizeof log, nullptr, log);
        glDeleteProgram(program);
        throw std::runtime_error(what + " program does not link: " + log);
    }
    return program;
}

}  // namespace rt::preview
