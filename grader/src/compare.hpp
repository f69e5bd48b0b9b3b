#pragma once
// The grader's images: the comparison shared with the preview (rt/compare.hpp, the framework's
// rt::compare) and the raw image a worker writes.
#include <string>

#include "rt/compare.hpp"
#include "rt/image.hpp"

namespace rt::grading {

// The raw image a worker writes (worker_protocol.hpp); throws std::runtime_error with the cause.
// With owner >= 0 the file must be a plain file of that uid (not a link to something else).
Image readWorkerImage(const std::string& path, int expectedWidth, int expectedHeight, int owner = -1);

}  // namespace rt::grading
