#!/usr/bin/env python3
"""A sandbox that fails is the grader's fault, never the student's. Graded through the shims of
bubblewraps.py, as the user runs rt-grade:

  - a bubblewrap that cannot set up any sandbox, under --isolation namespaces: rt-grade exits 2,
    says "the grader could not grade this submission" on stderr, in summary.txt, results.json
    (which holds no score and no tests) and report.html, and never "does not compile";
  - the same under --isolation auto: the probe job fails, the grading takes the fallback, says why
    in the summary, and gives the solution full marks;
  - a bubblewrap that breaks on the renders, after the probe and the compile passed: exit 2 and the
    same reports, in a single grading and in a batch (exit 2, the reason in grades.csv);
  - an ordinary user without namespaces (--isolation fallback, no uid of its own): rt-grade refuses
    to run the submission as that user (exit 2, saying why and naming --trusted-submissions) and
    grades with --trusted-submissions.

Exit status 0 when all hold, 77 when bubblewrap is not here.
"""
import argparse
import csv
import json
import os
import pathlib
import shutil
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bubblewraps  # noqa: E402
import hostile  # noqa: E402

FAULT = "the grader could not grade this submission"
failures = []


def check(ok, message):
    if not ok:
        failures.append(message)
    return ok


def grade(args, bwrap, out, *extra, tree=None):
    shutil.rmtree(out, ignore_errors=True)
    cmd = [args.rt_grade, str(tree or args.root / "solution"), "--out", str(out), "--seed", "3", "--bwrap", str(bwrap), *extra]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600)


def check_fault_reports(label, r, out):
    check(r.returncode == 2, f"{label}: rt-grade exited {r.returncode}, expected 2:\n{r.stderr[-1500:]}")
    check(FAULT in r.stderr, f"{label}: stderr does not say '{FAULT}':\n{r.stderr[-1500:]}")
    texts = {}
    for name in ("summary.txt", "results.json", "report.html"):
        path = out / name
        if check(path.is_file(), f"{label}: no {name} was written"):
            texts[name] = path.read_text()
    for name, text in texts.items():
        check(FAULT in text, f"{label}: {name} does not say '{FAULT}'")
        check("does not compile" not in text, f"{label}: {name} blames the student's compile")
        check("bwrap:" in text, f"{label}: {name} does not quote bubblewrap's own message")
    if "results.json" in texts:
        results = json.loads(texts["results.json"])
        check("score" not in results and not results.get("tests"),
              f"{label}: results.json gives a score or tests: {sorted(results)}")
        check(FAULT in results.get("extra_data", {}).get("grader_error", ""), f"{label}: results.json has no grader_error")
    if "summary.txt" in texts:
        check("total:" not in texts["summary.txt"], f"{label}: summary.txt gives a total")


def check_ordinary_user(args):
    user = hostile.tester_user()
    if user[0] is None:
        print(f"note: not checked as an ordinary user: {user[1]}")
        return
    out = args.work / "ordinary-user"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    os.chown(out, user[1], user[2])
    sdk = pathlib.Path(args.rt_grade).resolve().parent / "sdk/rt-sdk-config.cmake"
    probe = subprocess.run(hostile.as_user(user, ["test", "-x", args.rt_grade, "-a", "-r", str(sdk), "-a", "-r",
                                                 str(args.root / "solution/intersect.cpp")]))
    if probe.returncode != 0:
        print(f"note: not checked as an ordinary user: {user[0]} cannot run {args.rt_grade} or read the kit here")
        return
    env = dict(os.environ, TMPDIR="/tmp")
    # runuser sets HOME to the user's own, which a system user may not have: the cache goes here.
    base = ["env", f"HOME={out}", f"XDG_CACHE_HOME={out}/cache", args.rt_grade, str(args.root / "solution"), "--out", str(out / "grade"), "--seed", "3", "--isolation", "fallback"]
    r = subprocess.run(hostile.as_user(user, base), capture_output=True, text=True, env=env, timeout=600)
    label = f"{user[0]} under --isolation fallback"
    check(r.returncode == 2 and "refusing to run the submission as this user" in r.stderr and "--trusted-submissions" in r.stderr,
          f"{label}: exit {r.returncode}, expected a refusal that names --trusted-submissions:\n{r.stderr[-1200:]}")
    r = subprocess.run(hostile.as_user(user, [*base, "--trusted-submissions"]), capture_output=True, text=True, env=env,
                       timeout=600)
    results = out / "grade/results.json"
    score = json.loads(results.read_text()).get("score") if results.is_file() else None
    check(r.returncode == 0 and score is not None and score > 0,
          f"{label} with --trusted-submissions: exit {r.returncode}, score {score}:\n{r.stderr[-1200:]}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rt-grade", required=True)
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    args = ap.parse_args()
    args.root = args.root.resolve()
    args.rt_grade = str(pathlib.Path(args.rt_grade).resolve())
    args.work.mkdir(parents=True, exist_ok=True)
    shims = {}
    try:
        for spec in ("broken", "breaks-renders"):
            path, folder, _ = bubblewraps.bwrap_for(spec, args.work)
            shims[spec] = (path, folder)
    except bubblewraps.Unavailable as e:
        print(f"skipped: {e}")
        return bubblewraps.SKIPPED
    try:
        broken, later = shims["broken"][0], shims["breaks-renders"][0]
        # First: a fallback graded as root (below) closes the kit's folder to other users.
        check_ordinary_user(args)

        out = args.work / "broken-namespaces"
        check_fault_reports("a broken bubblewrap under --isolation namespaces", grade(args, broken, out, "--isolation", "namespaces"), out)

        out = args.work / "broken-auto"
        r = grade(args, broken, out)
        if check(r.returncode == 0, f"a broken bubblewrap under --isolation auto: exit {r.returncode}:\n{r.stderr[-1500:]}"):
            summary = (out / "summary.txt").read_text()
            results = json.loads((out / "results.json").read_text())
            mode = results.get("extra_data", {}).get("isolation", {}).get("mode")
            check(mode == "fallback", f"a broken bubblewrap under --isolation auto graded with {mode!r}, expected the fallback")
            check("cannot run a job here" in summary and "bwrap:" in summary,
                  "a broken bubblewrap under --isolation auto: the summary does not say why the fallback was taken")
            check(abs(results.get("score", -1) - results["extra_data"]["max_score"]) < 1e-6,
                  f"the solution under the fallback got {results.get('score')}")

        out = args.work / "breaks-renders"
        check_fault_reports("a bubblewrap that breaks on the renders", grade(args, later, out), out)

        # A batch of two: both gradings are the grader's fault; the batch exits 2 and grades.csv says why.
        batch = args.work / "batch"
        shutil.rmtree(batch, ignore_errors=True)
        for name in ("alice", "bob"):
            shutil.copytree(args.root / "solution", batch / name, ignore=shutil.ignore_patterns("*.md"))
        grades = args.work / "batch-grades"
        shutil.rmtree(grades, ignore_errors=True)
        r = subprocess.run([args.rt_grade, "--batch", str(batch), "--out", str(grades), "--seed", "3", "--jobs", "2",
                            "--bwrap", str(later)], capture_output=True, text=True, timeout=900)
        check(r.returncode == 2, f"a batch whose gradings the sandbox broke exited {r.returncode}, expected 2:\n{r.stderr[-1500:]}")
        rows = list(csv.DictReader((grades / "grades.csv").open())) if (grades / "grades.csv").is_file() else []
        check(len(rows) == 2, f"grades.csv has {len(rows)} rows, expected 2")
        for row in rows:
            check(row["score"] == "" and FAULT in row["error"],
                  f"grades.csv gives {row['submission']} score {row['score']!r}, error {row['error'][:200]!r}")
    finally:
        for _, folder in shims.values():
            shutil.rmtree(folder, ignore_errors=True)
    for f in failures:
        print(f"FAILED: {f}")
    print(f"{'all held' if not failures else str(len(failures)) + ' failures'}: broken and breaking bubblewraps")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
