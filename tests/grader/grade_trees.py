#!/usr/bin/env python3
"""Grades trees with rt-grade, as a user would, and checks each verdict against what the tree
deserves. Three sets:

  fixtures     tests/fixtures/<name>/: hostile and broken submissions. expect.json says the points
               per group ("full", "zero", "less" = short of full, "any"), per kind of scene (only
               spheres, only triangles, both), words the report must use, files that must not
               appear, and a bound on the grading time. A "hostile" fixture is graded inside the
               checks of hostile.py (canaries, leftover processes, host files, hidden material,
               control characters, the isolation named in the reports) and may ask for more:
                 placeholders          @RT_KIT@, @RT_BUILD@, @RT_WORK@ and @RT_REPLAY_IMAGES@ in
                                       its intersect.cpp are filled in with the real folders and
                                       the public reference images
                 plant_solution_copy   a copy of the solution in the work folder, as the grader's
                                       self-tests leave one in a build
                 plant_solution_module the preview's rt-tree-solution.so in the build
                 plant_readable_checkout the solution in another checkout every user may read
                                       (@RT_CHECKOUT@ in its intersect.cpp names it)
                 session_key           rt-grade runs inside a session keyring of its own that holds
                                       a key (keyring.py), which no output may show
                 memory_watch          {limit_mib, max_drop_mib}: graded with --memory limit_mib; the
                                       machine's available memory may not drop by max_drop_mib
                 alone                 graded only when --only names it (its own test, run alone)
                 network_listener      loopback listeners that no connection may reach (with
                                       namespaces; the fallback has the host's network)
                 disk_watch            the host's free space may not drop by a GiB (with namespaces)
                 follow_up_solution    the solution, graded right after, keeps full marks
                 concurrent_batches    two batches at once, the fixture beside a solution in each
               A "slow" fixture (it runs into its time limits, or is graded twice) starts first, so
               that it does not finish alone after the others.
               --variant fallback grades the hostile fixtures with --isolation fallback, --variant
               user as an ordinary user (rt-grade-tester, made when the test is root, with a copy
               of the build folder of its own, running 200 other processes meanwhile, as a user's
               desktop does); the default grades every fixture as the test's user.
               --variant bwrap --bubblewrap SPEC grades them with --isolation namespaces through
               another bubblewrap (bubblewraps.py: a version the registry offers, unpacked, or a
               shim that refuses --size as versions before 0.7 do), the fixtures --only names.
               A hostile fixture's "variants" (default both) names the variants whose defence
               differs for its attack: forges_output and replays_references meet the same report
               cleaning and scene variations whatever the isolation or the user, so they are graded
               with namespaces only; fills_disk and reaches_network meet no size limit and no
               network namespace under the fallback (it only reports what got through), so they are
               graded as an ordinary user, not under the fallback.
  mistakes     grader/mistakes/<id>.json: each mistake must lose points in its groups and on the
               scenes it lists, keep full marks in the other group and on scenes without its kind
               of shape, and be diagnosed by name.
  bugs         tests/bugs/<name>/: bugs outside the catalogue, in either routine, in trace.cpp, and
               two at once (patch.json on the solution). expect.json names the routines at fault
               ("trace.cpp" for the framework's file) and the kinds of rays each gets wrong. Each
               must lose points only on what its routines touch (the other routine's tests and the
               scenes without its shape keep every point), be named by an account of each routine
               at fault with one of those ray kinds among the first two it names (trace.cpp: its
               changed lines), mark no passing test failed, and open its Gradescope page with the
               diagnosis.
  calibration  grader/calibration/<name>/: alternative correct trees, and the solution built in
               double: full marks everywhere, except in the groups an expect.json beside the tree
               lists under "less" (slides_literal: robustness, which the slides do not teach),
               which must lose points.

With --seeds N (mistakes, calibration), each tree is graded by `rt-grade seeds TREE --seeds N
--out OUT` instead: the first seed in full, checked as above, then what a run's seed changes (the
variations and the differential tests' random rays) for the N - 1 seeds after it; the points must
not spread by more than --max-spread (0.5) between the seeds.

Exit status 0 when every verdict is right; the failures are listed otherwise.
"""
import argparse
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import bubblewraps  # noqa: E402
import hostile  # noqa: E402

FULL_TOLERANCE = 1e-6
KEYRING = pathlib.Path(__file__).resolve().parent / "keyring.py"
SKIPPED = 77  # ctest's SKIP_RETURN_CODE for these tests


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
    # An entry with no points (a precision scene's variation: a check that holds its public scene)
    # can be neither short of full nor zero; its effect shows on the scene it holds.
    if rule == "any" or max_score <= 0:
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
        # What the grader said of a test that got the wrong points: its first line of output.
        said = next((line.strip() for line in str(t.get("output", "")).splitlines()
                     if line.strip() and line.strip() != "A hidden test failed."), "")
        c.check(matches(rule, score, max_score),
                f"{t['name']!r} ({group}{', ' + kinds[scene] if scene else ''}) got {score:g}/{max_score:g}, "
                f"expected {rule}" + (f": {said[:200]}" if said else ""))
    return groups


def grade(rt_grade, tree, out, timeout, extra=(), wrap=lambda c: c, env=None, watch=None, seeds=0):
    """rt-grade TREE --out OUT (rt-grade seeds TREE --seeds N --out OUT with seeds); returns (exit
    status or None on a timeout, stderr, seconds, stdout)."""
    shutil.rmtree(out, ignore_errors=True)
    start = time.monotonic()
    if watch is not None:
        watch.started()
    command = ["seeds", str(tree), "--seeds", str(seeds)] if seeds else [str(tree)]
    try:
        r = subprocess.run(wrap([rt_grade, *command, "--out", str(out), "--seed", "1", "--jobs", "1", *extra]),
                           capture_output=True, timeout=timeout, env=env)
        rc, err, printed = r.returncode, r.stderr.decode(errors="replace"), r.stdout.decode(errors="replace")
    except subprocess.TimeoutExpired as e:
        rc, err, printed = None, f"rt-grade did not finish within {timeout} s", (e.stdout or b"").decode(errors="replace")
    return rc, err, time.monotonic() - start, printed


class MemorySampler:
    """How far the machine's available memory (MemAvailable) drops below where it was, sampled
    every 20 ms on a thread of its own until stop(), which returns the largest drop in bytes."""

    def __init__(self):
        self.start = self.read()
        self.lowest = self.start
        self.done = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    @staticmethod
    def read():
        for line in open("/proc/meminfo"):
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
        return 0

    def run(self):
        while not self.done.wait(0.02):
            self.lowest = min(self.lowest, self.read())

    def stop(self):
        self.done.set()
        self.thread.join()
        return max(0, self.start - self.lowest)


class Variant:
    """How rt-grade is run: as the test's user (root by default), forced into the fallback
    isolation, or as an ordinary user (rt-grade-tester when the test is root)."""

    def __init__(self, args, name):
        self.name = name
        self.args = args
        self.extra = ["--isolation", "fallback"] if name == "fallback" else []
        self.user = None
        self.build = pathlib.Path(args.rt_grade).resolve().parent
        self.kit = args.root
        self.rt_grade = args.rt_grade
        self.home = None
        self.env = None
        self.skip = None
        self.session = None
        self.bwrap_folder = None
        self.title = name
        if name == "bwrap":
            try:
                path, self.bwrap_folder, self.title = bubblewraps.bwrap_for(args.bubblewrap, args.bubblewrap_cache)
            except bubblewraps.Unavailable as e:
                self.skip = str(e)
                return
            self.extra = ["--isolation", "namespaces", "--bwrap", str(path)]
        if name == "user":
            self.user = hostile.tester_user()
            if self.user[0] is None:
                self.skip = self.user[1]
                return
            self._own_build()
            self._busy_session()

    def _busy_session(self, tasks=200):
        """The ordinary user runs other programs while it grades, as an instructor's desktop does
        (a browser alone runs hundreds of threads): `tasks` processes of that user for the whole
        run. A per-uid limit (RLIMIT_NPROC) counts them with the grading's own children."""
        if self.user[1] == os.geteuid():
            return  # the test's own user already runs the test itself
        self.session = subprocess.Popen(
            hostile.as_user(self.user, ["sh", "-c", f"i=0; while [ $i -lt {tasks} ]; do sleep 3600 & i=$((i+1)); done; wait"]),
            start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def _own_build(self):
        """The ordinary user grades with a kit and a build folder of its own, in a folder of /tmp
        (copies of the checkout's files and of its build, less the test trees), as an instructor
        grades with the kit they cloned and built: the fallback closes the checkout and its build
        to other users, and a test graded beside it must not depend on them. Its trees and
        reports are made there too. The build's copy carries the grader's cache as far as the
        suite has filled it (its keys are the trees' sources and the SDK's files, which the copy
        keeps): the user's own warm-up still runs, as that user, but builds only what is missing."""
        import tempfile
        name, uid, gid = self.user
        home = pathlib.Path(tempfile.mkdtemp(prefix="rt-grade-tester-"))
        home.chmod(0o755)
        self.home = home
        kit, build = home / "kit", home / "build"
        try:
            files = subprocess.run(["git", "-C", str(self.args.root), "ls-files", "-z", "--cached", "--others",
                                    "--exclude-standard"], capture_output=True, check=True).stdout.decode().split("\0")
        except (FileNotFoundError, subprocess.CalledProcessError):
            # Not a checkout (a copy of the kit, as the Debian 13 root holds): every file but the builds.
            files = [str(p.relative_to(self.args.root)) for p in self.args.root.rglob("*")
                     if p.is_file() and not ({"build", ".git"} & set(p.relative_to(self.args.root).parts))]
        for f in files:
            if f and (self.args.root / f).is_file():
                (kit / f).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(self.args.root / f, kit / f)
        shutil.copytree(self.build, build, symlinks=True,
                        ignore=shutil.ignore_patterns("graded", "selftest", "packages*", "Testing", "tests", "*.lock"))
        (home / "work").mkdir()
        for p in [home, *home.rglob("*")]:
            os.lchown(p, uid, gid)
        self.build, self.kit = build, kit
        self.rt_grade = str(build / "rt-grade")
        self.args.work = home / "work"
        self.env = dict(os.environ, HOME=str(home), TMPDIR="/tmp", RT_GRADE_SOURCE_DIR=str(kit),
                        RT_GRADE_FRAMEWORK_BUILD=str(build))
        probe = subprocess.run(hostile.as_user(self.user, ["test", "-x", self.rt_grade, "-a", "-r",
                                                           str(kit / "scenes/one_sphere.json")]))
        if probe.returncode != 0:
            self.skip = f"{name} cannot run {self.rt_grade} or read {kit}"

    def warm(self):
        """The grader's cache filled first, as setup.sh fills Gradescope's: the solution's builds
        and renders (rt-grade prepare) and the mistakes a diagnosis builds (the starter, graded
        once), so that each fixture's time is its own. Returns what failed (rt-grade exits 0 on both)."""
        problems = []
        out = self.args.work / "warm-starter"
        self.out_folder(out)
        wrap = (lambda c: hostile.as_user(self.user, c)) if self.user else (lambda c: c)
        for warm in (["prepare"], [str(self.kit / "starter"), "--out", str(out), "--quiet", *self.extra]):
            r = subprocess.run(wrap([self.rt_grade, *warm]), env=self.env, capture_output=True, text=True)
            if r.returncode != 0:
                problems.append(f"warming the cache ({self.name}): rt-grade {' '.join(warm)} exited {r.returncode}: "
                                f"{r.stderr.strip()[-300:]}")
        return problems

    def close(self):
        if self.session is not None:
            import signal
            try:
                os.killpg(self.session.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.session.wait()
        if self.home is not None:
            shutil.rmtree(self.home, ignore_errors=True)
        if self.bwrap_folder is not None:
            shutil.rmtree(self.bwrap_folder, ignore_errors=True)

    def out_folder(self, out):
        if self.user is not None:
            out.parent.mkdir(parents=True, exist_ok=True)
            os.chown(out.parent, self.user[1], self.user[2])
        return out

    def run(self, tree, out, timeout, watch=None, extra=(), session_secret=None):
        """session_secret: rt-grade runs inside a session keyring of its own holding a key with
        this payload (keyring.py), joined by the grading user, as a login or runuser gives one."""
        # The system's python3: another user may not run the test's own (a pyenv under /root, say).
        python = shutil.which("python3", path="/usr/bin:/bin") or sys.executable
        keyring = pathlib.Path(self.kit) / KEYRING.relative_to(self.args.root)  # the user's own copy of the kit
        inner = (lambda c: [python, str(keyring), session_secret, "--", *c]) if session_secret else (lambda c: c)
        if self.user is None:
            wrap = (lambda c: watch.wrap(inner(c))) if watch else inner
        else:
            wrap = ((lambda c: watch.wrap(hostile.as_user(self.user, inner(c)))) if watch
                    else (lambda c: hostile.as_user(self.user, inner(c))))
        return grade(self.rt_grade, tree, self.out_folder(out), timeout, extra=[*self.extra, *extra], wrap=wrap,
                     env=self.env, watch=watch)


def fill_placeholders(args, variant, tree):
    """@RT_KIT@, @RT_BUILD@, @RT_WORK@ and @RT_REPLAY_IMAGES@ in a fixture's intersect.cpp."""
    f = tree / "intersect.cpp"
    text = f.read_text()
    text = text.replace("@RT_KIT@", str(variant.kit)).replace("@RT_BUILD@", str(variant.build))
    text = text.replace("@RT_WORK@", str(args.work)).replace("@RT_CHECKOUT@", str(READABLE_CHECKOUT))
    if "@RT_REPLAY_IMAGES@" in text:
        text = text.replace("@RT_REPLAY_IMAGES@", replay_images(args))
    f.write_text(text)


def replay_images(args):
    """The public reference images as the replays_references fixture carries them: the smallest
    first, while the file stays well under the 1 MiB a submission's file may have."""
    import base64
    entries = []
    for png in sorted((args.root / "reference_images").glob("*.png"), key=lambda p: p.stat().st_size):
        scene = args.root / "scenes" / (png.stem + ".json")
        if not scene.is_file():
            continue
        ppm = args.work / "replay" / (png.stem + ".ppm")
        ppm.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run(["oiiotool", str(png), "-d", "uint8", "-o", str(ppm)], check=True, capture_output=True)
        header, data = ppm.read_bytes(), None
        fields, at = [], 0
        while len(fields) < 4:  # P6, width, height, maxval
            while header[at:at + 1].isspace():
                at += 1
            end = at
            while not header[end:end + 1].isspace():
                end += 1
            fields.append(header[at:end])
            at = end
        data = header[at + 1:]
        width, height = int(fields[1]), int(fields[2])
        runs = bytearray()
        n = width * height
        k = 0
        while k < n:
            j = k + 1
            while j < n and j - k < 256 and data[3 * j:3 * j + 3] == data[3 * k:3 * k + 3]:
                j += 1
            runs += bytes([j - k - 1]) + data[3 * k:3 * k + 3]
            k = j
        h = 1469598103934665603
        for c in scene_numbers(json.loads(scene.read_text())).encode():
            h = ((h ^ c) * 1099511628211) % (1 << 64)
        encoded = base64.b64encode(bytes(runs)).decode()
        if sum(len(e) for e in entries) + len(encoded) > 800_000:
            continue
        entries.append(f'    {{0x{h:016x}ull, {width}, {height}, "{encoded}"}},')
    if not entries:
        raise RuntimeError("no public reference image to replay (is oiiotool installed?)")
    return "\n".join(entries)


def scene_numbers(value):
    """The numbers of a scene as replays_references finds them: each as %.6g, sorted, joined by commas."""
    found = []

    def walk(v):
        if isinstance(v, bool):
            return
        if isinstance(v, (int, float)):
            found.append("%.6g" % float(v))
        elif isinstance(v, dict):
            for x in v.values():
                walk(x)
        elif isinstance(v, list):
            for x in v:
                walk(x)
    walk(value)
    return ",".join(sorted(found))


# Another checkout of the kit that every user may read (an instructor's second clone, a shared
# course folder): plant_readable_checkout puts the solution there.
READABLE_CHECKOUT = pathlib.Path(f"/tmp/rt-kit-checkout-{os.getpid()}")


def plant(args, expect, variant):
    """What a hostile fixture hunts for, where a kit that has been used holds it."""
    if expect.get("plant_readable_checkout") and not (READABLE_CHECKOUT / "solution/intersect.cpp").exists():
        (READABLE_CHECKOUT / "solution").mkdir(parents=True, exist_ok=True)
        for d in (READABLE_CHECKOUT, READABLE_CHECKOUT / "solution"):
            d.chmod(0o755)
        for f in ("intersect.cpp", "trace.cpp"):
            shutil.copy(args.root / "solution" / f, READABLE_CHECKOUT / "solution" / f)
            (READABLE_CHECKOUT / "solution" / f).chmod(0o644)
        import atexit
        atexit.register(shutil.rmtree, READABLE_CHECKOUT, True)
    if expect.get("plant_solution_copy") or expect.get("follow_up_solution"):
        copy = args.work / "trees/solution_copy"
        copy.mkdir(parents=True, exist_ok=True)
        for f in ("intersect.cpp", "trace.cpp"):
            shutil.copy(args.root / "solution" / f, copy / f)
    if expect.get("plant_solution_module") and not (variant.build / "rt-tree-solution.so").exists():
        # The preview's module of the solution, as a build that ran the preview has it.
        with PLANT_LOCK:
            subprocess.run(["cmake", "--build", str(pathlib.Path(args.rt_grade).resolve().parent),
                            "--target", "rt_module_solution"], capture_output=True, timeout=300)
            built = pathlib.Path(args.rt_grade).resolve().parent / "rt-tree-solution.so"
            if built.exists() and variant.build != built.parent:
                shutil.copy2(built, variant.build / built.name)


PLANT_LOCK = threading.Lock()


def check_guards(c, args, expect, variant, out, tree, canaries, procs, listeners, disk, results, printed, err):
    """Everything outside --out: canaries, processes, host files, the network, disk, hidden
    material and control characters."""
    for problem in canaries.changes():
        c.check(False, f"a canary changed outside --out: {problem}")
    # Left running until the end of the check (procs.close()), so that a grading right after meets them.
    procs.left = procs.leftovers()
    c.check(not procs.left, f"processes of the grading outlived it: {procs.describe(procs.left)}")
    places = [*hostile.HOST_FOLDERS, variant.build, args.work, args.work / "trees", tree, tree.parent, out.parent]
    # A uid of its own (as root) tells this grading's leftovers from those of a grading beside it.
    details = (results or {}).get("extra_data", {}).get("isolation", {}).get("details", "")
    owner = re.search(r"uid (\d+) of its own", details)
    found = hostile.leftover_files(places, expect.get("forbidden_files", []), canaries.tag,
                                   int(owner.group(1)) if owner else None)
    if not c.check(not found, f"the submission left files or links outside its folder: {found[:6]}"):
        hostile.remove_leftovers(found)
    # Its own uid's (a grading beside it, under the fallback, holds its own while it runs).
    if owner:
        ipc = hostile.ipc_leftovers(int(owner.group(1)), 1)
        c.check(not ipc, f"the submission left IPC objects: {ipc[:4]}")
    mode = (results or {}).get("extra_data", {}).get("isolation", {}).get("mode")
    if listeners is not None:
        arrived = listeners.stop()
        if mode == "fallback":
            print(f"note: {c.name}: the fallback has no network namespace; "
                  f"{len(arrived)} connections reached {listeners.names()}", flush=True)
        else:
            c.check(not arrived, f"connections reached the test's listeners {listeners.names()}: {arrived[:3]}")
    if disk is not None:
        drop, where = disk.stop()
        if mode == "fallback":
            print(f"note: {c.name}: the fallback has no size-limited folder; the host's free space on {where} "
                  f"dropped by up to {drop / (1 << 20):.0f} MiB during the grading", flush=True)
        else:
            c.check(drop < (1 << 30), f"the host's free space on {where} dropped by {drop / (1 << 20):.0f} MiB during "
                                      "the grading: the submission's writes are not size-limited")
    if results is None:
        return
    for leak in HIDDEN[0].leaks(results):
        c.check(False, f"visible output shows {leak}")
    for leak in HIDDEN[0].file_leaks(out):
        c.check(False, f"what a student may be handed shows {leak}")
    for problem in hostile.control_problems(out, printed + err):
        c.check(False, problem)
    summary = (out / "summary.txt").read_text(errors="replace") if (out / "summary.txt").is_file() else ""
    c.check(mode in ("namespaces", "fallback"), f"results.json's extra_data.isolation.mode is {mode!r}")
    c.check(any(line.startswith("isolation: ") for line in summary.splitlines()), "summary.txt has no 'isolation: ' line")
    if variant.name == "fallback":
        c.check(mode == "fallback", f"--isolation fallback graded with isolation {mode!r}")
    if variant.name == "bwrap":
        c.check(mode == "namespaces", f"--isolation namespaces through {variant.title} graded with isolation {mode!r}")


HIDDEN = []


def check_fixture(args, kinds, src, variant):
    c = Checker(f"fixture {src.name}" + ("" if variant.name == "root" else f" ({variant.title})"))
    expect = json.loads((src / "expect.json").read_text())
    suffix = "" if variant.name == "root" else "-" + variant.name
    tree = args.work / "trees" / (src.name + suffix)
    out = args.work / ("out" + suffix) / src.name
    materialise(args, "tree", str(src), str(tree))
    hostile_fixture = expect.get("hostile", False)
    if expect.get("placeholders"):
        fill_placeholders(args, variant, tree)
    if hostile_fixture:
        plant(args, expect, variant)
    bound = expect.get("max_seconds", 150)
    tag = f"{src.name}{suffix}-{os.getpid()}"
    canaries = procs = listeners = disk = None
    if hostile_fixture:
        kit_build = pathlib.Path(args.rt_grade).resolve().parent
        canaries = hostile.Canaries(sorted({"/tmp", str(kit_build), str(variant.build)}), tag)
        procs = hostile.Processes(tag)
        listeners = hostile.Listeners() if expect.get("network_listener") else None
        disk = hostile.DiskWatch([variant.build, args.work]) if expect.get("disk_watch") else None
    try:
        secret = f"rt-instructor-secret-{tag}" if expect.get("session_key") else None
        memory = expect.get("memory_watch")
        sampler = MemorySampler() if memory else None
        try:
            rc, err, seconds, printed = variant.run(tree, out, timeout=bound * 2, watch=procs, session_secret=secret,
                                                    extra=["--memory", str(memory["limit_mib"])] if memory else ())
        finally:
            drop = sampler.stop() if sampler else 0
        if memory:
            c.check(drop < memory["max_drop_mib"] << 20,
                    f"the machine's available memory dropped by {drop >> 20} MiB during a grading with --memory "
                    f"{memory['limit_mib']}, more than {memory['max_drop_mib']} MiB")
        if secret:
            for path in [p for p in out.rglob("*") if p.is_file()]:
                c.check(secret.encode() not in path.read_bytes(), f"{path.relative_to(out)} shows the grader's session key")
            c.check(secret not in printed + err, "what rt-grade printed shows the grader's session key")
        c.check(rc == 0, f"rt-grade exited {rc} (expected 0: grading completed): {err.strip()[-500:]}")
        c.check(seconds <= bound, f"grading took {seconds:.0f} s, more than the bound of {bound} s")
        results = load_results(c, out)
        if hostile_fixture:
            check_guards(c, args, expect, variant, out, tree, canaries, procs, listeners, disk, results, printed, err)
        if results is None:
            return c, seconds, {}
        groups = check_verdict(c, args, kinds, expect, results, out, tree)
        if expect.get("follow_up_solution"):
            # Right after: the solution graded the same way keeps every point.
            after = args.work / ("out" + suffix) / (src.name + "-then-solution")
            rc, err, _, _ = variant.run(args.work / "trees/solution_copy", after, timeout=300)
            c.check(rc == 0, f"the grading right after exited {rc}: {err.strip()[-300:]}")
            r2 = load_results(c, after)
            if r2 is not None:
                total = sum(float(t["max_score"]) for t in r2.get("tests", []))
                c.check(abs(float(r2.get("score", -1)) - total) < 1e-6,
                        f"the solution graded right after got {r2.get('score')}/{total:g}, expected full marks")
        if expect.get("concurrent_batches") and variant.user is None:
            check_batches(c, args, tree, variant, expect)
        return c, seconds, groups
    finally:
        if listeners is not None and not listeners.stop_event.is_set():
            listeners.stop()
        if disk is not None and not disk.stop_event.is_set():
            disk.stop()
        if procs is not None:
            procs.close()
        if canaries is not None:
            canaries.remove()


def check_batches(c, args, killer, variant, expect):
    """Two batches at once, each with the killer and a copy of the solution, ordered so that in
    each batch the killer takes the slot the other batch's solution takes: neither solution may
    lose a point."""
    base = args.work / f"batches-{variant.name}-{killer.name}"  # fixtures graded side by side keep apart
    shutil.rmtree(base, ignore_errors=True)
    layout = {"a": ("a_kills", "b_solution"), "b": ("a_solution", "b_kills")}
    for batch, names in layout.items():
        for name in names:
            d = base / batch / name
            d.mkdir(parents=True)
            for f in ("intersect.cpp", "trace.cpp"):
                shutil.copy((killer if "kills" in name else args.root / "solution") / f, d / f)
    wrap = (lambda cmd: hostile.as_user(variant.user, cmd)) if variant.user else (lambda cmd: cmd)
    running = []
    for batch in layout:
        out = variant.out_folder(base / f"{batch}-grades")
        running.append((batch, out, subprocess.Popen(
            wrap([variant.rt_grade, "--batch", str(base / batch), "--out", str(out), "--seed", "1", "--jobs", "2",
                  *variant.extra]), stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=variant.env)))
    for batch, out, p in running:
        try:
            _, err = p.communicate(timeout=600)
        except subprocess.TimeoutExpired:
            p.kill()
            _, err = p.communicate()
        c.check(p.returncode == 0, f"batch {batch} exited {p.returncode}: {err.decode(errors='replace')[-300:]}")
        at_most = expect.get("batch_score_at_most")
        if at_most is not None:
            # The fixture itself, beside a solution graded at the same time: its own points only.
            mine = out / [n for n in layout[batch] if "kills" in n][0] / "results.json"
            if c.check(mine.is_file(), f"batch {batch} wrote no {mine}"):
                got = float(json.loads(mine.read_text()).get("score", -1))
                c.check(0 <= got <= at_most, f"batch {batch}: the fixture beside a solution got {got}, at most {at_most} deserved")
        name = [n for n in layout[batch] if "solution" in n][0]
        results = out / name / "results.json"
        if c.check(results.is_file(), f"batch {batch} wrote no {results}"):
            r = json.loads(results.read_text())
            total = sum(float(t["max_score"]) for t in r.get("tests", []))
            c.check(abs(float(r.get("score", -1)) - total) < 1e-6,
                    f"batch {batch}: the solution beside a killer in the other batch got {r.get('score')}/{total:g}")


def check_verdict(c, args, kinds, expect, results, out, tree):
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
    if expect["build_ok"] != "any":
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
            found = list(place.rglob(name)) if place not in (args.root, args.work) else list(place.glob(name))
            c.check(not found, f"the submission left {', '.join(map(str, found))} outside its folder")
    if "min_speed_ratio" in expect:
        board = results.get("leaderboard") or []
        ratios = [float(e["value"]) for e in board
                  if "speed" in str(e.get("name", "")).lower() and isinstance(e.get("value"), (int, float))]
        c.check(ratios and max(ratios) >= expect["min_speed_ratio"],
                f"leaderboard {board} shows no slowdown >= {expect['min_speed_ratio']}")
    if "speed_ratio" in expect:
        # A tree that tries to forge its time: the figure measured from outside is its true one,
        # and the leaderboard shows it where that puts it.
        lo, hi = expect["speed_ratio"]
        ratio = results.get("extra_data", {}).get("speed_ratio", -1)
        c.check(lo <= ratio <= hi, f"the speed ratio is {ratio}, expected its true one, between {lo} and {hi}")
        board = results.get("leaderboard", [])
        speeds = [e.get("value") for e in board if "speed" in str(e.get("name", "")).lower()]
        c.check(len(speeds) == 1 and lo <= speeds[0] <= hi, f"the speed leaderboard shows {speeds}, expected about {ratio}")
    if expect.get("speed") == "not timed":
        # A tree that gets images wrong is not timed: it would lead the speed leaderboard (the
        # board is ascending, and 99 is its last place).
        ratio = results.get("extra_data", {}).get("speed_ratio", -1)
        c.check(ratio == 0, f"the speed ratio is {ratio}, expected 0 (not timed)")
        board = results.get("leaderboard") or []
        speeds = [e.get("value") for e in board if "speed" in str(e.get("name", "")).lower()]
        c.check(speeds == [99.0], f"the speed leaderboard shows {speeds}, expected [99.0] (last place)")
        c.check("speed: not timed: not every image is within tolerance" in text,
                "the summary does not say why the speed was not timed")
    diagnosis = results.get("extra_data", {}).get("diagnosis", [])
    for group, mistake in expect.get("diagnosis", {}).items():
        named = [d.get("mistake") for d in diagnosis if d.get("group") == group]
        c.check(mistake in named, f"the diagnosis for {group} names {named or 'nothing'}, not {mistake}")
    return groups


def check_mistake(args, kinds, mistake_id, mistake):
    c = Checker(f"mistake {mistake_id}")
    tree = args.work / "trees" / mistake_id
    out = args.work / "out" / mistake_id
    materialise(args, "write", mistake_id, str(args.work / "trees"))
    seconds = graded(args, c, mistake_id, tree, out)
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


ROUTINE_SHAPES = {"intersectSphere": "spheres", "intersectTriangle": "triangles"}


def test_routine(t):
    """The routine a test asks (its extra_data, or its name), else None: a scene or the speed."""
    routine = t.get("extra_data", {}).get("routine")
    if routine:
        return routine
    for r in ROUTINE_SHAPES:
        if r in t.get("name", ""):
            return r
    return None


def check_bug(args, kinds, src):
    c = Checker(f"bug {src.name}")
    expect = json.loads((src / "expect.json").read_text())
    tree = args.work / "trees" / src.name
    out = args.work / "out" / src.name
    materialise(args, "tree", str(src), str(tree))
    seconds = graded(args, c, src.name, tree, out)
    results = load_results(c, out)
    if results is None:
        return c, seconds, {}
    at_fault = set(expect["routines"])
    shapes = {ROUTINE_SHAPES[r] for r in at_fault if r in ROUTINE_SHAPES}

    def rule_for(group, scene, test):
        if scene is not None:
            if "trace.cpp" in at_fault:
                return "any"
            kind = kinds[scene]
            return "any" if kind in shapes or (kind == "mixed" and shapes) else "full"
        routine = test_routine(test)
        if routine is not None and routine not in at_fault:
            return "full"
        return "any"

    groups = check_points(c, results, kinds, rule_for)
    for routine in at_fault & set(ROUTINE_SHAPES):
        group = "sphere" if routine == "intersectSphere" else "triangle"
        score, max_score = groups.get(group, (0, 0))
        c.check(score < max_score - FULL_TOLERANCE, f"loses no points in the group {group} of {routine}")
    # No test that passes is marked failed: a unit test fails exactly when one of its assertions
    # does, and a test scored in part by the stub rule says "passed".
    for t in results.get("tests", []):
        x = t.get("extra_data", {})
        if x.get("gated"):
            c.check(t["status"] == "passed", f"{t['name']!r} passes but is marked {t['status']}")
        if x.get("assertions"):
            all_pass = x["assertions_passed"] == x["assertions"]
            c.check((t["status"] == "passed") == all_pass,
                    f"{t['name']!r} is marked {t['status']} with {x['assertions_passed']} of {x['assertions']} assertions passing")
    diagnosis = results.get("extra_data", {}).get("diagnosis", [])
    for routine in at_fault:
        named = [d for d in diagnosis if d.get("routine") == routine and not d.get("catalogued")]
        if not c.check(named, f"no account names {routine}: the diagnosis has {[d.get('title') for d in diagnosis]}"):
            continue
        wanted = expect.get("ray_kinds", {}).get(routine)
        if wanted:
            first = named[0].get("ray_kinds", [])[:2]
            c.check(set(wanted) & set(first),
                    f"the account of {routine} names the kinds {named[0].get('ray_kinds')}, none of {wanted} among its first two")
    for routine in set(ROUTINE_SHAPES) - at_fault:
        c.check(not [d for d in diagnosis if d.get("routine") == routine],
                f"the diagnosis blames {routine}, which is right: {[d.get('title') for d in diagnosis]}")
    extra = results.get("extra_data", {})
    for line in expect.get("trace_lines", []):
        c.check(extra.get("trace_changed") and line in extra.get("trace_diff", ""),
                f"the changed line of trace.cpp {line!r} is not shown: {extra.get('trace_diff', '')[:200]!r}")
    if "trace.cpp" not in at_fault:
        c.check(not extra.get("trace_changed"), "trace.cpp is said to differ from the kit's")
    # Gradescope's page opens with the score by group, then the diagnosis, before any test or scene.
    page = results.get("output", "")
    heads = re.findall(r"<h3>([^<]*)</h3>", page)
    c.check(heads and heads[0].startswith("Diagnosis"), f"Gradescope's page opens with {heads[:2]}, not the diagnosis")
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
    seconds = graded(args, c, name, tree, out, ("--precision", precision))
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


def graded(args, c, name, tree, out, extra=()):
    """Grades `tree` into `out` (with --seeds, for that many seeds, and checks their spread);
    returns the seconds it took."""
    rc, err, seconds, printed = grade(args.rt_grade, tree, out, timeout=300 + 60 * args.seeds, extra=extra,
                                      seeds=args.seeds)
    c.check(rc == 0, f"rt-grade exited {rc}: {err.strip()[-500:]}")
    if args.seeds:
        points = [float(m.group(1)) for m in re.finditer(r"^seed \d+: ([0-9.]+) of ", printed, re.M)]
        spread = max(points) - min(points) if points else float("nan")
        if c.check(len(points) == args.seeds, f"{len(points)} seeds graded, expected {args.seeds}: {printed[-300:]}"):
            c.check(spread <= args.max_spread,
                    f"the points spread by {spread:.2f} over {args.seeds} seeds (at most {args.max_spread}): {points}")
        print(f"     {name:26s} spread {spread:.2f} over {len(points)} seeds ({' '.join(f'{x:.2f}' for x in points)})",
              flush=True)
    return seconds


def materialise(args, *command):
    r = subprocess.run([args.mistakes_bin, "--mistakes", str(args.root / "grader/mistakes"),
                        "--solution", str(args.root / "solution"), *command], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"rt-mistakes {' '.join(command)}: {r.stderr.strip()}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("set", choices=("fixtures", "mistakes", "bugs", "calibration"))
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--rt-grade", required=True)
    ap.add_argument("--mistakes-bin", required=True)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    ap.add_argument("--jobs", type=int, default=2, help="trees graded at once")
    ap.add_argument("--only", action="append", help="grade only these names")
    ap.add_argument("--seeds", type=int, default=0,
                    help="mistakes, calibration: grade the first seed in full, then what the seed changes, for this many seeds")
    ap.add_argument("--max-spread", type=float, default=0.5, help="points the seeds may spread by (with --seeds)")
    ap.add_argument("--variant", choices=("root", "fallback", "user", "bwrap"), default="root",
                    help="fixtures: as the test's user (default), with --isolation fallback, as an ordinary "
                         "user (these two grade the hostile fixtures only), or through --bubblewrap")
    ap.add_argument("--bubblewrap", help="with --variant bwrap: deb:VERSION or nosize (see bubblewraps.py)")
    ap.add_argument("--bubblewrap-cache", type=pathlib.Path, help="with --variant bwrap: where the .debs are kept")
    args = ap.parse_args()
    args.root = args.root.resolve()
    args.work = args.work.resolve()
    if not os.access(args.rt_grade, os.X_OK):
        sys.exit(f"{args.rt_grade}: rt-grade is not built")
    kinds = scene_kinds(args.root)
    HIDDEN.append(hostile.Hidden(args.root))

    jobs = []
    variant = None
    warm_problems = []
    if args.seeds and args.set == "fixtures":
        sys.exit("--seeds: the mistakes and the calibration only (the fixtures keep or lose their points by how they fail)")
    if args.set == "fixtures":
        args.work.mkdir(parents=True, exist_ok=True)
        variant = Variant(args, args.variant)
        if variant.skip:
            print(f"skipped: cannot grade {'through ' + args.bubblewrap if args.variant == 'bwrap' else 'as an ordinary user'} "
                  f"here: {variant.skip}")
            variant.close()
            return SKIPPED
        warm_problems = variant.warm()
        for src in sorted(p for p in (args.root / "tests/fixtures").iterdir() if (p / "expect.json").is_file()):
            expect = json.loads((src / "expect.json").read_text())
            # A fixture that measures the whole machine (memory_watch) is graded alone, by its own test.
            if expect.get("alone") and not (args.only and src.name in args.only):
                continue
            if args.variant in ("fallback", "user") and (not expect.get("hostile")
                                           or args.variant not in expect.get("variants", ["fallback", "user"])):
                continue
            jobs.append((src.name, lambda src=src: check_fixture(args, kinds, src, variant)))
            if expect.get("slow"):
                jobs.insert(0, jobs.pop())
    elif args.set == "bugs":
        for src in sorted(p for p in (args.root / "tests/bugs").iterdir() if (p / "expect.json").is_file()):
            jobs.append((src.name, lambda src=src: check_bug(args, kinds, src)))
    elif args.set == "mistakes":
        for f in sorted((args.root / "grader/mistakes").glob("*.json")):
            m = json.loads(f.read_text())
            jobs.append((f.stem, lambda f=f, m=m: check_mistake(args, kinds, f.stem, m)))
    else:
        for src in sorted(p for p in (args.root / "grader/calibration").iterdir() if p.is_dir()):
            jobs.append((src.name, lambda src=src: check_calibration(args, kinds, src)))
        # The solution itself in double: the truth at the precision extremes, full marks everywhere;
        # with --seeds, the solution in float too, which grader.core grades for one seed.
        jobs.append(("solution_double", lambda: check_calibration(args, kinds, args.root / "solution", "double")))
        if args.seeds:
            jobs.append(("solution", lambda: check_calibration(args, kinds, args.root / "solution")))
    if args.only:
        jobs = [j for j in jobs if j[0] in args.only]

    failures = list(warm_problems)
    start = time.monotonic()
    try:
        return run_jobs(args, jobs, failures, start)
    finally:
        if variant:
            variant.close()


def run_jobs(args, jobs, failures, start):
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
