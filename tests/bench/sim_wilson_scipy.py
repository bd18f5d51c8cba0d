#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""Baseline for bench_sim_integrate: the same banded Wilson-theta integration in numpy/scipy.

Reads the matrices dumped by `bench_sim_integrate --dump DIR` (LAPACK upper band storage,
column-major [(kd+1) x n]), checks itself against the C integrator's response to a
deterministic load (so it is the same computation), then times the textbook scheme (Bathe
Table 9.3): per step two banded mat-vecs (scipy.linalg.blas.dsbmv, M and C) and one banded
Cholesky solve (scipy.linalg.cho_solve_banded on cholesky_banded's factor), with the ambient
load drawn by numpy (normal, 100/3 N on the ambient DOFs, drawn in blocks of 256 steps).
It runs --seconds of simulated time (default 20 s = 2000 steps) and scales to 1000 s.
Prints one JSON object. Run with Debian's /usr/bin/python3 (numpy, scipy).
"""
import json
import sys
import time

import numpy as np
from scipy.linalg import cho_solve_banded, cholesky_banded
from scipy.linalg.blas import dsbmv


def load(d):
    meta = {}
    for line in open(f"{d}/meta.txt"):
        k, *v = line.split()
        meta[k] = v
    n, kd = int(meta["n"][0]), int(meta["kd"][0])
    mb = np.fromfile(f"{d}/m_band.f64", dtype="<f8").reshape(n, kd + 1).T.copy()
    kb = np.fromfile(f"{d}/k_band.f64", dtype="<f8").reshape(n, kd + 1).T.copy()
    amb = np.fromfile(f"{d}/amb_dofs.i32", dtype="<i4")
    chk = np.fromfile(f"{d}/check_acc.f64", dtype="<f8").reshape(-1, 3)
    return meta, n, kd, mb, kb, amb, chk


class Wilson:
    def __init__(self, n, kd, mb, kb, cm, ck, dt, th):
        tau = th * dt
        self.b = b = [6 / tau**2, 3 / tau, 6 / tau, tau / 2, 6 / tau**2 / th, -6 / tau / th,
                      1 - 3 / th, dt / 2, dt * dt / 6]
        self.kd, self.dt, self.th = kd, dt, th
        self.mb = mb
        self.cb = cm * mb + ck * kb
        self.fac = cholesky_banded(kb + b[0] * mb + b[1] * self.cb, lower=False)
        self.u = np.zeros(n)
        self.v = np.zeros(n)
        self.a = np.zeros(n)
        self.r0 = np.zeros(n)

    def step(self, r1):
        b, u, v, a = self.b, self.u, self.v, self.a
        rhs = self.r0 + self.th * (r1 - self.r0)
        rhs = dsbmv(self.kd, 1.0, self.mb, b[0] * u + b[2] * v + 2 * a, beta=1.0, y=rhs)
        rhs = dsbmv(self.kd, 1.0, self.cb, b[1] * u + 2 * v + b[3] * a, beta=1.0, y=rhs)
        ut = cho_solve_banded((self.fac, False), rhs, check_finite=False)
        an = b[4] * (ut - u) + b[5] * v + b[6] * a
        self.v = v + b[7] * (an + a)
        self.u = u + self.dt * v + b[8] * (an + 2 * a)
        self.a = an
        self.r0 = r1


def main():
    d = sys.argv[1]
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 20.0
    meta, n, kd, mb, kb, amb, chk = load(d)
    cm, ck = float(meta["c_m"][0]), float(meta["c_k"][0])
    dt, th = float(meta["dt"][0]), float(meta["theta"][0])
    sens = [int(s) for s in meta["sensors"]]
    # 1. same computation as the C integrator: deterministic load, 300 steps
    w = Wilson(n, kd, mb, kb, cm, ck, dt, th)
    idx = np.arange(len(amb))
    out = np.zeros_like(chk)
    for k in range(1, len(chk) + 1):
        r = np.zeros(n)
        r[amb] = 50.0 * np.sin(0.37 * idx + 0.9 * k)
        w.step(r)
        out[k - 1] = w.a[sens]
    err = float(np.max(np.abs(out - chk)) / np.max(np.abs(chk)))
    # 2. timing: ambient load, streamed in blocks of 256 steps
    rng = np.random.default_rng(1)
    w = Wilson(n, kd, mb, kb, cm, ck, dt, th)
    steps = int(round(seconds / dt))
    r = np.zeros(n)
    acc = np.zeros(3)
    sq = 0.0
    t0 = time.perf_counter()
    c0 = time.process_time()
    done = 0
    while done < steps:
        blk = min(256, steps - done)
        F = rng.normal(0.0, 100.0 / 3.0, size=(blk, len(amb)))
        for k in range(blk):
            r[amb] = F[k]
            w.step(r.copy())
            acc = w.a[sens]
            sq += float(acc @ acc)
        done += blk
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    print(json.dumps({"check_max_rel_err": err, "steps": steps, "wall_s": wall, "cpu_s": cpu,
                      "wall_per_1000s": wall * 1000.0 / seconds,
                      "cpu_per_1000s": cpu * 1000.0 / seconds,
                      "us_per_step": 1e6 * wall / steps,
                      "rms": (sq / (3 * steps)) ** 0.5}))
    return 0 if err < 1e-8 else 1


if __name__ == "__main__":
    sys.exit(main())
