#pragma once
// A GL program of one vertex and one fragment shader, for the canvas and the interface's drawing
// alike. Needs a current GL 3.3 core context with glad loaded.
#include <string>

namespace rt::preview {

// Compiles both shaders and links them. Throws std::runtime_error naming `what` ("the
// preview's shader") with the compiler's log when a shader does not compile or the program does
// not link.
unsigned linkProgram(const char* vertexSource, const char* fragmentSource, const std::string& what);

}  // namespace rt::preview
