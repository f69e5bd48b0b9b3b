#!/usr/bin/env python3
"""Draws rt-bench's plots from the CSV files it wrote: python3 plot.py OUTDIR.

pareto.png     error against time per variant, with the Pareto front
stability.png  the stability map: the largest magnitude each variant survives, per sweep
cracks.png     cracks at shared edges by offset from the origin
crack_sizes.png  the area sum's cracks by quad size, against offset and offset / size
speed.png      Mrays/s on the mesh scene: the framework's BVH with each variant, and Embree
bvh-sizes.png  the framework's BVH against Embree by mesh size, 1k to 1M triangles

    python3 plot.py OUTDIR [IMAGES]   also writes bvh-sizes.png to IMAGES as lab-bvh-sizes.png
                                      (docs/images holds the one docs/speed-vs-accuracy.md shows)
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display: write files only
import matplotlib.pyplot as plt  # noqa: E402


def read(folder, name):
    with open(os.path.join(folder, name), newline="") as f:
        return list(csv.DictReader(f))


def pareto_front(points):
    """The points no other point beats on both time and error, sorted by time."""
    front = []
    for x, y, label in sorted(points):
        if not front or y < front[-1][1]:
            front.append((x, y, label))
    return front


def plot_pareto(folder, rows):
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    for col, shape in enumerate(["sphere", "triangle"]):
        sub = [r for r in rows if r["shape"] == shape]
        rays = max(int(r["rays"]) for r in sub)
        for row, (key, title) in enumerate(
            [("p99_rel_error", "99th percentile of |t - t*| / t*"), ("wrong_fraction", "wrong hit/miss decisions (fraction)")]
        ):
            ax = axes[row][col]
            # Zero is drawn on a line of its own: the oracle's resolution for t, "none" for decisions.
            floor = 1e-19 if key == "p99_rel_error" else 0.3 / rays
            if key == "wrong_fraction":
                ax.axhline(floor, color="grey", lw=0.8)
                ax.text(0.01, floor * 0.85, f" none of {rays}", transform=ax.get_yaxis_transform(), va="top", fontsize=8,
                        color="grey")
            points = []
            for r in sub:
                x = float(r["ns_per_test"])
                y = max(float(r[key]), floor)
                marker = "o" if r["precision"] == "float" else "s"
                ax.scatter([x], [y], marker=marker, s=60, label=f'{r["precision"]} {r["variant"]}')
                ax.annotate(f'{r["variant"]}\n({r["precision"]})', (x, y), textcoords="offset points", xytext=(6, 4),
                            fontsize=7)
                points.append((x, y, r["variant"]))
            front = pareto_front(points)
            if key == "wrong_fraction":
                ax.set_ylim(floor / 3, 1)
            ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=1, label="Pareto front")
            ax.set_yscale("log")
            ax.set_xlabel("ns per intersection test (1 thread)")
            ax.set_ylabel(title)
            ax.set_title(f"{shape}s: {title.split(' (')[0]}")
            ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("Error against time, random rays against the long-double oracle (circles float, squares double)")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "pareto.png"), dpi=110)
    plt.close(fig)


def plot_stability(folder, summary):
    sweeps = []
    for r in summary:
        if r["sweep"] not in [s[0] for s in sweeps]:
            sweeps.append((r["sweep"], r["title"], float(r["sweep_end"])))
    fig, axes = plt.subplots(1, 2, figsize=(15, 5.5), gridspec_kw={"width_ratios": [4, 5]})
    for ax, shape in zip(axes, ["sphere", "triangle"]):
        cols = [s for s in sweeps if s[0].startswith(shape)]
        variants = []
        for r in summary:
            key = f'{r["precision"]} {r["variant"]}'
            if r["sweep"].startswith(shape) and key not in variants:
                variants.append(key)
        grid = []
        for v in variants:
            line = []
            for sweep, _, _ in cols:
                cell = next(r for r in summary if r["sweep"] == sweep and f'{r["precision"]} {r["variant"]}' == v)
                line.append(cell)
            grid.append(line)
        # Colour: how far along its sweep (in decades) the variant holds, 0 = fails at once, 1 = all.
        values = []
        for line in grid:
            vals = []
            for (sweep, _, end), cell in zip(cols, line):
                held = float(cell["holds_up_to"])
                start = float(next(r for r in summary if r["sweep"] == sweep)["sweep_end"])
                vals.append(1.0 if cell["whole_sweep"] == "1" else
                            (0.0 if held <= 0 else max(0.05, math.log10(held) / max(math.log10(end), 1e-9))))
            values.append(vals)
        ax.imshow(values, cmap="RdYlGn", vmin=0, vmax=1, aspect="auto")
        for i, line in enumerate(grid):
            for j, cell in enumerate(line):
                held = float(cell["holds_up_to"])
                text = "fails" if held <= 0 else ("≥" if cell["whole_sweep"] == "1" else "") + f"{held:.3g}"
                ax.text(j, i, text, ha="center", va="center", fontsize=9)
        ax.set_xticks(range(len(cols)))
        ax.set_xticklabels([c[1].split(": ", 1)[1] + f"\n(to {c[2]:.0e})" for c in cols], fontsize=8)
        ax.set_yticks(range(len(variants)))
        ax.set_yticklabels(variants, fontsize=9)
        ax.set_title(f"{shape}s")
    fig.suptitle("Stability map: the largest magnitude at which every hit/miss is right and |t - t*| <= 1e-4 t*")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "stability.png"), dpi=110)
    plt.close(fig)


def plot_cracks(folder, rows):
    fig, ax = plt.subplots(figsize=(8, 5))
    keys = []
    for r in rows:
        k = (r["precision"], r["variant"])
        if k not in keys:
            keys.append(k)
    for prec, var in keys:
        sub = [r for r in rows if r["precision"] == prec and r["variant"] == var]
        xs = [float(r["offset"]) for r in sub]
        ys = [int(r["cracks"]) / int(r["rays"]) for r in sub]
        ax.plot(xs, [max(y, 1e-5) for y in ys], "o-" if prec == "float" else "s--", label=f"{prec} {var}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(0.7e-5, 1.5)
    ax.set_xlabel("offset of the mesh from the origin")
    ax.set_ylabel("fraction of shared-edge rays that hit neither triangle\n(1e-5 = none)")
    ax.set_title("Cracks at shared edges")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "cracks.png"), dpi=110)
    plt.close(fig)


def plot_crack_sizes(folder, rows):
    rows = [r for r in rows if r["variant"] == "slides-area-sum"]
    if not rows:
        return
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    for size in sorted({float(r["size"]) for r in rows}):
        sub = [r for r in rows if float(r["size"]) == size]
        ys = [max(int(r["cracks"]) / int(r["rays"]), 1e-5) for r in sub]
        axes[0].plot([float(r["offset"]) for r in sub], ys, "o-", label=f"quad {size:g} across")
        axes[1].plot([float(r["offset_over_size"]) for r in sub], ys, "o-", label=f"quad {size:g} across")
    axes[0].set_xlabel("offset of the quad from the origin")
    axes[1].set_xlabel("offset / size")
    axes[0].set_ylabel("fraction of shared-edge rays that hit neither triangle\n(1e-5 = none)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(0.7e-5, 1.5)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Cracks of the slides' area sum in float, by quad size")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "crack_sizes.png"), dpi=110)
    plt.close(fig)


def plot_speed(folder, embree):
    rows = [r for r in embree if r["scene"] == "torus_knot_mesh"] or embree
    if not rows:
        return
    # Each renderer was timed in alternation with Embree on the same rays: the ratio is the number
    # that holds on a busy machine, so that is what the bars show.
    fig, ax = plt.subplots(figsize=(12, 5.5))
    labels = [r["renderer"].replace(" + ", "\n+ ").replace(" ", "\n", 1) for r in rows]
    one = [float(r["ratio_bvh_1thread"]) for r in rows]
    alls = [float(r["ratio_bvh_all_threads"]) for r in rows]
    xs = range(len(labels))
    ax.bar([x - 0.2 for x in xs], one, 0.4, label="1 thread")
    ax.bar([x + 0.2 for x in xs], alls, 0.4, label="all threads")
    for x, v in zip(xs, one):
        ax.text(x - 0.2, v, f"{v:.2f}", ha="center", va="bottom", fontsize=7)
    ax.axhline(0.8, color="k", ls=":", lw=1, label="target: 0.8x Embree (float Möller–Trumbore)")
    ax.axhline(1.0, color="grey", ls="-", lw=0.8)
    ax.set_xticks(list(xs))
    ax.set_xticklabels(labels, fontsize=7)
    ax.set_ylabel("Mrays/s relative to Embree (rtcIntersect1)")
    e1 = sorted(float(r["embree_mrays_1thread"]) for r in rows)[len(rows) // 2]
    ax.set_title(f'{rows[0]["scene"]} ({rows[0]["triangles"]} triangles), primary rays, closest hit: '
                 f"the framework BVH with each variant\n(Embree: {e1:.1f} Mrays/s on 1 thread in this run)")
    ax.legend()
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "speed.png"), dpi=110)
    plt.close(fig)


def plot_sizes(folder, rows, images=None):
    knot = [r for r in rows if r["mesh"] == "torus_knot_mesh"]
    rows = [r for r in rows if r["mesh"].startswith("knot_")]
    if not rows:
        return
    fig, ax = plt.subplots(figsize=(9, 5.5))
    threads = rows[0]["threads"]
    for renderer, colour in [("float moller-trumbore", "C0"), ("float slides-area-sum", "C1")]:
        sub = sorted((r for r in rows if r["renderer"] == renderer), key=lambda r: int(r["triangles"]))
        if not sub:
            continue
        xs = [int(r["triangles"]) for r in sub]
        label = renderer.replace("float ", "float, ")
        ax.plot(xs, [float(r["ratio_1thread"]) for r in sub], "o-", color=colour, label=f"{label}: 1 thread")
        ax.plot(xs, [float(r["ratio_all_threads"]) for r in sub], "s--", color=colour,
                label=f"{label}: {threads} threads")
        ax.plot(xs, [float(r["cpu_ratio_1thread"]) for r in sub], ":", color=colour, lw=1,
                label=f"{label}: 1 thread, by CPU time")
        for r in knot:
            if r["renderer"] == renderer:
                ax.plot([int(r["triangles"])], [float(r["ratio_1thread"])], "*", ms=13, color=colour,
                        label=f"{label}: the kit's torus knot scene, 1 thread")
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.axhline(0.8, color="k", ls=":", lw=1, label="0.8x (target on the 10k-triangle torus knot)")
    ax.axhline(0.7, color="k", ls="-.", lw=1, label="0.7x (target at 1M triangles)")
    ax.set_xscale("log")
    ax.set_ylim(0, max(1.2, max(float(r["ratio_1thread"]) for r in rows) * 1.1))
    ax.set_xlabel("triangles (generated torus knot, scenes/meshes/make_mesh.py)")
    ax.set_ylabel("Mrays/s relative to Embree (rtcIntersect1)")
    build = next((r for r in rows if int(r["triangles"]) >= 1000000), rows[-1])
    ax.set_title("The framework's 8-wide BVH with the tree's own triangle test, against Embree on the same rays\n"
                 f'(timed in alternation; build of {int(build["triangles"]):,} triangles on {threads} threads: '
                 f'{float(build["bvh_build_s_all_threads"]):.2f} s, {float(build["bvh_build_cpu_s_all_threads"]):.2f} '
                 f's of CPU; load {build["load_before"]})', fontsize=9)
    ax.legend(fontsize=7, loc="lower left", ncol=2)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "bvh-sizes.png"), dpi=110)
    if images:
        fig.savefig(os.path.join(images, "lab-bvh-sizes.png"), dpi=110)
    plt.close(fig)


def plot_mismatch(folder):
    renders = os.path.join(folder, "renders")
    cases = [("small_sphere_far_away", "float-slides-quadratic+slides-area-sum",
              "the slides' quadratic in float: the discriminant is noise"),
             ("one_triangle", "float-slides-quadratic+slides-area-sum", "the slides' area sum: 1.001 widens the edges")]
    cases = [c for c in cases if os.path.exists(os.path.join(renders, f"{c[0]}.{c[1]}.png"))]
    if not cases:
        return
    import matplotlib.image as mpimg
    import numpy as np

    fig, axes = plt.subplots(len(cases), 3, figsize=(12, 4.2 * len(cases)), squeeze=False)
    for row, (scene, renderer, caption) in enumerate(cases):
        oracle = mpimg.imread(os.path.join(renders, f"{scene}.oracle.png"))[..., :3]
        other = mpimg.imread(os.path.join(renders, f"{scene}.{renderer}.png"))[..., :3]
        diff = np.abs(oracle - other).max(axis=2) > 2.5 / 255
        mask = np.clip(np.dstack([diff, np.zeros_like(diff), np.zeros_like(diff)]).astype(float) * 0.9 + oracle * 0.25, 0, 1)
        for ax, img, title in zip(axes[row], [oracle, other, mask],
                                  [f"{scene}: the oracle (long double)", caption, "where they differ by more than 2/255 (red)"]):
            ax.imshow(img, interpolation="nearest")
            ax.set_title(title, fontsize=9)
            ax.axis("off")
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "mismatch.png"), dpi=100)
    plt.close(fig)


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: plot.py OUTDIR [IMAGES] (OUTDIR: the folder rt-bench wrote its CSV files to)")
    folder = sys.argv[1]
    images = sys.argv[2] if len(sys.argv) == 3 else None

    # rt-bench --speed-only writes bvh_sizes.csv alone: draw what is there.
    def have(name):
        return os.path.exists(os.path.join(folder, name))

    if have("accuracy.csv"):
        plot_pareto(folder, read(folder, "accuracy.csv"))
    if have("stability_summary.csv"):
        plot_stability(folder, read(folder, "stability_summary.csv"))
    if have("cracks.csv"):
        plot_cracks(folder, read(folder, "cracks.csv"))
    if have("crack_sizes.csv"):
        plot_crack_sizes(folder, read(folder, "crack_sizes.csv"))
    if have("embree.csv"):
        plot_speed(folder, read(folder, "embree.csv"))
    if have("bvh_sizes.csv"):
        plot_sizes(folder, read(folder, "bvh_sizes.csv"), images)
    plot_mismatch(folder)


if __name__ == "__main__":
    main()
