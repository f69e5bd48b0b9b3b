#!/usr/bin/env python3
"""A batch's folder names are the uploads' own: none can break or spoof what the instructor reads,
and no entry that is a link is graded as the folder it points to.

Graded: a sub-folder named with an escape sequence and a second "total:" line, one named like a
spreadsheet formula, ones named grades.csv and alice.log beside alice, and a link to the kit's
solution/. Checked: grades.csv has one row each, the
link's refused with no score, the formula kept as text, and no control byte in grades.csv or any
report. Then the command line a batch is started with: `rt-grade batch` without --out, an
unknown option and a value out of range exit 1 with a message that names them; --help lists
the subcommands and exits 0.
"""
import argparse
import csv
import pathlib
import shutil
import subprocess
import sys

failures = []


def check(ok, message):
    if not ok:
        failures.append(message)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--rt-grade", required=True)
    ap.add_argument("--root", required=True, type=pathlib.Path)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    args = ap.parse_args()
    root, work = args.root.resolve(), args.work.resolve()
    batch, out = work / "batch", work / "grades"
    shutil.rmtree(work, ignore_errors=True)
    batch.mkdir(parents=True)
    escape, formula = "a\x1b[2J\ntotal: 155.0/155.0", '=HYPERLINK("http://127.0.0.1/","x")'
    for name in (escape, formula, "grades.csv", "alice.log", "alice"):
        shutil.copytree(root / "starter", batch / name)
    (batch / "neighbour").symlink_to(root / "solution")
    r = subprocess.run([args.rt_grade, "batch", str(batch), "--out", str(out), "--seed", "1", "--jobs", "2"],
                       capture_output=True, text=True, timeout=900)
    check(r.returncode == 0, f"the batch exited {r.returncode}:\n{r.stderr[-1500:]}")
    text = (out / "grades.csv").read_text() if (out / "grades.csv").is_file() else ""
    rows = {row["submission"]: row for row in csv.DictReader(text.splitlines())}
    check(len(rows) == 6, f"grades.csv has {len(rows)} rows, expected 6: {sorted(rows)}")
    check(rows.get("grades.csv", {}).get("score") == "" and "batch's own files" in rows.get("grades.csv", {}).get("error", ""),
          f"a sub-folder named grades.csv was graded, or not said: {rows.get('grades.csv')}")
    for name in ("alice", "alice.log"):
        check(rows.get(name, {}).get("score") == "0.0", f"{name} got {rows.get(name, {}).get('score')!r}, expected 0.0 (the starter)")
    check(rows.get("neighbour", {}).get("score") == "" and "link" in rows.get("neighbour", {}).get("error", ""),
          f"the link to solution/ was graded: {rows.get('neighbour')}")
    check(any(name.startswith("'=HYPERLINK") for name in rows), f"the formula is not kept as text: {sorted(rows)}")
    check(not any(name.startswith("=") for name in rows), "a cell of grades.csv starts with '='")
    for path in [out / "grades.csv", *out.glob("*/summary.txt"), *out.glob("*/report.html"), *out.glob("*/results.json")]:
        data = path.read_bytes()
        check(b"\x1b" not in data, f"{path.relative_to(out)} holds an escape byte")
    summaries = list(out.glob("*/summary.txt"))
    check(len(summaries) == 4, f"{len(summaries)} summaries, expected 4")
    for s in summaries:
        totals = [line for line in s.read_text().splitlines() if line.startswith("total:")]
        check(len(totals) == 1, f"{s.parent.name!r}'s summary has {len(totals)} 'total:' lines")
    for argv, words in ((["batch", str(batch)], "--out is required"), (["batch", str(batch), "--out", str(work / "x"), "--frob"], "--frob"),
                        (["grade", "--memory", "10"], "--memory"), (["--isolation", "bogus"], "bogus")):
        r = subprocess.run([args.rt_grade, *argv], capture_output=True, text=True, timeout=60)
        check(r.returncode == 1 and words in r.stderr, f"rt-grade {' '.join(argv[:1] + argv[2:])} exited {r.returncode}: {r.stderr[-300:]}")
    r = subprocess.run([args.rt_grade, "--help"], capture_output=True, text=True, timeout=60)
    check(r.returncode == 0 and all(c in r.stdout for c in ("grade", "batch", "seeds", "prepare", "gradescope", "handout")),
          f"rt-grade --help exited {r.returncode}: {r.stdout[-500:]}")
    for f in failures:
        print(f"FAILED: {f}")
    print(f"{'all held' if not failures else str(len(failures)) + ' failures'}: a batch's hostile names and links")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
