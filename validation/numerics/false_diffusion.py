#!/usr/bin/env python3
"""Numerical diffusion of the solver's convection scheme across a flow oblique to the grid.

    python3 validation/numerics/false_diffusion.py        # needs numpy

The face values of convection.rs, re-implemented here on a scalar: the upwind-biased
third-order value (5 u + 2 d - uu)/6 bounded by WaterLily's median limiter, the flux a * phi_face,
its conservative difference, AB2 in time at CFL 0.25 (the tows' cfl). A periodic shear layer
phi = sin(k . x) is carried ALONG its crests (a . k = 0), so the exact solution does not
change: the decay of its amplitude, A = A0 exp(-nu_num |k|^2 t), is numerical diffusion
across the flow. The table gives nu_num / (U h) against the cells per wavelength and the flow's
angle to the grid lines (0: along x, none by construction; tan = 1/4, 1/2, 1). Times U h
(U the speed, h the cell) it compares with an eddy viscosity.

For comparison it also runs fifth-order face values: unlimited, bounded by the same median
limiter, and bounded by Suresh & Huynh's monotonicity-preserving limiter (MP5), which keeps
the unlimited value on smooth data from six cells per wavelength.

This models the scheme, not the solver's code (no cut cells, no pressure, one scalar), so it
says how much the scheme alone smears a layer that a flow crosses the grid lines through: at
the SUBOFF stern the near-wall flow crosses them at the taper angle and, at drift, with the
cross-flow (docs/towing.md, "The inner layer at the stern depends on the grid's axes").
"""
import numpy as np


def median(a, b, c):
    return np.maximum(np.minimum(a, b), np.minimum(np.maximum(a, b), c))


def face_value(uu, u, d):
    # convection.rs `quick`: far-upwind uu, upwind u, downwind d
    return median((5 * u + 2 * d - uu) / 6, u, median(10 * u - 9 * uu, u, d))


def flux(phi, a, axis):
    """a * phi at the faces i + 1/2 along `axis` (periodic), upwinded on the sign of a."""
    m1 = phi
    p1 = np.roll(phi, -1, axis)
    m2 = np.roll(phi, 1, axis)
    p2 = np.roll(phi, -2, axis)
    return a * np.where(a > 0, face_value(m2, m1, p1), face_value(p2, p1, m1))


def flux_fifth(phi, a, axis):
    """For comparison: the fifth-order upwind-biased face value (the linear weights of WENO5),
    no limiter."""
    def at(s):
        return np.roll(phi, -s, axis)  # at(s)[i] = phi[i + s]
    from_low = (2 * at(-2) - 13 * at(-1) + 47 * phi + 27 * at(1) - 3 * at(2)) / 60
    from_high = (2 * at(3) - 13 * at(2) + 47 * at(1) + 27 * phi - 3 * at(-1)) / 60
    return a * np.where(a > 0, from_low, from_high)


def flux_fifth_limited(phi, a, axis):
    """The fifth-order value bounded by the same median limiter as the solver's."""
    def at(s):
        return np.roll(phi, -s, axis)
    m2, m1, c0, p1, p2, p3 = at(-2), at(-1), phi, at(1), at(2), at(3)
    q_low = (2 * m2 - 13 * m1 + 47 * c0 + 27 * p1 - 3 * p2) / 60
    q_high = (2 * p3 - 13 * p2 + 47 * p1 + 27 * c0 - 3 * m1) / 60
    from_low = median(q_low, c0, median(10 * c0 - 9 * m1, c0, p1))
    from_high = median(q_high, p1, median(10 * p1 - 9 * p2, p1, c0))
    return a * np.where(a > 0, from_low, from_high)


def minmod(a, b):
    return np.where(a * b > 0, np.sign(a) * np.minimum(abs(a), abs(b)), 0.0)


def minmod4(a, b, c, d):
    s = np.sign(a)
    same = (np.sign(b) == s) & (np.sign(c) == s) & (np.sign(d) == s)
    least = np.minimum(np.minimum(abs(a), abs(b)), np.minimum(abs(c), abs(d)))
    return np.where(same, s * least, 0.0)


def mp5_value(vm2, vm1, v0, vp1, vp2, alpha=4.0):
    """Suresh & Huynh's (1997, J. Comput. Phys. 136) monotonicity-preserving bound on the
    fifth-order value at i + 1/2: the linear value where it lies between v_i and the
    monotone bound v_mp, else clipped to an interval that admits smooth extrema."""
    vor = (2 * vm2 - 13 * vm1 + 47 * v0 + 27 * vp1 - 3 * vp2) / 60
    vmp = v0 + minmod(vp1 - v0, alpha * (v0 - vm1))
    d_m = vm2 - 2 * vm1 + v0
    d_0 = vm1 - 2 * v0 + vp1
    d_p = v0 - 2 * vp1 + vp2
    curv_hi = minmod4(4 * d_0 - d_p, 4 * d_p - d_0, d_0, d_p)
    curv_lo = minmod4(4 * d_0 - d_m, 4 * d_m - d_0, d_0, d_m)
    v_ul = v0 + alpha * (v0 - vm1)
    v_md = 0.5 * (v0 + vp1) - 0.5 * curv_hi
    v_lc = v0 + 0.5 * (v0 - vm1) + 4.0 / 3.0 * curv_lo
    lo = np.maximum(np.minimum(np.minimum(v0, vp1), v_md), np.minimum(np.minimum(v0, v_ul), v_lc))
    hi = np.minimum(np.maximum(np.maximum(v0, vp1), v_md), np.maximum(np.maximum(v0, v_ul), v_lc))
    return np.where((vor - v0) * (vor - vmp) <= 0, vor, np.minimum(np.maximum(vor, lo), hi))


def flux_mp5(phi, a, axis):
    """For comparison: MP5 face values (bounded fifth order)."""
    def at(s):
        return np.roll(phi, -s, axis)
    from_low = mp5_value(at(-2), at(-1), phi, at(1), at(2))
    from_high = mp5_value(at(3), at(2), at(1), phi, at(-1))
    return a * np.where(a > 0, from_low, from_high)


def tendency(phi, a, h):
    fx = flux(phi, a[0], 0)
    fy = flux(phi, a[1], 1)
    return -((fx - np.roll(fx, 1, 0)) + (fy - np.roll(fy, 1, 1))) / h


def decay(periods, cells_per_wavelength, travel_wavelengths=10.0):
    """(angle of the flow to the grid [deg], nu_num / (U h)) for a wave with `periods` =
    (m_x, m_y) periods across the unit box."""
    mx, my = periods
    m = np.hypot(mx, my)
    n = int(round(cells_per_wavelength * m))
    h = 1.0 / n
    x = (np.arange(n) + 0.5) * h
    xx, yy = np.meshgrid(x, x, indexing="ij")
    k = 2 * np.pi * np.array([mx, my])
    phi = np.sin(k[0] * xx + k[1] * yy)
    a = np.array([-my, mx]) / m  # unit speed along the crests
    dt = 0.25 * h / np.max(np.abs(a))
    steps = int(travel_wavelengths * cells_per_wavelength * h / dt)
    amp0 = np.sqrt(2 * np.mean(phi**2))
    previous = None
    for _ in range(steps):
        r = tendency(phi, a, h)
        phi = phi + dt * (r if previous is None else 1.5 * r - 0.5 * previous)
        previous = r
    amp = np.sqrt(2 * np.mean(phi**2))
    nu = -np.log(amp / amp0) / (np.dot(k, k) * steps * dt)
    return np.degrees(np.arctan2(abs(a[1]), abs(a[0]))), nu / h + 0.0  # no -0


if __name__ == "__main__":
    waves = [(0, 1), (1, 4), (1, 2), (1, 1)]
    angles = [decay(w, 8, 1.0)[0] for w in waves]
    print("nu_num / (U h) across a layer carried at an angle to the grid lines")
    print("cells per wavelength | " + " | ".join(f"{t:4.1f} deg" for t in angles))
    for cells in [4, 6, 8, 12, 16, 24]:
        print(f"{cells:20d} | " + " | ".join(f"{decay(w, cells)[1]:.2e}" for w in waves))
    for title, f in [
        ("fifth-order upwind-biased face values (no limiter)", flux_fifth),
        ("fifth-order face values with the median limiter", flux_fifth_limited),
        ("fifth-order face values bounded by MP5 (Suresh & Huynh)", flux_mp5),
    ]:
        print(f"for comparison, {title}")
        flux = f
        for cells in [4, 6, 8, 12]:
            print(f"{cells:20d} | " + " | ".join(f"{decay(w, cells)[1]:.2e}" for w in waves))
