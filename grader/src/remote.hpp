#pragma once
// A tree's intersection routines answered by its worker (`rt-grade-worker serve`) in a sandboxed
// child. remote.cpp defines rt::intersectSphere and rt::intersectTriangle inside rt-grade as calls
// to the current RemoteTree, so that the intersection tests' assertions run in the grader while
// the submission's code runs, and crashes or hangs, in its own process.
#include <stdexcept>
#include <string>
#include <vector>

#include "rt/geometry.hpp"
#include "rt/ray.hpp"
#include "sandbox.hpp"
#include "worker_protocol.hpp"

namespace rt::grading {

// Thrown into a test when the tree's process failed; what() says so in a student's words.
class TreeFailure : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

struct SphereQuery {
    double ray[6];
    double sphere[4];
};
struct TriangleQuery {
    double ray[6];
    double p[9];
};

class RemoteTree {
public:
    RemoteTree(std::string label, ChildSpec spec, double queryTimeout);
    // A fresh process.
    void restart();
    // Before each test case: the process that answered the last one while it lives and has not
    // failed, else a fresh one, so that a crash or a hang costs one test alone. Should a kept
    // process turn out to have ended before it answers this test case anything, the test's first
    // question goes to a fresh process instead, as if the test had started with one.
    void nextCase();
    void stop() { child_.stop(); }
    // One batch; throws TreeFailure when the process crashes, hangs or answers nonsense.
    std::vector<protocol::Answer> spheres(const std::vector<SphereQuery>& queries);
    std::vector<protocol::Answer> triangles(const std::vector<TriangleQuery>& queries);
    const std::string& label() const { return label_; }
    // What went wrong last, "" if nothing.
    const std::string& failure() const { return failure_; }
    const ChildResult& lastResult() const { return child_.result(); }

private:
    void awaitStart(const std::string& what);
    std::vector<protocol::Answer> ask(std::uint32_t kind, const void* data, std::size_t doubles, std::size_t count,
                                      const std::string& what);
    std::vector<protocol::Answer> askOnce(std::uint32_t kind, const void* data, std::size_t doubles, std::size_t count,
                                          const std::string& what);

    std::string label_;
    ChildSpec spec_;
    double timeout_;
    ChildProcess child_;
    std::string failure_;
    int starts_ = 0;
    bool fresh_ = false;           // started, and not yet known to be ready
    bool kept_ = false;            // kept from the last test case, and not yet asked in this one
    int hangs_ = 0;                // questions that ran into their limit
    bool startTimedOut_ = false;   // a start has run out of time before
};

// The tree that rt::intersectSphere and rt::intersectTriangle ask (nullptr: they throw).
void setCurrentTree(RemoteTree* tree);

std::string describeRay(const double* ray);
std::string hexfloat(double value);

}  // namespace rt::grading
