#include "render_watch.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <mutex>
#include <optional>
#include <thread>
#include <unistd.h>

#include "rt/student.hpp"
#include "scene_objects.hpp"

namespace rt::render_watch {

namespace {

enum Routine : int { kNone = 0, kRender, kSphere, kTriangle };

// One worker thread's record: written by that thread alone, read by the signal handler (on the
// same thread) and by the time limit (another thread, which reads it once, as it stops the process).
struct Site {
    std::atomic<int> routine{kNone};
    std::atomic<int> rowBegin{-1}, rowEnd{-1};
    std::atomic<int> object{-1}, mesh{-1};
    std::atomic<float> dir[3];
};

constexpr int kSites = 256;
Site sites[kSites];
std::atomic<int> sitesUsed{0};
thread_local Site* mine = nullptr;

const Scene* watched = nullptr;
std::string sceneName;  // set before any thread renders; read-only afterwards

std::mutex limitMutex;
std::condition_variable limitChanged;
bool finished = false;
std::thread limitThread;

// Text built without allocating, for the signal handler: a fixed buffer, cut when full.
struct Text {
    char buf[1024];
    std::size_t n = 0;
    Text& operator<<(const char* s)
    {
        while (*s && n + 1 < sizeof buf) buf[n++] = *s++;
        return *this;
    }
    Text& operator<<(long v)
    {
        char digits[24];
        int k = 0;
        const bool negative = v < 0;
        unsigned long u = negative ? 0ul - static_cast<unsigned long>(v) : static_cast<unsigned long>(v);
        do digits[k++] = char('0' + u % 10); while ((u /= 10) && k < 22);
        if (negative) digits[k++] = '-';
        while (k > 0 && n + 1 < sizeof buf) buf[n++] = digits[--k];
        return *this;
    }
    void print() const { (void)!::write(2, buf, n); }
};

double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The column of the primary ray with direction dir on the rows [begin, end), or -1: the slides'
// camera (render() makes each ray through the pixel's place on the screen) run backwards.
long columnOf(const float dirf[3], int begin, int end, long* row)
{
    if (!watched) return -1;
    const Camera& c = watched->camera;
    const double dir[3] = {dirf[0], dirf[1], dirf[2]};
    const double right[3] = {double(c.right[0]), double(c.right[1]), double(c.right[2])};
    const double up[3] = {double(c.up[0]), double(c.up[1]), double(c.up[2])};
    const double look[3] = {double(c.look[0]), double(c.look[1]), double(c.look[2])};
    const double rr = dot(right, right), uu = dot(up, up), ll = dot(look, look);
    const int w = watched->width, h = watched->height;
    if (!(rr > 0 && uu > 0 && ll > 0) || w < 2 || h < 2) return -1;
    const double d = 1.0 / std::tan(double(c.halfAngle));
    const double depth = -dot(look, dir) / ll;
    if (!(depth > 0)) return -1;
    const double x = dot(right, dir) / rr, y = dot(up, dir) / uu;
    const long px = std::lround((x * d / depth + 1) * (w - 1) / 2);
    const long py = std::lround((1 - y * d / depth) * (h - 1) / 2);
    if (px < 0 || px >= w || py < begin || py >= end) return -1;
    *row = py;
    return px;
}

// "in intersectSphere (called from the tree's render()), sphere 3, scene S, pixel (x, y)".
void describe(Text& t, const Site& s)
{
    const int routine = s.routine.load(std::memory_order_relaxed);
    t << (routine == kSphere ? "in intersectSphere (called from the tree's render())"
          : routine == kTriangle ? "in intersectTriangle (called from the tree's render())"
                                 : "in the tree's render() (trace.cpp), outside the intersection routines");
    if (routine == kSphere && s.object >= 0) t << ", sphere " << long(s.object);
    if (routine == kTriangle && s.object >= 0) {
        if (s.mesh >= 0) t << ", mesh " << long(s.mesh) << " triangle " << long(s.object);
        else t << ", triangle " << long(s.object);
    }
    t << ", scene " << sceneName.c_str();
    const int begin = s.rowBegin, end = s.rowEnd;
    const float dir[3] = {s.dir[0], s.dir[1], s.dir[2]};
    long row = -1;
    const long column = routine == kSphere || routine == kTriangle ? columnOf(dir, begin, end, &row) : -1;
    if (column >= 0) t << ", pixel (" << column << ", " << row << ")";
    else if (end == begin + 1) t << ", row " << long(begin);
    else if (begin >= 0) t << ", rows " << long(begin) << " to " << long(end - 1);
    if (watched) t << " of " << long(watched->width) << "x" << long(watched->height);
}

const char* signalWords(int signal)
{
    switch (signal) {
    case SIGSEGV: return "SIGSEGV (a segmentation fault: a bad pointer, or an index out of bounds)";
    case SIGBUS: return "SIGBUS (a bad memory access)";
    case SIGFPE: return "SIGFPE (an integer division by zero)";
    case SIGILL: return "SIGILL (an illegal instruction, often undefined behaviour)";
    case SIGABRT: return "SIGABRT (an abort: a failed assert, or an uncaught exception)";
    default: return "a fatal signal";
    }
}

void onFatalSignal(int signal)
{
    Text t;
    t << "error: the tree's code crashed with " << signalWords(signal) << ".\n";
    if (mine && mine->routine != kNone) {
        t << "It was ";
        describe(t, *mine);
        t << ".\n";
    } else {
        t << "It was in none of the tree's routines (scene " << sceneName.c_str() << ").\n";
    }
    t.print();
    std::signal(signal, SIG_DFL);
    std::raise(signal);
}

void watchTime(double seconds)
{
    std::unique_lock<std::mutex> lock(limitMutex);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    if (limitChanged.wait_until(lock, until, [] { return finished; })) return;
    Text t;
    t << "error: rendering " << sceneName.c_str() << " passed its time limit of " << long(std::lround(seconds))
      << " s (--seconds), so it was stopped: an endless loop, or far too slow.\n";
    int busy = 0;
    const int used = std::min(sitesUsed.load(), kSites);
    for (int i = 0; i < used; ++i)
        if (sites[i].routine != kNone) {
            t << (busy++ == 0 ? "It was " : "Another thread was ");
            describe(t, sites[i]);
            t << ".\n";
        }
    if (busy == 0) t << "It was in none of the tree's routines.\n";
    t.print();
    ::_exit(kTimeLimitExit);
}

Site* claimSite()
{
    if (!mine) {
        const int i = sitesUsed.fetch_add(1);
        mine = i < kSites ? &sites[i] : &sites[kSites - 1];
    }
    return mine;
}

void record(int routine, const Ray& ray, int object, int mesh)
{
    Site* s = mine;
    if (!s) return;
    for (int a = 0; a < 3; ++a) s->dir[a].store(float(ray.direction[a]), std::memory_order_relaxed);
    s->object.store(object, std::memory_order_relaxed);
    s->mesh.store(mesh, std::memory_order_relaxed);
    s->routine.store(routine, std::memory_order_release);
}


// Back in render() once the routine returns.
struct InRender {
    ~InRender()
    {
        if (mine) mine->routine.store(kRender, std::memory_order_relaxed);
    }
};

}  // namespace

void start(const Scene& scene, double seconds)
{
    watched = &scene;
    sceneName = scene.name;
    for (int signal : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(signal, onFatalSignal);
    if (seconds > 0 && !limitThread.joinable()) limitThread = std::thread(watchTime, seconds);
}

void stop()
{
    {
        const std::lock_guard<std::mutex> lock(limitMutex);
        finished = true;
    }
    limitChanged.notify_all();
    if (limitThread.joinable()) limitThread.join();
}

void enterRows(int begin, int end)
{
    Site* s = claimSite();
    s->rowBegin.store(begin, std::memory_order_relaxed);
    s->rowEnd.store(end, std::memory_order_relaxed);
    s->routine.store(kRender, std::memory_order_release);
}

void leaveRows()
{
    if (mine) mine->routine.store(kNone, std::memory_order_release);
}

}  // namespace rt::render_watch

// The tree's calls of its intersection routines, from its render() in trace.cpp, come here first
// (--wrap in cmake/RtTree.cmake): recorded, then passed to the tree's own.

extern "C" std::optional<rt::real> RT_WRAPPED(__wrap_, RT_SPHERE_SYMBOL)(const rt::Ray& ray, const rt::Sphere& sphere)
{
    using namespace rt::render_watch;
    if (mine) record(kSphere, ray, watched ? rt::apps::sphereIndex(*watched, sphere) : -1, -1);
    const InRender back;
    return RT_WRAPPED(__real_, RT_SPHERE_SYMBOL)(ray, sphere);
}

extern "C" std::optional<rt::real> RT_WRAPPED(__wrap_, RT_TRIANGLE_SYMBOL)(const rt::Ray& ray, const rt::Triangle& triangle)
{
    using namespace rt::render_watch;
    if (mine) {
        int mesh = -1;
        const int object = watched ? rt::apps::triangleIndex(*watched, triangle, mesh) : -1;
        record(kTriangle, ray, object, mesh);
    }
    const InRender back;
    return RT_WRAPPED(__real_, RT_TRIANGLE_SYMBOL)(ray, triangle);
}
