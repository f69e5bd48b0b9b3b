#include "gl_program.hpp"

#include <stdexcept>

#include <glad/gl.h>

namespace rt::preview {

namespace {

// Throws `message` and the object's log, after deleting the object, unless its `status` is set:
// for a shader (glGetShaderiv, ...) and a program (glGetProgramiv, ...) alike.
void require(GLuint object, GLenum status, PFNGLGETSHADERIVPROC getIv, PFNGLGETSHADERINFOLOGPROC getLog,
             PFNGLDELETESHADERPROC remove, const std::string& message)
{
    GLint ok = 0;
    getIv(object, status, &ok);
    if (ok) return;
    char log[2048] = "";
    getLog(object, sizeof log, nullptr, log);
    remove(object);
    throw std::runtime_error(message + ": " + log);
}

GLuint compile(GLenum type, const char* source, const std::string& what)
{
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    require(shader, GL_COMPILE_STATUS, glGetShaderiv, glGetShaderInfoLog, glDeleteShader, what + " does not compile");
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
    require(program, GL_LINK_STATUS, glGetProgramiv, glGetProgramInfoLog, glDeleteProgram, what + " program does not link");
    return program;
}

}  // namespace rt::preview
