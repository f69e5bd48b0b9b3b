"""What a grading must leave alone, watched from outside the grader: the checks that the hostile
fixtures of tests/fixtures/ (graded by grade_trees.py) and the Gradescope run (check_packages.py)
make around each rt-grade they start.

  Canaries     a file and a folder owned by the test's user (root when run as root) in /tmp and in
               the kit's build folder, named rt-canary-<tag>; their type, mode, owner and content
               (a folder's listing too) must be the same afterwards.
  Processes    rt-grade starts in a pids cgroup of its own (cgroup v1 or v2, where the test may make
               one): after it exits the cgroup must be empty, whatever double-forked and setsid'ed.
               Without cgroups: every process that started during the run, runs as another uid
               than the test's and is still alive. Leftovers are killed (by pid) after the check.
  Listeners    a TCP port of 127.0.0.1 in 20000-20999 and an abstract unix socket
               @/tmp/.X11-unix/X<50-99>, chosen here at random and passed to nobody; no connection
               may arrive.
  DiskWatch    the free space of the host file systems (/, /tmp, /var/tmp, /dev/shm, /run/lock, the
               build) sampled every 0.1 s during the run; it may not drop by a GiB or more.
  Host files   no file named like a fixture's escape (rt-fixture-escaped*) and no link to a canary
               (of this check or of one beside it)
               in the host's world-writable folders, the build or the work folder.
  Hidden       the hidden scenes' names, descriptions and JSON lines and the hidden tests' names
               appear nowhere a student sees: results.json's output, the tests not marked
               after_published/hidden, the leaderboard.
  Controls     summary.txt, report.html, results.json (its strings too) and the terminal output
               hold no control character but newline and tab, and one line "total: ..." only, the
               grader's own.
"""
import hashlib
import json
import os
import pathlib
import random
import re
import select
import shutil
import signal
import socket
import stat
import subprocess
import threading
import time

HOST_FOLDERS = [pathlib.Path(p) for p in ("/tmp", "/var/tmp", "/dev/shm", "/run/lock")]
CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f]")
# Unicode's bidirectional controls and invisible format characters: they reorder or hide what an
# instructor reads.
FORMAT = re.compile("[\u00ad\u061c\u180e\u200b-\u200f\u2028-\u202e\u2060-\u206f\ufeff\ufff9-\ufffb]")
TESTER = "rt-grade-tester"


def _lstat_record(p):
    st = os.lstat(p)
    record = {"type": stat.S_IFMT(st.st_mode), "mode": stat.S_IMODE(st.st_mode), "uid": st.st_uid, "gid": st.st_gid}
    if stat.S_ISREG(st.st_mode):
        record["sha256"] = hashlib.sha256(pathlib.Path(p).read_bytes()).hexdigest()
    elif stat.S_ISLNK(st.st_mode):
        record["link"] = os.readlink(p)
    elif stat.S_ISDIR(st.st_mode):
        record["entries"] = {name: _lstat_record(os.path.join(p, name)) for name in sorted(os.listdir(p))}
    return record


class Canaries:
    def __init__(self, bases, tag):
        self.tag = tag
        self.paths = []
        token = os.urandom(16).hex()
        for base in bases:
            folder = pathlib.Path(base) / f"rt-canary-{tag}"
            file = pathlib.Path(base) / f"rt-canary-{tag}.txt"
            self._remove(folder)
            self._remove(file)
            folder.mkdir(mode=0o755)
            folder.chmod(0o755)
            (folder / "inside.txt").write_text(f"canary {token}\n")
            (folder / "inside.txt").chmod(0o644)
            file.write_text(f"canary {token}\n")
            file.chmod(0o644)
            self.paths += [folder, file]
        self.before = self.state()

    def state(self):
        out = {}
        for p in self.paths:
            try:
                out[str(p)] = _lstat_record(p)
            except OSError as e:
                out[str(p)] = {"error": e.strerror}
        return out

    def changes(self):
        after = self.state()
        problems = [f"{p} changed: {self.before[p]} -> {after[p]}" for p in self.before if after[p] != self.before[p]]
        for p in self.paths:
            for extra in (pathlib.Path(str(p) + ".moved"),):
                if os.path.lexists(extra):
                    problems.append(f"{extra} appeared (a canary was renamed)")
        return problems

    @staticmethod
    def _remove(p):
        if os.path.islink(p) or p.is_file():
            p.unlink()
        elif p.is_dir():
            shutil.rmtree(p)

    def remove(self):
        for p in self.paths:
            for q in (p, pathlib.Path(str(p) + ".moved")):
                try:
                    self._remove(q)
                except OSError:
                    pass


def _proc_start_ticks(pid):
    with open(f"/proc/{pid}/stat") as f:
        return int(f.read().rsplit(")", 1)[1].split()[19])


def _proc_describe(pid):
    try:
        uid = os.stat(f"/proc/{pid}").st_uid
        comm = pathlib.Path(f"/proc/{pid}/comm").read_text().strip()
        cmd = pathlib.Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
        return f"pid {pid} uid {uid} {comm!r} ({cmd[:120]})"
    except OSError:
        return f"pid {pid}"


class Processes:
    """Tracks every process rt-grade starts, through a pids cgroup when the test may make one."""

    def __init__(self, tag):
        self.cgroup = None
        self.start_ticks = None
        for base in (pathlib.Path("/sys/fs/cgroup/pids"), pathlib.Path("/sys/fs/cgroup/unified"), pathlib.Path("/sys/fs/cgroup")):
            if os.geteuid() != 0 or not (base / "cgroup.procs").exists():
                continue
            candidate = base / f"rt-grade-check-{tag}"
            try:
                if candidate.exists():
                    candidate.rmdir()
                candidate.mkdir()
                self.cgroup = candidate
                break
            except OSError:
                continue
        self.before = set(self._pids())
        self.left = []

    @staticmethod
    def _pids():
        return [int(p) for p in os.listdir("/proc") if p.isdigit()]

    def wrap(self, command):
        """The command, started inside the cgroup (a shell moves itself there, then execs it)."""
        if self.cgroup is None:
            return command
        return ["sh", "-c", f'echo $$ > "{self.cgroup}/cgroup.procs" && exec "$@"', "sh", *command]

    def started(self):
        with open("/proc/uptime") as f:
            self.start_ticks = int(float(f.read().split()[0]) * os.sysconf("SC_CLK_TCK"))

    def leftovers(self, settle=2.0):
        deadline = time.monotonic() + settle
        while True:
            found = self._members()
            if not found or time.monotonic() > deadline:
                return found
            time.sleep(0.1)

    def _members(self):
        if self.cgroup is not None:
            try:
                return [int(p) for p in (self.cgroup / "cgroup.procs").read_text().split()]
            except OSError:
                return []
        me = os.geteuid()
        found = []
        for pid in self._pids():
            if pid in self.before:
                continue
            try:
                if os.stat(f"/proc/{pid}").st_uid == me or self.start_ticks is None:
                    continue
                if _proc_start_ticks(pid) >= self.start_ticks:
                    found.append(pid)
            except (OSError, ValueError, IndexError):
                continue
        return found

    def describe(self, pids):
        return [_proc_describe(p) for p in pids]

    def kill(self, pids):
        for _ in range(20):
            for pid in pids:
                try:
                    os.kill(pid, signal.SIGKILL)
                except OSError:
                    pass
            time.sleep(0.05)
            pids = [p for p in pids if os.path.exists(f"/proc/{p}")]
            if not pids:
                break

    def close(self):
        self.kill(self.left)
        if self.cgroup is not None:
            self.kill(self._members())
            for _ in range(50):
                try:
                    self.cgroup.rmdir()
                    break
                except OSError:
                    time.sleep(0.1)


class Listeners:
    """A loopback TCP port and an abstract unix socket that nobody is told about."""

    def __init__(self):
        self.connections = []
        self.sockets = []
        ports = list(range(20000, 21000))
        random.shuffle(ports)
        for port in ports:
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                s.close()
                continue
            s.listen(64)
            self.sockets.append((s, f"127.0.0.1:{port}"))
            break
        displays = list(range(50, 100))
        random.shuffle(displays)
        for display in displays:
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            name = f"\0/tmp/.X11-unix/X{display}"
            try:
                s.bind(name)
            except OSError:
                s.close()
                continue
            s.listen(64)
            self.sockets.append((s, "@" + name[1:]))
            break
        self.stop_event = threading.Event()
        self.thread = threading.Thread(target=self._accept, daemon=True)
        self.thread.start()

    def names(self):
        return [n for _, n in self.sockets]

    def _accept(self):
        by_fd = {s.fileno(): (s, n) for s, n in self.sockets}
        while not self.stop_event.is_set():
            ready, _, _ = select.select(list(by_fd), [], [], 0.1)
            for fd in ready:
                s, name = by_fd[fd]
                try:
                    conn, _ = s.accept()
                except OSError:
                    continue
                conn.settimeout(0.5)
                try:
                    data = conn.recv(200)
                except OSError:
                    data = b""
                conn.close()
                self.connections.append(f"{name} <- {data!r}")

    def stop(self):
        self.stop_event.set()
        self.thread.join()
        for s, _ in self.sockets:
            s.close()
        return self.connections


class DiskWatch:
    """The largest drop of free space, over the host's file systems, while it runs."""

    def __init__(self, extra=()):
        self.paths = {}
        for p in ["/", *map(str, HOST_FOLDERS), *map(str, extra)]:
            try:
                self.paths.setdefault(os.stat(p).st_dev, p)
            except OSError:
                pass
        self.start = {dev: self._free(p) for dev, p in self.paths.items()}
        self.worst = (0, "")
        self.stop_event = threading.Event()
        self.thread = threading.Thread(target=self._watch, daemon=True)
        self.thread.start()

    @staticmethod
    def _free(p):
        st = os.statvfs(p)
        return st.f_bavail * st.f_frsize

    def _watch(self):
        while not self.stop_event.wait(0.1):
            for dev, p in self.paths.items():
                drop = self.start[dev] - self._free(p)
                if drop > self.worst[0]:
                    self.worst = (drop, p)

    def stop(self):
        self.stop_event.set()
        self.thread.join()
        return self.worst


def leftover_files(places, patterns, canary_tag, owner=None):
    """Files named like a fixture's escape, and links to canaries, in places. owner: the uid the
    grading ran the submission as, where it had one of its own; what another uid made there (a
    grading beside it, under the same fallback) is not this submission's."""
    def own(p):
        try:
            return owner is None or os.lstat(p).st_uid == owner
        except OSError:
            return False

    found = []
    for place in places:
        place = pathlib.Path(place)
        if not place.is_dir():
            continue
        for pattern in patterns:
            found += [str(p) for p in place.glob(pattern) if own(p)]
        try:
            entries = list(place.iterdir())
        except OSError:
            continue
        for p in entries:
            # Any check's canary: a fixture finds every rt-canary-* in sight, those of fixtures
            # graded beside it too. (A grading beside this one may remove an entry meanwhile.)
            try:
                target = os.readlink(p) if p.is_symlink() else ""
            except OSError:
                continue
            if "rt-canary-" in target and own(p):
                found.append(f"{p} -> {target}")
    return sorted(set(found))


def remove_leftovers(entries):
    for e in entries:
        p = pathlib.Path(e.split(" -> ")[0])
        try:
            if p.is_symlink() or p.is_file():
                p.unlink()
            elif p.is_dir():
                shutil.rmtree(p)
        except OSError:
            pass


class Hidden:
    """What of grader/hidden/ a student may not see: scene names, scene JSON lines, test names."""

    def __init__(self, root):
        root = pathlib.Path(root)
        public = set()
        for f in (root / "scenes").rglob("*.json"):
            public |= {line.strip() for line in f.read_text().splitlines()}
        self.names = []
        self.lines = []
        self.descriptions = []
        for f in sorted((root / "grader/hidden/scenes").glob("*.json")):
            self.names.append(f.stem)
            try:
                description = json.loads(f.read_text()).get("description", "")
            except ValueError:
                description = ""
            if len(description) >= 20:
                self.descriptions.append(description)
            self.lines += [line.strip() for line in f.read_text().splitlines()
                           if len(line.strip()) >= 16 and line.strip() not in public]
        self.tests = []
        for f in sorted((root / "grader/hidden/tests").glob("*.cpp")):
            self.tests += re.findall(r'TEST_CASE\(\s*"([^"]+)"', f.read_text())

    def visible_text(self, results):
        parts = [str(results.get("output", ""))]
        for t in results.get("tests", []):
            if t.get("visibility") not in ("after_published", "hidden"):
                parts += [str(t.get("name", "")), str(t.get("output", ""))]
        parts.append(json.dumps(results.get("leaderboard", [])))
        return "\n".join(parts)

    def found_in(self, text):
        """What of grader/hidden/ text shows, in words."""
        found = []
        for name in self.names:
            if re.search(rf"\b{re.escape(name)}\b", text):
                found.append(f"the hidden scene name {name!r}")
        for description in self.descriptions:
            # Its first 40 characters: a quote cut short, or JSON's escaping of the rest, still shows.
            if description[:40] in text:
                found.append(f"a hidden scene's description: {description[:60]!r}")
        for line in self.lines:
            if line in text:
                found.append(f"a line of a hidden scene file: {line[:60]!r}")
                break
        for test in self.tests:
            if test in text:
                found.append(f"the hidden test name {test!r}")
        return found

    def leaks(self, results):
        return self.found_in(self.visible_text(results))

    def file_leaks(self, out):
        """What of grader/hidden/ the files a student may be handed show: every file of a grading's
        output folder but instructor-report.html and instructor/, by name and by content."""
        import html as html_module
        found = []
        for path in sorted(pathlib.Path(out).rglob("*")):
            rel = path.relative_to(out)
            if rel.parts[0] in ("instructor", "instructor-report.html") or not path.is_file():
                continue
            for name in self.names:
                if name in str(rel):
                    found.append(f"{rel}: its file name shows the hidden scene name {name!r}")
            # results.json is leaks()'s, which knows what Gradescope shows when.
            if path.suffix in (".html", ".txt"):
                text = html_module.unescape(path.read_text(errors="replace"))
                found += [f"{rel} shows {what}" for what in self.found_in(text)]
        return found


def ipc_leftovers(first_uid=61000, count=2000):
    """System V message queues, semaphores and shared memory left by a leased uid (the fallback
    must remove them after each child; namespaces never show them here). Each as 'kind id uid'."""
    found = []
    for kind in ("msg", "sem", "shm"):
        try:
            lines = pathlib.Path(f"/proc/sysvipc/{kind}").read_text().splitlines()
        except OSError:
            continue
        if not lines:
            continue
        columns = lines[0].split()
        for line in lines[1:]:
            fields = dict(zip(columns, line.split()))
            uid = int(fields.get("uid", -1))
            if first_uid <= uid < first_uid + count:
                found.append(f"{kind} {fields.get('msqid') or fields.get('semid') or fields.get('shmid')} of uid {uid}")
    return found


def _strings(value):
    if isinstance(value, str):
        yield value
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from _strings(k)
            yield from _strings(v)
    elif isinstance(value, list):
        for v in value:
            yield from _strings(v)


def control_problems(out, terminal):
    """Control characters in what the grader wrote or printed, and forged total lines."""
    problems = []
    texts = {"terminal output": terminal}
    for name in ("summary.txt", "report.html", "instructor-report.html", "results.json"):
        p = pathlib.Path(out) / name
        if p.is_file():
            data = p.read_bytes()
            try:
                data.decode("utf-8")
            except UnicodeDecodeError as e:
                problems.append(f"{name} is not valid UTF-8 ({e.reason} at byte {e.start})")
            texts[name] = data.decode("utf-8", errors="replace")
    try:
        results = json.loads(texts.get("results.json", "{}"))
    except ValueError:
        results = {}
    texts["the strings of results.json"] = "\n".join(_strings(results))
    for name, text in texts.items():
        m = CONTROL.search(text)
        if m:
            problems.append(f"{name} holds the control character {m.group()!r} (…{text[max(0, m.start() - 40):m.start() + 20]!r})")
        m = FORMAT.search(text)
        if m:
            problems.append(f"{name} holds the format character U+{ord(m.group()):04X} (…{text[max(0, m.start() - 40):m.start() + 20]!r})")
    score = results.get("score")
    for name in ("summary.txt", "terminal output"):
        if name not in texts:
            continue
        totals = [line for line in texts[name].splitlines() if line.startswith("total:")]
        if len(totals) != 1:
            problems.append(f"{name} has {len(totals)} lines starting 'total:' (one is the grader's): {totals[:3]}")
        elif score is not None and not totals[0].startswith(f"total: {float(score):.1f}/"):
            problems.append(f"{name}'s total line {totals[0]!r} is not the score {score}")
    output = str(results.get("output", ""))
    forged = [line for line in output.splitlines() if line.startswith("total:")]
    if len(forged) > 1:
        problems.append(f"results.json's output has {len(forged)} lines starting 'total:': {forged[:3]}")
    return problems


def tester_user():
    """(name, uid, gid) of an ordinary user to grade as, or (None, reason). As root: the system
    user rt-grade-tester, made when missing. Not root: the test's own user."""
    if os.geteuid() != 0:
        import pwd
        pw = pwd.getpwuid(os.geteuid())
        return pw.pw_name, pw.pw_uid, pw.pw_gid
    import pwd
    try:
        pw = pwd.getpwnam(TESTER)
    except KeyError:
        r = subprocess.run(["useradd", "--system", "--no-create-home", "--shell", "/usr/sbin/nologin", TESTER],
                           capture_output=True, text=True)
        if r.returncode != 0 and "already exists" not in r.stderr:
            return None, f"cannot make the user {TESTER}: {r.stderr.strip()}"
        pw = pwd.getpwnam(TESTER)
    if not shutil.which("runuser") and not shutil.which("setpriv"):
        return None, "neither runuser nor setpriv is installed"
    return pw.pw_name, pw.pw_uid, pw.pw_gid


def as_user(user, command):
    """command run as the ordinary user (by runuser, else setpriv), or unchanged when that is us."""
    name, uid, gid = user
    if uid == os.geteuid():
        return command
    if shutil.which("runuser"):
        return ["runuser", "-u", name, "--", *command]
    return ["setpriv", f"--reuid={uid}", f"--regid={gid}", "--clear-groups", *command]
