#!/usr/bin/python3
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
"""Plots stewart-plan CSVs of one stream in several modes: commanded pose against the stream's samples,
and the leg velocities and accelerations (finite differences of the commanded lengths) against their
limits.

usage: plot_stream.py TARGETS.csv OUT.png MODE=PLAN.csv [MODE=PLAN.csv ...] [--velocity-limit 0.2]
       [--acceleration-limit 0.6]
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("targets")
    ap.add_argument("png")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--velocity-limit", type=float, default=0.2)
    ap.add_argument("--acceleration-limit", type=float, default=0.6)
    a = ap.parse_args()
    samples = [line.split(",") for line in open(a.targets) if line.startswith("sample,")]
    ts = np.array([float(s[1]) for s in samples])
    zs = np.array([float(s[4]) for s in samples])
    xs = np.array([float(s[2]) for s in samples])
    fig, ax = plt.subplots(3, len(a.runs), figsize=(7 * len(a.runs), 10), sharex=True, squeeze=False)
    for j, run in enumerate(a.runs):
        mode, path = run.split("=", 1)
        rows = list(csv.DictReader(open(path)))
        col = {k: np.array([float(r[k]) if k != "status" else 0.0 for r in rows]) for k in rows[0].keys()}
        t = col["time"]
        ax[0][j].plot(ts, xs, "C0:", label="x sample")
        ax[0][j].plot(t, col["x"], "C0", label="x commanded")
        ax[0][j].plot(ts, zs - 1.58, "C1:", label="z - 1.58 sample")
        ax[0][j].plot(t, col["z"] - 1.58, "C1", label="z - 1.58 commanded")
        ax[0][j].set_title(f"{mode} mode")
        ax[0][j].set_ylabel("pose [m]")
        ax[0][j].legend(fontsize=8, ncol=2)
        for i in range(1, 7):
            ax[1][j].plot(t, col[f"ld{i}"], lw=0.8)
            ax[2][j].plot(t, col[f"ldd{i}"], lw=0.8)
        for k, lim in ((1, a.velocity_limit), (2, a.acceleration_limit)):
            ax[k][j].axhline(lim, color="k", ls="--")
            ax[k][j].axhline(-lim, color="k", ls="--")
        ax[1][j].set_ylabel("leg velocity [m/s]\n(l_k - l_k-1) / Ts")
        ax[2][j].set_ylabel("leg acceleration [m/s^2]\n(l_k+1 - 2 l_k + l_k-1) / Ts^2")
        ax[2][j].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(a.png, dpi=80)


if __name__ == "__main__":
    main()
