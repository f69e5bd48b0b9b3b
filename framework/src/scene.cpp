#include "rt/scene.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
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

using nlohmann::json;
namespace fs = std::filesystem;

// Reads one scene document, naming the file, the line and the field in every error.
class Reader {
public:
    Reader(const std::string& text, std::string path) : path_(std::move(path)), lines_(detail::jsonLines(text)) {}

    [[noreturn]] void fail(const std::string& pointer, const std::string& message) const
    {
        std::ostringstream out;
        out << path_;
        if (const auto it = lines_.find(pointer); it != lines_.end()) out << ':' << it->second;
        out << ": ";
        if (!pointer.empty()) out << display(pointer) << ": ";
        out << message;
        throw SceneError(out.str());
    }

    static std::string display(const std::string& pointer)
    {
        std::string out;
        std::size_t i = 1;
        while (i <= pointer.size()) {
            const std::size_t j = std::min(pointer.find('/', i), pointer.size());
            const std::string part = pointer.substr(i, j - i);
            const bool index = !part.empty() && part.find_first_not_of("0123456789") == std::string::npos;
            if (index) out += "[" + part + "]";
            else out += (out.empty() ? "" : ".") + part;
            i = j + 1;
        }
        return out;
    }

    static std::string describe(const json& v)
    {
        std::string s = v.dump();
        if (s.size() > 40) s = s.substr(0, 37) + "...";
        return s;
    }

    const json& member(const json& obj, const std::string& pointer, const char* key) const
    {
        const auto it = obj.find(key);
        if (it == obj.end()) fail(pointer, std::string("missing field \"") + key + "\"");
        return *it;
    }

    void object(const json& v, const std::string& pointer, std::initializer_list<const char*> allowed) const
    {
        if (!v.is_object()) fail(pointer, "expected an object, got " + describe(v));
        for (const auto& [key, value] : v.items()) {
            bool known = false;
            for (const char* a : allowed) known = known || key == a;
            if (!known) {
                std::string list;
                for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
                fail(pointer + "/" + key, "unknown field (expected one of: " + list + ")");
            }
        }
    }

    real number(const json& v, const std::string& pointer) const
    {
        if (!v.is_number()) fail(pointer, "expected a number, got " + describe(v));
        const double d = v.get<double>();
        if (!std::isfinite(d)) fail(pointer, "expected a finite number, got " + describe(v));
        return real(d);
    }

    int integer(const json& v, const std::string& pointer, int lo, int hi) const
    {
        if (!v.is_number_integer())
            fail(pointer, "expected a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) +
                              ", got " + describe(v));
        const auto i = v.get<long long>();
        if (i < lo || i > hi)
            fail(pointer, "expected a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) +
                              ", got " + describe(v));
        return int(i);
    }

    vec3 vector(const json& v, const std::string& pointer) const
    {
        if (!v.is_array() || v.size() != 3) fail(pointer, "expected an array of 3 numbers, got " + describe(v));
        vec3 out;
        for (int i = 0; i < 3; ++i) out[i] = number(v[i], pointer + "/" + std::to_string(i));
        return out;
    }

    vec3 color(const json& v, const std::string& pointer) const
    {
        if (!v.is_array() || v.size() != 3) fail(pointer, "expected a colour [r, g, b] with each in [0, 1], got " + describe(v));
        const vec3 c = vector(v, pointer);
        for (int i = 0; i < 3; ++i)
            if (c[i] < real(0) || c[i] > real(1))
                fail(pointer + "/" + std::to_string(i), "expected a colour component in [0, 1], got " + describe(v[i]));
        return c;
    }

    const json& array(const json& obj, const std::string& pointer, const char* key) const
    {
        static const json empty = json::array();
        const auto it = obj.find(key);
        if (it == obj.end()) return empty;
        if (!it->is_array()) fail(pointer + "/" + key, "expected an array, got " + describe(*it));
        return *it;
    }

private:
    std::string path_;
    std::unordered_map<std::string, int> lines_;
};

bool unitLength(vec3 v) { return std::abs(double(glm::length(v)) - 1.0) <= 1e-3; }

Camera readCamera(const Reader& r, const json& v, const std::string& p)
{
    r.object(v, p, {"eye", "target", "up", "right", "look", "half_angle"});
    const vec3 eye = r.vector(r.member(v, p, "eye"), p + "/eye");
    const real degrees = r.number(r.member(v, p, "half_angle"), p + "/half_angle");
    if (!(degrees > real(0) && degrees < real(90)))
        r.fail(p + "/half_angle", "expected the half-angle field of view in degrees, between 0 and 90 (exclusive), got " +
                                     Reader::describe(v["half_angle"]));
    const real theta = glm::radians(degrees);

    if (v.contains("target")) {
        // eye, target and up: the slides' basis is derived from them.
        if (v.contains("right") || v.contains("look"))
            r.fail(p, "give either eye, target and up, or eye, right, up and look, not both");
        const vec3 target = r.vector(v["target"], p + "/target");
        const vec3 up = r.vector(r.member(v, p, "up"), p + "/up");
        const vec3 view = target - eye;
        if (!(glm::length(view) > real(0))) r.fail(p + "/target", "expected a target different from the eye");
        if (!(glm::length(up) > real(0))) r.fail(p + "/up", "expected a non-zero up vector");
        const double sine = double(glm::length(glm::cross(glm::normalize(view), glm::normalize(up))));
        if (!(sine > 1e-6)) r.fail(p + "/up", "expected an up vector that is not parallel to the view direction");
        return lookAt(eye, target, up, theta);
    }

    Camera cam;
    cam.eye = eye;
    cam.right = r.vector(r.member(v, p, "right"), p + "/right");
    cam.up = r.vector(r.member(v, p, "up"), p + "/up");
    cam.look = r.vector(r.member(v, p, "look"), p + "/look");
    cam.halfAngle = theta;
    for (const auto& [name, w] : {std::pair{"right", cam.right}, std::pair{"up", cam.up}, std::pair{"look", cam.look}})
        if (!unitLength(w)) r.fail(p + "/" + name, "expected a unit vector (length 1 within 1e-3)");
    const double overlap = std::max({std::abs(double(glm::dot(cam.right, cam.up))), std::abs(double(glm::dot(cam.up, cam.look))),
                                     std::abs(double(glm::dot(cam.look, cam.right)))});
    if (overlap > 1e-3) r.fail(p, "expected right, up and look to be perpendicular to each other (within 1e-3)");
    return cam;
}

Mesh readMesh(const Reader& r, const json& v, const std::string& p, const fs::path& sceneDir)
{
    r.object(v, p, {"file", "color"});
    const json& f = r.member(v, p, "file");
    if (!f.is_string() || f.get<std::string>().empty()) r.fail(p + "/file", "expected the path of an OBJ file, got " + Reader::describe(f));
    Mesh mesh;
    mesh.color = r.color(r.member(v, p, "color"), p + "/color");
    const fs::path file = sceneDir / f.get<std::string>();
    mesh.file = file.string();

    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) r.fail(p + "/file", "cannot read mesh " + file.string() + ": no such file");
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    config.mtl_search_path = "";
    tinyobj::ObjReader obj;
    if (!obj.ParseFromFile(file.string(), config)) {
        std::string why = obj.Error();
        while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
        r.fail(p + "/file", "cannot read mesh " + file.string() + ": " + (why.empty() ? "not an OBJ file" : why));
    }
    const auto& vertices = obj.GetAttrib().vertices;
    const std::size_t vertexCount = vertices.size() / 3;
    for (const auto& shape : obj.GetShapes()) {
        const auto& idx = shape.mesh.indices;
        if (idx.size() % 3 != 0) r.fail(p + "/file", "mesh " + file.string() + ": faces did not triangulate");
        for (std::size_t k = 0; k + 2 < idx.size(); k += 3) {
            Triangle tri;
            for (int j = 0; j < 3; ++j) {
                const int vi = idx[k + j].vertex_index;
                if (vi < 0 || std::size_t(vi) >= vertexCount)
                    r.fail(p + "/file", "mesh " + file.string() + ": face refers to vertex " + std::to_string(vi + 1) +
                                            " of " + std::to_string(vertexCount));
                tri.p[j] = vec3(vertices[3 * vi], vertices[3 * vi + 1], vertices[3 * vi + 2]);
                for (int a = 0; a < 3; ++a)
                    if (!std::isfinite(double(tri.p[j][a])))
                        r.fail(p + "/file", "mesh " + file.string() + ": vertex " + std::to_string(vi + 1) + " is not finite");
            }
            mesh.triangles.push_back(tri);
            if (mesh.triangles.size() > kMaxMeshTriangles)
                r.fail(p + "/file", "mesh " + file.string() + ": more than " + std::to_string(kMaxMeshTriangles) + " triangles");
        }
    }
    if (mesh.triangles.empty()) r.fail(p + "/file", "mesh " + file.string() + " has no faces");
    mesh.bvh = Bvh(mesh.triangles);
    return mesh;
}

}  // namespace

Scene parseScene(const std::string& text, const std::string& path)
{
    json doc;
    try {
        doc = json::parse(text);
    } catch (const json::parse_error& e) {
        // nlohmann's message names a byte offset; a person wants the line.
        const auto [line, column] = detail::lineColumn(text, e.byte == 0 ? 0 : e.byte - 1);
        std::string what = e.what();
        if (const auto at = what.find("syntax error"); at != std::string::npos) what = what.substr(at);
        throw SceneError(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": not valid JSON: " + what);
    } catch (const json::exception& e) {
        // A number beyond double's range: nlohmann names the token but not where it is.
        std::string what = e.what();
        if (const auto at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
        throw SceneError(path + ": not a usable number: " + what);
    }
    const Reader r(text, path);
    r.object(doc, "", {"description", "image", "camera", "light", "background", "spheres", "triangles", "meshes"});
    if (doc.contains("description") && !doc["description"].is_string())
        r.fail("/description", "expected a string, got " + Reader::describe(doc["description"]));

    Scene scene;
    scene.name = fs::path(path).stem().string();

    const json& image = r.member(doc, "", "image");
    r.object(image, "/image", {"width", "height"});
    scene.width = r.integer(r.member(image, "/image", "width"), "/image/width", 2, kMaxImageSide);
    scene.height = r.integer(r.member(image, "/image", "height"), "/image/height", 2, kMaxImageSide);

    scene.camera = readCamera(r, r.member(doc, "", "camera"), "/camera");

    const json& light = r.member(doc, "", "light");
    r.object(light, "/light", {"position"});
    scene.light.position = r.vector(r.member(light, "/light", "position"), "/light/position");

    scene.background = r.color(r.member(doc, "", "background"), "/background");

    const json& spheres = r.array(doc, "", "spheres");
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const std::string p = "/spheres/" + std::to_string(i);
        r.object(spheres[i], p, {"center", "radius", "color"});
        SceneSphere s;
        s.shape.center = r.vector(r.member(spheres[i], p, "center"), p + "/center");
        s.shape.radius = r.number(r.member(spheres[i], p, "radius"), p + "/radius");
        if (!(s.shape.radius > real(0)))
            r.fail(p + "/radius", "expected a number > 0, got " + Reader::describe(spheres[i]["radius"]));
        s.color = r.color(r.member(spheres[i], p, "color"), p + "/color");
        scene.spheres.push_back(s);
    }

    const json& triangles = r.array(doc, "", "triangles");
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        const std::string p = "/triangles/" + std::to_string(i);
        r.object(triangles[i], p, {"vertices", "color"});
        const json& vs = r.member(triangles[i], p, "vertices");
        if (!vs.is_array() || vs.size() != 3)
            r.fail(p + "/vertices", "expected 3 vertices, each an array of 3 numbers, got " + Reader::describe(vs));
        SceneTriangle t;
        for (int j = 0; j < 3; ++j) t.shape.p[j] = r.vector(vs[j], p + "/vertices/" + std::to_string(j));
        t.color = r.color(r.member(triangles[i], p, "color"), p + "/color");
        scene.triangles.push_back(t);
    }

    const fs::path sceneDir = fs::path(path).parent_path();
    const json& meshes = r.array(doc, "", "meshes");
    for (std::size_t i = 0; i < meshes.size(); ++i)
        scene.meshes.push_back(readMesh(r, meshes[i], "/meshes/" + std::to_string(i), sceneDir));

    return scene;
}

Scene loadScene(const std::string& path)
{
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw SceneError(path + ": is a folder, expected a scene file (.json)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError(path + ": cannot open the scene file (" + std::string(std::strerror(errno)) + ")");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw SceneError(path + ": cannot read the scene file");
    return parseScene(text.str(), path);
}

}  // namespace rt
