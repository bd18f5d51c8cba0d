#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
"""Baseline for bench_analyze_csv: scour-analyze --csv's job done with numpy/scipy (Debian
python3-numpy, python3-scipy): read a bridge-sim CSV (t_s,s1_ms2,s2_ms2,s3_ms2) with
numpy.loadtxt (numpy's own C reader, its fastest), then per 100 s segment the Welch cross-PSD
matrix, the SVD per band line, the mode-1 peak and the MSR (analyse() of dsp_fdd_scipy.py, the
same computation as dsp_segment: Hann 2048 / 1024 / 8192, band 0.8-3 Hz), and print one line per
segment and the window's mean f and MSR. Times the whole job (read, analyse, print) in CPU
seconds inside the interpreter (py_job_ms: the interpreter's start and the imports left out,
which favours this side; best of NREP runs, NREP from the environment, default 3).
Usage: analyze_csv_scipy.py FILE.csv
"""
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dsp_fdd_scipy import NS, analyse  # noqa: E402

NREP = int(os.environ.get("NREP", "3"))


def job(path, out):
    x = np.loadtxt(path, delimiter=",", skiprows=1)
    a = x[:, 1:4]
    res = [analyse(a[g * NS:(g + 1) * NS].T.copy()) for g in range(len(a) // NS)]
    for g, (f, m) in enumerate(res):
        out.append(f"segment {g} f_hz {f:.9f} msr {m:.9f}")
    out.append(f"window f_mean {np.mean([r[0] for r in res]):.9f} "
               f"msr_mean {np.mean([r[1] for r in res]):.9f}")


def main():
    best = None
    for _ in range(NREP):
        out = []
        t0 = time.process_time()
        job(sys.argv[1], out)
        sys.stdout.write("\n".join(out) + "\n")
        t = time.process_time() - t0
        best = t if best is None else min(best, t)
    print(f"py_job_ms {1e3 * best:.3f}")


if __name__ == "__main__":
    main()
