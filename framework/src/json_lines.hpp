#pragma once
// Where each value of a JSON text starts, so that the scene loader can name the line of a
// wrong value. nlohmann::json keeps no positions; this walks the (already validated) text once.
#include <string>
#include <unordered_map>

namespace rt::detail {

// Maps a JSON pointer ("/spheres/0/radius"; "" for the root) to the 1-based line where that
// value starts. For a key of an object the line is the key's. Precondition: text is valid JSON.
std::unordered_map<std::string, int> jsonLines(const std::string& text);

// The 1-based line and column of a byte offset.
std::pair<int, int> lineColumn(const std::string& text, std::size_t offset);

}  // namespace rt::detail
