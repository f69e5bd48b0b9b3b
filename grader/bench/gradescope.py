#!/usr/bin/env python3
"""Gradescope's budget, emulated: grades one submission with run_autograder in the stand-in
/autograder that check_packages.py sets up (setup.sh run there, the cache filled by
rt-grade prepare), under Gradescope's documented default of 768 MB of memory, on one CPU (and on
half a CPU: a CFS quota of 50 ms per 100 ms), beside the same run without limits. Runs alternate,
so that the machine's load falls on each alike; the load average is printed beside each time.
A benchmark that prints numbers, not a test: needs root (a memory cgroup and the layout's users).

  python3 grader/bench/gradescope.py --root . --work build/tests/grader/packages [--runs 2] [--no-setup]
"""
import argparse
import json
import os
import pathlib
import shutil
import subprocess
import sys
import time

# The stand-in /autograder is the packaging test's (tests/grader/check_packages.py).
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tests" / "grader"))
import check_packages  # noqa: E402

MEMORY = 768 * 1000 * 1000


class Cgroup:
    """A v1 memory (and cpu) cgroup, or a v2 one; the command is started inside it by a shell."""

    def __init__(self, name, memory, cpu_quota=None):
        self.dirs = []
        v1 = pathlib.Path("/sys/fs/cgroup/memory")
        if (v1 / "cgroup.procs").exists():
            mem = v1 / name
            mem.mkdir(exist_ok=True)
            (mem / "memory.limit_in_bytes").write_text(str(memory))
            if (mem / "memory.memsw.limit_in_bytes").exists():
                (mem / "memory.memsw.limit_in_bytes").write_text(str(memory))
            self.dirs.append(mem)
            self.peak_file = mem / "memory.max_usage_in_bytes"
            if cpu_quota:
                cpu = pathlib.Path("/sys/fs/cgroup/cpu") / name
                cpu.mkdir(exist_ok=True)
                (cpu / "cpu.cfs_period_us").write_text("100000")
                (cpu / "cpu.cfs_quota_us").write_text(str(int(cpu_quota * 100000)))
                self.dirs.append(cpu)
        else:
            v2 = pathlib.Path("/sys/fs/cgroup") / name
            v2.mkdir(exist_ok=True)
            (v2 / "memory.max").write_text(str(memory))
            if (v2 / "memory.swap.max").exists():
                (v2 / "memory.swap.max").write_text("0")
            if cpu_quota:
                (v2 / "cpu.max").write_text(f"{int(cpu_quota * 100000)} 100000")
            self.dirs.append(v2)
            self.peak_file = v2 / "memory.peak"

    def wrap(self, command):
        moves = " && ".join(f'echo $$ > "{d}/cgroup.procs"' for d in self.dirs)
        return ["sh", "-c", f'{moves} && exec "$@"', "sh", *command]

    def peak(self):
        try:
            return int(self.peak_file.read_text())
        except (OSError, ValueError):
            return None

    def close(self):
        for d in self.dirs:
            for _ in range(50):
                try:
                    d.rmdir()
                    break
                except OSError:
                    time.sleep(0.1)


def run_once(base, label, cgroup=None, cpus=None):
    shutil.rmtree(base / "submission", ignore_errors=True)
    (base / "submission").mkdir()
    for f in ("intersect.cpp", "trace.cpp"):
        shutil.copy(base / "source/kit/solution" / f, base / "submission" / f)
    command = ["bash", str(base / "source/run_autograder")]
    if cpus is not None:
        command = ["taskset", "-c", cpus, *command]
    if cgroup is not None:
        command = cgroup.wrap(command)
    load = os.getloadavg()[0]
    start = time.monotonic()
    r = subprocess.run(command, env=dict(os.environ, AUTOGRADER=str(base)), capture_output=True, text=True)
    seconds = time.monotonic() - start
    results = json.loads((base / "results/results.json").read_text())
    total = sum(float(t["max_score"]) for t in results.get("tests", []))
    peak = cgroup.peak() if cgroup else None
    print(f"{label:38s} {seconds:6.1f} s  score {results.get('score')}/{total:g}  "
          f"load {load:.1f} -> {os.getloadavg()[0]:.1f}" + (f"  peak memory {peak / 1e6:.0f} MB" if peak else "")
          + ("" if r.returncode == 0 else f"  (exit {r.returncode})"), flush=True)
    return seconds


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--work", required=True, type=pathlib.Path, help="check_packages.py's work folder")
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--no-setup", action="store_true", help="use the stand-in /autograder as it is (setup.sh ran)")
    args = ap.parse_args()
    if os.geteuid() != 0:
        sys.exit("grader/bench/gradescope.py: needs root (a memory cgroup, and setup.sh makes the student user)")
    args.root = args.root.resolve()
    work = args.work.resolve() / "gradescope"
    work.mkdir(parents=True, exist_ok=True)
    zip_path = work / "autograder.zip"
    subprocess.run([sys.executable, str(args.root / "grader/package/package.py"), "gradescope", "--out", str(zip_path)],
                   check=True, capture_output=True)
    base = work / "autograder"
    if not args.no_setup:
        check_packages.prepare_autograder(argparse.Namespace(root=args.root), zip_path, base)
    print(f"one submission (the solution), {os.cpu_count()} CPUs here; limits: {MEMORY / 1e6:.0f} MB of memory")
    tag = f"rt-grade-bench-{os.getpid()}"
    times = {}
    for _ in range(args.runs):
        for label, quota, cpus in (("no limits", None, None), ("768 MB, one CPU (taskset -c 0)", None, "0"),
                                   ("768 MB, half a CPU (CFS quota)", 0.5, "0")):
            cgroup = Cgroup(tag, MEMORY, quota) if label != "no limits" else None
            try:
                times.setdefault(label, []).append(run_once(base, label, cgroup, cpus))
            finally:
                if cgroup:
                    cgroup.close()
    for label, t in times.items():
        print(f"median {label:31s} {sorted(t)[len(t) // 2]:6.1f} s over {len(t)} runs")


if __name__ == "__main__":
    main()
