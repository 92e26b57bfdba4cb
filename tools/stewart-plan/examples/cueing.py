#!/usr/bin/env python3
# Copyright 2026 The stewartd Authors
# SPDX-License-Identifier: Apache-2.0
"""Writes a cueing-like target stream for stewart-plan: a sum of incommensurate sines in every axis
around the paper rig's neutral pose, sampled at RATE Hz for SECONDS, peaking near FACTOR times the leg
velocity limit. The stream is closed (end_stream) after its last sample.

    tools/stewart-plan/examples/cueing.py out.csv [--factor 2.5] [--rate 100] [--seconds 20]
"""
import argparse
import math

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("out")
p.add_argument("--factor", type=float, default=2.5)
p.add_argument("--rate", type=float, default=100.0)
p.add_argument("--seconds", type=float, default=20.0)
a = p.parse_args()
k = a.factor / 2.5
deg = 180.0 / math.pi
with open(a.out, "w") as f:
    f.write(f"# cueing-like stream, {a.rate:g} Hz, {a.seconds:g} s, about {a.factor:g}x the leg velocity limit\n")
    n = int(a.seconds * a.rate)
    for i in range(n + 1):
        t = i / a.rate
        x = k * (0.05 * math.sin(2.1 * t) + 0.02 * math.sin(5.3 * t))
        y = k * (0.04 * math.sin(1.7 * t + 1) + 0.015 * math.sin(6.1 * t))
        z = 1.58 + k * (0.05 * math.sin(2.9 * t + 2) + 0.02 * math.sin(7.3 * t))
        r = k * 0.04 * math.sin(2.3 * t) * deg
        q = k * 0.04 * math.sin(1.9 * t + 0.5) * deg
        w = k * 0.05 * math.sin(1.3 * t) * deg
        f.write(f"sample,{t:.4f},{x:.6f},{y:.6f},{z:.6f},{r:.5f},{q:.5f},{w:.5f}\n")
    f.write(f"end_stream,{a.seconds:.4f}\n")
