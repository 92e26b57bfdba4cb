#!/usr/bin/python3
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
"""Plots a stewartd recording (record start/stop CSV) and prints a summary.

usage: plot_run.py RUN.csv OUT.png [--velocity-limit 0.2] [--acceleration-limit 0.6] [--jerk-limit J]

The jerk panel is the commanded jerk (ldddot, the third difference of the commanded lengths); with
--jerk-limit it is drawn against that limit, without it (the second-order planner) it is shown alone.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--velocity-limit", type=float, default=0.2)
    ap.add_argument("--acceleration-limit", type=float, default=0.6)
    ap.add_argument("--jerk-limit", type=float, default=None, help="m/s^3; none: no jerk limit")
    args = ap.parse_args()

    with open(args.csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{args.csv}: no rows")
    col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0].keys()}
    t = col["t"] - col["t"][0]
    legs = np.stack([col[f"l{i}"] for i in range(6)], axis=1)
    ldot = np.stack([col[f"ldot{i}"] for i in range(6)], axis=1)
    lddot = np.stack([col[f"lddot{i}"] for i in range(6)], axis=1)
    ldddot = np.stack([col[f"ldddot{i}"] for i in range(6)], axis=1)
    actual = np.stack([col[f"actual{i}"] for i in range(6)], axis=1)
    enabled = col["power"] == 2

    fig, ax = plt.subplots(6, 1, figsize=(11, 15.5), sharex=True)
    for i, name in enumerate(["x", "y", "z"]):
        ax[0].plot(t, col[name] - (col[name][0] if name == "z" else 0), label=f"{name}" + (" - z0" if name == "z" else ""))
    for name in ["roll", "pitch", "yaw"]:
        ax[0].plot(t, np.degrees(col[name]) / 100, "--", label=f"{name} [deg/100]")
    ax[0].set_ylabel("pose [m]")
    ax[0].legend(ncol=6, fontsize=8)
    ax[0].set_title(f"stewartd run: {args.csv}")
    # s counts 0..1 on a move and samples on a stream, so show dimensionless figures: how much of V+
    # (the leg limits at this state) and of the filter's speed bound the speed uses, and the
    # regulation's lambda_v. A jerk-limited speed follows a falling filter bound with a delay (above 1
    # there). The limits themselves are judged on the leg panels below.
    with np.errstate(divide="ignore", invalid="ignore"):
        if "v_plus" in col:
            of_v_plus = np.where(col["v_plus"] > 0, col["sdot"] / col["v_plus"], 0.0)
            ax[1].plot(t, np.clip(of_v_plus, 0, 1.5), label="sdot / V+ (leg limits)")
        use = np.where(col["v_bound"] > 0, col["sdot"] / col["v_bound"], 0.0)
    ax[1].plot(t, np.clip(use, 0, 1.5), ":", lw=0.8, label="sdot / filter's speed bound")
    ax[1].plot(t, col["lambda_v"], label="lambda_v")
    ax[1].set_ylim(-0.05, 1.5)
    ax[1].legend(ncol=3, fontsize=8)
    ax[1].set_ylabel("path")
    for i in range(6):
        ax[2].plot(t, legs[:, i], label=f"leg {i}")
    ax[2].set_ylabel("commanded length [m]")
    ax[2].legend(ncol=6, fontsize=8)
    for i in range(6):
        ax[3].plot(t, ldot[:, i])
    ax[3].axhline(args.velocity_limit, color="k", ls=":")
    ax[3].axhline(-args.velocity_limit, color="k", ls=":")
    ax[3].set_ylabel("leg velocity [m/s]")
    for i in range(6):
        ax[4].plot(t, lddot[:, i])
    ax[4].axhline(args.acceleration_limit, color="k", ls=":")
    ax[4].axhline(-args.acceleration_limit, color="k", ls=":")
    ax[4].set_ylabel("leg acceleration [m/s^2]")
    for i in range(6):
        ax[5].plot(t, ldddot[:, i])
    if args.jerk_limit is not None:
        ax[5].axhline(args.jerk_limit, color="k", ls=":")
        ax[5].axhline(-args.jerk_limit, color="k", ls=":")
        ax[5].set_ylim(-3 * args.jerk_limit, 3 * args.jerk_limit)  # spikes beyond are cut, the summary has them
    ax[5].set_ylabel("leg jerk [m/s^3]")
    ax[5].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(args.png, dpi=90)

    tracking = np.abs(actual - legs)[enabled]
    print(f"recording       {len(rows)} rows, {t[-1]:.2f} s ({args.csv})")
    print(f"plot            {args.png}")
    print(f"max |ldot|      {np.max(np.abs(ldot)):.4f} m/s ({np.max(np.abs(ldot)) / args.velocity_limit * 100:.1f} % of the limit)")
    print(f"max |lddot|     {np.max(np.abs(lddot)):.4f} m/s^2 ({np.max(np.abs(lddot)) / args.acceleration_limit * 100:.1f} % of the limit)")
    worst_jerk = np.max(np.abs(ldddot))
    if args.jerk_limit is not None:
        print(f"max |ldddot|    {worst_jerk:.1f} m/s^3 ({worst_jerk / args.jerk_limit * 100:.1f} % of the limit)")
    else:
        print(f"max |ldddot|    {worst_jerk:.1f} m/s^3 (no jerk limit)")
    if tracking.size:
        print(f"tracking error  max {np.max(tracking) * 1e3:.3f} mm, mean {np.mean(tracking) * 1e3:.3f} mm (|actual - commanded|, enabled rows)")
    if "sent0" in col:  # the RPDO targets (recordings of older daemons lack them)
        sent = np.stack([col[f"sent{i}"] for i in range(6)], axis=1)
        gap = np.abs(sent - legs)
        for label, rows_of in (("enabled", enabled), ("others", ~enabled)):
            if np.any(rows_of):
                print(f"sent - command  max {np.nanmax(gap[rows_of]) * 1e3:.4f} mm ({label} rows: "
                      + ("rounding to counts)" if label == "enabled" else "held targets vs actual positions)"))
    print(f"stroke used     {np.min(legs):.4f} .. {np.max(legs):.4f} m")
    print(f"faults          {int(np.max(col['fault']))}")


if __name__ == "__main__":
    main()
