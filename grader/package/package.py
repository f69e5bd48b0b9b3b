#!/usr/bin/env python3
"""Writes the two zips the kit ships (run as `rt-grade gradescope|handout [--out FILE]`):

  gradescope   the Gradescope autograder: setup.sh and run_autograder at the root, the kit
               (solution, hidden scenes and tests, rubric, mistakes included) under kit/.
  handout      the student's zip: the framework, the starter, the public scenes, reference images
               and public tests, cmake/, rt, README and docs. No solution, hidden scenes or tests,
               rubric, mistakes, calibration trees, fixtures or grader code.

Files are those git knows or would add when the kit is a git checkout (tracked, or untracked and
not ignored: never a build folder), else every file of the folder.
"""
import argparse
import json
import os
import pathlib
import re
import stat
import subprocess
import sys
import zipfile

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent

# What a student gets. Everything else of the kit stays with the instructor.
HANDOUT = ["CMakeLists.txt", "README.md", "rt", "cmake/", "framework/", "starter/", "scenes/",
           "reference_images/", "tests/public/", "docs/"]
# Never in a handout, whatever the list above grows to hold.
HANDOUT_NEVER = ["solution/", "tools/", "grader/hidden/", "grader/mistakes/", "grader/calibration/", "grader/src/",
                 "grader/package/", "grader/rubric.json", "grader/CMakeLists.txt", "grader/speed/",
                 "tests/CMakeLists.txt", "tests/grader/", "tests/fixtures/", "tests/preview/", "lab/",
                 "docs/instructor-guide.md", "docs/speed-vs-accuracy.md",
                 # The instructor's grading page (the catalogue of mistakes, the hidden scenes, the
                 # sandbox): the student's is docs/grading-for-students.md.
                 "docs/grading.md",
                 # The maintainers' map of the kit (the grader's files, the catalogue's how-to).
                 "docs/architecture.md"]
# The kit's README is the instructor's: the handout's README.md is written for the student.
HANDOUT_README = HERE / "handout-README.md"
# What the autograder needs to build rt-grade and grade: the kit and the public tests (compiled into
# rt-grade), less the project's own tests and the lab.
GRADESCOPE = ["CMakeLists.txt", "rt", "cmake/", "framework/", "starter/", "solution/", "scenes/",
              "reference_images/", "grader/", "tests/public/", "tools/"]
GRADESCOPE_NEVER = ["grader/calibration/", "grader/package/", "grader/bench/"]


def kit_files(root):
    """Paths relative to root: tracked or addable files when root is a checkout, else every file."""
    try:
        out = subprocess.run(["git", "-C", str(root), "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                             capture_output=True, check=True)
        # Once each: a file in a merge's conflict is listed once per stage.
        files = sorted({f for f in out.stdout.decode().split("\0") if f})
        return [f for f in files if (root / f).is_file()]
    except (subprocess.CalledProcessError, FileNotFoundError):
        return [str(p.relative_to(root)) for p in root.rglob("*") if p.is_file() and ".git" not in p.parts]


def selected(files, keep, never):
    def under(f, prefixes):
        return any(f == p or (p.endswith("/") and f.startswith(p)) for p in prefixes)
    return sorted(f for f in files if under(f, keep) and not under(f, never))


def add_file(z, arcname, data, executable=False):
    info = zipfile.ZipInfo(arcname, date_time=(2024, 1, 1, 0, 0, 0))
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = ((0o755 if executable else 0o644) | stat.S_IFREG) << 16
    z.writestr(info, data)


def write_zip(out, entries):
    """entries: (arcname, bytes, executable). Written beside and renamed: no half-written zip."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    with zipfile.ZipFile(tmp, "w") as z:
        for arcname, data, executable in entries:
            add_file(z, arcname, data, executable)
    os.replace(tmp, out)


def file_entries(root, files, prefix=""):
    for f in files:
        p = root / f
        yield prefix + f, p.read_bytes(), bool(p.stat().st_mode & stat.S_IXUSR)


def solution_lines(root, make_starter):
    """The lines of solution/'s BEGIN/END SOLUTION regions that are code a student could only have
    from the solution, as rt-make-starter (the kit's one reader of those markers) lists them."""
    if not make_starter.is_file():
        sys.exit(f"handout: {make_starter} does not exist: build the kit first (./rt setup) or name it with --make-starter")
    r = subprocess.run([str(make_starter), "--solution-lines", str(root / "solution")], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"handout: {make_starter} --solution-lines {root / 'solution'} failed: {r.stderr.strip()}")
    return {line for line in r.stdout.splitlines() if line}


def public_image_rule(root):
    """grading.json, the part of grader/rubric.json a student may see: the numbers the preview's
    view 5 counts and grades an image with (docs/grading.md states them), nothing else of the
    rubric."""
    path = root / "grader/rubric.json"
    try:
        rubric = json.loads(path.read_text())
        comparison, groups = rubric["comparison"], rubric["groups"]
        scenes = sorted(p.stem for p in (root / "scenes").glob("*.json"))
        rule = {
            "about": "The grader's image rule for the public scenes, as the preview's view 5 counts and grades by it "
                     "(docs/grading.md, \"Images\"; written from the course's rubric).",
            "pixel_threshold": comparison["pixel_threshold"],
            "full_marks_at_most": comparison["full_marks_at_most"],
            "zero_marks_from": comparison["zero_marks_from"],
            "scene_points": groups["scenes"]["scene"],
            "scenes": {name: points for name, points in rubric["scenes"].items() if name in scenes},
            "precision_scenes": [name for name in groups["stability"]["scenes"] if name in scenes],
            "precision_scene_points": groups["stability"]["scene"],
        }
    except (OSError, ValueError, KeyError, TypeError) as e:
        sys.exit(f"handout: {path}: cannot take the image rule from it: {e!r}")
    return (json.dumps(rule, indent=2) + "\n").encode()


def handout(root, out, make_starter):
    files = selected(kit_files(root), HANDOUT, HANDOUT_NEVER)
    if "starter/intersect.cpp" not in files:
        sys.exit(f"handout: {root}/starter/intersect.cpp is not part of the kit (is starter/ committed?)")
    entries = [e for e in file_entries(root, files, "raytracing-kit/") if e[0] != "raytracing-kit/README.md"]
    entries.append(("raytracing-kit/README.md", HANDOUT_README.read_bytes(), False))
    entries.append(("raytracing-kit/grading.json", public_image_rule(root), False))
    # A last guard against the list above letting solution code through (e.g. a scene comment or
    # a doc that quotes it): a handout that would carry a line of a solution region is not written.
    secret = solution_lines(root, make_starter) if (root / "solution").is_dir() else set()
    for arcname, data, _ in entries:
        text = data.decode(errors="replace")
        for s in secret:
            if s in text:
                sys.exit(f"handout: {arcname} holds a line of the solution ({s!r}); not writing {out}")
    write_zip(out, entries)
    print(f"wrote {out} ({len(entries)} files)")


SETUP_SH = r"""#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder image (Ubuntu 22.04, where the
# kit keeps to OpenImageIO 2.2, CLI11 2.1, Catch2 2.13.8, CMake 3.22 and g++ 11). It builds the
# grader from the kit in source/kit and fills its cache (rt-grade prepare: the solution in float
# and double, the starter's outcomes, the solution's renders of the fixed scenes), so that grading
# a submission builds and renders only the submission.
# (AUTOGRADER stands in for /autograder in the kit's own test.)
set -euo pipefail
AG="${AUTOGRADER:-/autograder}"
export DEBIAN_FRONTEND=noninteractive
# The kit's build dependencies less the preview's and the lab's, and bubblewrap for the sandbox.
PACKAGES=(cmake ninja-build g++ pkg-config python3 libglm-dev nlohmann-json3-dev libtinyobjloader-dev
          libcli11-dev libopenimageio-dev catch2 bubblewrap)
if ! dpkg -s "${PACKAGES[@]}" >/dev/null 2>&1; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${PACKAGES[@]}" >/dev/null
fi
cmake -S "$AG/source/kit" -B "$AG/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DRT_BUILD_PREVIEW=OFF -DRT_BUILD_LAB=OFF -DRT_BUILD_TESTS=OFF
cmake --build "$AG/build" -j "$(nproc)" --target rt-grade
# The lab's measured variants, when the instructor's ./rt bench wrote them before the zip was made:
# the report's accuracy maps place the student's routines among them.
if [ -f "$AG/source/lab-accuracy.csv" ]; then
  mkdir -p "$AG/build/bench"
  cp "$AG/source/lab-accuracy.csv" "$AG/build/bench/accuracy.csv"
fi
# Student code runs as this user (rt-grade drops to it for every child it starts).
id student >/dev/null 2>&1 || useradd --system --no-create-home --shell /usr/sbin/nologin student
"$AG/build/rt-grade" prepare
# The diagnosis's catalogue of mistakes does not depend on a submission either: grading the
# starter once (it loses every point) builds, renders and tests every mistake into the cache.
"$AG/build/rt-grade" "$AG/source/kit/starter" --out "$AG/build/starter-grade" --quiet
rm -rf "$AG/build/starter-grade"
"""

RUN_AUTOGRADER = r"""#!/usr/bin/env bash
# Gradescope runs this for every submission, as root, in /autograder. It grades the submission with
# rt-grade and writes /autograder/results/results.json, whatever happens.
# (AUTOGRADER stands in for /autograder in the kit's own test.)
set -uo pipefail
AG="${AUTOGRADER:-/autograder}"
BUILD="$AG/build"
RESULTS="$AG/results/results.json"
WORK="$AG/work"
mkdir -p "$AG/results"
rm -rf "$WORK" && mkdir -p "$WORK/submission"

fail() {  # A results.json that says why no grade could be given (not "failed to execute").
  python3 - "$1" >"$RESULTS" <<'PY'
import json, sys
print(json.dumps({"score": 0, "output": sys.argv[1], "tests": [], "extra_data": {"build": {"ok": False}}}))
PY
  exit 0
}

# The student's two files, wherever in the upload they sit (find does not follow links): only
# plain files, copied without following a link, and never a file from outside the upload.
# trace.cpp may be left out (the starter's is complete).
# More than one intersect.cpp (a backup in attempts/v1/, say) is refused with the list, unless
# one is at the top of the upload: never a guess at which the student meant.
candidates="$(find "$AG/submission" -name intersect.cpp | sort)"
[ -n "$candidates" ] || fail "No intersect.cpp in your submission: upload intersect.cpp (and trace.cpp) from your starter/ folder."
if [ -e "$AG/submission/intersect.cpp" ] || [ -L "$AG/submission/intersect.cpp" ]; then
  intersect="$AG/submission/intersect.cpp"
elif [ "$(printf '%s\n' "$candidates" | wc -l)" -gt 1 ]; then
  fail "Your submission holds more than one intersect.cpp, and none at its top: $(printf '%s\n' "$candidates" | sed "s|^$AG/submission/||" | tr '\n' ' ')- upload one (or put the one to grade at the top)."
else
  intersect="$candidates"
fi
dir="$(dirname "$intersect")"
trace="$dir/trace.cpp"
[ -e "$trace" ] || [ -L "$trace" ] || trace="$AG/source/kit/starter/trace.cpp"
python3 - "$AG/submission" "$intersect" "$trace" "$WORK/submission" "$AG/source/kit/starter/trace.cpp" >"$WORK/copy.log" 2>&1 <<'PY'
import os, stat, sys
upload, intersect, trace, dest, starter_trace = sys.argv[1:]
def copy(path, name, inside):
    if inside:
        real = os.path.realpath(os.path.dirname(path))
        if os.path.commonpath([real, os.path.realpath(upload)]) != os.path.realpath(upload):
            sys.exit(f"{name} is not in your upload. Upload the files themselves.")
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError as e:
        sys.exit(f"{name} in your submission is a link or cannot be read ({e.strerror}): upload the file itself, not a link.")
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        sys.exit(f"{name} in your submission is not a plain file: upload the file itself.")
    if st.st_size > 1 << 20:
        sys.exit(f"{name} is over 1 MiB.")
    with os.fdopen(fd, "rb") as f:
        data = f.read()
    out = os.open(os.path.join(dest, name), os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644)
    with os.fdopen(out, "wb") as f:
        f.write(data)
copy(intersect, "intersect.cpp", True)
copy(trace, "trace.cpp", trace != starter_trace)
PY
[ $? -eq 0 ] || fail "$(cat "$WORK/copy.log")"
# What was graded, for the student's page: each file's place in the upload, its size and hash.
python3 - "$AG/submission" "$intersect" "$trace" "$WORK/submission" "$AG/source/kit/starter/trace.cpp" >"$WORK/graded.html" <<'PY'
import hashlib, html, os, sys
upload, intersect, trace, dest, starter_trace = sys.argv[1:]
rows = []
for name, path in (("intersect.cpp", intersect), ("trace.cpp", trace)):
    data = open(os.path.join(dest, name), "rb").read()
    where = "the kit's starter (not in your upload)" if path == starter_trace else os.path.relpath(path, upload)
    rows.append(f"<li><code>{html.escape(name)}</code> from <code>{html.escape(where)}</code>: {len(data)} bytes, "
                f"SHA-256 {hashlib.sha256(data).hexdigest()[:16]}</li>")
print("<p>Graded:</p><ul>" + "".join(rows) + "</ul>")
PY

# Nothing of the grader is readable by others but the framework's SDK, which the student's compile
# (run as the student user) needs.
chmod -R go-rwx "$AG/source" "$AG/results" "$BUILD"
chmod go+x "$AG" "$BUILD"
[ -d "$BUILD/sdk" ] && chmod -R go+rX "$BUILD/sdk"

# Children run as the user setup.sh made (rt-grade's default when root is nobody).
uid=()
if id -u student >/dev/null 2>&1; then uid=(--uid "$(id -u student)"); fi
# Gradescope stops the whole run at its limit (10 minutes by default): stop a little before it,
# so that a results.json is always written. rt-grade runs in a process group of its own, and the
# whole group goes when it is done or out of time: nothing it started outlives the run.
# Gradescope's machine has 768 MB in all: a child of the submission and everything it starts may
# hold 512 MiB together (where the container lets rt-grade make cgroups), the rest is the grader's.
setsid "$BUILD/rt-grade" "$WORK/submission" --out "$WORK/out" --jobs "$(nproc)" "${uid[@]}" \
  --memory "${RT_GRADE_MEMORY_MIB:-512}" \
  >"$WORK/rt-grade.log" 2>&1 </dev/null &
grader=$!
setsid sh -c 'sleep "$1"; touch "$2"; kill -TERM -- -"$3"; sleep 10; kill -KILL -- -"$3"' sh \
  "${RT_GRADE_TIMEOUT:-540}" "$WORK/timed-out" "$grader" >/dev/null 2>&1 </dev/null &
watchdog=$!
wait "$grader"
rc=$?
kill -KILL -- -"$watchdog" 2>/dev/null
wait "$watchdog" 2>/dev/null
kill -KILL -- -"$grader" 2>/dev/null
cat "$WORK/rt-grade.log"
if [ -f "$WORK/timed-out" ]; then
  fail "The grader ran out of time. Look for an endless loop or a very slow intersection routine."
elif [ $rc -eq 0 ] && [ -f "$WORK/out/results.json" ]; then
  # The page says which files were graded (their place in the upload), after the score and the
  # diagnosis, where rt-grade marks the place.
  python3 - "$WORK/out/results.json" "$WORK/graded.html" "$RESULTS.new" <<'PY' && mv "$RESULTS.new" "$RESULTS" || cp "$WORK/out/results.json" "$RESULTS"
import json, sys
results = json.load(open(sys.argv[1]))
graded = open(sys.argv[2]).read()
mark = "<!-- rt-grade: graded files -->"
if results.get("output_format") == "html":
    page = results.get("output", "")
    results["output"] = page.replace(mark, graded, 1) if mark in page else graded + page
json.dump(results, open(sys.argv[3], "w"))
PY
else
  # A fault of the grader or the kit (rt-grade exits 2: the sandbox, the solution's build): never
  # a zero for the student. No results.json and a failed exit make Gradescope show a failed
  # autograder run, which the instructor sees and can rerun; the reason is in the log above.
  rm -f "$RESULTS"
  echo "run_autograder: the grader could not grade this submission (rt-grade exit $rc); no score was given." >&2
  exit 1
fi
"""


def gradescope(root, out, build):
    files = selected(kit_files(root), GRADESCOPE, GRADESCOPE_NEVER)
    for needed in ("solution/intersect.cpp", "grader/CMakeLists.txt", "grader/rubric.json"):
        if needed not in files:
            sys.exit(f"gradescope: {root}/{needed} is not part of the kit (the autograder needs it)")
    entries = [("setup.sh", SETUP_SH.encode(), True), ("run_autograder", RUN_AUTOGRADER.encode(), True)]
    entries += list(file_entries(root, files, "kit/"))
    # The lab's measurements of its variants (./rt bench), for the accuracy maps, when there are any.
    lab = build / "bench/accuracy.csv"
    if lab.is_file():
        entries.append(("lab-accuracy.csv", lab.read_bytes(), False))
    write_zip(out, entries)
    print(f"wrote {out} ({len(entries)} files)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("gradescope", "handout"))
    ap.add_argument("--out", type=pathlib.Path, help="the zip to write (default BUILD/<what>.zip)")
    ap.add_argument("--root", type=pathlib.Path, default=ROOT, help="the kit (default: this checkout)")
    ap.add_argument("--build", type=pathlib.Path,
                    help="the kit's build folder, for the default --out and --make-starter (default $RT_BUILD_DIR, else ROOT/build)")
    ap.add_argument("--make-starter", type=pathlib.Path,
                    help="the rt-make-starter that lists the solution's lines for the handout (default BUILD/rt-make-starter)")
    args = ap.parse_args()
    root = args.root.resolve()
    build = args.build or (pathlib.Path(os.environ["RT_BUILD_DIR"]) if os.environ.get("RT_BUILD_DIR") else root / "build")
    out = args.out or build / ("gradescope-autograder.zip" if args.what == "gradescope" else "raytracing-kit-handout.zip")
    if args.what == "gradescope":
        gradescope(root, out.resolve(), build)
    else:
        handout(root, out.resolve(), (args.make_starter or build / "rt-make-starter").resolve())


if __name__ == "__main__":
    main()
