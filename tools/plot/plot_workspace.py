#!/usr/bin/python3
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
"""Plots a slice of the stewartd workspace map: the three nested regions (reachable, total-orientation,
rated) and kappa contours at the neutral orientation.

Input: the CSV written by `stewart-kin --map-slice` (columns u, v, level, kappa; the header names the two
axes). Usually called by stewart-kin; standalone:
    /usr/bin/python3 tools/plot/plot_workspace.py --input slice.csv --output slice.png --title "z = 1.58 m"
"""
import argparse
import csv
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

LEVELS = ["outside", "reachable", "total-orientation", "rated"]
COLOURS = ["#ffffff", "#c6dbef", "#6baed6", "#08519c"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--input", required=True)
    ap.add_argument("--output", required=True)
    ap.add_argument("--title", default="workspace map slice")
    args = ap.parse_args()

    with open(args.input, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [(float(r[0]), float(r[1]), int(r[2]), float(r[3]) if r[3] != "nan" else math.nan) for r in reader]
    us = sorted({r[0] for r in rows})
    vs = sorted({r[1] for r in rows})
    ui = {u: i for i, u in enumerate(us)}
    vi = {v: i for i, v in enumerate(vs)}
    level = np.zeros((len(vs), len(us)))
    kappa = np.full((len(vs), len(us)), np.nan)
    for u, v, lv, k in rows:
        level[vi[v], ui[u]] = lv
        kappa[vi[v], ui[u]] = k if lv >= 2 else np.nan
    step_u = us[1] - us[0] if len(us) > 1 else 1.0
    step_v = vs[1] - vs[0] if len(vs) > 1 else 1.0
    extent = [us[0] - step_u / 2, us[-1] + step_u / 2, vs[0] - step_v / 2, vs[-1] + step_v / 2]

    fig, ax = plt.subplots(figsize=(7.5, 6.5), dpi=110)
    cmap = ListedColormap(COLOURS)
    ax.imshow(level, origin="lower", extent=extent, cmap=cmap, norm=BoundaryNorm([-0.5, 0.5, 1.5, 2.5, 3.5], 4),
              interpolation="nearest", aspect="equal")
    if np.isfinite(kappa).sum() > 4:
        cs = ax.contour(np.array(us), np.array(vs), kappa, levels=8, colors="#d94801", linewidths=0.8)
        ax.clabel(cs, fmt="%.2f", fontsize=7)
    counts = [int((level == k).sum()) for k in range(4)]
    handles = [Patch(facecolor=COLOURS[k], edgecolor="#444444", label=f"{LEVELS[k]} ({counts[k]} cells)")
               for k in range(1, 4)]
    handles.append(plt.Line2D([0], [0], color="#d94801", lw=0.8, label="kappa (neutral orientation)"))
    ax.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.9)
    ax.set_xlabel(f"{header[0]} [m]")
    ax.set_ylabel(f"{header[1]} [m]")
    ax.set_title(args.title)
    ax.grid(True, color="#999999", lw=0.3, alpha=0.5)
    fig.tight_layout()
    fig.savefig(args.output)


if __name__ == "__main__":
    main()
