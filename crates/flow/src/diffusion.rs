//! Viscous stress ∇·(2(ν+ν_t) S(u)) on the MAC grid, and the Smagorinsky eddy viscosity.
//!
//! With a constant viscosity (laminar) the stress divergence is ν∇²u (∇·u = 0); it is applied
//! in that form, which keeps the cut-cell divergence D_β u = −q near the body from leaking into
//! the stress. With an eddy viscosity the transpose part ∇·(ν_t (∇u)ᵀ) is added: τ_dd lives at
//! the cell centres, τ_de at the cell edges, ν at an edge is the mean of its four cells.
//! The no-slip wall correction (wall links) is applied in flow.rs.

use crate::grid::{Grid, PAD};

/// out[plane] += ∇·(ν_eff (∇u_d + [ν_t ≠ 0]·∂_d u)) for component d, padded plane kp.
/// `nu_t` (padded cells) is `None` for laminar flow.
pub fn add(
    g: &Grid,
    u: &[Vec<f64>; 3],
    d: usize,
    nu: f64,
    nu_t: Option<&[f64]>,
    kp: usize,
    out: &mut [f64],
) {
    let e = (d + 1) % 3;
    let f = (d + 2) % 3;
    let s = g.stride;
    let (sd, se, sf) = (s[d] as isize, s[e] as isize, s[f] as isize);
    let ud = &u[d];
    let base = kp * s[2];
    let mut hi = [PAD + g.n[0], PAD + g.n[1], PAD + g.n[2]];
    hi[d] += 1;
    for jp in PAD..hi[1] {
        for ip in PAD..hi[0] {
            let p = [ip, jp, kp];
            let idx = g.at(ip, jp, kp) as isize;
            let at = |o: isize| ud[(idx + o) as usize];
            let u0 = at(0);
            let wd_hi = g.width[d][p[d]];
            let wd_lo = g.width[d][p[d] - 1];
            let ld = g.link[d][p[d]];
            let acc = match nu_t {
                None => {
                    let mut acc = ((at(sd) - u0) / wd_hi - (u0 - at(-sd)) / wd_lo) / ld;
                    for (t, st) in [(e, se), (f, sf)] {
                        acc += ((at(st) - u0) / g.link[t][p[t] + 1]
                            - (u0 - at(-st)) / g.link[t][p[t]])
                            / g.width[t][p[t]];
                    }
                    nu * acc
                }
                Some(nt) => {
                    let nc = |o: isize| nu + nt[(idx + o) as usize];
                    // τ_dd / ρ = 2ν ∂_d u_d at the two cell centres.
                    let mut acc = 2.0
                        * (nc(0) * (at(sd) - u0) / wd_hi - nc(-sd) * (u0 - at(-sd)) / wd_lo)
                        / ld;
                    for (t, st) in [(e, se), (f, sf)] {
                        let ut = &u[t];
                        let ne_hi = 0.25 * (nc(0) + nc(-sd) + nc(st) + nc(st - sd));
                        let ne_lo = 0.25 * (nc(0) + nc(-sd) + nc(-st) + nc(-st - sd));
                        // ∂_t u_d + ∂_d u_t at the high and low edges.
                        let s_hi = (at(st) - u0) / g.link[t][p[t] + 1]
                            + (ut[(idx + st) as usize] - ut[(idx + st - sd) as usize]) / ld;
                        let s_lo = (u0 - at(-st)) / g.link[t][p[t]]
                            + (ut[idx as usize] - ut[(idx - sd) as usize]) / ld;
                        acc += (ne_hi * s_hi - ne_lo * s_lo) / g.width[t][p[t]];
                    }
                    acc
                }
            };
            out[idx as usize - base] += acc;
        }
    }
}

/// Smagorinsky ν_t = (C_s Δ)² |S|, |S| = √(2 S:S), Δ = (Δx Δy Δz)^{1/3}, at the cell centres of
/// padded plane kp; off-diagonal strain from the mean of the four edges around each centre.
pub fn smagorinsky(g: &Grid, u: &[Vec<f64>; 3], cs: f64, kp: usize, out: &mut [f64]) {
    let s = g.stride;
    let base = kp * s[2];
    for jp in PAD..PAD + g.n[1] {
        for ip in PAD..PAD + g.n[0] {
            let p = [ip, jp, kp];
            let idx = g.at(ip, jp, kp);
            let w = [g.width[0][ip], g.width[1][jp], g.width[2][kp]];
            let mut ss = 0.0;
            for d in 0..3 {
                let sii = (u[d][idx + s[d]] - u[d][idx]) / w[d];
                ss += sii * sii;
            }
            for d in 0..3 {
                let e = (d + 1) % 3;
                // S_de at the four d-e edges around the centre, averaged.
                let mut sde = 0.0;
                for (od, oe) in [(0usize, 0usize), (1, 0), (0, 1), (1, 1)] {
                    let c = idx + od * s[d] + oe * s[e];
                    let dud_de = (u[d][c] - u[d][c - s[e]]) / g.link[e][p[e] + oe];
                    let due_dd = (u[e][c] - u[e][c - s[d]]) / g.link[d][p[d] + od];
                    sde += 0.25 * 0.5 * (dud_de + due_dd);
                }
                ss += 2.0 * sde * sde;
            }
            let delta = (w[0] * w[1] * w[2]).cbrt();
            out[idx - base] = (cs * delta).powi(2) * (2.0 * ss).sqrt();
        }
    }
}
