#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""Baseline for bench_dsp_fdd: the same computation with scipy/numpy (Debian python3-scipy).

For each of the 10 segments of 100 s (3 channels, 100 Hz): the Welch cross-PSD matrix with
scipy.signal.csd (Hann 2048, overlap 1024, nfft 8192, detrend constant; all channel pairs in one
broadcast call, the fastest way scipy offers), numpy.linalg.svd on the lines of the 0.8-3 Hz band
(the lines dsp_fdd decomposes), the highest interior peak of s1 refined by a parabola on log(s1),
and MSR = u(S1)/u(S2) as a signed real. Prints the median CPU time per window and each
segment's f and MSR (compared with the C numbers by bench_dsp_fdd.sh).
Usage: dsp_fdd_scipy.py RAW   (little-endian doubles [100000 x 3], written by bench_dsp_fdd)
"""
import math
import sys
import time

import numpy as np
from scipy import signal

FS, NSEG, NS, NREP = 100.0, 10, 10000, 5
NPERSEG, NOVERLAP, NFFT, BAND = 2048, 1024, 8192, (0.8, 3.0)


def analyse(x):
    # scipy conjugates its first argument: csd(x_j, x_i) = E[X_i conj(X_j)] = G[i][j]
    _, g = signal.csd(x[None, :, :], x[:, None, :], fs=FS, window="hann", nperseg=NPERSEG,
                      noverlap=NOVERLAP, nfft=NFFT, detrend="constant", axis=-1)
    df = FS / NFFT
    lo = max(int(math.floor(BAND[0] / df)) - 1, 0)
    hi = min(int(math.ceil(BAND[1] / df)) + 2, NFFT // 2 + 1)
    gb = np.moveaxis(g[:, :, lo:hi], -1, 0)  # [lines x nch x nch]
    u, s, _ = np.linalg.svd(gb)
    s1 = s[:, 0]
    inner = np.arange(1, len(s1) - 1)
    is_max = (s1[inner] > s1[inner - 1]) & (s1[inner] >= s1[inner + 1])
    k = inner[is_max][np.argmax(s1[inner][is_max])]
    a, b, c = np.log(s1[k - 1]), np.log(s1[k]), np.log(s1[k + 1])
    den = a - 2 * b + c
    delta = 0.5 * (a - c) / den if den < 0 else 0.0
    f = (lo + k + max(-0.5, min(0.5, delta))) * df
    r = u[k, 0, 0] / u[k, 1, 0]
    msr = abs(r) * (1.0 if r.real >= 0 else -1.0)
    return f, msr


def main():
    x = np.fromfile(sys.argv[1], dtype="<f8").reshape(-1, 3)
    assert x.shape[0] == NSEG * NS, x.shape
    times, res = [], []
    for _ in range(NREP):
        t0 = time.process_time()
        res = [analyse(x[g * NS:(g + 1) * NS].T.copy()) for g in range(NSEG)]
        times.append(time.process_time() - t0)
    for g, (f, m) in enumerate(res):
        print(f"segment {g} f_hz {f:.9f} msr {m:.9f}")
    print(f"py_window_ms {1e3 * sorted(times)[NREP // 2]:.3f}")


if __name__ == "__main__":
    main()
