#!/usr/bin/python3
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
"""PNG plots of the paper's experiments in the style of its Figures 3, 6, 7, 8 (and 9), from the CSVs
written by stewart-experiments, and fig10 (jerk limits against the second order through the servo
model). Usage: plot_experiments.py OUT_DIR"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    cols = {k: [] for k in rows[0]}
    for r in rows:
        for k, v in r.items():
            try:
                cols[k].append(float(v))
            except ValueError:
                cols[k].append(v)
    return cols


def figure3(d):
    c = load(f"{d}/single_axis.csv")
    t = c["t"]
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    ax[0].plot(t, c["o"], "k--", label="reference o")
    ax[0].plot(t, c["s_conv"], label="conventional")
    ax[0].plot(t, c["s_impr"], label="improved")
    ax[0].set_ylabel("s")
    ax[1].plot(t, c["odot"], "k--", label="reference odot")
    ax[1].plot(t, c["sdot_conv"], label="conventional")
    ax[1].plot(t, c["sdot_impr"], label="improved")
    ax[1].set_ylabel("sdot [1/s]")
    ax[2].plot(t, c["a_minus"], "r:", label="a-")
    ax[2].plot(t, c["a_plus"], "g:", label="a+")
    ax[2].plot(t, c["sddot_conv"], label="conventional")
    ax[2].plot(t, c["sddot_impr"], label="improved")
    ax[2].set_ylabel("sddot [1/s^2]")
    ax[2].set_xlabel("t [s]")
    for a in ax:
        a.grid(True)
        a.legend(loc="best", fontsize=8)
    fig.suptitle("Single axis, a- forced positive for 0.4 s (cf. paper Figure 3)")
    fig.tight_layout()
    fig.savefig(f"{d}/fig3_single_axis.png", dpi=110)


def platform_runs(d, suffix):
    names = [("none", "lambda_v = 1"), ("paper", "paper lambda_v (10/20)"), ("derived", "lambda_v, p50/p99 kappa")]
    return [(label, load(f"{d}/platform_{key}{suffix}.csv"), load(f"{d}/platform_{key}{suffix}_servo.csv"))
            for key, label in names]


def figure6(d, runs, suffix):
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(runs[0][1]["time"], runs[0][1]["o"], "k--", label="desired o")
    for label, c, _ in runs:
        ax.plot(c["time"], c["s"], label=f"s, {label}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("path displacement s")
    ax.grid(True)
    ax.legend()
    fig.suptitle(f"Planned path displacement (cf. Figure 6), {suffix[1:]}")
    fig.tight_layout()
    fig.savefig(f"{d}/fig6_displacement{suffix}.png", dpi=110)


def figure7(d, runs, suffix):
    fig, ax = plt.subplots(2, len(runs), figsize=(5 * len(runs), 7), sharex=True)
    for j, (label, c, _) in enumerate(runs):
        t = c["time"]
        ax[0][j].plot(t, c["V_plus"], "r:", label="V+ (joined)")
        ax[0][j].plot(t, c["v_scaled"], "m--", label="lambda_v V+")
        ax[0][j].plot(t, c["sdot"], label="sdot")
        ax[0][j].set_title(label)
        ax[0][j].set_ylim(0, 1.5 * max(c["sdot"]) + 1e-3)
        ax[1][j].plot(t, c["a_minus"], "r:", label="a-")
        ax[1][j].plot(t, c["a_plus"], "g:", label="a+")
        ax[1][j].plot(t, c["sddot"], label="sddot")
        lo, hi = min(c["sddot"]), max(c["sddot"])
        ax[1][j].set_ylim(lo - 0.5 * (hi - lo) - 0.1, hi + 0.5 * (hi - lo) + 0.1)
        ax[1][j].set_xlabel("t [s]")
        for a in (ax[0][j], ax[1][j]):
            a.grid(True)
            a.legend(fontsize=8)
    fig.suptitle(f"Path velocity and acceleration with their bounds (cf. Figure 7), {suffix[1:]}")
    fig.tight_layout()
    fig.savefig(f"{d}/fig7_velocity_acceleration{suffix}.png", dpi=110)


def figure8(d, runs, suffix):
    fig, ax = plt.subplots(3, len(runs), figsize=(5 * len(runs), 9), sharex=True)
    for j, (label, c, _) in enumerate(runs):
        t = c["time"]
        for i in range(1, 7):
            ax[0][j].plot(t, c[f"l{i}"], label=f"leg {i}")
            ax[1][j].plot(t, c[f"ld{i}"])
            ax[2][j].plot(t, c[f"ldd{i}"])
        ax[0][j].set_title(label)
        ax[0][j].set_ylabel("length [m]")
        ax[1][j].set_ylabel("velocity [m/s]")
        ax[2][j].set_ylabel("acceleration [m/s^2]")
        ax[2][j].set_xlabel("t [s]")
        ax[0][j].legend(fontsize=7)
        for a in ax[:, j]:
            a.grid(True)
    fig.suptitle(f"Actuator lengths, velocities, accelerations (cf. Figure 8), {suffix[1:]}")
    fig.tight_layout()
    fig.savefig(f"{d}/fig8_legs{suffix}.png", dpi=110)


def finish(fig, ax, title, path):
    """Time axis label, grid and legend on a column of axes, the title, and the PNG."""
    ax[-1].set_xlabel("t [s]")
    for a in ax:
        a.grid(True)
        a.legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def figure9(d, runs, suffix):
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, _, f in runs:
        ax[0].plot(f["time"], [1e3 * e for e in f["e_pos"]], label=label)
        ax[1].plot(f["time"], f["e_att_deg"], label=label)
    ax[0].set_ylabel("position error e_p [mm]")
    ax[1].set_ylabel("attitude error [deg]")
    finish(fig, ax, f"Tracking through the servo model, eqs 68-69 (cf. Figure 9), {suffix[1:]}",
           f"{d}/fig9_errors{suffix}.png")


def figure10(d, suffix):
    """The paper's lambda_v run, second order and jerk-limited: tracking error, the commanded and the
    servo's acceleration of the leg that moves most (by finite differences of the lengths)."""
    runs = [(f"J = {j} m/s^3" if j != "inf" else "second order", load(f"{d}/platform_jerk{j}{suffix}.csv"),
             load(f"{d}/platform_jerk{j}{suffix}_servo.csv")) for j in ("inf", "20", "5", "2")]
    first = runs[0][1]
    leg = max(range(1, 7), key=lambda i: max(abs(v) for v in first[f"ld{i}"]))
    fig, ax = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for label, c, f in runs:
        t = f["time"]
        ax[0].plot(t, [1e3 * e for e in f["e_pos"]], label=label)
        ax[1].plot(c["time"], c[f"ldd{leg}"], label=label)
        la = f[f"la{leg}"]
        ts = t[1] - t[0]
        ax[2].plot(t[1:-1], [(la[k + 1] - 2 * la[k] + la[k - 1]) / ts**2 for k in range(1, len(la) - 1)], label=label)
    ax[0].set_ylabel("position error e_p [mm]")
    ax[1].set_ylabel(f"commanded accel. leg {leg} [m/s^2]")
    ax[2].set_ylabel(f"servo accel. leg {leg} [m/s^2]")
    finish(fig, ax, f"Jerk limits through the servo model, paper lambda_v, {suffix[1:]}",
           f"{d}/fig10_jerk_servo{suffix}.png")


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "."
    figure3(d)
    for suffix in ("_T5", "_T2"):
        runs = platform_runs(d, suffix)
        figure6(d, runs, suffix)
        figure7(d, runs, suffix)
        figure8(d, runs, suffix)
        figure9(d, runs, suffix)
        figure10(d, suffix)
    print(f"plots written to {d}")


if __name__ == "__main__":
    main()
