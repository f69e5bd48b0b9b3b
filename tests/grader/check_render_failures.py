#!/usr/bin/env python3
"""The render command with a tree that crashes or hangs says so, as the preview does: the signal or
the time limit, the routine, the object, the scene and the pixel, and writes no image.

The trees are the fixtures crash_in_triangle (a null write in intersectTriangle) and infinite_loop
(intersectSphere never returns), built as `./rt render --tree PATH` builds a tree (cmake/tree
against the kit's build), and run as it runs them.
"""
import argparse
import pathlib
import re
import subprocess
import sys
import time

failures = []


def check(ok, message):
    if not ok:
        failures.append(message)
    return ok


def build_tree(args, name):
    tree = args.work / name
    subprocess.run([args.mistakes_bin, "--mistakes", str(args.root / "grader/mistakes"), "--solution",
                    str(args.root / "solution"), "tree", str(args.root / "tests/fixtures" / name), str(tree)], check=True)
    build = args.work / f"{name}-build"
    for cmd in (["cmake", "-S", str(args.root / "cmake/tree"), "-B", str(build), "-G", "Ninja",
                 f"-DRT_FRAMEWORK_BUILD={args.build}", f"-DRT_TREE_DIR={tree}"], ["cmake", "--build", str(build)]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed:\n{(r.stdout + r.stderr)[-2000:]}")
    return build / "rt-render-tree"


def render(binary, scene, out, *extra):
    out.unlink(missing_ok=True)
    start = time.monotonic()
    r = subprocess.run([str(binary), str(scene), "-o", str(out), *extra], capture_output=True, text=True, timeout=120)
    return r, time.monotonic() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--build", required=True, type=pathlib.Path)
    ap.add_argument("--mistakes-bin", required=True)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    args = ap.parse_args()
    args.root, args.build, args.work = args.root.resolve(), args.build.resolve(), args.work.resolve()
    args.work.mkdir(parents=True, exist_ok=True)
    scenes = args.root / "scenes"

    crash = build_tree(args, "crash_in_triangle")
    for scene, where in (("one_triangle", r"triangle 0"), ("torus_knot_mesh", r"mesh 0 triangle \d+")):
        out = args.work / f"crash-{scene}.png"
        r, _ = render(crash, scenes / f"{scene}.json", out)
        label = f"crash_in_triangle on {scene}"
        check(r.returncode == -11, f"{label}: exit {r.returncode}, expected death by SIGSEGV")
        check("crashed with SIGSEGV" in r.stderr, f"{label}: no word of the signal:\n{r.stderr[-800:]}")
        check(re.search(rf"in intersectTriangle \(called from the tree's render\(\)\), {where}, scene {scene}, "
                        r"pixel \(\d+, \d+\) of 512x512", r.stderr), f"{label}: the routine, object, scene or pixel is not said:\n"
                                                                     f"{r.stderr[-800:]}")
        check(not out.exists(), f"{label}: an image was written")

    hang = build_tree(args, "infinite_loop")
    out = args.work / "hang.png"
    r, seconds = render(hang, scenes / "one_sphere.json", out, "--seconds", "2")
    label = "infinite_loop on one_sphere with --seconds 2"
    check(r.returncode == 5, f"{label}: exit {r.returncode}, expected 5")
    check("passed its time limit of 2 s (--seconds)" in r.stderr, f"{label}: the limit is not said:\n{r.stderr[-800:]}")
    check(re.search(r"It was in intersectSphere \(called from the tree's render\(\)\), sphere 0, scene one_sphere, "
                    r"pixel \(\d+, \d+\) of 512x512", r.stderr), f"{label}: the routine, object, scene or pixel is not said:\n"
                                                                 f"{r.stderr[-800:]}")
    check(seconds < 20, f"{label}: took {seconds:.1f} s")
    check(not out.exists(), f"{label}: an image was written")

    # The same binaries render a scene their bug does not reach, untouched by the watch.
    out = args.work / "spheres.png"
    r, _ = render(crash, scenes / "one_sphere.json", out)
    check(r.returncode == 0 and out.is_file(), f"crash_in_triangle on one_sphere (no triangle): exit {r.returncode}:\n{r.stderr[-500:]}")

    for f in failures:
        print(f"FAILED: {f}")
    print(f"{'all held' if not failures else str(len(failures)) + ' failures'}: the render command's crash and hang reports")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
