#!/usr/bin/env python3
"""Grades trees with rt-grade, as a user would, and checks each verdict against what the tree
deserves. Three sets:

  fixtures     tests/fixtures/<name>/: hostile and broken submissions. expect.json says the points
               per group ("full", "zero", "less" = short of full, "any"), per kind of scene (only
               spheres, only triangles, both), words the report must use, files that must not
               appear, and a bound on the grading time.
  mistakes     grader/mistakes/<id>.json: each mistake must lose points in its groups and on the
               scenes it lists, keep full marks in the other group and on scenes without its kind
               of shape, and be diagnosed by name.
  calibration  grader/calibration/<name>/: alternative correct trees, and the solution built in
               double: full marks everywhere, except in the groups an expect.json beside the tree
               lists under "less" (slides_literal: robustness, which the slides do not teach),
               which must lose points.

With --seeds N, each tree of the set is graded instead by `rt-grade seeds TREE --seeds N`: only
what a run's seed changes (the variations and the differential tests' random rays), for N seeds,
and the points must not spread by more than --max-spread (0.5) between them.

Exit status 0 when every verdict is right; the failures are listed otherwise.
"""
import argparse
import json
import os
import pathlib
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

FULL_TOLERANCE = 1e-6


class Checker:
    def __init__(self, name):
        self.name = name
        self.failures = []

    def check(self, ok, message):
        if not ok:
            self.failures.append(f"{self.name}: {message}")
        return ok


def scene_kinds(root):
    """Scene name -> 'spheres', 'triangles', 'mixed' or 'empty', for public and hidden scenes."""
    kinds = {}
    for folder in (root / "scenes", root / "grader/hidden/scenes"):
        if not folder.is_dir():
            continue
        for f in folder.glob("*.json"):
            d = json.loads(f.read_text())
            spheres = bool(d.get("spheres"))
            triangles = bool(d.get("triangles")) or bool(d.get("meshes"))
            kinds[f.stem] = ("mixed" if spheres and triangles else "spheres" if spheres
                             else "triangles" if triangles else "empty")
    return kinds


def entry_group(test):
    tags = test.get("tags") or []
    for g in ("sphere", "triangle", "robustness", "scenes", "stability", "speed"):
        if g in tags:
            return g
    return tags[0] if tags else "?"


def entry_scene(test, kinds):
    """The scene an entry is about, or None for a unit test."""
    name = test.get("name", "")
    prefix, _, rest = name.partition(": ")
    if prefix == "hidden scene":
        # A hidden scene shows as a number; its name opens the output published after the deadline.
        return test.get("output", "").partition(":")[0].strip()
    if prefix in ("scene", "variation") or (prefix == "stability" and rest.strip() in kinds):
        return rest.strip()
    return None


def matches(rule, score, max_score):
    if rule == "any":
        return True
    if rule == "full":
        return score >= max_score - FULL_TOLERANCE
    if rule == "zero":
        return abs(score) <= FULL_TOLERANCE
    if rule == "less":
        return score < max_score - FULL_TOLERANCE
    raise ValueError(f"unknown rule {rule!r}")


def load_results(c, out):
    path = out / "results.json"
    if not c.check(path.is_file(), f"no results.json in {out}"):
        return None
    try:
        results = json.loads(path.read_text())
    except ValueError as e:
        c.check(False, f"results.json is not JSON: {e}")
        return None
    # Gradescope's documented fields.
    for key in ("score", "execution_time", "tests"):
        c.check(key in results, f"results.json has no '{key}'")
    for t in results.get("tests", []):
        for key in ("name", "score", "max_score", "status", "output", "visibility", "tags"):
            if not c.check(key in t, f"test {t.get('name')!r} has no '{key}'"):
                break
        if t.get("status") not in ("passed", "failed"):
            c.check(False, f"test {t.get('name')!r} has status {t.get('status')!r}")
        if t.get("name", "").startswith("hidden"):
            c.check(t.get("visibility") == "after_published", f"hidden test {t['name']!r} is visible")
    return results


def report_text(out, results):
    parts = [results.get("output", "") or ""]
    parts += [t.get("output", "") or "" for t in results.get("tests", [])]
    parts += [json.dumps(results.get("extra_data", {}))]
    for f in ("summary.txt", "report.html"):
        p = out / f
        if p.is_file():
            parts.append(p.read_text(errors="replace"))
    return "\n".join(parts).lower()


def check_points(c, results, kinds, rule_for):
    """rule_for(group, scene, test) -> rule; returns the per-group (score, max) actually given."""
    groups = {}
    for t in results.get("tests", []):
        group = entry_group(t)
        scene = entry_scene(t, kinds)
        if scene is not None and scene not in kinds:
            c.check(False, f"{t['name']!r}: scene '{scene}' is in neither scenes/ nor grader/hidden/scenes/")
            continue
        rule = rule_for(group, scene, t)
        score, max_score = float(t.get("score", 0)), float(t.get("max_score", 0))
        g = groups.setdefault(group, [0.0, 0.0])
        g[0] += score
        g[1] += max_score
        c.check(matches(rule, score, max_score),
                f"{t['name']!r} ({group}{', ' + kinds[scene] if scene else ''}) got {score:g}/{max_score:g}, "
                f"expected {rule}")
    return groups


def grade(rt_grade, tree, out, timeout, extra=()):
    shutil.rmtree(out, ignore_errors=True)
    start = time.monotonic()
    try:
        r = subprocess.run([rt_grade, str(tree), "--out", str(out), "--seed", "1", "--jobs", "1", *extra],
                           capture_output=True, text=True, timeout=timeout)
        rc, err = r.returncode, r.stderr
    except subprocess.TimeoutExpired:
        rc, err = None, f"rt-grade did not finish within {timeout} s"
    return rc, err, time.monotonic() - start


def check_fixture(args, kinds, src):
    c = Checker(f"fixture {src.name}")
    expect = json.loads((src / "expect.json").read_text())
    tree = args.work / "trees" / src.name
    out = args.work / "out" / src.name
    materialise(args, "tree", str(src), str(tree))
    bound = expect.get("max_seconds", 150)
    rc, err, seconds = grade(args.rt_grade, tree, out, timeout=bound * 2)
    c.check(rc == 0, f"rt-grade exited {rc} (expected 0: grading completed): {err.strip()[-500:]}")
    c.check(seconds <= bound, f"grading took {seconds:.0f} s, more than the bound of {bound} s")
    results = load_results(c, out)
    if results is None:
        return c, seconds, {}
    points = expect["points"]

    # "full" and "zero" hold for every test of a group; "less" for the group's sum (a routine
    # that fails some of its tests).
    def rule_for(group, scene, test):
        if scene is not None:
            return points["scenes"][kinds[scene]]
        rule = points[group] if group in ("sphere", "triangle") else points.get(f"{group}_tests", "any")
        return "any" if rule == "less" else rule

    groups = check_points(c, results, kinds, rule_for)
    for group in ("sphere", "triangle"):
        if points[group] == "less" and group in groups:
            score, max_score = groups[group]
            c.check(score < max_score - FULL_TOLERANCE, f"group {group} got full marks {score:g}/{max_score:g}, expected less")
    extra = results.get("extra_data", {})
    c.check(extra.get("build", {}).get("ok") == expect["build_ok"],
            f"extra_data.build.ok is {extra.get('build', {}).get('ok')}, expected {expect['build_ok']}")
    if all(v == "zero" for v in (points["sphere"], points["triangle"], *points["scenes"].values())):
        c.check(float(results.get("score", -1)) == 0, f"score {results.get('score')}, expected 0")
    events = extra.get("events", [])
    kinds_seen = {e.get("kind") for e in events}
    for alternatives in expect.get("event_kinds", []):
        c.check(kinds_seen & set(alternatives), f"extra_data.events has kinds {sorted(kinds_seen)}, none of {alternatives}")
    details = " ".join(str(e.get("detail", "")) for e in events).lower()
    for alternatives in expect.get("event_words", []):
        c.check(any(w.lower() in details for w in alternatives),
                f"no event says any of {alternatives}: {sorted(set(str(e.get('detail'))[:80] for e in events))[:3]}")
    text = report_text(out, results)
    for alternatives in expect.get("report_words", []):
        c.check(any(w.lower() in text for w in alternatives),
                f"the report never says any of {alternatives} (a student must learn what happened)")
    # What fake_output prints and writes as its grade (numbers alone could occur by chance).
    c.check("perfect!" not in text and "4242 assertions" not in text and "100 / 100: perfect" not in text,
            "the report repeats what the submission printed as its grade")
    for name in expect.get("forbidden_files", []):
        for place in (out, tree, args.work, args.root):
            found = list(place.rglob(name)) if place != args.root else list(place.glob(name))
            c.check(not found, f"the submission left {', '.join(map(str, found))} outside its folder")
    if "min_speed_ratio" in expect:
        board = results.get("leaderboard") or []
        ratios = [float(e["value"]) for e in board
                  if "speed" in str(e.get("name", "")).lower() and isinstance(e.get("value"), (int, float))]
        c.check(ratios and max(ratios) >= expect["min_speed_ratio"],
                f"leaderboard {board} shows no slowdown >= {expect['min_speed_ratio']}")
    if "max_speed_ratio" in expect:
        ratio = results.get("extra_data", {}).get("speed_ratio", 0)
        c.check(0 < ratio <= expect["max_speed_ratio"],
                f"the speed ratio is {ratio}, expected above 0 and at most {expect['max_speed_ratio']}")
    diagnosis = results.get("extra_data", {}).get("diagnosis", [])
    for group, mistake in expect.get("diagnosis", {}).items():
        named = [d.get("mistake") for d in diagnosis if d.get("group") == group]
        c.check(mistake in named, f"the diagnosis for {group} names {named or 'nothing'}, not {mistake}")
    return c, seconds, groups


def check_mistake(args, kinds, mistake_id, mistake):
    c = Checker(f"mistake {mistake_id}")
    tree = args.work / "trees" / mistake_id
    out = args.work / "out" / mistake_id
    materialise(args, "write", mistake_id, str(args.work / "trees"))
    rc, err, seconds = grade(args.rt_grade, tree, out, timeout=300)
    c.check(rc == 0, f"rt-grade exited {rc}: {err.strip()[-500:]}")
    results = load_results(c, out)
    if results is None:
        return c, seconds, {}
    own = set(mistake["groups"])
    shapes = {"sphere": "spheres", "triangle": "triangles"}
    untouched_kinds = {shapes[g] for g in ("sphere", "triangle") if g not in own}

    def rule_for(group, scene, test):
        if scene is not None:
            return "full" if kinds[scene] in untouched_kinds or kinds[scene] == "empty" else "any"
        if group in ("sphere", "triangle") and group not in own:
            return "full"
        return "any"

    groups = check_points(c, results, kinds, rule_for)
    for g in own:
        score, max_score = groups.get(g, (0, 0))
        c.check(score < max_score - FULL_TOLERANCE, f"loses no points in its group {g} ({score:g}/{max_score:g})")
    by_name = {t["name"]: t for t in results.get("tests", [])}
    for t in results.get("tests", []):
        if t.get("name", "").startswith("hidden scene: "):
            by_name[f"hidden scene: {entry_scene(t, kinds)}"] = t
    for scene in mistake.get("scenes", []):
        t = (by_name.get(f"scene: {scene}") or by_name.get(f"stability: {scene}")
             or by_name.get(f"hidden scene: {scene}"))
        if c.check(t is not None, f"no entry for the scene {scene} it should spoil"):
            c.check(float(t["score"]) < float(t["max_score"]) - FULL_TOLERANCE,
                    f"keeps full marks on the scene {scene} ({t['score']}/{t['max_score']})")
    diagnosis = results.get("extra_data", {}).get("diagnosis", [])
    for g in own:
        named = [d for d in diagnosis if d.get("group") == g]
        c.check(any(d.get("mistake") == mistake_id for d in named),
                f"the diagnosis for {g} names {[d.get('mistake') for d in named] or 'nothing'}, not {mistake_id}")
    text = report_text(out, results)
    c.check(mistake["title"].lower() in text, f"the report never names the mistake '{mistake['title']}'")
    return c, seconds, groups


def check_calibration(args, kinds, src, precision="float"):
    name = src.name if precision == "float" else f"{src.name}_{precision}"
    expect_file = src / "expect.json"
    expect = json.loads(expect_file.read_text()) if expect_file.is_file() else {}
    less = set(expect.get("less", []))
    c = Checker(f"calibration {name}")
    tree = args.work / "trees" / name
    out = args.work / "out" / name
    materialise(args, "tree", str(src), str(tree))
    rc, err, seconds = grade(args.rt_grade, tree, out, timeout=300, extra=("--precision", precision))
    c.check(rc == 0, f"rt-grade exited {rc}: {err.strip()[-500:]}")
    results = load_results(c, out)
    if results is None:
        return c, seconds, {}
    groups = check_points(c, results, kinds, lambda g, s, t: "any" if g == "speed" or g in less else "full")
    for g in less:
        score, max_score = groups.get(g, (0, 0))
        c.check(score < max_score - FULL_TOLERANCE, f"keeps full marks in the group {g} ({score:g}/{max_score:g})")
    by_name = {t["name"]: t for t in results.get("tests", [])}
    for scene, least in expect.get("bonus_at_least", {}).items():
        bonus = by_name.get(f"stability: {scene}", {}).get("extra_data", {}).get("bonus", 0)
        c.check(bonus >= least, f"earns a bonus of {bonus:.2f} on {scene}, expected at least {least}")
    return c, seconds, groups


def check_seeds(args, name, tree_of, precision="float"):
    c = Checker(f"seeds {name}")
    tree = tree_of()
    start = time.monotonic()
    try:
        r = subprocess.run([args.rt_grade, "seeds", str(tree), "--seeds", str(args.seeds), "--seed", "1",
                            "--jobs", "1", "--precision", precision], capture_output=True, text=True, timeout=1200)
        rc, out, err = r.returncode, r.stdout, r.stderr
    except subprocess.TimeoutExpired:
        rc, out, err = None, "", "rt-grade seeds did not finish within 1200 s"
    seconds = time.monotonic() - start
    c.check(rc == 0, f"rt-grade seeds exited {rc}: {err.strip()[-500:]}")
    points = [float(line.split(": ")[1].split()[0]) for line in out.splitlines() if line.startswith("seed ")]
    spread = max(points) - min(points) if points else float("nan")
    if c.check(len(points) == args.seeds, f"{len(points)} seeds graded, expected {args.seeds}: {out[-300:]}"):
        c.check(spread <= args.max_spread,
                f"the points spread by {spread:.2f} over {args.seeds} seeds (at most {args.max_spread}): {points}")
    summary = {"seeded": (min(points) if points else 0, max(points) if points else 0)}
    print(f"     {name:26s} spread {spread:.2f} over {len(points)} seeds ({' '.join(f'{x:.2f}' for x in points)})",
          flush=True)
    return c, seconds, summary


def materialise(args, *command):
    r = subprocess.run([args.mistakes_bin, "--mistakes", str(args.root / "grader/mistakes"),
                        "--solution", str(args.root / "solution"), *command], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"rt-mistakes {' '.join(command)}: {r.stderr.strip()}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("set", choices=("fixtures", "mistakes", "calibration"))
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--rt-grade", required=True)
    ap.add_argument("--mistakes-bin", required=True)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    ap.add_argument("--jobs", type=int, default=2, help="trees graded at once")
    ap.add_argument("--only", action="append", help="grade only these names")
    ap.add_argument("--seeds", type=int, default=0, help="grade only what the seed changes, for this many seeds")
    ap.add_argument("--max-spread", type=float, default=0.5, help="points the seeds may spread by (with --seeds)")
    args = ap.parse_args()
    args.root = args.root.resolve()
    args.work = args.work.resolve()
    if not os.access(args.rt_grade, os.X_OK):
        sys.exit(f"{args.rt_grade}: rt-grade is not built")
    kinds = scene_kinds(args.root)

    jobs = []
    if args.seeds:
        def tree(kind, source):
            def make():
                if kind == "write":
                    materialise(args, "write", source, str(args.work / "trees"))
                    return args.work / "trees" / source
                out = args.work / "trees" / pathlib.Path(source).name
                materialise(args, "tree", source, str(out))
                return out
            return make
        if args.set == "fixtures":
            for src in sorted(p for p in (args.root / "tests/fixtures").iterdir() if (p / "expect.json").is_file()):
                jobs.append((src.name, lambda src=src: check_seeds(args, src.name, tree("tree", str(src)))))
        elif args.set == "mistakes":
            for f in sorted((args.root / "grader/mistakes").glob("*.json")):
                jobs.append((f.stem, lambda f=f: check_seeds(args, f.stem, tree("write", f.stem))))
        else:
            for src in sorted(p for p in (args.root / "grader/calibration").iterdir() if p.is_dir()):
                jobs.append((src.name, lambda src=src: check_seeds(args, src.name, tree("tree", str(src)))))
            jobs.append(("solution", lambda: check_seeds(args, "solution", lambda: args.root / "solution")))
            jobs.append(("solution_double",
                         lambda: check_seeds(args, "solution_double", lambda: args.root / "solution", "double")))
    elif args.set == "fixtures":
        for src in sorted(p for p in (args.root / "tests/fixtures").iterdir() if (p / "expect.json").is_file()):
            jobs.append((src.name, lambda src=src: check_fixture(args, kinds, src)))
    elif args.set == "mistakes":
        for f in sorted((args.root / "grader/mistakes").glob("*.json")):
            m = json.loads(f.read_text())
            jobs.append((f.stem, lambda f=f, m=m: check_mistake(args, kinds, f.stem, m)))
    else:
        for src in sorted(p for p in (args.root / "grader/calibration").iterdir() if p.is_dir()):
            jobs.append((src.name, lambda src=src: check_calibration(args, kinds, src)))
        # The solution itself in double: the truth at the precision extremes, full marks everywhere.
        jobs.append(("solution_double", lambda: check_calibration(args, kinds, args.root / "solution", "double")))
    if args.only:
        jobs = [j for j in jobs if j[0] in args.only]

    failures = []
    start = time.monotonic()
    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for (name, _), (c, seconds, groups) in zip(jobs, pool.map(lambda j: j[1](), jobs)):
            summary = "  ".join(f"{g} {s:g}/{m:g}" for g, (s, m) in sorted(groups.items()))
            print(f"{'FAIL' if c.failures else 'ok  '} {name:26s} {seconds:6.1f} s  {summary}", flush=True)
            failures += c.failures
    print(f"{len(jobs)} {args.set} graded in {time.monotonic() - start:.0f} s, {len(failures)} problems")
    for f in failures:
        print("  " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
