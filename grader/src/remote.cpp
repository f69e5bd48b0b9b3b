#include "remote.hpp"

#include <cstdio>
#include <cstring>

#include "rt/student.hpp"
#include "vocabulary.hpp"

namespace rt::grading {

namespace {
RemoteTree* gCurrent = nullptr;
}

void setCurrentTree(RemoteTree* tree) { gCurrent = tree; }

std::string hexfloat(double value)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a", value);
    return buf;
}

std::string describeRay(const double* r)
{
    char buf[256];
    std::snprintf(buf, sizeof buf, "s = (%.9g, %.9g, %.9g), v = (%.9g, %.9g, %.9g)", r[0], r[1], r[2], r[3], r[4], r[5]);
    return buf;
}

// How long a fresh process may take to start, on top of its first query's limit.
constexpr double kStartSeconds = 30.0;
// A question's limit once two have run into the full one: the routine most likely loops, and a
// routine that answers (in microseconds) is far inside a quarter of a second even on a loaded
// machine, so that a tree that hangs on every test costs seconds, not a second a test.
constexpr double kShortQuerySeconds = 0.25;
constexpr int kHangsBeforeShortLimit = 2;

RemoteTree::RemoteTree(std::string label, ChildSpec spec, double queryTimeout) :
    label_(std::move(label)), spec_(std::move(spec)), timeout_(queryTimeout)
{
}

void RemoteTree::restart()
{
    failure_.clear();
    ++starts_;
    fresh_ = true;
    kept_ = false;
    if (!child_.start(spec_)) failure_ = label_ + " could not be started: " + child_.why();
}

// A fresh process first has to start (the sandbox, the dynamic loader, the tree's static
// initialisers): on a loaded machine that alone can take seconds, and must not count against the
// first query. An empty request is answered as soon as the process is ready. Once a start has run
// out of time, later starts get only the query limit, so that a tree that never starts costs
// seconds, not a start allowance per test.
void RemoteTree::awaitStart(const std::string& what)
{
    fresh_ = false;
    const protocol::RequestHeader header{protocol::kRequestMagic, protocol::kSphere, 0, 0};
    const std::string request(reinterpret_cast<const char*>(&header), sizeof header);
    std::string reply;
    const double seconds = startTimedOut_ ? timeout_ : kStartSeconds;
    if (child_.exchange(request, reply, sizeof(protocol::ReplyHeader), seconds)) return;
    const ChildResult& r = child_.result();
    startTimedOut_ = startTimedOut_ || r.timedOut;
    failure_ = "your " + what + " " +
               (r.started && !r.timedOut && r.signal == 0
                    ? "ended its process (exit status " + std::to_string(r.exitCode) + ") before it was ready"
                    : child_.why()) +
               " (while starting, before any query)";
    throw TreeFailure(failure_);
}

void RemoteTree::nextCase()
{
    if (child_.running() && failure_.empty()) {
        kept_ = !fresh_;  // a process not yet asked anything is as good as a fresh one
        return;
    }
    restart();
}

std::vector<protocol::Answer> RemoteTree::ask(std::uint32_t kind, const void* data, std::size_t doubles,
                                              std::size_t count, const std::string& what)
{
    if (!kept_) return askOnce(kind, data, doubles, count, what);
    try {
        return askOnce(kind, data, doubles, count, what);
    } catch (const TreeFailure&) {
        // Asked again only if the kept process had ended: a question it ran out of time on would
        // hang a fresh one as well, and cost the limit twice.
        if (child_.result().timedOut) throw;
        restart();
        return askOnce(kind, data, doubles, count, what);
    }
}

std::vector<protocol::Answer> RemoteTree::askOnce(std::uint32_t kind, const void* data, std::size_t doubles,
                                                  std::size_t count, const std::string& what)
{
    if (!failure_.empty()) throw TreeFailure(failure_);
    if (!child_.running()) restart();
    if (!failure_.empty()) throw TreeFailure(failure_);
    if (fresh_) awaitStart(what);
    std::vector<protocol::Answer> answers;
    const auto* bytes = static_cast<const char*>(data);
    for (std::size_t begin = 0; begin < count; begin += protocol::kMaxBatch) {
        const std::size_t n = std::min<std::size_t>(protocol::kMaxBatch, count - begin);
        const protocol::RequestHeader header{protocol::kRequestMagic, kind, std::uint32_t(n), 0};
        std::string request(reinterpret_cast<const char*>(&header), sizeof header);
        request.append(bytes + begin * doubles * sizeof(double), n * doubles * sizeof(double));
        std::string reply;
        const std::size_t replySize = sizeof(protocol::ReplyHeader) + n * sizeof(protocol::Answer);
        // A query costs microseconds: the limit is for a loop that never ends, scaled for big batches.
        const double base = hangs_ >= kHangsBeforeShortLimit ? std::min(timeout_, kShortQuerySeconds) : timeout_;
        const double seconds = base + 1e-4 * double(n);
        if (!child_.exchange(request, reply, replySize, seconds)) {
            const ChildResult& r = child_.result();
            if (r.timedOut) ++hangs_;
            failure_ = "your " + what + " " +
                       (r.started && !r.timedOut && r.signal == 0
                            ? "ended its process (exit status " + std::to_string(r.exitCode) +
                                  ") before answering: did it call exit()?"
                            : child_.why());
            if (n == 1) failure_ += ", on the ray " + describeRay(reinterpret_cast<const double*>(bytes + begin * doubles * sizeof(double)));
            throw TreeFailure(failure_);
        }
        protocol::ReplyHeader rh{};
        std::memcpy(&rh, reply.data(), sizeof rh);
        if (rh.magic != protocol::kReplyMagic || rh.count != n) {
            child_.stop();
            failure_ = "your " + what + " garbled the grader's answers (did it write to a file descriptor it does not own?)";
            throw TreeFailure(failure_);
        }
        const std::size_t at = answers.size();
        answers.resize(at + n);
        std::memcpy(answers.data() + at, reply.data() + sizeof rh, n * sizeof(protocol::Answer));
        kept_ = false;
    }
    return answers;
}

std::vector<protocol::Answer> RemoteTree::spheres(const std::vector<SphereQuery>& queries)
{
    static_assert(sizeof(SphereQuery) == protocol::kSphereDoubles * sizeof(double));
    return ask(protocol::kSphere, queries.data(), protocol::kSphereDoubles, queries.size(), toText(Routine::Sphere));
}

std::vector<protocol::Answer> RemoteTree::triangles(const std::vector<TriangleQuery>& queries)
{
    static_assert(sizeof(TriangleQuery) == protocol::kTriangleDoubles * sizeof(double));
    return ask(protocol::kTriangle, queries.data(), protocol::kTriangleDoubles, queries.size(), toText(Routine::Triangle));
}

}  // namespace rt::grading

// The student contract, as rt-grade's tests see it: each call is a question to the tree's worker.
namespace rt {

namespace {
grading::RemoteTree& tree()
{
    if (!grading::gCurrent) throw grading::TreeFailure("no tree to ask (the grader's own error)");
    return *grading::gCurrent;
}

std::optional<real> answer(const grading::protocol::Answer& a)
{
    if (!a.hit) return std::nullopt;
    return real(a.t);
}
}  // namespace

std::optional<real> intersectSphere(const Ray& ray, const Sphere& sphere)
{
    grading::SphereQuery q{{ray.origin.x, ray.origin.y, ray.origin.z, ray.direction.x, ray.direction.y, ray.direction.z},
                           {sphere.center.x, sphere.center.y, sphere.center.z, sphere.radius}};
    return answer(tree().spheres({q}).at(0));
}

std::optional<real> intersectTriangle(const Ray& ray, const Triangle& triangle)
{
    grading::TriangleQuery q{{ray.origin.x, ray.origin.y, ray.origin.z, ray.direction.x, ray.direction.y, ray.direction.z},
                             {triangle.p[0].x, triangle.p[0].y, triangle.p[0].z, triangle.p[1].x, triangle.p[1].y,
                              triangle.p[1].z, triangle.p[2].x, triangle.p[2].y, triangle.p[2].z}};
    return answer(tree().triangles({q}).at(0));
}

}  // namespace rt
