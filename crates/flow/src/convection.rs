//! Convection of the absolute velocity by the relative velocity u − w in the body frame, plus
//! the frame-rotation term Ω × u (team brief formulation):
//!
//! ```text
//! ∂u/∂t|grid = −∇·((u − w) u) − Ω × u + …,   w = U + Ω × (x − x_pivot)
//! ```
//!
//! (∇·w = 0, so the conservative and advective forms agree). Face values are upwind-biased
//! QUICK with WaterLily's median limiter (third-order on smooth data, bounded at extrema).

use crate::grid::Grid;

/// Rigid velocity of the grid (body) about the pivot.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub v: [f64; 6],
    pub pivot: [f64; 3],
}

impl Frame {
    /// Component d of w at x (independent of x_d).
    #[inline(always)]
    pub fn w(&self, d: usize, x: [f64; 3]) -> f64 {
        crate::mask::rigid_velocity(&self.v, x, self.pivot, d)
    }
}

#[inline(always)]
fn median(a: f64, b: f64, c: f64) -> f64 {
    a.max(b).min(a.min(b).max(c))
}

/// QUICK face value from far-upwind, upwind and downwind nodes, with WaterLily's limiter.
#[inline(always)]
fn quick(uu: f64, u: f64, d: f64) -> f64 {
    median(
        (5.0 * u + 2.0 * d - uu) / 6.0,
        u,
        median(10.0 * u - 9.0 * uu, u, d),
    )
}

/// Upwinded flux a·φ_face through a momentum-cell face with transport velocity `a`; `m2, m1,
/// p1, p2` the nodes at −2, −1 (low side), +1, +2 (high side) around the face.
#[inline(always)]
fn flux(a: f64, m2: f64, m1: f64, p1: f64, p2: f64) -> f64 {
    if a > 0.0 {
        a * quick(m2, m1, p1)
    } else {
        a * quick(p2, p1, m1)
    }
}

/// out[plane] −= ∇·((u − w) u_d) + (Ω × u)_d for component d, padded plane kp.
pub fn add(g: &Grid, u: &[Vec<f64>; 3], d: usize, frame: &Frame, kp: usize, out: &mut [f64]) {
    let e = (d + 1) % 3;
    let f = (d + 2) % 3;
    let s = g.stride;
    let (sd, se, sf) = (s[d] as isize, s[e] as isize, s[f] as isize);
    let ud = &u[d];
    let ue = &u[e];
    let uf = &u[f];
    let omega = [frame.v[3], frame.v[4], frame.v[5]];
    let base = kp * s[2];
    let mut hi = [
        crate::grid::PAD + g.n[0],
        crate::grid::PAD + g.n[1],
        crate::grid::PAD + g.n[2],
    ];
    hi[d] += 1;
    let lo = crate::grid::PAD;
    for jp in lo..hi[1] {
        for ip in lo..hi[0] {
            let p = [ip, jp, kp];
            let idx = g.at(ip, jp, kp) as isize;
            let at = |o: isize| ud[(idx + o) as usize];
            let mut x = [0.0; 3];
            x[d] = g.edge[d][p[d]];
            x[e] = g.centre[e][p[e]];
            x[f] = g.centre[f][p[f]];
            // Along d: transport at the cell centres either side; w_d does not vary along d.
            let wd = frame.w(d, x);
            let a_hi = 0.5 * (at(0) + at(sd)) - wd;
            let a_lo = 0.5 * (at(-sd) + at(0)) - wd;
            let f_hi = flux(a_hi, at(-sd), at(0), at(sd), at(2 * sd));
            let f_lo = flux(a_lo, at(-2 * sd), at(-sd), at(0), at(sd));
            let mut c = (f_hi - f_lo) / g.link[d][p[d]];
            // Along e and f: transport at the edges.
            for (t, st, ut) in [(e, se, ue), (f, sf, uf)] {
                let mut xe = x;
                xe[t] = g.edge[t][p[t] + 1];
                let w_hi = frame.w(t, xe);
                xe[t] = g.edge[t][p[t]];
                let w_lo = frame.w(t, xe);
                let a_hi = 0.5 * (ut[(idx + st - sd) as usize] + ut[(idx + st) as usize]) - w_hi;
                let a_lo = 0.5 * (ut[(idx - sd) as usize] + ut[idx as usize]) - w_lo;
                let f_hi = flux(a_hi, at(-st), at(0), at(st), at(2 * st));
                let f_lo = flux(a_lo, at(-2 * st), at(-st), at(0), at(st));
                c += (f_hi - f_lo) / g.width[t][p[t]];
            }
            // Ω × u, other components averaged to the face.
            if omega != [0.0; 3] {
                let avg = |v: &Vec<f64>, st: isize| {
                    0.25 * (v[idx as usize]
                        + v[(idx + st) as usize]
                        + v[(idx - sd) as usize]
                        + v[(idx - sd + st) as usize])
                };
                let ue_f = avg(ue, se);
                let uf_f = avg(uf, sf);
                c += omega[e] * uf_f - omega[f] * ue_f;
            }
            out[idx as usize - base] -= c;
        }
    }
}
