#!/usr/bin/env python3
"""Profiles normal to the SUBOFF hull, hydrodb against the OpenFOAM peer (issue 9).

    profiles.py sample-dict PEER_CASE          # writes PEER_CASE/system/profilesDict
    profiles.py collect PEER_LINES OUT.csv     # the peer's sampled lines as one CSV
    profiles.py compare FIELD.vtr PEER.csv     # prints speed, Cp and nu_t tables
    profiles.py azimuths FIELD.vtr [X ...]     # a straight-ahead run's speed and wall stress by azimuth

The first writes an OpenFOAM `sets` function object that samples U, p and nut along lines
normal to the hull (radially, in the leeward, windward and top meridians) at a few stations
of the afterbody; run it with

    postProcess -dict system/profilesDict -latestTime -fields '(U p nut)'

in the peer's case folder, which writes PEER_CASE/postProcessing/profiles/<time>/; `collect`
gathers those files into one CSV (results/profiles_beta6.csv is the 600-iteration β = 6° run
of RESULTS.md). `compare` reads hydrodb's `field.vtr` (`hydrodb tow --field`; absolute velocity in body axes, pressure
in Pa) and the peer's lines and prints, at the same distances from the wall, the speed
relative to the hull, Cp = p/(1/2 rho V^2) and nu_t of both.

Axes and signs. Both use body axes (x forward, y starboard, z down; x from Roddy's moment
point, nose at +2.013 m). The peer drifts with the body velocity V(cos b, -sin b, 0), hydrodb
at +b with V(cos b, +sin b, 0): the peer's flow is hydrodb's mirrored in y, so its leeward
meridian is +y and hydrodb's -y; each hydrodb point is read at (x, -y, z). The top meridian
is +z in both (the peer is a half model, z >= 0; hydrodb keeps z >= 0 under its mirror plane).
The peer's p is kinematic (p/rho).
"""
import array
import csv
import base64
import bisect
import math
import os
import re
import struct
import sys

FT = 0.3048
SPEED = 3.344
RHO = 998.2
BETA_DEG = 6.0
STATIONS = [-1.0, -1.6, -1.8, -1.95, -2.1, -2.2]
MERIDIANS = [("lee", (1, 0)), ("wind", (-1, 0)), ("top", (0, 1))]  # peer's (y, z) direction
DISTANCES = [0.005, 0.01, 0.02, 0.03, 0.045, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3]
START = 0.0005  # the lines start this far off the wall [m]


def radius_ft(x):
    """Groves, Huang & Chang (1989) bare hull radius [ft] at x [ft] from the nose."""
    r_max = 0.833333
    if x < 0 or x > 14.291667:
        return 0.0
    if x <= 3.333333:
        a = 0.3 * x - 1
        v = 1.126395101 * x * a**4 + 0.442874707 * x * x * a**3 + 1 - a**4 * (1.2 * x + 1)
        return r_max * max(v, 0) ** (1 / 2.1)
    if x <= 10.645833:
        return r_max
    if x <= 13.979167:
        xi = (13.979167 - x) / 3.333333
        rh, k0, k1 = 0.1175, 10.0, 44.6244
        v = (rh * rh + rh * k0 * xi**2 + (20 - 20 * rh * rh - 4 * rh * k0 - k1 / 3) * xi**3
             + (-45 + 45 * rh * rh + 6 * rh * k0 + k1) * xi**4
             + (36 - 36 * rh * rh - 4 * rh * k0 - k1) * xi**5
             + (-10 + 10 * rh * rh + rh * k0 + k1 / 3) * xi**6)
        return r_max * math.sqrt(max(v, 0))
    return 0.1175 * r_max * math.sqrt(max(1 - (3.2 * x - 44.733333) ** 2, 0))


def radius(x_body):
    """Hull radius [m] at body x [m] (origin 2.013 m aft of the nose)."""
    return radius_ft((2.013 - x_body) / FT) * FT


def line_name(x, meridian):
    return f"x{x:+.2f}_{meridian}"


def sample_dict(case):
    lines = []
    for x in STATIONS:
        r = radius(x)
        for name, (dy, dz) in MERIDIANS:
            a, b = r + START, r + START + 0.35
            lines.append(
                f"        {line_name(x, name)} {{ type uniform; axis distance; "
                f"start ({x} {a * dy:.5f} {a * dz:.5f}); end ({x} {b * dy:.5f} {b * dz:.5f}); "
                f"nPoints 141; }}")
    text = ("FoamFile { version 2.0; format ascii; class dictionary; object profilesDict; }\n"
            "functions\n{\n    profiles\n    {\n    type sets;\n    libs (\"libsampling.so\");\n"
            "    interpolationScheme cellPoint;\n    setFormat raw;\n    fields (U p nut);\n"
            "    sets\n    (\n" + "\n".join(lines) + "\n    );\n    }\n}\n")
    path = os.path.join(case, "system", "profilesDict")
    with open(path, "w") as f:
        f.write(text)
    print(f"wrote {path}")


class Field:
    """hydrodb's field.vtr: cell-centred u (3), p, beta and, where present, nu_t."""

    def __init__(self, path):
        data = open(path, "rb").read()
        arrays = {}
        for m in re.finditer(rb'<DataArray[^>]*Name="(\w+)"[^>]*>\s*([A-Za-z0-9+/=]+)\s*</DataArray>',
                             data):
            raw = base64.b64decode(m.group(2))
            n = struct.unpack("<Q", raw[:8])[0]
            a = array.array("d")
            a.frombytes(raw[8:8 + n])
            arrays[m.group(1).decode()] = a
        edges = [list(arrays[k]) for k in ("x", "y", "z")]
        self.centre = [[0.5 * (e[i] + e[i + 1]) for i in range(len(e) - 1)] for e in edges]
        self.n = [len(c) for c in self.centre]
        self.arrays = arrays

    def sample(self, x, name, comps=1):
        """Trilinear in the cell centres over the cells with fluid (beta > 0)."""
        brackets = []
        for d in range(3):
            c = self.centre[d]
            i = min(max(bisect.bisect_right(c, x[d]) - 1, 0), len(c) - 2)
            w = min(max((x[d] - c[i]) / (c[i + 1] - c[i]), 0.0), 1.0)
            brackets.append((i, w))
        values, total = [0.0] * comps, 0.0
        a, beta = self.arrays[name], self.arrays["beta"]
        for corner in range(8):
            idx, w = [], 1.0
            for d in range(3):
                up = (corner >> d) & 1
                idx.append(brackets[d][0] + up)
                w *= brackets[d][1] if up else 1 - brackets[d][1]
            q = idx[0] + self.n[0] * (idx[1] + self.n[1] * idx[2])
            if beta[q] <= 0:
                continue
            total += w
            for e in range(comps):
                values[e] += w * a[comps * q + e]
        return [v / total for v in values] if total > 0 else None


def read_lines(folder, name):
    """The peer's line `name`: rows (distance, Ux, Uy, Uz, p, nut), or None."""
    u_path = os.path.join(folder, f"{name}_U.xy")
    s_path = os.path.join(folder, f"{name}_nut_p.xy")
    if not (os.path.exists(u_path) and os.path.exists(s_path)):
        return None
    u = [[float(v) for v in line.split()] for line in open(u_path) if line.strip()]
    s = [[float(v) for v in line.split()] for line in open(s_path) if line.strip()]
    return [a[:4] + [b[2], b[1]] for a, b in zip(u, s)]


def collect(folder, out):
    with open(out, "w") as f:
        f.write("line,distance_m,ux,uy,uz,p_kinematic,nut\n")
        for x in STATIONS:
            for name, _ in MERIDIANS:
                rows = read_lines(folder, line_name(x, name)) or []
                for r in rows:
                    f.write(line_name(x, name) + "," + ",".join(f"{v:.7g}" for v in r) + "\n")
    print(f"wrote {out}")


def read_csv(path):
    lines = {}
    for i, line in enumerate(open(path)):
        if i == 0 or not line.strip():
            continue
        name, *vals = line.strip().split(",")
        lines.setdefault(name, []).append([float(v) for v in vals])
    return lines


def at(rows, d, col):
    if rows is None:
        return None
    for a, b in zip(rows, rows[1:]):
        if a[0] <= d <= b[0]:
            w = (d - a[0]) / (b[0] - a[0])
            return a[col] + w * (b[col] - a[col])
    return None


def compare(field_path, peer_csv):
    f = Field(field_path)
    peer_lines = read_csv(peer_csv)
    b = math.radians(BETA_DEG)
    v_body = (SPEED * math.cos(b), SPEED * math.sin(b), 0.0)
    q = 0.5 * SPEED * SPEED
    has_nut = "nu_t" in f.arrays
    print(f"peer / hydrodb at distances from the wall [m] {DISTANCES}")
    for title in ("speed relative to the hull [m/s]", "Cp", "nu_t [1e-4 m^2/s]"):
        if title.startswith("nu_t") and not has_nut:
            continue
        print(f"\n{title}")
        for x in STATIONS:
            r = radius(x)
            for name, (dy, dz) in MERIDIANS:
                rows = peer_lines.get(line_name(x, name))
                cells = []
                for d in DISTANCES:
                    rr = r + START + d
                    point = [x, -dy * rr, dz * rr]
                    if title.startswith("speed"):
                        u = f.sample(point, "u", 3)
                        pu = [at(rows, d, c) for c in (1, 2, 3)]
                        ours = None if u is None else math.sqrt(
                            sum((u[e] - v_body[e]) ** 2 for e in range(3)))
                        peer = None if None in pu else math.sqrt(sum(c * c for c in pu))
                        fmt = "{:4.2f}"
                    elif title == "Cp":
                        p = f.sample(point, "p")
                        pp = at(rows, d, 4)
                        ours = None if p is None else p[0] / RHO / q
                        peer = None if pp is None else pp / q
                        fmt = "{:+.3f}"
                    else:
                        nt = f.sample(point, "nu_t")
                        pn = at(rows, d, 5)
                        ours = None if nt is None else nt[0] * 1e4
                        peer = None if pn is None else pn * 1e4
                        fmt = "{:5.1f}"
                    show = lambda v: "--" if v is None else fmt.format(v)
                    cells.append(f"{show(peer)}/{show(ours)}")
                print(f"x={x:+.2f} r={r:.3f} {name:4s} " + " ".join(cells))


AZIMUTHS = [0, 15, 30, 45, 60, 75, 90]


def azimuths(field_path, stations):
    """A straight-ahead run's speed along radial lines at azimuths 0-90 deg (0: +y, 90: +z,
    the grid's axes) and, from the run's wall.csv beside the field, its wall stress by
    azimuth. The flow is axisymmetric, so what varies with the azimuth is the grid's."""
    f = Field(field_path)
    print(f"speed relative to the hull [m/s] at distances from the wall [m] {DISTANCES[:9]}")
    for x in stations:
        r = radius(x)
        print(f"x={x:+.2f} r={r:.3f}")
        for az in AZIMUTHS:
            a = math.radians(az)
            cells = []
            for d in DISTANCES[:9]:
                rr = r + START + d
                u = f.sample([x, rr * math.cos(a), rr * math.sin(a)], "u", 3)
                cells.append("  --" if u is None else "{:4.2f}".format(
                    math.sqrt((u[0] - SPEED) ** 2 + u[1] ** 2 + u[2] ** 2)))
            print(f"  azimuth {az:2d}: " + " ".join(cells))
    wall = os.path.join(os.path.dirname(field_path), "wall.csv")
    if not os.path.exists(wall):
        return
    edges = [-2.2, -2.0, -1.6, -1.1, 1.0]
    bins = 9
    acc = {}
    with open(wall) as fh:
        rows = csv.DictReader(fh)
        for row in rows:
            if row["comp"] != "0":
                continue
            x = float(row["x_m"])
            k = next((i for i in range(len(edges) - 1) if edges[i] <= x < edges[i + 1]), None)
            if k is None:
                continue
            phi = math.degrees(math.atan2(abs(float(row["z_m"])), abs(float(row["y_m"]))))
            b = min(int(phi / 90 * bins), bins - 1)
            a = float(row["area_m2"])
            sums = acc.setdefault((k, b), [0.0, 0.0, 0.0])
            sums[0] += a
            sums[1] += a * float(row["tau_over_rho_m2_per_s2"])
            sums[2] += a * float(row["slip_m_per_s"])
    if not acc:
        return
    print("\nwall stress -tau_w/rho [m^2/s^2] (x-columns, area-weighted) by azimuth, 10 deg bins from +y")
    for k in range(len(edges) - 1):
        cells = []
        for b in range(bins):
            s = acc.get((k, b))
            cells.append("  --  " if s is None else f"{-s[1] / s[0]:.4f}")
        print(f"x {edges[k]:+.1f} to {edges[k + 1]:+.1f}: " + " ".join(cells))


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "sample-dict":
        sample_dict(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "collect":
        collect(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 4 and sys.argv[1] == "compare":
        compare(sys.argv[2], sys.argv[3])
    elif len(sys.argv) >= 3 and sys.argv[1] == "azimuths":
        azimuths(sys.argv[2], [float(x) for x in sys.argv[3:]] or [-1.0, -1.8, -1.95, -2.1])
    else:
        sys.exit(__doc__)
