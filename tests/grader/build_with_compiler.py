#!/usr/bin/env python3
"""Configures the kit in a folder of its own with another compiler (g++ 11: Gradescope's Ubuntu
22.04 has it) and builds rt-grade, the framework in both precisions, the SDK the grader shows
a submission's compiler and the solution's tree in both precisions. A build only: it proves the grader's code and the framework keep to
what that compiler accepts, warnings as errors included where the kit turns them on.

Exit status 0 when everything built; the compiler's last messages otherwise.
"""
import argparse
import pathlib
import shutil
import subprocess
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--cc", required=True)
    ap.add_argument("--cxx", required=True)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    build = args.work.resolve()
    shutil.rmtree(build, ignore_errors=True)
    version = subprocess.run([args.cxx, "-dumpfullversion"], capture_output=True, text=True).stdout.strip()
    start = time.monotonic()
    steps = [["cmake", "-S", str(args.root.resolve()), "-B", str(build), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
              f"-DCMAKE_C_COMPILER={args.cc}", f"-DCMAKE_CXX_COMPILER={args.cxx}",
              "-DRT_BUILD_PREVIEW=OFF", "-DRT_BUILD_LAB=OFF", "-DRT_BUILD_TESTS=OFF"],
             # rt-grade brings the SDK (the framework and the worker in both precisions) and the
             # render command; the solution's tree in both precisions is what Gradescope's
             # compiler builds first. The kit's other programs add nothing that needs proving here.
             ["cmake", "--build", str(build), "-j", str(args.jobs), "--target", "rt-grade",
              "rt_tree_solution", "rt_tree_solution_double"]]
    for step in steps:
        r = subprocess.run(step, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"FAIL: {' '.join(step)} exited {r.returncode} with {args.cxx} {version}:\n"
                     f"{(r.stdout + r.stderr)[-6000:]}")
    warnings = r.stdout.count("warning:")
    print(f"rt-grade, the framework and the SDK built with {args.cxx} {version} in {time.monotonic() - start:.0f} s"
          f" ({warnings} warnings)")
    if warnings:
        print("\n".join(line for line in r.stdout.splitlines() if "warning:" in line)[:4000])
        sys.exit(1)
    shutil.rmtree(build, ignore_errors=True)


if __name__ == "__main__":
    main()
