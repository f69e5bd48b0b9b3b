#!/usr/bin/env python3
"""The bubblewraps the suite grades through, side by side with the system's own:

  deb:VERSION  a version Debian's registry offers (`apt-cache madison bubblewrap`), fetched with
               `apt-get download bubblewrap=VERSION` into a cache folder and unpacked with
               `dpkg-deb -x` into a fresh folder: Debian 12 offers 0.8.0 (the release) and 0.12.0
               (its security update), whose mount handling differs
  nosize       a shim that refuses --size as bubblewrap before 0.7 does (Ubuntu 22.04, Gradescope's
               image, has 0.6), and runs the system's bubblewrap otherwise
  broken       a shim that fails to set up every sandbox, printing what bubblewrap prints
  breaks-renders  a shim that runs the probe and the compile, then fails to set up every render:
               a sandbox that breaks in the middle of a grading

Every binary lands in a folder of its own made for the run (0755, the grader's), which the uid a
grading leases may walk and run: never the build folder, which the fallback closes to other users.

  bubblewraps.py versions                 the versions the registry offers, one a line
  bubblewraps.py path SPEC --cache DIR    unpacks or writes SPEC and prints the bwrap's path
"""
import argparse
import os
import pathlib
import shutil
import stat
import subprocess
import sys
import tempfile

SKIPPED = 77


class Unavailable(Exception):
    """What a system lacks for a spec (no apt, the registry unreachable): the test is skipped."""


def offered_versions():
    """The versions of bubblewrap the registry offers this system, newest first."""
    if not shutil.which("apt-cache"):
        raise Unavailable("apt-cache is not here: not a Debian system")
    r = subprocess.run(["apt-cache", "madison", "bubblewrap"], capture_output=True, text=True)
    versions = []
    for line in r.stdout.splitlines():
        parts = [p.strip() for p in line.split("|")]
        if len(parts) >= 2 and parts[1] and parts[1] not in versions:
            versions.append(parts[1])
    if not versions:
        raise Unavailable("the registry offers no bubblewrap (run apt-get update)")
    return versions


def system_bwrap():
    path = shutil.which("bwrap")
    if not path:
        raise Unavailable("bubblewrap is not installed")
    return os.path.realpath(path)


def fetch_deb(version, cache):
    """The .deb of bubblewrap=version, downloaded once into cache."""
    cache.mkdir(parents=True, exist_ok=True)
    # apt names the file with the version's ':' as %3a; a version with an epoch is none of Debian's here.
    for deb in cache.glob("bubblewrap_*.deb"):
        probe = subprocess.run(["dpkg-deb", "-f", str(deb), "Version"], capture_output=True, text=True)
        if probe.returncode == 0 and probe.stdout.strip() == version:
            return deb
    # apt-get download as root warns that it cannot drop to _apt in a folder _apt cannot write:
    # download into a fresh folder of 0755 that it may write.
    with tempfile.TemporaryDirectory(prefix="rt-bwrap-deb-") as tmp:
        os.chmod(tmp, 0o777)
        r = subprocess.run(["apt-get", "download", f"bubblewrap={version}"], cwd=tmp, capture_output=True, text=True)
        debs = list(pathlib.Path(tmp).glob("bubblewrap_*.deb"))
        if r.returncode != 0 or not debs:
            raise Unavailable(f"apt-get download bubblewrap={version} failed: {(r.stderr or r.stdout).strip()[-300:]}")
        target = cache / debs[0].name
        shutil.copy(debs[0], target)
        return target


def make_folder():
    folder = pathlib.Path(tempfile.mkdtemp(prefix="rt-bwrap-"))
    folder.chmod(0o755)
    return folder


def write_shim(folder, text):
    path = folder / "bwrap"
    path.write_text(text)
    path.chmod(stat.S_IRWXU | stat.S_IRGRP | stat.S_IXGRP | stat.S_IROTH | stat.S_IXOTH)
    return path


def bwrap_for(spec, cache):
    """(path of a bwrap for spec, its folder to remove afterwards, a name for titles)."""
    folder = make_folder()
    try:
        if spec.startswith("deb:"):
            version = spec[4:]
            if version not in offered_versions():
                raise Unavailable(f"the registry does not offer bubblewrap {version} here")
            subprocess.run(["dpkg-deb", "-x", str(fetch_deb(version, cache)), str(folder)], check=True)
            for p in [folder, *folder.rglob("*")]:
                if p.is_dir() and not p.is_symlink():
                    p.chmod(0o755)
            path = folder / "usr/bin/bwrap"
            r = subprocess.run([str(path), "--version"], capture_output=True, text=True)
            if r.returncode != 0:
                raise Unavailable(f"the unpacked {path} does not run: {r.stderr.strip()}")
            return path, folder, f"bubblewrap {version} (unpacked)"
        real = system_bwrap()
        if spec == "nosize":
            return write_shim(folder, f"""#!/bin/sh
# bubblewrap before 0.7: no --size.
for a in "$@"; do
  if [ "$a" = --size ]; then echo "bwrap: Unknown option --size" >&2; exit 1; fi
done
exec {real} "$@"
"""), folder, "a bubblewrap without --size (as before 0.7)"
        if spec == "broken":
            return write_shim(folder, """#!/bin/sh
echo "bwrap: Can't mkdir parents for /tmp/rt-grade-job/worker: Permission denied" >&2
exit 1
"""), folder, "a bubblewrap that cannot set up a sandbox"
        if spec == "breaks-renders":
            return write_shim(folder, f"""#!/bin/sh
# Sets up the probe, the compile and the query servers; fails on every render.
for a in "$@"; do
  if [ "$a" = render ]; then echo "bwrap: Can't mkdir parents for /tmp/rt-grade-job/image.raw: Permission denied" >&2; exit 1; fi
done
exec {real} "$@"
"""), folder, "a bubblewrap that fails on the renders"
        raise SystemExit(f"unknown bubblewrap spec {spec!r}")
    except BaseException:
        shutil.rmtree(folder, ignore_errors=True)
        raise


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=("versions", "path"))
    ap.add_argument("spec", nargs="?")
    ap.add_argument("--cache", type=pathlib.Path, default=pathlib.Path("bubblewrap-debs"))
    args = ap.parse_args()
    try:
        if args.what == "versions":
            print("\n".join(offered_versions()))
        else:
            path, _, name = bwrap_for(args.spec, args.cache.resolve())
            print(f"{path}\t{name}")
    except Unavailable as e:
        print(f"skipped: {e}")
        return SKIPPED
    return 0


if __name__ == "__main__":
    sys.exit(main())
