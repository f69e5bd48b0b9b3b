#!/usr/bin/env python3
"""How steady the grader's speed ratio is: grades the same tree N times (default 5) with rt-grade
and prints each run's ratio (the CPU time of the submission's renders of the speed scene's fresh
variations against the solution's, measured in their cgroups), their mean and their spread as +-% of the mean, with the
load average before and after. Run it on an idle machine: the target is +-5%.

  python3 grader/bench/speed.py --rt-grade build/rt-grade [--runs 5] [TREE...]

TREE defaults to the solution; give several to compare them (e.g. a calibration tree and a slow
one). Only a tree whose every image is within tolerance is timed: a wrong one exits with the reason.
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rt-grade", required=True)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("trees", nargs="*")
    args = ap.parse_args()
    root = pathlib.Path(__file__).resolve().parents[2]
    trees = args.trees or [str(root / "solution")]
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    worst = 0.0
    with tempfile.TemporaryDirectory(prefix="rt-bench-speed-") as work:
        for tree in trees:
            ratios = []
            for k in range(args.runs):
                out = pathlib.Path(work) / f"{pathlib.Path(tree).name}-{k}"
                r = subprocess.run([args.rt_grade, tree, "--out", str(out), "--seed", str(k + 1), "--quiet"],
                                   capture_output=True, text=True)
                if r.returncode != 0:
                    sys.exit(f"rt-grade {tree} failed: {r.stderr.strip()[-400:]}")
                ratio = json.loads((out / "results.json").read_text())["extra_data"]["speed_ratio"]
                if not ratio > 0:
                    said = next((line for line in (out / "summary.txt").read_text().splitlines()
                                 if line.startswith("speed:")), "speed: not timed")
                    sys.exit(f"{tree}: {said}")
                ratios.append(ratio)
            mean = statistics.mean(ratios)
            spread = max(abs(x - mean) for x in ratios) / mean * 100 if mean > 0 else float("nan")
            worst = max(worst, spread)
            print(f"{tree}: ratios {' '.join(f'{x:.3f}' for x in ratios)}; mean {mean:.3f}, spread +-{spread:.1f}%")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"largest spread: +-{worst:.1f}% (target at idle: +-5%)")


if __name__ == "__main__":
    main()
