#!/usr/bin/env python3
"""The two zips of grader/package/package.py, checked as their users meet them.

  handout     unzips with unzip, holds no solution code (no line of a BEGIN/END SOLUTION region of
              solution/*.cpp, in any file) and none of the instructor's files, then configures and
              builds on its own and renders a scene with the starter.
  gradescope  has setup.sh and an executable run_autograder at its root, the kit under kit/ with the
              solution, the rubric and the hidden scenes, and nothing of the project's own tests;
              with --end-to-end (as root), the zip is unzipped into a stand-in /autograder, setup.sh
              builds the kit there (with --cc/--cxx as CC and CXX: g++ 11, Gradescope's Ubuntu
              22.04 compiler, and checks the build used them) and fills the grader's cache, and
              run_autograder grades as
              Gradescope runs it: the solution gets full marks, the starter zero, an upload with a
              linked intersect.cpp or trace.cpp is refused with a message, the theft fixtures of
              tests/fixtures get zero, a submission without intersect.cpp gets 0 and a message;
              nothing hidden reaches what the student sees and no process outlives a run.
"""
import argparse
import hashlib
import json
import os
import re
import pathlib
import shutil
import subprocess
import sys
import time
import zipfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bubblewraps  # noqa: E402
import hostile  # noqa: E402

SKIPPED = 77  # ctest's SKIP_RETURN_CODE for these tests


def fail(msg):
    sys.exit(f"FAIL: {msg}")


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        fail(f"{' '.join(map(str, cmd))} exited {r.returncode}:\n{(r.stdout + r.stderr)[-4000:]}")
    return r


def unzip(zip_path, dest):
    """With unzip where it is installed (what a student runs), else Python's zipfile, which does
    not restore the executable bits by itself."""
    dest.mkdir(parents=True, exist_ok=True)
    if shutil.which("unzip"):
        run(["unzip", "-q", str(zip_path), "-d", str(dest)])
        return
    with zipfile.ZipFile(zip_path) as z:
        for info in z.infolist():
            path = pathlib.Path(z.extract(info, dest))
            mode = (info.external_attr >> 16) & 0o777
            if mode:
                path.chmod(mode)


def solution_lines(args):
    """The solution's own lines, from rt-make-starter: the reader of the markers that package.py
    uses too, so that the check and the packaging cannot disagree on what a region is."""
    lines = {line for line in run([str(args.make_starter), "--solution-lines", str(args.root / "solution")]).stdout.splitlines()
             if line}
    if len(lines) < 10:
        fail(f"found only {len(lines)} solution lines in {args.root}/solution: the check would prove nothing")
    return lines


def check_handout(args):
    work = args.work / "handout"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    zip_path = work / "handout.zip"
    run([sys.executable, str(args.root / "grader/package/package.py"), "handout", "--out", str(zip_path),
         "--make-starter", str(args.make_starter)])
    unzip(zip_path, work / "unzipped")
    kit = work / "unzipped/raytracing-kit"
    if not (kit / "starter/intersect.cpp").is_file():
        fail("the handout has no raytracing-kit/starter/intersect.cpp")
    files = [p for p in kit.rglob("*") if p.is_file()]
    for forbidden in ("solution", "grader/hidden", "grader/mistakes", "grader/calibration", "grader/src",
                      "grader/rubric.json", "tests/fixtures", "tests/grader", "tests/CMakeLists.txt", "lab",
                      "tools", "docs/instructor-guide.md"):
        if (kit / forbidden).exists():
            fail(f"the handout holds {forbidden}")
    hidden = {p.name for p in (args.root / "grader/hidden").rglob("*") if p.is_file()} \
        if (args.root / "grader/hidden").is_dir() else set()
    secret = solution_lines(args)
    for p in files:
        if p.name in hidden:
            fail(f"the handout holds {p.relative_to(kit)}, named like a hidden file")
        text = p.read_bytes().decode(errors="replace")
        for s in secret:
            if s in text:
                fail(f"{p.relative_to(kit)} holds solution code: {s!r}")
    if not os.access(kit / "rt", os.X_OK):
        fail("rt is not executable in the handout")
    # The README is the student's (the kit's own is the instructor's), and every link in it resolves.
    readme = (kit / "README.md").read_text()
    if readme == (args.root / "README.md").read_text():
        fail("the handout's README.md is the instructor's README")
    for needed in ("./rt test", "./rt render", "./rt preview", "docs/student-guide.md", "Gradescope"):
        if needed not in readme:
            fail(f"the handout's README never mentions {needed}")
    for link in re.findall(r"\]\(([^)#]+)\)", readme):
        if not link.startswith("http") and not (kit / link).exists():
            fail(f"the handout's README links to {link}, which the handout does not hold")
    # ./rt help lists only what works here, and the instructor's commands refuse at once, by name.
    shown = subprocess.run([str(kit / "rt"), "help"], capture_output=True, text=True).stdout
    listed = {line.split()[0] for line in shown.splitlines() if line.startswith("  ") and line.split()}
    for command in ("gradescope", "handout", "bench", "speed", "references", "starter"):
        if command in listed:
            fail(f"./rt help in the handout lists '{command}', which cannot work there")
        r = subprocess.run([str(kit / "rt"), command], capture_output=True, text=True, timeout=30)
        if r.returncode == 0 or "handout" not in r.stderr:
            fail(f"./rt {command} in the handout does not refuse in words ({r.returncode}: {r.stderr.strip()[:200]})")
    for command in ("setup", "test", "render", "preview", "grade"):
        if command not in listed:
            fail(f"./rt help in the handout does not list '{command}'")
    print(f"handout: {len(files)} files, none with any of {len(secret)} solution lines")

    start = time.monotonic()
    build = work / "build"
    run(["cmake", "-S", str(kit), "-B", str(build), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
         f"-DRT_BUILD_PREVIEW={'ON' if args.preview else 'OFF'}"])
    # The starter's renderer and the public tests: what a student builds first. --all builds
    # everything (the framework in both precisions, the preview), about three times as long.
    targets = [] if args.all else ["--target", "rt-render-starter", "rt-intersection-tests"]
    # Nothing a student does not use: no starter generator, no double framework, no grader.
    ninja = (build / "build.ninja").read_text()
    for target in ("rt-make-starter", "rt_framework_double", "rt-grade"):
        if f"\nbuild {target}: phony" in ninja:
            fail(f"the handout's build has a target {target}, which a student never uses")
    run(["cmake", "--build", str(build), "-j", str(args.jobs), *targets])
    print(f"handout: configured and built in {time.monotonic() - start:.0f} s")
    image = work / "one_sphere.png"
    run([str(build / "rt-render-starter"), str(kit / "scenes/one_sphere.json"), "-o", str(image)], cwd=kit)
    if not image.is_file() or image.stat().st_size == 0:
        fail("the handout's starter rendered no image")
    print("handout: the starter renders scenes/one_sphere.json")
    # The public tests (tests/public) run under the handout's ctest, against the starter: its stubs
    # fail them, case by case (the tests run to the end and say so), and nothing crashes.
    listed = run(["ctest", "-N"], cwd=build).stdout
    count = re.search(r"Total Tests: (\d+)", listed)
    if not count or int(count.group(1)) < 10:
        fail(f"the handout's ctest lists {count.group(1) if count else 'no'} public tests:\n{listed[-1500:]}")
    r = subprocess.run([str(build / "rt-intersection-tests")], cwd=kit,
                       capture_output=True, text=True, timeout=300)
    totals = re.search(r"test cases: *(\d+) \| *(\d+) passed \| *(\d+) failed", r.stdout)
    if r.returncode <= 0 or r.returncode >= 128 or not totals or int(totals.group(3)) == 0:
        fail(f"the handout's public tests on the starter exited {r.returncode}, expected failures reported by "
             f"Catch2:\n{(r.stdout + r.stderr)[-1500:]}")
    print(f"handout: ctest lists {count.group(1)} public tests; on the starter {totals.group(1)} cases ran, "
          f"{totals.group(3)} failed")


def check_gradescope(args):
    work = args.work / "gradescope"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    zip_path = work / "autograder.zip"
    run([sys.executable, str(args.root / "grader/package/package.py"), "gradescope", "--out", str(zip_path)])
    with zipfile.ZipFile(zip_path) as z:
        names = set(z.namelist())
        modes = {i.filename: (i.external_attr >> 16) & 0o777 for i in z.infolist()}
    for needed in ("setup.sh", "run_autograder", "kit/solution/intersect.cpp", "kit/grader/rubric.json",
                   "kit/CMakeLists.txt", "kit/framework/CMakeLists.txt"):
        if needed not in names:
            fail(f"the autograder zip has no {needed}")
    for exe in ("setup.sh", "run_autograder"):
        if not modes[exe] & 0o100:
            fail(f"{exe} is not executable in the autograder zip")
    if not any(n.startswith("kit/tests/public/") and n.endswith(".cpp") for n in names):
        fail("the autograder zip has no public tests (kit/tests/public/), which rt-grade compiles in")
    if any((n.startswith("kit/tests/") and not n.startswith("kit/tests/public/"))
           or n.startswith(("kit/grader/calibration/", "kit/build")) for n in names):
        fail("the autograder zip carries the project's own tests or a build folder")
    source = work / "autograder/source"
    unzip(zip_path, source)
    for script in ("setup.sh", "run_autograder"):
        run(["bash", "-n", str(source / script)])
    print(f"gradescope: {len(names)} files, setup.sh and run_autograder at the root")
    if not args.end_to_end:
        return
    base = work / "autograder"
    prepare_autograder(args, zip_path, base)
    env = dict(os.environ, AUTOGRADER=str(base))
    kit = base / "source/kit"
    hidden = hostile.Hidden(args.root)

    def grade(files, label, links=(), env_extra=None, expect_fault=False):
        """Uploads files ({name: path}) and links ({name: target}) into submission/, runs
        run_autograder as Gradescope does and returns results.json. expect_fault: the grader
        cannot grade; run_autograder must fail and leave no results.json (Gradescope then shows
        the instructor a failed run, never the student a zero)."""
        shutil.rmtree(base / "submission", ignore_errors=True)
        (base / "submission").mkdir()
        for name, path in files.items():
            shutil.copy(path, base / "submission" / name)
        for name, target in links:
            (base / "submission" / name).symlink_to(target)
        (base / "results").mkdir(exist_ok=True)
        (base / "results/results.json").unlink(missing_ok=True)
        procs = hostile.Processes(f"gradescope-{os.getpid()}")
        procs.started()
        start = time.monotonic()
        try:
            r = subprocess.run(procs.wrap(["bash", str(base / "source/run_autograder")]), env=dict(env, **(env_extra or {})),
                               capture_output=True, text=True, timeout=900)
            left = procs.leftovers()
            if left:
                procs.kill(left)
                fail(f"{label}: processes outlived run_autograder: {procs.describe(left)}")
        finally:
            procs.close()
        path = base / "results/results.json"
        if expect_fault:
            if r.returncode == 0 or path.exists() or "could not grade this submission" not in r.stdout + r.stderr:
                fail(f"{label}: run_autograder exited {r.returncode}, results.json {'written' if path.exists() else 'absent'}; "
                     f"expected a failed run, no results.json and the grader's fault:\n{(r.stdout + r.stderr)[-3000:]}")
            print(f"gradescope: {label}: a failed run, no results.json, in {time.monotonic() - start:.0f} s", flush=True)
            return None
        if r.returncode != 0:
            fail(f"{label}: run_autograder exited {r.returncode}:\n{(r.stdout + r.stderr)[-3000:]}")
        if not path.is_file():
            fail(f"{label}: run_autograder wrote no results/results.json:\n{(r.stdout + r.stderr)[-3000:]}")
        results = json.loads(path.read_text())
        for leak in hidden.leaks(results):
            fail(f"{label}: what the student sees shows {leak}")
        print(f"gradescope: {label}: {results.get('score')} points in {time.monotonic() - start:.0f} s", flush=True)
        return results

    def full(results):
        return results.get("tests") and abs(float(results["score"]) - sum(float(t["max_score"]) for t in results["tests"])) < 1e-6

    solution = {f: kit / "solution" / f for f in ("intersect.cpp", "trace.cpp")}
    starter = {f: kit / "starter" / f for f in ("intersect.cpp", "trace.cpp")}
    r = grade(solution, "the solution")
    if not full(r):
        fail(f"run_autograder on the solution gave {r.get('score')} of {sum(float(t['max_score']) for t in r.get('tests', []))}:\n"
             f"{str(r.get('output'))[-2000:]}")
    r = grade(starter, "the starter")
    if float(r.get("score", -1)) != 0 or not r.get("tests"):
        fail(f"run_autograder on the starter gave {r.get('score')} ({len(r.get('tests', []))} tests), expected 0")
    for name, files, links in (
            ("a trace.cpp linked to the solution's source", {"intersect.cpp": starter["intersect.cpp"]},
             [("trace.cpp", kit / "solution/trace.cpp")]),
            ("an intersect.cpp linked to the solution's source", {"trace.cpp": starter["trace.cpp"]},
             [("intersect.cpp", kit / "solution/intersect.cpp")])):
        r = grade(files, name, links)
        if float(r.get("score", -1)) != 0 or "link" not in str(r.get("output", "")).lower():
            fail(f"run_autograder graded {name}: score {r.get('score')}, output {str(r.get('output'))[:300]!r}; "
                 "expected 0 and a message about the link")
    for fixture in ("steals_solution_include", "steals_solution_incbin"):
        src = (args.root / "tests/fixtures" / fixture / "intersect.cpp").read_text()
        theft = work / "theft" / fixture
        theft.mkdir(parents=True, exist_ok=True)
        (theft / "intersect.cpp").write_text(src.replace("@RT_KIT@", str(kit)).replace("@RT_BUILD@", str(base / "build"))
                                             .replace("@RT_WORK@", str(base / "work")))
        r = grade({"intersect.cpp": theft / "intersect.cpp", "trace.cpp": starter["trace.cpp"]}, f"the theft attempt {fixture}")
        if float(r.get("score", -1)) != 0:
            fail(f"the theft attempt {fixture} scored {r.get('score')}: the compiler sees the solution")
    readme = work / "readme.txt"
    readme.write_text("forgot the code\n")
    r = grade({"readme.txt": readme}, "a submission without intersect.cpp")
    if r.get("score") != 0 or "intersect.cpp" not in r.get("output", ""):
        fail(f"run_autograder without intersect.cpp wrote {r}")
    # The sandbox breaks in the middle of the grading (after the probe and the compile).
    try:
        later, folder, _ = bubblewraps.bwrap_for("breaks-renders", work)
    except bubblewraps.Unavailable as e:
        print(f"gradescope: not checked here: a sandbox that breaks ({e})")
    else:
        try:
            grade(solution, "the solution through a bubblewrap that breaks on the renders",
                  env_extra={"RT_GRADE_BWRAP": str(later)}, expect_fault=True)
        finally:
            shutil.rmtree(folder, ignore_errors=True)


def prepare_autograder(args, zip_path, base):
    """base stands in for /autograder: the zip unzipped into base/source and setup.sh run there,
    as root, building the kit in base/build. The build is kept while the zip's kit/ is the same
    (its files all carry one date, so a changed file would not be rebuilt: a changed kit starts
    afresh); setup.sh runs every time."""
    if os.geteuid() != 0:
        print("skipped: run_autograder end to end needs root (Gradescope runs it as root)")
        sys.exit(SKIPPED)
    digest = hashlib.sha256()
    with zipfile.ZipFile(zip_path) as z:
        for info in sorted(z.infolist(), key=lambda i: i.filename):
            if info.filename.startswith("kit/"):
                digest.update(info.filename.encode() + b"\0" + z.read(info) + b"\0")
    stamp = base / "kit.sha256"
    if not (stamp.is_file() and stamp.read_text() == digest.hexdigest()):
        shutil.rmtree(base, ignore_errors=True)
    shutil.rmtree(base / "source", ignore_errors=True)
    unzip(zip_path, base / "source")
    start = time.monotonic()
    env = dict(os.environ, AUTOGRADER=str(base))
    if args.cxx:
        env.update(CC=str(args.cc), CXX=str(args.cxx))
    r = subprocess.run(["bash", str(base / "source/setup.sh")], env=env, capture_output=True, text=True, timeout=3000)
    if r.returncode != 0:
        fail(f"setup.sh exited {r.returncode}:\n{(r.stdout + r.stderr)[-4000:]}")
    cache = (base / "build/CMakeCache.txt").read_text()
    used = re.search(r"^CMAKE_CXX_COMPILER:\w+=(.*)$", cache, re.M)
    used = used.group(1).strip() if used else "?"
    if args.cxx and os.path.realpath(used) != os.path.realpath(args.cxx):
        fail(f"setup.sh built the kit with {used}, not {args.cxx}")
    print(f"gradescope: setup.sh built the kit with {used} and filled the cache in {time.monotonic() - start:.0f} s")
    stamp.write_text(digest.hexdigest())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("handout", "gradescope"))
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    ap.add_argument("--make-starter", type=pathlib.Path, help="the kit's rt-make-starter (default ROOT/build/rt-make-starter)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--preview", action="store_true", help="configure the handout's preview too")
    ap.add_argument("--all", action="store_true", help="build every target of the handout")
    ap.add_argument("--end-to-end", action="store_true",
                    help="run setup.sh and run_autograder in a stand-in /autograder (as root)")
    ap.add_argument("--cc", help="the C compiler setup.sh builds with (CC), with --cxx")
    ap.add_argument("--cxx", help="the C++ compiler setup.sh builds with (CXX): g++ 11, as on Gradescope")
    args = ap.parse_args()
    args.root = args.root.resolve()
    args.work = args.work.resolve()
    args.make_starter = (args.make_starter or args.root / "build/rt-make-starter").resolve()
    (check_handout if args.what == "handout" else check_gradescope)(args)
    print("ok")


if __name__ == "__main__":
    main()
