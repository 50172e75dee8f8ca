#!/usr/bin/env python3
"""The peer's load along the hull as a hydrodb sections.csv (issue 9).

    bins.py CASE_DIR OUT.csv [LAST_ITERATIONS]

Reads CASE_DIR/postProcessing/forces/0/forceBin.dat (the forces function object's binData:
96 slices along x, pressure and viscous parts, half hull), averages the last
LAST_ITERATIONS (default 100) iterations, doubles X and Y for the mirror half (Z of the half
hull cancels with the mirror and is written as 0), and writes hydrodb's sections.csv columns.
Signs: the peer drifts with the body velocity V(cos b, -sin b, 0) (v' = -sin b, Roddy's),
hydrodb's tow at +b with V(cos b, +sin b, 0); Y is written with its sign changed, so that the
file reads as hydrodb's tow at +b would (X and the slice bounds as they are).
"""
import re
import sys

case, out = sys.argv[1], sys.argv[2]
last_n = int(sys.argv[3]) if len(sys.argv) > 3 else 100
path = f"{case}/postProcessing/forces/0/forceBin.dat"
start = delta = None
rows = []
for line in open(path):
    if line.startswith("# start"):
        start = float(line.split(":")[1])
    elif line.startswith("# delta"):
        delta = float(line.split(":")[1])
    elif line.strip() and not line.startswith("#"):
        rows.append([float(v) for v in re.split(r"[\s()]+", line.strip()) if v])
rows = rows[-last_n:]
nbins = (len(rows[0]) - 1) // 9
mean = [sum(r[k] for r in rows) / len(rows) for k in range(len(rows[0]))]
with open(out, "w") as f:
    f.write("x_lo_m,x_hi_m,px_n,py_n,pz_n,fx_n,fy_n,fz_n,"
            "px_n_per_m,py_n_per_m,pz_n_per_m,fx_n_per_m,fy_n_per_m,fz_n_per_m\n")
    for b in range(nbins):
        k = 1 + 9 * b
        p = [2 * mean[k + 3], -2 * mean[k + 4], 0.0]
        v = [2 * mean[k + 6], -2 * mean[k + 7], 0.0]
        lo = start + b * delta
        vals = p + v + [x / delta for x in p + v]
        f.write(f"{lo:e},{lo + delta:e}," + ",".join(f"{x:e}" for x in vals) + "\n")
print(f"{out}: {nbins} slices, mean of iterations {rows[0][0]:.0f}-{rows[-1][0]:.0f}; "
      f"Y {sum(-2 * (mean[1 + 9 * b + 4] + mean[1 + 9 * b + 7]) for b in range(nbins)):.3f} N")
