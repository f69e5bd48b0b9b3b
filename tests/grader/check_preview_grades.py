#!/usr/bin/env python3
"""The preview's grade of a scene is rt-grade's: for every catalogued mistake (grader/mistakes/,
written out by rt-mistakes) and the solution, on every public scene (scenes/*.json), the grade
`rt-preview --grade` prints (the tree against the solution, view 4) equals the scene's own image
score in rt-grade's results.json (`image_score`: before a public scene is held to its fresh
variation, which the preview cannot know), to the three decimals both print.

Each tree is rendered once per scene by the preview (one run of rt-preview for all the scenes)
and graded once by rt-grade (one batch of all the trees, seed 1).

Exit status 0 when every grade agrees; the disagreements are listed otherwise.
"""
import argparse
import json
import pathlib
import re
import shutil
import subprocess
import sys
import time

RECORD = re.compile(r"^rt-preview grade: scene=(\S+) truth=(\S+) differing=(\d+) object_pixels=(\d+) share=(\S+) "
                    r"graded=(yes|no) score=(\S+) points=(\S+)$")


def fail(message):
    sys.exit(f"check_preview_grades: {message}")


def preview_grades(rt_preview, tree, scenes):
    """{scene: (score text, the whole line)} for one tree, every scene in one run."""
    command = [rt_preview, *map(str, scenes), "--grade", "--view", "diff", "--tree", str(tree)]
    r = subprocess.run(command, capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        fail(f"{' '.join(command)} exited {r.returncode}:\n{r.stdout}{r.stderr}")
    grades = {}
    for line in r.stdout.splitlines():
        m = RECORD.match(line)
        if not m:
            fail(f"rt-preview --grade printed a line that is not a grade: {line!r}")
        if m.group(6) != "yes":
            fail(f"rt-preview gave {m.group(1)} no grade: {line!r}")
        grades[m.group(1)] = (m.group(7), line)
    missing = [s.stem for s in scenes if s.stem not in grades]
    if missing:
        fail(f"rt-preview --grade --tree {tree} printed no grade for {', '.join(missing)}:\n{r.stdout}{r.stderr}")
    return grades


def grader_scores(results):
    """{scene: image_score} of the fixed public scenes in one results.json."""
    data = json.loads(results.read_text())
    scores = {}
    for test in data.get("tests", []):
        name = test["name"]
        for prefix in ("scene: ", "stability: "):
            if name.startswith(prefix) and "image_score" in test.get("extra_data", {}):
                scores[name[len(prefix):]] = test["extra_data"]["image_score"]
    return scores


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--rt-grade", required=True)
    ap.add_argument("--rt-preview", required=True)
    ap.add_argument("--mistakes-bin", required=True)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    ap.add_argument("--only", action="append", default=[], help="this mistake only (repeatable)")
    ap.add_argument("--jobs", type=int, default=4, help="trees rt-grade grades at once")
    args = ap.parse_args()
    root = args.root.resolve()
    shutil.rmtree(args.work, ignore_errors=True)
    trees_dir = args.work / "trees"
    trees_dir.mkdir(parents=True)

    r = subprocess.run([args.mistakes_bin, "--mistakes", str(root / "grader/mistakes"), "--solution", str(root / "solution"),
                        "write", "all", str(trees_dir)], capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"rt-mistakes write all failed: {r.stderr.strip()}")
    trees = sorted(pathlib.Path(line) for line in r.stdout.split())
    if args.only:
        unknown = set(args.only) - {t.name for t in trees}
        if unknown:
            fail(f"no such mistake: {', '.join(sorted(unknown))}")
        for t in trees:
            if t.name not in args.only:
                shutil.rmtree(t)
        trees = [t for t in trees if t.name in args.only]
    if not trees:
        fail("rt-mistakes wrote no trees")
    solution = trees_dir / "solution"
    shutil.copytree(root / "solution", solution)
    trees.append(solution)
    scenes = sorted((root / "scenes").glob("*.json"))
    if not scenes:
        fail(f"no scenes in {root / 'scenes'}")

    start = time.monotonic()
    preview = {t.name: preview_grades(args.rt_preview, t, scenes) for t in trees}
    preview_seconds = time.monotonic() - start

    start = time.monotonic()
    grades = args.work / "grades"
    r = subprocess.run([args.rt_grade, "--batch", str(trees_dir), "--out", str(grades), "--seed", "1",
                        "--jobs", str(args.jobs)], capture_output=True, text=True, timeout=1200)
    grade_seconds = time.monotonic() - start
    if r.returncode != 0:
        fail(f"rt-grade --batch exited {r.returncode}:\n{r.stdout[-4000:]}{r.stderr[-4000:]}")

    wrong, compared = [], 0
    for tree in trees:
        results = grades / tree.name / "results.json"
        if not results.exists():
            fail(f"rt-grade wrote no {results}:\n{r.stdout[-4000:]}")
        scores = grader_scores(results)
        for scene in scenes:
            name = scene.stem
            if name not in scores:
                fail(f"{results} has no image_score for the scene {name}")
            mine, line = preview[tree.name][name]
            theirs = f"{scores[name]:.3f}"
            compared += 1
            print(f"{tree.name:22} {name:24} preview {mine:>6}  rt-grade {theirs:>6}")
            if mine != theirs:
                wrong.append(f"{tree.name} on {name}: the preview grades {mine}, rt-grade {theirs}\n    {line}")
    print(f"{compared} grades of {len(trees)} trees on {len(scenes)} scenes compared "
          f"(the preview {preview_seconds:.1f} s, rt-grade {grade_seconds:.1f} s)")
    if wrong:
        fail(f"{len(wrong)} grades disagree:\n" + "\n".join(wrong))


if __name__ == "__main__":
    main()
