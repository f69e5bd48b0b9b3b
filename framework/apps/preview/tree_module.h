/* The preview's plug-in contract: one tree (starter, solution, a submission) built as a shared
 * module that exports a single C table.
 *
 * Why a module and not a link: the preview shows a student's tree beside the solution, and both
 * define the same rt:: functions. Each module is loaded with RTLD_LOCAL and built with hidden
 * visibility, so its rt:: symbols stay private and only rtTreeModule() is visible. A rebuilt tree
 * is loaded again without restarting the preview.
 *
 * Why the scene is an opaque handle: a tree may be built with rt::real = double, and the preview
 * with float. Each module loads and owns its own rt::Scene, so no precision-dependent layout ever
 * crosses this boundary; only doubles, ints and the float rt::Image do. No C++ exception crosses it
 * either: failures come back as a non-zero return and a message. */
#ifndef RT_PREVIEW_TREE_MODULE_H
#define RT_PREVIEW_TREE_MODULE_H

#define RT_TREE_MODULE_ABI 2
#define RT_TREE_MODULE_SYMBOL "rtTreeModule"

#ifdef __cplusplus
extern "C" {
#endif

/* The slides' camera: Right, Up, Look and Eye, and the half-angle field of view in radians. */
typedef struct RtCameraState {
    double eye[3], right[3], up[3], look[3];
    double halfAngle;
} RtCameraState;

typedef struct RtSceneInfo {
    int width, height;        /* the image size the scene asks for */
    RtCameraState camera;     /* the scene's own camera */
    double boundsLo[3], boundsHi[3]; /* of every sphere, triangle and mesh; lo > hi when empty */
    long spheres, triangles;  /* triangles counts the meshes' too */
} RtSceneInfo;

/* What a tree's closestHit() says about the primary ray of one pixel. */
typedef struct RtPixelProbe {
    double origin[3], direction[3]; /* primaryRay(scene, pixx, pixy) */
    int hit;                        /* 0: the ray hit nothing (background) */
    double t;
    int kind;                       /* rt::ObjectId::Kind: 0 sphere, 1 triangle, 2 mesh */
    int index, triangle;
    float color[3];                 /* traceRay() of the same ray */
} RtPixelProbe;

/* The tree routine a thread is in: the module writes it before it calls one, so that the render
 * server can say where a crash or a hang happened. */
enum {
    RT_ROUTINE_NONE = 0,
    RT_ROUTINE_LOAD_SCENE,
    RT_ROUTINE_RENDER,
    RT_ROUTINE_TRACE_RAY,
    RT_ROUTINE_CLOSEST_HIT,
    RT_ROUTINE_PRIMARY_RAY,
    RT_ROUTINE_INTERSECT_SPHERE,
    RT_ROUTINE_INTERSECT_TRIANGLE
};

/* One thread's record of what it is calling, in memory the render server shares with the
 * window. ray: the last ray handed to intersectSphere or intersectTriangle; object: the index of
 * its sphere or triangle in the scene's lists, or of the triangle in mesh `mesh` (else -1). */
typedef struct RtCallSite {
    volatile int routine, outer; /* outer: the routine that called routine */
    volatile int pixx, pixy;     /* the pixel, or pixx = -1 when only the row is known */
    volatile int object, mesh;
    volatile float ray[6];
} RtCallSite;

typedef struct RtTreeModuleApi {
    int abi;      /* RT_TREE_MODULE_ABI */
    int realBits; /* 32 or 64: the tree's rt::real */

    /* Returns a scene handle, or null with the loader's message in error. */
    void* (*loadScene)(const char* path, char* error, int errorSize);
    void (*freeScene)(void* scene);
    void (*describeScene)(const void* scene, RtSceneInfo* info);
    /* Replaces the camera and the image size. Not while a render of this scene runs. */
    void (*setView)(void* scene, const RtCameraState* camera, int width, int height);
    /* rt::render(scene, *image, rowBegin, rowEnd); image is an rt::Image of the scene's size.
     * Safe to call from several threads on distinct rows. Returns 0, or 1 with a message. */
    int (*render)(const void* scene, void* image, int rowBegin, int rowEnd, char* error, int errorSize);
    /* primaryRay, closestHit and traceRay for one pixel. Returns 0, or 1 with a message. */
    int (*probe)(const void* scene, int pixx, int pixy, RtPixelProbe* out, char* error, int errorSize);
    /* Where the calling thread records what it calls from now on (null: nowhere). */
    void (*recordCalls)(RtCallSite* site);
} RtTreeModuleApi;

typedef const RtTreeModuleApi* (*RtTreeModuleEntry)(void);

#ifdef __cplusplus
}
#endif

#endif
