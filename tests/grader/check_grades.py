#!/usr/bin/env python3
"""The grader's own end-to-end check (ctest label "grader"): grades the solution and the starter
in one batch, as an instructor would (rt-grade --batch), and checks the verdicts a user relies on:

  - the solution scores full marks on every test and scene;
  - the starter scores zero on every intersection test and every scene with geometry;
  - results.json carries Gradescope's documented fields (score, execution_time, tests with name,
    score, max_score, status, output, visibility, leaderboard) and the extra_data of the contract;
  - report.html exists and every image it shows is beside it; grades.csv has a row per submission;
  - a submission without trace.cpp scores zero, and its summary, its report and its tests say the
    file is missing (there was nothing to compile, so no compiler messages to point to);
  - a submission's trace.cpp is compiled unless it is the kit's own, byte for byte, whose object
    from the solution's build is linked: one that differs and does not compile fails the build
    with its own line, and a damaged object in the cache is never linked.
"""
import argparse
import csv
import json
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import time

failures = []


def check(ok, message):
    if not ok:
        failures.append(message)
    return ok


def check_gradescope_fields(name, r):
    for key, kind in (("score", (int, float)), ("execution_time", (int, float)), ("tests", list),
                      ("leaderboard", list), ("output", str), ("extra_data", dict)):
        check(isinstance(r.get(key), kind), f"{name}: results.json '{key}' missing or not {kind}")
    for t in r.get("tests", []):
        for key in ("name", "score", "max_score", "status", "output", "visibility", "tags"):
            check(key in t, f"{name}: test {t.get('name')!r} lacks '{key}'")
        check(t.get("status") in ("passed", "failed"), f"{name}: {t.get('name')!r} status {t.get('status')!r}")
        check(t.get("visibility") in ("hidden", "after_due_date", "after_published", "visible"),
              f"{name}: {t.get('name')!r} visibility {t.get('visibility')!r}")
        hidden = t["name"].startswith("hidden scene: ")
        if hidden:
            check(t["visibility"] == "after_published", f"{name}: hidden {t['name']!r} is {t['visibility']}")
        check(re.match(r"^(sphere|triangle|robustness|stability|scene|hidden scene|variation|speed): ", t["name"]) is not None,
              f"{name}: test name {t['name']!r} does not start with its kind")
    for entry in r.get("leaderboard", []):
        check({"name", "value"} <= set(entry), f"{name}: leaderboard entry {entry} lacks name/value")
    extra = r.get("extra_data", {})
    check(isinstance(extra.get("diagnosis"), list), f"{name}: extra_data.diagnosis is not a list")
    check(isinstance(extra.get("build", {}).get("ok"), bool), f"{name}: extra_data.build.ok is not a bool")
    check(isinstance(extra.get("events"), list), f"{name}: extra_data.events is not a list")
    total = sum(t["score"] for t in r["tests"])
    check(abs(total - r["score"]) < 0.01, f"{name}: the tests sum to {total}, the score says {r['score']}")


def check_report(name, folder):
    html = (folder / "report.html").read_text() if (folder / "report.html").exists() else ""
    check(html.startswith("<!DOCTYPE html>"), f"{name}: report.html missing or not HTML")
    images = re.findall(r'<img src="([^"]+)"', html)
    check(len(images) >= 10, f"{name}: report.html shows only {len(images)} images")
    for src in images:
        check((folder / src).is_file(), f"{name}: report.html shows {src}, which is not beside it")
    check((folder / "summary.txt").is_file(), f"{name}: no summary.txt")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rt-grade", required=True)
    ap.add_argument("--root", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    root = pathlib.Path(args.root)
    work = pathlib.Path(args.work)
    shutil.rmtree(work, ignore_errors=True)
    batch = work / "submissions"
    for tree in ("solution", "starter"):
        (batch / tree).mkdir(parents=True)
        for f in ("intersect.cpp", "trace.cpp"):
            shutil.copy(root / tree / f, batch / tree / f)
    (batch / "no_trace").mkdir()
    shutil.copy(root / "solution/intersect.cpp", batch / "no_trace/intersect.cpp")
    (batch / "own_trace").mkdir()
    shutil.copy(root / "solution/intersect.cpp", batch / "own_trace/intersect.cpp")
    kit_trace = (root / "starter/trace.cpp").read_text()
    (batch / "own_trace/trace.cpp").write_text(kit_trace + "#error this trace.cpp belongs to the submission\n")
    error_line = kit_trace.count("\n") + 1
    out = work / "grades"
    start = time.monotonic()
    run = subprocess.run([args.rt_grade, "--batch", str(batch), "--out", str(out), "--seed", "20261213"],
                         capture_output=True, text=True)
    seconds = time.monotonic() - start
    check(run.returncode == 0, f"rt-grade --batch exited {run.returncode}: {run.stderr[-2000:]}")
    print(f"graded 4 submissions in {seconds:.1f} s")

    results = {}
    for tree in ("solution", "starter"):
        path = out / tree / "results.json"
        if not check(path.is_file(), f"{tree}: no results.json"):
            continue
        results[tree] = json.loads(path.read_text())
        check_gradescope_fields(tree, results[tree])
        check_report(tree, out / tree)

    sol = results.get("solution")
    if sol:
        max_score = sol["extra_data"]["max_score"]
        check(max_score > 0 and abs(sol["score"] - max_score) < 1e-6, f"solution: {sol['score']} of {max_score}")
        for t in sol["tests"]:
            check(t["status"] == "passed" and abs(t["score"] - t["max_score"]) < 1e-6,
                  f"solution: {t['name']} got {t['score']}/{t['max_score']}: {t['output'][:300]}")
        check(sol["extra_data"]["build"]["ok"], "solution: build not ok")
        log = sol["extra_data"]["build"]["log"]
        check("trace.cpp is the kit's own" in log and "trace.cpp.o" not in log,
              f"solution: its trace.cpp, the kit's own, was compiled again instead of linked: {log[-600:]}")

    own = json.loads((out / "own_trace/results.json").read_text()) if (out / "own_trace/results.json").exists() else {}
    own_log = own.get("extra_data", {}).get("build", {}).get("log", "")
    check(own.get("extra_data", {}).get("build", {}).get("ok") is False and own.get("score") == 0,
          f"own_trace: its trace.cpp does not compile, yet build ok is {own.get('extra_data', {}).get('build', {}).get('ok')}")
    check(f"trace.cpp:{error_line}" in own_log and "belongs to the submission" in own_log and "kit's own" not in own_log,
          f"own_trace: the build log does not show its own trace.cpp's error at line {error_line}: {own_log[-600:]}")

    st = results.get("starter")
    if st:
        for t in st["tests"]:
            routine = t["name"].startswith(("sphere: ", "triangle: ", "stability: "))
            geometry = t["name"].startswith(("scene: ", "hidden scene: ", "variation: ")) or (
                t["name"].startswith("stability: ") and "extra_data" in t)
            if routine or geometry:
                check(t["score"] == 0, f"starter: {t['name']} got {t['score']}/{t['max_score']}")
        check(st["score"] == 0, f"starter: total {st['score']}")

    summary = (out / "no_trace/summary.txt").read_text() if (out / "no_trace/summary.txt").exists() else ""
    build = next((line for line in summary.splitlines() if line.startswith("build: ")), "")
    check("trace.cpp is missing" in build and "compiler" not in build,
          f"no_trace: the summary's build line is {build!r}, not that trace.cpp is missing")
    no_trace = json.loads((out / "no_trace/results.json").read_text()) if (out / "no_trace/results.json").exists() else {}
    check(no_trace.get("score") == 0, f"no_trace: score {no_trace.get('score')}, expected 0")
    check(any(e.get("kind") == "missing_file" for e in no_trace.get("extra_data", {}).get("events", [])),
          "no_trace: results.json has no missing_file event")
    wrong = [t["name"] for t in no_trace.get("tests", []) if "does not compile" in t.get("output", "")]
    check(not wrong, f"no_trace: {len(wrong)} tests say the submission does not compile, e.g. {wrong[:1]}")
    html = (out / "no_trace/report.html").read_text() if (out / "no_trace/report.html").exists() else ""
    check("trace.cpp is missing" in html and "does not compile" not in html,
          "no_trace: report.html does not say that trace.cpp is missing, or says the code does not compile")

    # A damaged object of the kit's trace.cpp in the cache is never linked: trace.cpp is compiled.
    objects = list((pathlib.Path(args.rt_grade).resolve().parent / "grader-cache/trees").glob("*/trace-float.o"))
    check(objects, "the cache holds no object of the solution's trace.cpp")
    kept = {o: o.read_bytes() for o in objects}
    try:
        for o in objects:
            o.write_bytes(b"damaged")
        damaged = work / "damaged-object"
        r = subprocess.run([args.rt_grade, str(batch / "solution"), "--out", str(damaged), "--seed", "20261213", "--quiet"],
                           capture_output=True, text=True)
        res = json.loads((damaged / "results.json").read_text()) if (damaged / "results.json").exists() else {}
        log = res.get("extra_data", {}).get("build", {}).get("log", "")
        check(r.returncode == 0 and res.get("score") == res.get("extra_data", {}).get("max_score", -1),
              f"with a damaged object of trace.cpp in the cache the solution got {res.get('score')}: {log[-400:]}")
        check("kit's own" not in log and "trace.cpp.o" in log,
              f"a damaged object of trace.cpp was linked instead of compiling trace.cpp: {log[-400:]}")
    finally:
        for o, data in kept.items():
            o.write_bytes(data)

    rows = list(csv.DictReader((out / "grades.csv").open())) if (out / "grades.csv").exists() else []
    check(sorted(r["submission"] for r in rows) == ["no_trace", "own_trace", "solution", "starter"], f"grades.csv rows: {rows}")
    for r in rows:
        if r["submission"] in results:
            check(abs(float(r["score"]) - results[r["submission"]]["score"]) < 1e-3, f"grades.csv disagrees: {r}")

    for f in failures:
        print("FAIL:", f)
    print("ok" if not failures else f"{len(failures)} problems")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
