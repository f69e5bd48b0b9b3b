#!/usr/bin/env python3
"""The two zips of grader/package/package.py, checked as their users meet them.

  handout     unzips with unzip, holds no solution code (no line of a BEGIN/END SOLUTION region of
              solution/*.cpp, in any file) and none of the instructor's files; then its README's
              commands run as written in the unzipped folder, as a student runs them (see student).
  student     the README's commands of an unzipped handout (--kit), exactly as written, in order,
              each checked: ./rt setup builds the starter, the preview and the public tests and
              installs the packages the README lists; ./rt test runs the public tests, every [hit]
              case failing and every [miss] case passing on the starter's stubs; ./rt test -R X
              runs only those; ./rt render writes a PNG of the scene's size, all background;
              ./rt preview --headless --screenshot saves a PNG of that size; ./rt preview opens
              its window (under xvfb-run without a display), which Q closes (xdotool). --enter
              runs each command on another system (tools/ci-debian13: a Debian 13 root).
              With --rt-grade (handout), a test case the grader writes is run there as a student
              saves it: a tree with a bug in each routine (tests/fixtures/two_bugs) is graded, the
              differential tests' cases are read from results.json (the same in report.html),
              each saved as a file of its own in tests/public/; ./rt test -R regression fails both
              with the buggy routines in starter/ and passes both with the solution's.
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


def secret_material(root, kit, files):
    """What of the instructor's material the text files of a handout show: a hidden scene's name,
    description or JSON lines and a hidden test's name (hostile.Hidden, the check of a grading's
    reports), and a catalogued mistake's id (grader/mistakes/<id>.json: the report names a
    diagnosed mistake by its title, and the handout lists none)."""
    hidden = hostile.Hidden(root)
    ids = sorted(p.stem for p in (root / "grader/mistakes").glob("*.json"))
    found = []
    for p in files:
        try:
            text = p.read_bytes().decode()
        except UnicodeDecodeError:
            continue  # an image
        rel = p.relative_to(kit)
        found += [f"{rel} shows {what}" for what in hidden.found_in(text)]
        found += [f"{rel} names the mistake {m!r}" for m in ids if re.search(rf"\b{re.escape(m)}\b", text)]
    return found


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
                      "tools", "docs/instructor-guide.md", "docs/grading.md", "docs/speed-vs-accuracy.md"):
        if (kit / forbidden).exists():
            fail(f"the handout holds {forbidden}")
    hidden = {p.name for p in (args.root / "grader/hidden").rglob("*") if p.is_file()} \
        if (args.root / "grader/hidden").is_dir() else set()
    secret = solution_lines(args)
    leaks = secret_material(args.root, kit, files)
    if leaks:
        fail("the handout shows what a student may not see:\n  " + "\n  ".join(leaks))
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
    # grading.json: the rubric's image rule for the public scenes, and nothing else of the rubric.
    rubric = json.loads((args.root / "grader/rubric.json").read_text())
    rule = json.loads((kit / "grading.json").read_text()) if (kit / "grading.json").is_file() else None
    expected = {"pixel_threshold": rubric["comparison"]["pixel_threshold"],
                "full_marks_at_most": rubric["comparison"]["full_marks_at_most"],
                "zero_marks_from": rubric["comparison"]["zero_marks_from"],
                "scene_points": rubric["groups"]["scenes"]["scene"],
                "precision_scene_points": rubric["groups"]["stability"]["scene"],
                "precision_scenes": rubric["groups"]["stability"]["scenes"]}
    if rule is None or {k: rule.get(k) for k in expected} != expected or set(rule) != {*expected, "about", "scenes"}:
        fail(f"the handout's grading.json is not the rubric's image rule: {rule}")
    print(f"handout: {len(files)} files, none with any of {len(secret)} solution lines")
    run_student_commands(kit, [], args.jobs)
    # View 5's grade in the handout, for a correct tree (the kit's solution, a tree folder outside
    # the handout): within tolerance, full marks, on every scene but the precision ones.
    command = f"build/rt-preview scenes/*.json --grade --tree {shlex_quote(args.root / 'solution')}"
    r = subprocess.run(["bash", "-c", f"cd {shlex_quote(kit)} && {command}"], capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        fail(f"`{command}` in the handout exited {r.returncode}:\n{(r.stdout + r.stderr)[-3000:]}")
    grades = handout_grades(kit, r.stdout, command)
    short = {n: g for n, g in grades.items() if g["graded"] == "yes" and float(g["score"]) != float(g["points"])}
    if short:
        fail(f"`{command}`: the solution is not within tolerance of the reference images on {sorted(short)}:\n{r.stdout}")
    print(f"handout: the solution's grade in view 5: full marks on the {sum(g['graded'] == 'yes' for g in grades.values())} "
          f"scenes graded, the precision scenes counted only")
    if args.rt_grade:
        check_regression_cases(args, kit)


# --- A test case from the grader's report, saved in the handout as a student saves it -----------

PASTE = "As a test case to paste into a test file:\n"


def patched_solution(root, patch):
    """solution/intersect.cpp with the exact replacements of a fixture's patch.json."""
    text = (root / "solution/intersect.cpp").read_text()
    for r in json.loads(patch.read_text())["replacements"]:
        if text.count(r["from"]) != 1:
            fail(f"{patch}: {r['from']!r} is not in solution/intersect.cpp exactly once")
        text = text.replace(r["from"], r["to"])
    return text


def check_regression_cases(args, kit):
    import html
    work = args.work / "handout-regression"
    shutil.rmtree(work, ignore_errors=True)
    tree = work / "two_bugs"
    tree.mkdir(parents=True)
    buggy = patched_solution(args.root, args.root / "tests/fixtures/two_bugs/patch.json")
    (tree / "intersect.cpp").write_text(buggy)
    shutil.copy(args.root / "solution/trace.cpp", tree / "trace.cpp")
    out = work / "grade"
    run([str(args.rt_grade), str(tree), "--out", str(out), "--seed", "1", "--jobs", str(args.jobs)])
    results = json.loads((out / "results.json").read_text())
    report = html.unescape((out / "report.html").read_text())
    cases = {}
    for t in results.get("tests", []):
        if "differential test" not in t["name"] or PASTE not in t.get("output", ""):
            continue
        case = t["output"].split(PASTE, 1)[1]
        if case not in report:
            fail(f"the test case of {t['name']!r} in results.json is not the one report.html shows:\n{case}")
        tag = t["name"].split(":", 1)[0]
        cases[tag] = case
    if sorted(cases) != ["sphere", "triangle"]:
        fail(f"grading {tree} gave test cases to paste for {sorted(cases)}, expected one for each routine: "
             f"{[t['name'] for t in results.get('tests', [])]}")
    starter = (kit / "starter/intersect.cpp").read_text()
    saved = []
    for tag, case in sorted(cases.items()):
        path = kit / f"tests/public/test_regression_{tag}.cpp"
        path.write_text(case)
        saved.append(path)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("RT_", "CTEST_"))}
    try:
        for label, source, should_pass in (("the buggy routines", buggy, False),
                                           ("the solution's routines", (args.root / "solution/intersect.cpp").read_text(), True)):
            (kit / "starter/intersect.cpp").write_text(source)
            command = "./rt test -R regression"
            start = time.monotonic()
            r = subprocess.run(["bash", "-c", command], capture_output=True, text=True, timeout=600, env=env, cwd=kit)
            output = r.stdout + r.stderr
            names = {re.sub(r"^starter: ?", "", n): ok for n, ok in ctest_results(output).items()}
            expected = {next(line[len('TEST_CASE("'):].split('"', 1)[0] for line in case.splitlines()
                             if line.startswith('TEST_CASE("')) for case in cases.values()}
            if set(names) != expected:
                fail(f"`{command}` with {label} in starter/ ran {sorted(names)}, expected the saved cases {sorted(expected)}:\n"
                     f"{output[-3000:]}")
            if any(ok != should_pass for ok in names.values()) or (r.returncode == 0) != should_pass:
                fail(f"`{command}` with {label} in starter/ exited {r.returncode}: {names}, expected every case to "
                     f"{'pass' if should_pass else 'fail'}:\n{output[-3000:]}")
            print(f"handout: the grader's two test cases, each saved as a file of its own in tests/public/: "
                  f"`{command}` with {label} {'passes' if should_pass else 'fails'} both "
                  f"({time.monotonic() - start:.0f} s)", flush=True)
    finally:
        (kit / "starter/intersect.cpp").write_text(starter)
        for path in saved:
            path.unlink()


# --- The handout's README, run as a student runs it ---------------------------------------------

def readme_commands(kit):
    """The ./rt command lines of the README's sh blocks, in order, without their comments."""
    commands, in_sh = [], False
    for line in (kit / "README.md").read_text().splitlines():
        stripped = line.strip()
        if stripped.startswith("```"):
            in_sh = stripped in ("```sh", "```bash", "```shell")
            continue
        if in_sh:
            command = re.sub(r"\s+#.*$", "", stripped)
            if command.startswith("./rt"):
                commands.append(command)
    return commands


def readme_packages(kit):
    """The package names of the README's ```text block that follows the words "installs these"."""
    text = (kit / "README.md").read_text()
    m = re.search(r"installs these.*?```text\n(.*?)```", text, re.S)
    return sorted(m.group(1).split()) if m else None


def png_size(path):
    data = path.read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        fail(f"{path} is not a PNG")
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def png_colours(path, most=2):
    """Up to `most` distinct pixel values of an 8-bit RGB or RGBA PNG (a minimal reader: enough to
    tell a picture from an image of one colour)."""
    import zlib
    data = path.read_bytes()
    width, height = png_size(path)
    depth, kind, interlace = data[24], data[25], data[28]
    if depth != 8 or kind not in (2, 6) or interlace:
        fail(f"{path}: a PNG of depth {depth}, colour type {kind}, interlace {interlace}: not what ./rt render writes")
    channels = 3 if kind == 2 else 4
    raw, at = b"", 8
    while at < len(data):
        length = int.from_bytes(data[at:at + 4], "big")
        if data[at + 4:at + 8] == b"IDAT":
            raw += data[at + 8:at + 8 + length]
        at += 12 + length
    raw = zlib.decompress(raw)
    stride = width * channels
    previous, seen = bytearray(stride), set()
    for y in range(height):
        kind_of_filter, row = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = row[x - channels] if x >= channels else 0
            b = previous[x]
            c = previous[x - channels] if x >= channels else 0
            if kind_of_filter == 1:
                row[x] = (row[x] + a) & 255
            elif kind_of_filter == 2:
                row[x] = (row[x] + b) & 255
            elif kind_of_filter == 3:
                row[x] = (row[x] + (a + b) // 2) & 255
            elif kind_of_filter == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[x] = (row[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        for x in range(0, stride, channels):
            seen.add(bytes(row[x:x + channels]))
        if len(seen) >= most:
            break
        previous = row
    return seen


def scene_size(kit, scene):
    image = json.loads((kit / scene).read_text())["image"]
    return image["width"], image["height"]


def ctest_results(output):
    """{test name: passed} from ctest's progress lines."""
    results = {}
    for m in re.finditer(r"^\s*\d+/\d+ Test\s+#\d+: (.+?) \.{3,}\s*(\**)(Passed|Failed|Exception|Timeout|Not Run|Skipped|Disabled)",
                         output, re.M):
        results[m.group(1).strip()] = m.group(3) == "Passed"
    return results


def tagged_cases(binary, tag, enter=()):
    """The names of the test cases of `binary` with `tag`, in Catch2 2 or 3 (run through `enter`)."""
    # Catch2 2 lists with --list-test-names-only (its exit status: how many), 3 with --verbosity quiet.
    for listing in (["--list-test-names-only"], ["--list-tests", "--verbosity", "quiet"]):
        r = subprocess.run([*enter, str(binary), f"[{tag}]", *listing], capture_output=True, text=True, timeout=60)
        names = [line.strip() for line in r.stdout.splitlines() if line.strip()]
        if 0 <= r.returncode < 128 and names and "Unrecognised" not in r.stdout + r.stderr:
            return set(names)
    fail(f"{binary} lists no test cases tagged [{tag}]")


WINDOW = r"""
set -u
cd "$1"
shift
if [ -z "${DISPLAY:-}" ]; then
  command -v xvfb-run >/dev/null || { echo "no display and no xvfb-run: the window cannot be opened here"; exit 77; }
  exec xvfb-run -a -s "-screen 0 1280x1024x24" bash "$0" "$PWD" "$@"
fi
"$@" > preview-window.log 2>&1 &
pid=$!
if command -v xdotool >/dev/null; then
  wid=$(timeout 120 xdotool search --sync --onlyvisible --name '^rt-preview' | head -n 1)
  [ -n "$wid" ] || { echo "no window of rt-preview within 120 s"; kill -9 "$pid"; exit 1; }
  echo "window $wid: $(xdotool getwindowname "$wid")"
  sleep 1
  xdotool windowfocus --sync "$wid" 2>/dev/null; xdotool key q
  for i in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$pid" 2>/dev/null; then echo "still running 10 s after Q"; kill -9 "$pid"; exit 1; fi
  wait "$pid"; rc=$?
  echo "quit with Q, exit $rc"
  exit "$rc"
fi
echo "no xdotool: the window is left open 10 s, then stopped"
sleep 10
kill -0 "$pid" 2>/dev/null || { wait "$pid"; echo "rt-preview ended by itself, exit $?"; exit 1; }
kill -TERM "$pid"; wait "$pid"
echo "still open after 10 s"
exit 0
"""


def run_student_commands(kit, enter, jobs):
    """Runs the handout's README commands in `kit` exactly as written and checks what each gives.
    `enter`: a prefix that runs a command on the student's system (a Debian 13 root), else here.
    The environment is a student's: none of the kit's own RT_* variables."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("RT_", "CTEST_"))}
    commands = readme_commands(kit)
    if not commands or commands[0] != "./rt setup":
        fail(f"the handout's README does not start with ./rt setup: {commands}")
    for needed in ("./rt test", "./rt render", "./rt preview"):
        if not any(c == needed or c.startswith(needed + " ") for c in commands):
            fail(f"the handout's README has no {needed} command in its sh blocks: {commands}")

    def student(command, timeout=900, script=None):
        argv = ["bash", "-c", f"cd {shlex_quote(kit)} && {command}"] if script is None else script
        start = time.monotonic()
        r = subprocess.run([*enter, *argv], capture_output=True, text=True, timeout=timeout, env=env, cwd=kit)
        print(f"handout: `{command}` exited {r.returncode} in {time.monotonic() - start:.0f} s", flush=True)
        return r

    def expect_zero(command, r):
        if r.returncode != 0:
            fail(f"`{command}` in the handout exited {r.returncode}:\n{(r.stdout + r.stderr)[-4000:]}")

    build = kit / "build"
    everything = None  # the number of public tests, from the README's ./rt test
    for command in commands:
        words = command.split()
        sub = words[1] if len(words) > 1 else ""
        if sub == "setup":
            r = student(command)
            expect_zero(command, r)
            for target in ("rt-render-starter", "rt-preview", "rt-preview-server", "rt-intersection-tests"):
                if not (build / target).is_file():
                    fail(f"`{command}` built no build/{target}:\n{(r.stdout + r.stderr)[-2000:]}")
            ninja = (build / "build.ninja").read_text()
            for target in ("rt-make-starter", "rt_framework_double", "rt-grade", "rt-bench"):
                if f"\nbuild {target}: phony" in ninja:
                    fail(f"the handout's build has a target {target}, which a student never uses")
            packages = student("./rt setup --list", timeout=120)
            expect_zero("./rt setup --list", packages)
            listed, shown = sorted(packages.stdout.split()), readme_packages(kit)
            if shown != listed:
                fail(f"the handout's README lists the packages {shown}, its ./rt setup installs {listed}")
            # What it installed where they were missing (all of them on a fresh system): the list.
            installed = re.findall(r"^rt: installing (.*)$", r.stdout + r.stderr, re.M)
            installed = sorted(" ".join(installed).split())
            if not set(installed) <= set(listed):
                fail(f"`{command}` installed {sorted(set(installed) - set(listed))}, which the README does not list")
            print(f"handout: setup built the starter, the preview and the public tests; the README lists the "
                  f"{len(listed)} packages it installs; it installed {len(installed)} here: {' '.join(installed) or 'none'}")
        elif sub == "test":
            r = student(command, timeout=600)
            out = r.stdout + r.stderr
            results = ctest_results(out)
            if r.returncode in (0,) or r.returncode >= 128 or not results:
                fail(f"`{command}` on the starter exited {r.returncode}, expected failing tests reported by ctest:\n{out[-3000:]}")
            names = {re.sub(r"^starter: ?", "", n): ok for n, ok in results.items()}
            filters = [words[i + 1] for i, w in enumerate(words[:-1]) if w == "-R"]
            if not filters:
                hits = tagged_cases(build / "rt-intersection-tests", "hit", enter)
                misses = tagged_cases(build / "rt-intersection-tests", "miss", enter)
                if not (hits | misses) <= set(names):
                    fail(f"`{command}` ran {len(names)} tests, fewer than the [hit] and [miss] cases")
                wrong = sorted(n for n in hits if names.get(n, True)) + sorted(n for n in misses if not names.get(n, False))
                if wrong:
                    fail(f"on the starter, whose routines never hit, a [hit] case passed or a [miss] case failed: {wrong}")
                everything = len(names)
                print(f"handout: `{command}`: {everything} public tests, {sum(names.values())} pass on the starter "
                      f"(every [miss] case among them), {everything - sum(names.values())} fail (every [hit] case among them)")
            else:
                if not all(re.search(f, n) for f in filters for n in results) or (everything and len(names) >= everything):
                    fail(f"`{command}` ran {sorted(names)}: not only the tests matching {filters}")
                print(f"handout: `{command}`: {len(names)} of the {everything} tests")
        elif sub == "render":
            r = student(command, timeout=300)
            expect_zero(command, r)
            out = kit / words[words.index("-o") + 1]
            scene = next(w for w in words if w.endswith(".json"))
            if not out.is_file() or png_size(out) != scene_size(kit, scene):
                fail(f"`{command}` wrote {out if out.is_file() else 'no image'}, not a PNG of {scene_size(kit, scene)}")
            if len(png_colours(out)) != 1:
                fail(f"`{command}`: the starter's image is not all background, yet its routines are stubs")
            print(f"handout: `{command}`: a {png_size(out)} PNG, all background (the starter's stubs)")
        elif sub == "preview" and "--screenshot" in words:
            out = kit / words[words.index("--screenshot") + 1]
            r = student(command, timeout=300)
            expect_zero(command, r)
            scene = next(w for w in words if w.endswith(".json"))
            if not out.is_file() or png_size(out) != scene_size(kit, scene):
                fail(f"`{command}` saved {out if out.is_file() else 'no screenshot'}, not a PNG of {scene_size(kit, scene)}")
            print(f"handout: `{command}`: a {png_size(out)} screenshot")
        elif sub == "preview" and "--grade" in words:
            r = student(command, timeout=300)
            expect_zero(command, r)
            grades = handout_grades(kit, r.stdout, command)
            if any(g["graded"] == "yes" and g["score"] != "0.000" for g in grades.values()):
                fail(f"`{command}`: the starter, whose routines never hit, got points:\n{r.stdout}")
            print(f"handout: `{command}`: {len(grades)} scenes counted against their reference images, "
                  f"{sum(g['graded'] == 'yes' for g in grades.values())} graded (0 points each, the starter)")
        elif sub == "preview":
            script = kit.parent / "preview-window.sh"
            script.write_text(WINDOW)
            r = student(command, timeout=300, script=["bash", str(script), str(kit), *words])
            log = kit / "preview-window.log"
            detail = (r.stdout + r.stderr + "\n--- rt-preview:\n" + (log.read_text() if log.is_file() else ""))[-3000:]
            if r.returncode == 77:
                print(f"handout: `{command}` not run: {r.stdout.strip()}")
            elif r.returncode != 0:
                fail(f"`{command}` in the handout: {detail}")
            else:
                print(f"handout: `{command}`: {r.stdout.strip().splitlines()[-1]}")
        else:
            fail(f"the handout's README has `{command}`, which this test does not know how to check")


GRADE_LINE = re.compile(r"^rt-preview grade: scene=(?P<scene>\S+) truth=(?P<truth>\S+) differing=(?P<differing>\d+) "
                        r"object_pixels=(?P<objects>\d+) share=(?P<share>\S+) graded=(?P<graded>yes|no) "
                        r"score=(?P<score>\S+) points=(?P<points>\S+)$")


def handout_grades(kit, out, command):
    """The lines of `rt-preview --grade` in a handout: one per public scene, against the reference
    image, graded by grading.json's points, the precision scenes counted but not graded."""
    rule = json.loads((kit / "grading.json").read_text())
    grades = {}
    for line in out.splitlines():
        m = GRADE_LINE.match(line)
        if not m:
            fail(f"`{command}` printed a line that is not a grade: {line!r}")
        grades[m["scene"]] = m.groupdict()
    scenes = sorted(p.stem for p in (kit / "scenes").glob("*.json"))
    if sorted(grades) != scenes:
        fail(f"`{command}` graded {sorted(grades)}, not the handout's scenes {scenes}")
    for name, g in grades.items():
        precision = name in rule["precision_scenes"]
        points = rule["precision_scene_points"] if precision else rule["scenes"].get(name, rule["scene_points"])
        if g["truth"] != "reference" or g["graded"] != ("no" if precision else "yes") or float(g["points"]) != points:
            fail(f"`{command}` on {name}: {g} (expected the reference image as the truth, {points} points, "
                 f"{'no grade: a precision scene' if precision else 'a grade'})")
    return grades


def shlex_quote(path):
    import shlex
    return shlex.quote(str(path))


def check_student(args):
    """The README's commands of an unzipped handout (--kit), run through --enter."""
    import shlex
    run_student_commands(args.kit.resolve(), shlex.split(args.enter or ""), args.jobs)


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
            (base / "submission" / name).parent.mkdir(parents=True, exist_ok=True)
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
    # An upload with two intersect.cpp and none at the top is refused with both named; with one
    # at the top, that one is graded (a backup elsewhere ignored), and the page says which files.
    r = grade({"attempts/v1/intersect.cpp": starter["intersect.cpp"], "attempts/v2/intersect.cpp": solution["intersect.cpp"]},
              "two intersect.cpp, none at the top")
    if r.get("score") != 0 or "attempts/v1/intersect.cpp" not in r.get("output", "") or "attempts/v2/intersect.cpp" not in r.get("output", ""):
        fail(f"run_autograder with two intersect.cpp wrote {str(r)[:600]}")
    r = grade({"intersect.cpp": solution["intersect.cpp"], "attempts/v1/intersect.cpp": starter["intersect.cpp"]},
              "one intersect.cpp at the top and a backup")
    if not full(r) or "<code>intersect.cpp</code> from <code>intersect.cpp</code>" not in r.get("output", "") \
            or "starter (not in your upload)" not in r.get("output", ""):
        fail(f"run_autograder with a backup beside the top intersect.cpp gave {r.get('score')}: {str(r.get('output'))[:600]}")
    # A bug outside the catalogue: the page opens with the score by group, then the diagnosis
    # naming the routine and the rays it gets wrong, and only then which files were graded.
    bug = work / "bug" / "intersect.cpp"
    bug.parent.mkdir(parents=True, exist_ok=True)
    bug.write_text(solution["intersect.cpp"].read_text().replace(
        "    if (ahead2) return t2;  // the origin is inside the sphere: the far root\n", ""))
    r = grade({"intersect.cpp": bug}, "a sphere that misses from inside")
    page = str(r.get("output", ""))
    heads = re.findall(r"<h3>([^<]*)</h3>", page)
    if not heads or not heads[0].startswith("Diagnosis") or "intersectSphere is wrong on rays from inside" not in page \
            or "<!-- rt-grade" in page or page.find("<code>intersect.cpp</code> from") < page.find("Diagnosis"):
        fail(f"the page of a sphere that misses from inside opens with {heads[:3]}: {page[:800]}")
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
    ap.add_argument("what", choices=("handout", "gradescope", "student"))
    ap.add_argument("--root", type=pathlib.Path, help="the kit (handout, gradescope)")
    ap.add_argument("--work", type=pathlib.Path, help="a folder for the zips and their builds (handout, gradescope)")
    ap.add_argument("--kit", type=pathlib.Path, help="student: an unzipped handout, to run its README's commands in")
    ap.add_argument("--enter", help="student: the command prefix that runs a command on the student's system")
    ap.add_argument("--make-starter", type=pathlib.Path, help="the kit's rt-make-starter (default ROOT/build/rt-make-starter)")
    ap.add_argument("--rt-grade", type=pathlib.Path,
                    help="handout: the kit's rt-grade, to grade a buggy tree and run its test cases in the handout")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--end-to-end", action="store_true",
                    help="run setup.sh and run_autograder in a stand-in /autograder (as root)")
    ap.add_argument("--cc", help="the C compiler setup.sh builds with (CC), with --cxx")
    ap.add_argument("--cxx", help="the C++ compiler setup.sh builds with (CXX): g++ 11, as on Gradescope")
    args = ap.parse_args()
    if args.what == "student":
        if not args.kit:
            ap.error("student needs --kit")
        check_student(args)
        print("ok")
        return
    if not args.root or not args.work:
        ap.error(f"{args.what} needs --root and --work")
    args.root = args.root.resolve()
    args.work = args.work.resolve()
    args.make_starter = (args.make_starter or args.root / "build/rt-make-starter").resolve()
    args.rt_grade = args.rt_grade.resolve() if args.rt_grade else None
    (check_handout if args.what == "handout" else check_gradescope)(args)
    print("ok")


if __name__ == "__main__":
    main()
