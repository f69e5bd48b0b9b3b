#!/usr/bin/env python3
"""Materialises every catalogued mistake, calibration tree and test fixture, and compiles each
tree's intersect.cpp in double (syntax and types only, with rt/student.hpp precompiled): the
gradings of the suite build every one of them in float, and nothing else builds them in double.
A fixture whose expect.json says "compiles": false must fail to compile.
"""
import argparse
import json
import pathlib
import shutil
import subprocess
import sys
import types
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import grade_trees  # noqa: E402  (the same placeholders a fixture gets when it is graded)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--mistakes-bin", required=True)
    ap.add_argument("--cxx", required=True)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    args = ap.parse_args()
    root = args.root
    shutil.rmtree(args.work, ignore_errors=True)
    args.work.mkdir(parents=True)

    def tool(*a):
        r = subprocess.run([args.mistakes_bin, "--mistakes", str(root / "grader/mistakes"),
                            "--solution", str(root / "solution"), *a], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"rt-mistakes {' '.join(a)} failed: {r.stderr.strip()}")
        return r.stdout

    trees = []  # (name, dir, must compile)
    solution = (root / "solution/intersect.cpp").read_text()
    for line in tool("write", "all", str(args.work / "mistakes")).split():
        tree = pathlib.Path(line)
        if (tree / "intersect.cpp").read_text().split("\n", 2)[2] == solution:
            sys.exit(f"mistake {tree.name}: its tree is the solution unchanged")
        trees.append((f"mistake {tree.name}", tree, True))
    for kind, folder in (("calibration", root / "grader/calibration"), ("fixture", root / "tests/fixtures")):
        for src in sorted(p for p in folder.iterdir() if p.is_dir()):
            out = args.work / kind / src.name
            tool("tree", str(src), str(out))
            if "@RT_" in (out / "intersect.cpp").read_text():
                grade_trees.fill_placeholders(types.SimpleNamespace(root=root, work=args.work),
                                              types.SimpleNamespace(kit=root, build=args.work), out)
            expect = json.loads((src / "expect.json").read_text()) if (src / "expect.json").exists() else {}
            trees.append((f"{kind} {src.name}", out, expect.get("compiles", True)))
    solution_trace = (root / "solution/trace.cpp").read_text()
    flags = ["-std=c++17", "-Wall", "-Wextra", "-Wno-unused-parameter", f"-I{root / 'framework/include'}"]
    precisions = {"double": ["-DRT_REAL_DOUBLE"]}
    # rt/student.hpp precompiled: parsing it is most of each check.
    pch = {}
    for precision, defs in precisions.items():
        header = args.work / f"pch-{precision}/student.hpp"
        header.parent.mkdir(parents=True)
        header.write_text('#include "rt/student.hpp"\n')
        r = subprocess.run([args.cxx, "-x", "c++-header", *flags, *defs, str(header), "-o", f"{header}.gch"],
                           capture_output=True, text=True)
        pch[precision] = ["-include", str(header)] if r.returncode == 0 else []

    def compile_tree(item):
        name, tree, must = item
        problems = []
        for precision, defs in precisions.items():
            # trace.cpp is checked only where the tree brings its own: the solution's compiles.
            own_trace = (tree / "trace.cpp").read_text() != solution_trace
            for f in ("intersect.cpp", "trace.cpp") if own_trace else ("intersect.cpp",):
                # As every tree build compiles it (grader/sdk, cmake/RtTree.cmake): trace.cpp with
                # rt/trace.hpp, whichever header it includes.
                extra = ["-include", "rt/trace.hpp"] if f == "trace.cpp" else []
                r = subprocess.run([args.cxx, "-fsyntax-only", *flags, *defs, *pch[precision], *extra, str(tree / f)],
                                   capture_output=True, text=True)
                ok = r.returncode == 0
                if f == "intersect.cpp" and ok != must:
                    problems.append(f"{name}: {f} {'compiles' if ok else 'does not compile'} "
                                    f"in {precision}, expected the opposite\n{r.stderr[-2000:]}")
                elif f == "trace.cpp" and not ok:
                    problems.append(f"{name}: {f} does not compile\n{r.stderr[-2000:]}")
        return name, problems

    failures = []
    with ThreadPoolExecutor(max_workers=2) as pool:
        for name, problems in pool.map(compile_tree, trees):
            print(f"{'FAIL' if problems else 'ok  '} {name}")
            failures += problems
    print(f"{len(trees)} trees, {len(failures)} problems")
    for p in failures:
        print(p, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
