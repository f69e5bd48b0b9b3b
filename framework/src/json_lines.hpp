#pragma once
// The scene loader's JSON reader: one pass over the text with a stack of its own, so that its
// time is linear in the text and its call stack constant whatever the nesting. Every value keeps
// the byte offset where it starts, so that a message can name its line. The elements of the large
// top-level arrays (a scene's spheres) are handed over one at a time as they complete and then
// dropped: a scene of a million spheres never exists as a tree.
#include <cstddef>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rt::detail {

enum class JsonKind : unsigned char { Null, Boolean, Number, String, Array, Object };

inline constexpr std::size_t kNoOffset = std::size_t(-1);

// One value. A container is followed by the nodes of its elements or members, in document order.
struct JsonNode {
    JsonKind kind = JsonKind::Null;
    bool integer = false;           // a Number written without fraction or exponent
    bool boolean = false;
    std::size_t keyAt = kNoOffset;  // a member of an object: where its key starts
    std::size_t at = 0;             // where the value starts in the text
    std::size_t size = 0;           // how many bytes of the text it spans
    std::size_t end = 0;            // the index one past the last node of its subtree
    double number = 0;
    std::string key;                // a member of an object: its name, unescaped
    std::string string;             // a String: its value, unescaped
};

// A value of a node list; cheap to copy, valid while the list is.
class JsonValue {
public:
    JsonValue(const std::vector<JsonNode>& nodes, std::size_t index) : nodes_(&nodes), index_(index) {}

    const JsonNode& node() const { return (*nodes_)[index_]; }
    JsonKind kind() const { return node().kind; }
    bool isObject() const { return kind() == JsonKind::Object; }
    bool isArray() const { return kind() == JsonKind::Array; }
    bool isNumber() const { return kind() == JsonKind::Number; }
    bool isString() const { return kind() == JsonKind::String; }
    double number() const { return node().number; }
    const std::string& string() const { return node().string; }
    const std::string& key() const { return node().key; }
    // Where a message about this value points: its key for a member of an object.
    std::size_t where() const { return node().keyAt != kNoOffset ? node().keyAt : node().at; }

    // The elements of an array or the members of an object, in order.
    class Iterator {
    public:
        Iterator(const std::vector<JsonNode>* nodes, std::size_t i) : nodes_(nodes), i_(i) {}
        JsonValue operator*() const { return {*nodes_, i_}; }
        Iterator& operator++() { i_ = (*nodes_)[i_].end; return *this; }
        bool operator!=(const Iterator& o) const { return i_ != o.i_; }
    private:
        const std::vector<JsonNode>* nodes_;
        std::size_t i_;
    };
    Iterator begin() const { return {nodes_, index_ + 1}; }
    Iterator end() const { return {nodes_, node().end}; }

    std::size_t size() const;
    JsonValue operator[](std::size_t i) const;         // precondition: i < size()
    std::optional<JsonValue> find(std::string_view key) const;  // the first member named key

private:
    const std::vector<JsonNode>* nodes_;
    std::size_t index_;
};

struct JsonReadOptions {
    std::vector<std::string> keys;      // the names allowed at the top level, each at most once
    std::vector<std::string> streamed;  // top-level arrays handed to `element` one element at a time
    int maxDepth = 64;                  // arrays and objects nested in each other, the top level included
    std::size_t maxEntryValues = 256;   // values in one top-level member or one streamed element
    std::string numberRange = "a finite number";  // "expected ..., got 1e400" for a number out of range
    // Called with the index into `streamed`, the element's index and the element, once it is complete.
    std::function<void(std::size_t array, std::size_t index, const JsonValue& element)> element;
};

// Input that readJson refuses. offset: where; field: the value concerned ("spheres[0].radius",
// empty where none); column: whether the column matters (not valid JSON, nesting too deep).
class JsonError : public std::runtime_error {
public:
    JsonError(std::size_t at, std::string name, bool withColumn, const std::string& message)
        : std::runtime_error(message), offset(at), field(std::move(name)), column(withColumn) {}
    std::size_t offset;
    std::string field;
    bool column;
};

// Reads a JSON text whose top level is an object, in one pass. Returns its nodes, the top-level
// object first; a streamed array is among its members, empty. Throws JsonError, and lets what
// `element` throws pass through.
std::vector<JsonNode> readJson(std::string_view text, const JsonReadOptions& options);

// Whether a decimal number that does not fit a double ([-]digits[.digits][e[+-]digits]) is too
// large rather than too small.
bool decimalOverflows(std::string_view number);

// The 1-based line and column (in bytes) of a byte offset.
std::pair<int, int> lineColumn(std::string_view text, std::size_t offset);

// A value as written, without the white space outside strings, cut to about `limit` characters.
std::string compactText(std::string_view text, const JsonNode& node, std::size_t limit = 40);

}  // namespace rt::detail
