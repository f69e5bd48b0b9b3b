#!/usr/bin/env python3
"""Benchmark of the grader (prints numbers, asserts nothing): the time to grade one submission with
the framework already built, where it goes, and the throughput of a batch.

  python3 grader/bench/grade.py --rt-grade build-grader/rt-grade [--batch 4] [--tree solution]

The first run also fills the grader's cache (the solution, the starter and the mistakes built
once): it is reported apart, as "cold". The machine's load average is printed beside the numbers,
since other work on the 2 cores slows every phase.
"""
import argparse
import json
import os
import resource
import pathlib
import shutil
import subprocess
import tempfile
import time


def cpu_seconds():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def grade(rt_grade, tree, out, seed):
    start, cpu = time.monotonic(), cpu_seconds()
    subprocess.run([rt_grade, str(tree), "--out", str(out), "--seed", str(seed), "--quiet"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.monotonic() - start
    timings = json.loads((out / "results.json").read_text())["extra_data"]["timings"]
    timings["cpu"] = cpu_seconds() - cpu
    return wall, timings


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rt-grade", required=True)
    ap.add_argument("--tree", default=None, help="default: the kit's solution/")
    ap.add_argument("--batch", type=int, default=4, help="submissions in the batch measurement (0: none)")
    ap.add_argument("--runs", type=int, default=2)
    args = ap.parse_args()
    root = pathlib.Path(__file__).resolve().parents[2]
    tree = pathlib.Path(args.tree) if args.tree else root / "solution"
    work = pathlib.Path(tempfile.mkdtemp(prefix="rt-grade-bench-"))
    print(f"load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    # cpu: user + system seconds of rt-grade and every child it ran (compiler, renders, queries): what
    # the grading costs whatever else the machine does; on idle cores the wall time is about cpu / cores.
    print(f"{'run':<8}{'wall s':>8}{'cpu s':>7}{'compile':>9}{'renders':>9}{'tests':>7}{'diagnosis':>11}{'solution build':>16}")
    for k in range(args.runs + 1):
        wall, t = grade(args.rt_grade, tree, work / f"one{k}", 1000 + k)
        label = "cold" if k == 0 else f"warm {k}"
        print(f"{label:<8}{wall:8.1f}{t['cpu']:7.1f}{t['compile']:9.1f}{t['renders']:9.1f}{t['tests']:7.1f}{t['diagnosis']:11.1f}"
              f"{t['solution_build']:16.1f}")
    if args.batch > 0:
        subs = work / "batch"
        for i in range(args.batch):
            shutil.copytree(tree, subs / f"submission{i}", ignore=shutil.ignore_patterns("*.o", "build*"))
        start = time.monotonic()
        subprocess.run([args.rt_grade, "--batch", str(subs), "--out", str(work / "batch-out"), "--seed", "7"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.monotonic() - start
        print(f"batch of {args.batch}: {wall:.1f} s, {60 * args.batch / wall:.2f} submissions a minute")
    print(f"load average after: {os.getloadavg()[0]:.1f}")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
