#include "rt/scene.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <tiny_obj_loader.h>

#include "json_lines.hpp"

namespace rt {

std::size_t Scene::triangleCount() const
{
    std::size_t n = triangles.size();
    for (const Mesh& m : meshes) n += m.triangles.size();
    return n;
}

namespace {

using detail::JsonValue;
namespace fs = std::filesystem;

constexpr const char* kPrecision = std::is_same_v<real, float> ? "float" : "double";

// 3.4e38, not 3.4e+38: the way a scene file would write it.
std::string shortNumber(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1e", v);
    std::string s = buf;
    if (const auto e = s.find("e+"); e != std::string::npos) s.erase(e + 1, 1);
    return s;
}

// "a finite number in float (magnitude at most 3.4e38)": what every number of a scene must be.
const std::string& numberRange()
{
    static const std::string text = std::string("a finite number in ") + kPrecision + " (magnitude at most " +
                                    shortNumber(double(std::numeric_limits<real>::max())) + ")";
    return text;
}

bool inRange(double d) { return std::abs(d) <= double(std::numeric_limits<real>::max()); }

// Where a value sits in the scene, as messages name it: spheres[0].center[1]. Built on the
// stack as the reader descends, and written out only for a message.
struct Field {
    const Field* parent = nullptr;
    std::string_view key;  // a member; unused for an element
    std::size_t index = 0;
    bool element = false;

    // Only of a named Field: a child keeps a pointer to its parent.
    Field operator/(std::string_view k) const& { return {this, k, 0, false}; }
    Field operator[](std::size_t i) const& { return {this, {}, i, true}; }
    Field operator/(std::string_view k) const&& = delete;
    Field operator[](std::size_t i) const&& = delete;

    std::string display() const
    {
        std::vector<const Field*> chain;
        for (const Field* f = this; f->parent; f = f->parent) chain.push_back(f);
        std::string out;
        for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
            if ((*it)->element) out += "[" + std::to_string((*it)->index) + "]";
            else out += (out.empty() ? "" : ".") + std::string((*it)->key);
        }
        return out;
    }
};

// Why a file cannot be read, in the words of a message: "no such file", "is a folder".
struct FileError {
    std::string why;
};

std::string kindOf(mode_t mode)
{
    if (S_ISDIR(mode)) return "is a folder";
    if (S_ISCHR(mode) || S_ISBLK(mode)) return "is a device";
    if (S_ISFIFO(mode)) return "is a FIFO";
    if (S_ISSOCK(mode)) return "is a socket";
    return "is not a regular file";
}

// A file's bytes, in memory mapped for them alone, in huge pages where the system grants them: a
// scene of a million spheres is 100 MB, and faulting that in 4 KB pages costs as much as parsing it.
class FileText {
public:
    FileText() = default;
    FileText(const FileText&) = delete;
    FileText& operator=(const FileText&) = delete;
    FileText(FileText&& o) noexcept : data_(std::exchange(o.data_, nullptr)), size_(o.size_), capacity_(o.capacity_) {}
    FileText& operator=(FileText&& o) noexcept
    {
        std::swap(data_, o.data_);
        std::swap(size_, o.size_);
        std::swap(capacity_, o.capacity_);
        return *this;
    }
    ~FileText() { release(); }

    std::string_view view() const { return {data_ ? data_ : "", size_}; }

    // Space for n bytes, keeping what is there.
    void reserve(std::size_t n)
    {
        if (n <= capacity_) return;
        void* p = ::mmap(nullptr, n, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (p == MAP_FAILED) throw FileError{"not enough memory to read it"};
        ::madvise(p, n, MADV_HUGEPAGE);
        if (size_ > 0) std::memcpy(p, data_, size_);
        release();
        data_ = static_cast<char*>(p);
        capacity_ = n;
    }
    char* free() { return data_ + size_; }
    std::size_t spare() const { return capacity_ - size_; }
    void grow(std::size_t n) { size_ += n; }

private:
    void release()
    {
        if (data_) ::munmap(data_, capacity_);
        data_ = nullptr;
    }
    char* data_ = nullptr;
    std::size_t size_ = 0, capacity_ = 0;
};

// The contents of a regular file. Anything else is refused by what it is, before it is opened:
// reading a device or a FIFO could block or never end. The opened file is checked again, in case
// the path changed in between. Throws FileError.
FileText readRegularFile(const fs::path& file)
{
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0) throw FileError{errno == ENOENT ? "no such file" : std::strerror(errno)};
    if (!S_ISREG(st.st_mode)) throw FileError{kindOf(st.st_mode)};
    const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) throw FileError{std::strerror(errno)};
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    if (::fstat(fd, &st) != 0) throw FileError{std::strerror(errno)};
    if (!S_ISREG(st.st_mode)) throw FileError{kindOf(st.st_mode)};

    FileText text;
    text.reserve(std::size_t(st.st_size) + 1);
    for (;;) {
        if (text.spare() == 0) text.reserve(2 * text.view().size());  // the file grew while being read
        const ssize_t n = ::read(fd, text.free(), text.spare());
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw FileError{std::strerror(errno)};
        if (n == 0) break;
        text.grow(std::size_t(n));
    }
    return text;
}

// Reads one scene document, naming the file, the line and the field in every error.
class Reader {
public:
    Reader(std::string_view text, std::string path) : text_(text), path_(std::move(path)) {}

    const std::string& path() const { return path_; }

    // "file:line" (with ":column" when asked) of a byte offset.
    std::string where(std::size_t offset, bool column = false) const
    {
        const auto [line, col] = detail::lineColumn(text_, offset);
        return path_ + ":" + std::to_string(line) + (column ? ":" + std::to_string(col) : "");
    }

    int line(std::size_t offset) const { return detail::lineColumn(text_, offset).first; }

    [[noreturn]] void fail(std::size_t offset, const std::string& field, const std::string& message) const
    {
        throw SceneError(where(offset) + ": " + (field.empty() ? "" : field + ": ") + message);
    }
    [[noreturn]] void fail(const JsonValue& at, const Field& f, const std::string& message) const
    {
        fail(at.where(), f.display(), message);
    }

    std::string describe(const JsonValue& v) const { return detail::compactText(text_, v.node()); }

    JsonValue member(const JsonValue& obj, const Field& f, const char* key) const
    {
        const auto v = obj.find(key);
        if (!v) fail(obj, f, std::string("missing field \"") + key + "\"");
        return *v;
    }

    // An object whose members are all among `allowed`, each at most once.
    void object(const JsonValue& v, const Field& f, std::initializer_list<const char*> allowed) const
    {
        if (!v.isObject()) fail(v, f, "expected an object, got " + describe(v));
        std::size_t first[8];  // where each allowed field was given; no object of the format allows more
        if (allowed.size() > std::size(first)) throw std::logic_error("Reader::object: too many fields allowed");
        std::fill(std::begin(first), std::end(first), detail::kNoOffset);
        for (const JsonValue m : v) {
            std::size_t k = 0;
            for (const char* a : allowed) {
                if (m.key() == a) break;
                ++k;
            }
            if (k == allowed.size()) {
                std::string list;
                for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
                fail(m, f / m.key(), "unknown field (expected one of: " + list + ")");
            }
            if (first[k] != detail::kNoOffset)
                fail(m, f / m.key(), "duplicate field (first given on line " + std::to_string(line(first[k])) + ")");
            first[k] = m.where();
        }
    }

    real number(const JsonValue& v, const Field& f) const
    {
        if (!v.isNumber()) fail(v, f, "expected a number, got " + describe(v));
        if (!inRange(v.number())) fail(v, f, "expected " + numberRange() + ", got " + describe(v));
        return real(v.number());
    }

    int integer(const JsonValue& v, const Field& f, int lo, int hi) const
    {
        if (!v.isNumber() || !v.node().integer || v.number() < lo || v.number() > hi)
            fail(v, f, "expected a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " +
                           describe(v));
        return int(v.number());
    }

    vec3 vector(const JsonValue& v, const Field& f) const
    {
        if (!v.isArray() || v.size() != 3) fail(v, f, "expected an array of 3 numbers, got " + describe(v));
        vec3 out;
        int i = 0;
        for (const JsonValue x : v) {
            out[i] = number(x, f[std::size_t(i)]);
            ++i;
        }
        return out;
    }

    vec3 color(const JsonValue& v, const Field& f) const
    {
        if (!v.isArray() || v.size() != 3) fail(v, f, "expected a colour [r, g, b] with each in [0, 1], got " + describe(v));
        const vec3 c = vector(v, f);
        for (int i = 0; i < 3; ++i)
            if (c[i] < real(0) || c[i] > real(1))
                fail(v[std::size_t(i)], f[std::size_t(i)], "expected a colour component in [0, 1], got " + describe(v[std::size_t(i)]));
        return c;
    }

    // An optional top-level array; its elements were read as they came.
    void array(const JsonValue& doc, const Field& root, const char* key) const
    {
        const auto v = doc.find(key);
        if (v && !v->isArray()) fail(*v, root / key, "expected an array, got " + describe(*v));
    }

private:
    std::string_view text_;
    std::string path_;
};

bool unitLength(vec3 v) { return std::abs(double(glm::length(v)) - 1.0) <= 1e-3; }

Camera readCamera(const Reader& r, const JsonValue& v, const Field& p)
{
    r.object(v, p, {"eye", "target", "up", "right", "look", "half_angle"});
    const vec3 eye = r.vector(r.member(v, p, "eye"), p / "eye");
    const JsonValue halfAngle = r.member(v, p, "half_angle");
    const real degrees = r.number(halfAngle, p / "half_angle");
    if (!(degrees > real(0) && degrees < real(90)))
        r.fail(halfAngle, p / "half_angle",
               "expected the half-angle field of view in degrees, between 0 and 90 (exclusive), got " + r.describe(halfAngle));
    const real theta = glm::radians(degrees);

    if (const auto target = v.find("target")) {
        // eye, target and up: the slides' basis is derived from them.
        if (v.find("right") || v.find("look")) r.fail(v, p, "give either eye, target and up, or eye, right, up and look, not both");
        const vec3 at = r.vector(*target, p / "target");
        const JsonValue upValue = r.member(v, p, "up");
        const vec3 up = r.vector(upValue, p / "up");
        const vec3 view = at - eye;
        if (!(glm::length(view) > real(0))) r.fail(*target, p / "target", "expected a target different from the eye");
        if (!(glm::length(up) > real(0))) r.fail(upValue, p / "up", "expected a non-zero up vector");
        const double sine = double(glm::length(glm::cross(glm::normalize(view), glm::normalize(up))));
        if (!(sine > 1e-6)) r.fail(upValue, p / "up", "expected an up vector that is not parallel to the view direction");
        return lookAt(eye, at, up, theta);
    }

    Camera cam;
    cam.eye = eye;
    cam.halfAngle = theta;
    for (const auto& [name, w] : {std::pair{"right", &cam.right}, std::pair{"up", &cam.up}, std::pair{"look", &cam.look}}) {
        const JsonValue value = r.member(v, p, name);
        *w = r.vector(value, p / name);
        if (!unitLength(*w)) r.fail(value, p / name, "expected a unit vector (length 1 within 1e-3)");
    }
    const double overlap = std::max({std::abs(double(glm::dot(cam.right, cam.up))), std::abs(double(glm::dot(cam.up, cam.look))),
                                     std::abs(double(glm::dot(cam.look, cam.right)))});
    if (overlap > 1e-3) r.fail(v, p, "expected right, up and look to be perpendicular to each other (within 1e-3)");
    return cam;
}

SceneSphere readSphere(const Reader& r, const JsonValue& v, const Field& p)
{
    r.object(v, p, {"center", "radius", "color"});
    SceneSphere s;
    s.shape.center = r.vector(r.member(v, p, "center"), p / "center");
    const JsonValue radius = r.member(v, p, "radius");
    s.shape.radius = r.number(radius, p / "radius");
    if (!(s.shape.radius > real(0))) r.fail(radius, p / "radius", "expected a number > 0, got " + r.describe(radius));
    // The quadratic's C holds r²: a radius whose square overflows would make the sphere vanish.
    if (!std::isfinite(s.shape.radius * s.shape.radius))
        r.fail(radius, p / "radius",
               std::string("expected a radius whose square is finite in ") + kPrecision + " (at most " +
                   shortNumber(std::sqrt(double(std::numeric_limits<real>::max()))) + "), got " + r.describe(radius));
    s.color = r.color(r.member(v, p, "color"), p / "color");
    return s;
}

SceneTriangle readTriangle(const Reader& r, const JsonValue& v, const Field& p)
{
    r.object(v, p, {"vertices", "color"});
    const JsonValue vs = r.member(v, p, "vertices");
    const Field pv = p / "vertices";
    if (!vs.isArray() || vs.size() != 3)
        r.fail(vs, pv, "expected 3 vertices, each an array of 3 numbers, got " + r.describe(vs));
    SceneTriangle t;
    std::size_t j = 0;
    for (const JsonValue vertex : vs) {
        t.shape.p[j] = r.vector(vertex, pv[j]);
        ++j;
    }
    t.color = r.color(r.member(v, p, "color"), p / "color");
    return t;
}

// A mesh as the scene names it; its file is read once the whole scene has been checked.
struct MeshEntry {
    std::size_t index;     // in meshes[]
    std::size_t fileAt;    // where "file" is, for messages
    std::string file;
    vec3 color;
};

MeshEntry readMeshEntry(const Reader& r, const JsonValue& v, const Field& p, std::size_t index)
{
    r.object(v, p, {"file", "color"});
    const JsonValue f = r.member(v, p, "file");
    if (!f.isString() || f.string().empty()) r.fail(f, p / "file", "expected the path of an OBJ file, got " + r.describe(f));
    return {index, f.where(), f.string(), r.color(r.member(v, p, "color"), p / "color")};
}

// Every vertex line of an OBJ text must hold three finite numbers: tinyobjloader reads "nan" or
// "inf" as 0 without a word. Returns a message naming the OBJ's line, or nothing.
std::optional<std::string> badVertex(const std::string& obj, const std::string& file)
{
    std::size_t lineNumber = 0, vertex = 0, pos = 0;
    while (pos < obj.size()) {
        std::size_t eol = obj.find('\n', pos);
        if (eol == std::string::npos) eol = obj.size();
        ++lineNumber;
        std::string_view line(obj.data() + pos, eol - pos);
        pos = eol + 1;
        const std::size_t start = line.find_first_not_of(" \t");
        if (start == std::string_view::npos || line.size() < start + 2 || line[start] != 'v' ||
            (line[start + 1] != ' ' && line[start + 1] != '\t'))
            continue;
        ++vertex;
        line.remove_prefix(start + 1);
        const auto where = [&] { return "mesh " + file + ":" + std::to_string(lineNumber) + ": vertex " + std::to_string(vertex); };
        for (int axis = 0; axis < 3; ++axis) {
            const std::size_t b = line.find_first_not_of(" \t\r");
            if (b == std::string_view::npos) return where() + ": expected 3 coordinates, got " + std::to_string(axis);
            line.remove_prefix(b);
            const std::string_view token = line.substr(0, line.find_first_of(" \t\r"));
            line.remove_prefix(token.size());
            std::string_view digits = token;
            if (!digits.empty() && digits[0] == '+') digits.remove_prefix(1);
            double d = 0;
            auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), d);
            if (ec == std::errc::result_out_of_range && !detail::decimalOverflows(digits)) ec = std::errc();  // too small: 0
            if (ec != std::errc() || end != digits.data() + digits.size() || !std::isfinite(d) || !inRange(d))
                return where() + ": expected " + numberRange() + ", got " + std::string(token);
        }
    }
    return std::nullopt;
}

Mesh loadMesh(const Reader& r, const MeshEntry& entry, const fs::path& sceneDir)
{
    const Field root, list = root / "meshes", item = list[entry.index], p = item / "file";
    Mesh mesh;
    mesh.color = entry.color;
    const fs::path file = sceneDir / entry.file;
    mesh.file = file.string();
    auto fail = [&](const std::string& message) { r.fail(entry.fileAt, p.display(), message); };

    std::string text;
    try {
        text = std::string(readRegularFile(file).view());
    } catch (const FileError& e) {
        fail("cannot read mesh " + mesh.file + ": " + e.why);
    }
    if (const auto bad = badVertex(text, mesh.file)) fail(*bad);
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    tinyobj::ObjReader obj;
    // No material text: the kit has no materials, and a mesh must not make the loader open other files.
    if (!obj.ParseFromString(text, "", config)) {
        std::string why = obj.Error();
        while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
        fail("cannot read mesh " + mesh.file + ": " + (why.empty() ? "not an OBJ file" : why));
    }
    const auto& vertices = obj.GetAttrib().vertices;
    const std::size_t vertexCount = vertices.size() / 3;
    for (const auto& shape : obj.GetShapes()) {
        const auto& idx = shape.mesh.indices;
        if (idx.size() % 3 != 0) fail("mesh " + mesh.file + ": faces did not triangulate");
        for (std::size_t k = 0; k + 2 < idx.size(); k += 3) {
            Triangle tri;
            for (int j = 0; j < 3; ++j) {
                const int vi = idx[k + std::size_t(j)].vertex_index;
                if (vi < 0 || std::size_t(vi) >= vertexCount)
                    fail("mesh " + mesh.file + ": face refers to vertex " + std::to_string(vi + 1) + " of " +
                         std::to_string(vertexCount));
                const std::size_t at = 3 * std::size_t(vi);
                tri.p[std::size_t(j)] = vec3(real(vertices[at]), real(vertices[at + 1]), real(vertices[at + 2]));
            }
            mesh.triangles.push_back(tri);
            if (mesh.triangles.size() > kMaxMeshTriangles)
                fail("mesh " + mesh.file + ": more than " + std::to_string(kMaxMeshTriangles) + " triangles");
        }
    }
    if (mesh.triangles.empty()) fail("mesh " + mesh.file + " has no faces");
    mesh.bvh = Bvh(mesh.triangles);
    return mesh;
}

}  // namespace

namespace {

Scene parseText(std::string_view text, const std::string& path)
{
    const Reader r(text, path);
    const Field root;
    Scene scene;
    scene.name = fs::path(path).stem().string();
    std::vector<MeshEntry> meshEntries;

    detail::JsonReadOptions options;
    options.keys = {"description", "image", "camera", "light", "background", "spheres", "triangles", "meshes"};
    options.streamed = {"spheres", "triangles", "meshes"};
    options.numberRange = numberRange();
    options.maxDepth = kMaxNesting;
    options.maxEntryValues = kMaxEntryValues;
    options.element = [&](std::size_t array, std::size_t i, const JsonValue& v) {
        const Field list = root / options.streamed[array], p = list[i];
        if (array == 0) scene.spheres.push_back(readSphere(r, v, p));
        else if (array == 1) scene.triangles.push_back(readTriangle(r, v, p));
        else meshEntries.push_back(readMeshEntry(r, v, p, i));
    };
    std::vector<detail::JsonNode> nodes;
    try {
        nodes = detail::readJson(text, options);
    } catch (const detail::JsonError& e) {
        throw SceneError(r.where(e.offset, e.column) + ": " + (e.field.empty() ? "" : e.field + ": ") + e.what());
    }
    const JsonValue doc(nodes, 0);

    if (const auto d = doc.find("description"); d && !d->isString())
        r.fail(*d, root / "description", "expected a string, got " + r.describe(*d));

    const JsonValue image = r.member(doc, root, "image");
    const Field pi = root / "image";
    r.object(image, pi, {"width", "height"});
    scene.width = r.integer(r.member(image, pi, "width"), pi / "width", 2, kMaxImageSide);
    scene.height = r.integer(r.member(image, pi, "height"), pi / "height", 2, kMaxImageSide);

    scene.camera = readCamera(r, r.member(doc, root, "camera"), root / "camera");

    const JsonValue light = r.member(doc, root, "light");
    const Field pl = root / "light";
    r.object(light, pl, {"position"});
    scene.light.position = r.vector(r.member(light, pl, "position"), pl / "position");

    scene.background = r.color(r.member(doc, root, "background"), root / "background");

    r.array(doc, root, "spheres");
    r.array(doc, root, "triangles");
    r.array(doc, root, "meshes");

    const fs::path sceneDir = fs::path(path).parent_path();
    for (const MeshEntry& m : meshEntries) scene.meshes.push_back(loadMesh(r, m, sceneDir));
    return scene;
}

}  // namespace

Scene parseScene(const std::string& text, const std::string& path) { return parseText(text, path); }

Scene loadScene(const std::string& path)
{
    FileText text;
    try {
        text = readRegularFile(path);
    } catch (const FileError& e) {
        if (e.why.rfind("is ", 0) == 0) throw SceneError(path + ": " + e.why + ", expected a scene file (.json)");
        throw SceneError(path + ": cannot open the scene file (" + e.why + ")");
    }
    return parseText(text.view(), path);
}

}  // namespace rt
