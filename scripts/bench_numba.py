#!/usr/bin/env python3
"""The ensemble workload of `clpt bench ensemble` (see docs/kernel.md), as a tuned
numba loop on one thread: the time-only cosine is evaluated once per RK4 stage
time for all vehicles, arrived vehicles are skipped, the rest run a scalar RK4.

Used to compare the Rust kernel with numba side by side on the same machine:

    python3 -m venv /tmp/nbenv && /tmp/nbenv/bin/pip install numba numpy
    /tmp/nbenv/bin/python scripts/bench_numba.py --vehicles 100000 --runs 3

Prints one JSON line per run (vehicle-steps per second, the final position of
vehicle 0). The biases come from numpy's default generator (seed 2026), so
vehicle 0 differs from the Rust benchmark's PCG64 draws.
"""
import argparse
import json
import math
import time

import numba
import numpy as np

S = 0.24
LIM = 0.999 * S
R_ARR2 = 200.0**2
DT = 60.0
STEPS = 1440
OMEGA = 2.0 * math.pi / (12.4206 * 3600.0)
MX, MY = 0.15, 0.03
AX, AY = 0.10 * math.cos(math.radians(30.0)), 0.10 * math.sin(math.radians(30.0))
GRX = 1.0e-5


@numba.njit(inline="always", fastmath=False)
def vel(x, y, bx, by, hx, hy):
    scale = 1.0 + GRX * x
    fx = MX + scale * hx
    fy = MY + scale * hy
    dx = -x
    dy = -y
    r = math.sqrt(max(dx * dx + dy * dy, 1e-12))
    tx = dx / r
    ty = dy / r
    c = fy * tx - fx * ty
    c = min(max(c, -LIM), LIM)
    w = math.sqrt(S * S - c * c)
    return c * ty + w * tx + fx + bx, -c * tx + w * ty + fy + by


@numba.njit(fastmath=False)
def integrate(x, y, bx, by):
    n = x.shape[0]
    h2 = 0.5 * DT
    h6 = DT / 6.0
    for k in range(STEPS):
        t = k * DT
        c0 = math.cos(OMEGA * t)
        c1 = math.cos(OMEGA * (t + h2))
        c2 = math.cos(OMEGA * (t + DT))
        h0x, h0y, h1x, h1y, h2x, h2y = AX * c0, AY * c0, AX * c1, AY * c1, AX * c2, AY * c2
        for i in range(n):
            px = x[i]
            py = y[i]
            if px * px + py * py <= R_ARR2:
                continue
            b1 = bx[i]
            b2 = by[i]
            k1x, k1y = vel(px, py, b1, b2, h0x, h0y)
            k2x, k2y = vel(px + h2 * k1x, py + h2 * k1y, b1, b2, h1x, h1y)
            k3x, k3y = vel(px + h2 * k2x, py + h2 * k2y, b1, b2, h1x, h1y)
            k4x, k4y = vel(px + DT * k3x, py + DT * k3y, b1, b2, h2x, h2y)
            x[i] = px + h6 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
            y[i] = py + h6 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vehicles", type=int, default=100_000)
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args()
    numba.set_num_threads(1)
    n = a.vehicles
    ang = 2.0 * np.pi * np.arange(n) / n
    rng = np.random.default_rng(2026)
    b = rng.normal(0.0, 0.02, size=(n, 2)) + np.array([-0.0764, -0.0083])
    bx, by = b[:, 0].copy(), b[:, 1].copy()
    t0 = time.perf_counter()
    integrate(np.array([20000.0]), np.array([0.0]), bx[:1].copy(), by[:1].copy())
    compile_s = time.perf_counter() - t0
    for _ in range(a.runs):
        x, y = 20000.0 * np.cos(ang), 20000.0 * np.sin(ang)
        t0 = time.perf_counter()
        integrate(x, y, bx, by)
        wall = time.perf_counter() - t0
        print(json.dumps({"tool": f"numba {numba.__version__} tuned, 1 thread", "vehicles": n,
                          "vehicle_steps_per_s": n * STEPS / wall, "wall_s": wall, "compile_s": compile_s,
                          "arrived_fraction": float(np.mean(x * x + y * y <= R_ARR2)),
                          "final_position_0": [x[0], y[0]]}))


if __name__ == "__main__":
    main()
