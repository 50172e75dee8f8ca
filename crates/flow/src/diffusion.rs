//! Viscous stress ∇·(2(ν+ν_t) S(u)) on the MAC grid, and the Smagorinsky eddy viscosity.
//!
//! With a constant viscosity (laminar) the stress divergence is ν∇²u (∇·u = 0); it is applied
//! in that form, which keeps the cut-cell divergence D_β u = −q near the body from leaking into
//! the stress. With an eddy viscosity the transpose part ∇·(ν_t (∇u)ᵀ) is added: τ_dd lives at
//! the cell centres, τ_de at the cell edges, ν at an edge is the mean of its four cells.
//! The no-slip wall correction (wall links) is applied in flow.rs.

use crate::grid::{along_row, row_slice, Grid, PAD};
use crate::simd::avx2_or_baseline;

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
    match (nu_t, d) {
        (None, 0) => laminar::<0>(g, &u[0], nu, kp, out),
        (None, 1) => laminar::<1>(g, &u[1], nu, kp, out),
        (None, _) => laminar::<2>(g, &u[2], nu, kp, out),
        (Some(nt), 0) => eddy::<0>(g, u, nu, nt, kp, out),
        (Some(nt), 1) => eddy::<1>(g, u, nu, nt, kp, out),
        (Some(nt), _) => eddy::<2>(g, u, nu, nt, kp, out),
    }
}

avx2_or_baseline! {
    /// Laminar [`add`] for component `D`: compiled for AVX2 where the CPU has it (the same IEEE
    /// operations on 4 lanes, no FMA: the same bits), else for the baseline target.
    fn laminar<const D: usize>(g: &Grid, ud: &[f64], nu: f64, kp: usize, out: &mut [f64]) => laminar_rows
}

/// ν∇²u_D row by row (x-rows): stencil neighbours as slices of the row's length (no bounds
/// checks, no branches, so it vectorises), the metric from the 1-D tables (only x varies
/// along a row). The operations and their order are those of the per-face form.
#[inline(always)]
fn laminar_rows<const D: usize>(g: &Grid, ud: &[f64], nu: f64, kp: usize, out: &mut [f64]) {
    let e = (D + 1) % 3;
    let f = (D + 2) % 3;
    let s = g.stride;
    let base = kp * s[2];
    let hi_x = PAD + g.n[0] + usize::from(D == 0);
    let n = hi_x - PAD;
    // x-tables at padded ip = PAD + i (and ip − 1, ip + 1).
    let width_x = &g.width[0][PAD..][..n];
    let width_xm = &g.width[0][PAD - 1..][..n];
    let link_x = &g.link[0][PAD..][..n];
    let link_xp = &g.link[0][PAD + 1..][..n];
    for (jp, row) in g.face_rows(D, kp) {
        let sl = |o: isize| row_slice(ud, row, o, n);
        let (sd, se, sf) = (s[D] as isize, s[e] as isize, s[f] as isize);
        let (d_m, d_0, d_p) = (sl(-sd), sl(0), sl(sd));
        let (e_m, e_p, f_m, f_p) = (sl(-se), sl(se), sl(-sf), sl(sf));
        let o = &mut out[row - base..][..n];
        let p_yz = [jp, kp];
        // Table value along direction t at the row's index + `off` (x: from the row tables).
        let width = |t: usize, i: usize, lower: bool| -> f64 {
            if t == 0 {
                if lower {
                    width_xm[i]
                } else {
                    width_x[i]
                }
            } else {
                g.width[t][p_yz[t - 1] - usize::from(lower)]
            }
        };
        let link = |t: usize, i: usize, upper: bool| -> f64 {
            if t == 0 {
                if upper {
                    link_xp[i]
                } else {
                    link_x[i]
                }
            } else {
                g.link[t][p_yz[t - 1] + usize::from(upper)]
            }
        };
        for i in 0..n {
            let u0 = d_0[i];
            let mut acc = ((d_p[i] - u0) / width(D, i, false) - (u0 - d_m[i]) / width(D, i, true))
                / link(D, i, false);
            acc += ((e_p[i] - u0) / link(e, i, true) - (u0 - e_m[i]) / link(e, i, false))
                / width(e, i, false);
            acc += ((f_p[i] - u0) / link(f, i, true) - (u0 - f_m[i]) / link(f, i, false))
                / width(f, i, false);
            o[i] += nu * acc;
        }
    }
}

avx2_or_baseline! {
    /// Eddy-viscosity [`add`] for component `D`: compiled for AVX2 where the CPU has it (the
    /// same IEEE operations on 4 lanes, no FMA: the same bits), else for the baseline target.
    fn eddy<const D: usize>(
        g: &Grid,
        u: &[Vec<f64>; 3],
        nu: f64,
        nt: &[f64],
        kp: usize,
        out: &mut [f64],
    ) => eddy_rows
}

/// ∇·(ν_eff (∇u_D + ∂_D u)) row by row (x-rows), ν_eff = ν + ν_t: τ_DD at the two cell
/// centres either side of the face, τ_Dt at the four D-t edges ([`Edges`]).
///
/// Row-wise so that it vectorises (the per-face form reads every operand through index
/// arithmetic and does not): the stencil neighbours are slices of the row's length (no bounds
/// checks, no branches), the metric comes from the 1-D tables (only x varies along a row).
/// The operations and their order per value are those of the per-face form, so the result is
/// bit-identical to it (unit test).
#[inline(always)]
fn eddy_rows<const D: usize>(
    g: &Grid,
    u: &[Vec<f64>; 3],
    nu: f64,
    nt: &[f64],
    kp: usize,
    out: &mut [f64],
) {
    let s = g.stride;
    let base = kp * s[2];
    let hi_x = PAD + g.n[0] + usize::from(D == 0);
    let n = hi_x - PAD;
    let sd = s[D] as isize;
    for (jp, row) in g.face_rows(D, kp) {
        let p = [PAD, jp, kp];
        let ud = &u[D][..];
        let sl = |v, o| row_slice(v, row, o, n);
        let (d_m, d_0, d_p) = (sl(ud, -sd), sl(ud, 0), sl(ud, sd));
        let (nt_0, nt_m) = (sl(nt, 0), sl(nt, -sd));
        let wd_hi = along_row(&g.width, D, p, 0, n);
        let wd_lo = along_row(&g.width, D, p, -1, n);
        let ld = along_row(&g.link, D, p, 0, n);
        let edges_e = edges(g, u, nt, D, (D + 1) % 3, p, row, n);
        let edges_f = edges(g, u, nt, D, (D + 2) % 3, p, row, n);
        let o = &mut out[row - base..][..n];
        for i in 0..n {
            let u0 = d_0[i];
            let (nc_0, nc_m) = (nu + nt_0[i], nu + nt_m[i]);
            let ld = ld(i);
            // τ_DD / ρ = 2ν ∂_D u_D at the two cell centres.
            let mut acc =
                2.0 * (nc_0 * (d_p[i] - u0) / wd_hi(i) - nc_m * (u0 - d_m[i]) / wd_lo(i)) / ld;
            acc += edges_e.term(i, nu, u0, nc_0, nc_m, ld);
            acc += edges_f.term(i, nu, u0, nc_0, nc_m, ld);
            o[i] += acc;
        }
    }
}

/// The stencil of an x-row of D-faces at their two D-t edges (t ≠ D): u_D, ν_t and u_t at
/// the offsets named after ±t and −D (`_pm`: +t−D), and the metric along t.
struct Edges<'a, L: Fn(usize) -> f64> {
    ud_p: &'a [f64],
    ud_m: &'a [f64],
    nt_p: &'a [f64],
    nt_pm: &'a [f64],
    nt_m: &'a [f64],
    nt_mm: &'a [f64],
    ut_p: &'a [f64],
    ut_pm: &'a [f64],
    ut_0: &'a [f64],
    ut_m: &'a [f64],
    link_hi: L,
    link_lo: L,
    width: L,
}

/// The [`Edges`] along `t` of the x-row of `n` D-faces from padded index `row` (at padded
/// `p`). A function, not a closure, so that it is always inlined and the loop sees the
/// slices' lengths (else it keeps bounds checks and does not vectorise).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn edges<'a>(
    g: &'a Grid,
    u: &'a [Vec<f64>; 3],
    nt: &'a [f64],
    d: usize,
    t: usize,
    p: [usize; 3],
    row: usize,
    n: usize,
) -> Edges<'a, impl Fn(usize) -> f64 + 'a> {
    let (sd, st) = (g.stride[d] as isize, g.stride[t] as isize);
    let sl = |v, o| row_slice(v, row, o, n);
    let ud = &u[d][..];
    Edges {
        ud_p: sl(ud, st),
        ud_m: sl(ud, -st),
        nt_p: sl(nt, st),
        nt_pm: sl(nt, st - sd),
        nt_m: sl(nt, -st),
        nt_mm: sl(nt, -st - sd),
        ut_p: sl(&u[t], st),
        ut_pm: sl(&u[t], st - sd),
        ut_0: sl(&u[t], 0),
        ut_m: sl(&u[t], -sd),
        link_hi: along_row(&g.link, t, p, 1, n),
        link_lo: along_row(&g.link, t, p, 0, n),
        width: along_row(&g.width, t, p, 0, n),
    }
}

impl<L: Fn(usize) -> f64> Edges<'_, L> {
    /// (ν_eff τ)_Dt/ρ at the high edge minus that at the low edge, over the width along t, at
    /// face i: ν_eff the mean of the edge's four cells, τ = ∂_t u_D + ∂_D u_t.
    #[inline(always)]
    fn term(&self, i: usize, nu: f64, u0: f64, nc_0: f64, nc_m: f64, ld: f64) -> f64 {
        let ne_hi = 0.25 * (nc_0 + nc_m + (nu + self.nt_p[i]) + (nu + self.nt_pm[i]));
        let ne_lo = 0.25 * (nc_0 + nc_m + (nu + self.nt_m[i]) + (nu + self.nt_mm[i]));
        let s_hi = (self.ud_p[i] - u0) / (self.link_hi)(i) + (self.ut_p[i] - self.ut_pm[i]) / ld;
        let s_lo = (u0 - self.ud_m[i]) / (self.link_lo)(i) + (self.ut_0[i] - self.ut_m[i]) / ld;
        (ne_hi * s_hi - ne_lo * s_lo) / (self.width)(i)
    }
}

avx2_or_baseline! {
    /// Smagorinsky ν_t = (C_s Δ)² |S|, |S| = √(2 S:S), Δ = (Δx Δy Δz)^{1/3}, at the cell centres of
    /// padded plane kp; off-diagonal strain from the mean of the four edges around each centre.
    /// Compiled for AVX2 where the CPU has it (the same IEEE operations on 4 lanes, no FMA: the
    /// same bits), else for the baseline target.
    pub fn smagorinsky(g: &Grid, u: &[Vec<f64>; 3], cs: f64, kp: usize, out: &mut [f64]) => smagorinsky_rows
}

/// Cells per run of [`smagorinsky_rows`]: Δ and S:S of a run live in stack buffers (2 × 1
/// KiB), so that rows of any length need no heap.
const RUN: usize = 128;

/// [`smagorinsky`] row by row (x-rows, in runs of at most [`RUN`] cells): Δ (libm's cbrt, the
/// one call that does not vectorise) for the run first, then S:S and ν_t over it with the
/// stencil neighbours as slices of the run and the metric from the 1-D tables, branch-free,
/// so that it vectorises. The operations and their order per value are those of the per-cell
/// form, so the result is bit-identical to it (unit test).
#[inline(always)]
fn smagorinsky_rows(g: &Grid, u: &[Vec<f64>; 3], cs: f64, kp: usize, out: &mut [f64]) {
    let base = kp * g.stride[2];
    let (lo, hi) = (PAD, PAD + g.n[0]);
    let (mut delta, mut ss) = ([0.0; RUN], [0.0; RUN]);
    for (jp, row0) in g.cell_rows(kp) {
        let mut ip = lo;
        while ip < hi {
            let (p, m) = ([ip, jp, kp], (hi - ip).min(RUN));
            let row = row0 + (ip - lo);
            let (wx, wy, wz) = (&g.width[0][ip..][..m], g.width[1][jp], g.width[2][kp]);
            for (dl, &w0) in delta[..m].iter_mut().zip(wx) {
                *dl = (w0 * wy * wz).cbrt();
            }
            let ss = &mut ss[..m];
            ss.fill(0.0);
            normal_strain_squared::<0>(g, u, row, p, ss);
            normal_strain_squared::<1>(g, u, row, p, ss);
            normal_strain_squared::<2>(g, u, row, p, ss);
            shear_strain_squared::<0>(g, u, row, p, ss);
            shear_strain_squared::<1>(g, u, row, p, ss);
            shear_strain_squared::<2>(g, u, row, p, ss);
            let o = &mut out[row - base..][..m];
            for ((o, &dl), &ss) in o.iter_mut().zip(&delta[..m]).zip(&*ss) {
                *o = (cs * dl).powi(2) * (2.0 * ss).sqrt();
            }
            ip += m;
        }
    }
}

/// Adds S_DD² at the centres of the `ss.len()` cells of an x-row run from padded index `row`
/// (at padded `p`) to `ss`.
#[inline(always)]
fn normal_strain_squared<const D: usize>(
    g: &Grid,
    u: &[Vec<f64>; 3],
    row: usize,
    p: [usize; 3],
    ss: &mut [f64],
) {
    let m = ss.len();
    let (u_hi, u_lo) = (
        row_slice(&u[D], row, g.stride[D] as isize, m),
        row_slice(&u[D], row, 0, m),
    );
    let w = along_row(&g.width, D, p, 0, m);
    for i in 0..m {
        let sii = (u_hi[i] - u_lo[i]) / w(i);
        ss[i] += sii * sii;
    }
}

/// Adds 2 S_De² (e = D + 1) at the centres of the cells of an x-row run to `ss`, S_De the
/// mean of the four D-e edges around each centre.
#[inline(always)]
fn shear_strain_squared<const D: usize>(
    g: &Grid,
    u: &[Vec<f64>; 3],
    row: usize,
    p: [usize; 3],
    ss: &mut [f64],
) {
    let m = ss.len();
    let e00 = edge_stencil::<D>(g, u, row, p, m, 0, 0);
    let e10 = edge_stencil::<D>(g, u, row, p, m, 1, 0);
    let e01 = edge_stencil::<D>(g, u, row, p, m, 0, 1);
    let e11 = edge_stencil::<D>(g, u, row, p, m, 1, 1);
    for i in 0..m {
        let mut sde = 0.0;
        for (dud_de, due_dd) in [e00.at(i), e10.at(i), e01.at(i), e11.at(i)] {
            sde += 0.25 * 0.5 * (dud_de + due_dd);
        }
        ss[i] += 2.0 * sde * sde;
    }
}

/// The stencil of one D-e edge (e = D + 1) for the cells of an x-row run, at (+od along D,
/// +oe along e) from their centres: u_D there and one step down e, u_e there and one step
/// down D, the links along e and D; [`EdgeStencil::at`] gives the edge derivatives ∂_e u_D
/// and ∂_D u_e (of the Smagorinsky strain and of the SA vorticity). Named locals of this type
/// (not an array of them, and not built in a closure) keep the slices' lengths in view of the
/// loop, which then has no bounds checks and vectorises.
pub(crate) struct EdgeStencil<'a, const D: usize, L: Fn(usize) -> f64> {
    ud: &'a [f64],
    ud_e: &'a [f64],
    ue: &'a [f64],
    ue_d: &'a [f64],
    link_e: L,
    link_d: L,
}

/// The [`EdgeStencil`] at (+`od`, +`oe`) of the `m` cells of the x-row run from padded index
/// `start` (at padded `p`).
#[inline(always)]
pub(crate) fn edge_stencil<'a, const D: usize>(
    g: &'a Grid,
    u: &'a [Vec<f64>; 3],
    start: usize,
    p: [usize; 3],
    m: usize,
    od: isize,
    oe: isize,
) -> EdgeStencil<'a, D, impl Fn(usize) -> f64 + 'a> {
    let e = (D + 1) % 3;
    let (sd, se) = (g.stride[D] as isize, g.stride[e] as isize);
    let o = od * sd + oe * se;
    EdgeStencil {
        ud: row_slice(&u[D], start, o, m),
        ud_e: row_slice(&u[D], start, o - se, m),
        ue: row_slice(&u[e], start, o, m),
        ue_d: row_slice(&u[e], start, o - sd, m),
        link_e: along_row(&g.link, e, p, oe, m),
        link_d: along_row(&g.link, D, p, od, m),
    }
}

impl<const D: usize, L: Fn(usize) -> f64> EdgeStencil<'_, D, L> {
    /// (∂_e u_D, ∂_D u_e) at the edge of cell i of the run.
    #[inline(always)]
    pub(crate) fn at(&self, i: usize) -> (f64, f64) {
        (
            (self.ud[i] - self.ud_e[i]) / (self.link_e)(i),
            (self.ue[i] - self.ue_d[i]) / (self.link_d)(i),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Side;

    /// [`smagorinsky`] cell by cell, the form the row loops replaced (reference).
    fn smagorinsky_per_cell(g: &Grid, u: &[Vec<f64>; 3], cs: f64, kp: usize, out: &mut [f64]) {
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

    /// [`add`] face by face, the form the row loops replaced (laminar and eddy viscosity):
    /// the reference they must reproduce bit for bit.
    fn per_face(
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

    /// Laminar row loops = per-face form, bit for bit, every component, stretched grid.
    #[test]
    fn laminar_rows_are_bit_identical_to_per_face_form() {
        let edges = crate::test_support::stretched_edges;
        let g = Grid::from_edges(
            [
                edges(9, -0.4, 1.07),
                edges(7, -0.3, 1.0),
                edges(6, 0.0, 1.12),
            ],
            [[Side::FarField; 2]; 3],
        );
        let mut seed = 4242u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let u: [Vec<f64>; 3] = [
            (0..g.len).map(|_| rnd()).collect(),
            (0..g.len).map(|_| rnd()).collect(),
            (0..g.len).map(|_| rnd()).collect(),
        ];
        let plane = g.stride[2];
        for d in 0..3 {
            for kp in PAD..PAD + g.n[2] + usize::from(d == 2) {
                // Non-zero start: the row loops add to what the plane holds (convection).
                let start: Vec<f64> = (0..plane).map(|_| rnd()).collect();
                let (mut row, mut face, mut base_row) = (start.clone(), start.clone(), start);
                add(&g, &u, d, 1.3e-3, None, kp, &mut row);
                per_face(&g, &u, d, 1.3e-3, None, kp, &mut face);
                // The baseline-target build too (`add` takes the AVX2 one where present).
                match d {
                    0 => laminar_rows::<0>(&g, &u[0], 1.3e-3, kp, &mut base_row),
                    1 => laminar_rows::<1>(&g, &u[1], 1.3e-3, kp, &mut base_row),
                    _ => laminar_rows::<2>(&g, &u[2], 1.3e-3, kp, &mut base_row),
                }
                for (a, b) in base_row.iter().zip(&face) {
                    assert_eq!(a.to_bits(), b.to_bits(), "component {d}, plane {kp}");
                }
                for (a, b) in row.iter().zip(&face) {
                    assert_eq!(a.to_bits(), b.to_bits(), "component {d}, plane {kp}");
                }
            }
        }
    }

    /// Eddy-viscosity row loops = per-face form, bit for bit, every component, in the AVX2
    /// build that `add` takes where the CPU has it and in the baseline build: stretched grid
    /// with a mirror plane, random velocity of both signs, random ν_t ≥ 0 with exact zeros
    /// (the kernel reads ghosts as stored, so random ghosts stand for any filled ones).
    #[test]
    fn eddy_rows_are_bit_identical_to_per_face_form() {
        let edges = crate::test_support::stretched_edges;
        let g = Grid::from_edges(
            [
                edges(9, -0.4, 1.07),
                edges(7, 0.0, 1.1),
                edges(6, -0.3, 1.12),
            ],
            [
                [Side::FarField; 2],
                [Side::Symmetry, Side::FarField],
                [Side::FarField; 2],
            ],
        );
        let mut seed = 777u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let u: [Vec<f64>; 3] = [0, 1, 2].map(|_| (0..g.len).map(|_| rnd() - 0.5).collect());
        let nt: Vec<f64> = (0..g.len)
            .map(|_| if rnd() < 0.1 { 0.0 } else { 1e-2 * rnd() })
            .collect();
        let (nu, plane) = (1.3e-3, g.stride[2]);
        for d in 0..3 {
            for kp in PAD..PAD + g.n[2] + usize::from(d == 2) {
                // Non-zero start: the row loops add to what the plane holds (convection).
                let start: Vec<f64> = (0..plane).map(|_| rnd() - 0.5).collect();
                let (mut row, mut face, mut base_row) = (start.clone(), start.clone(), start);
                add(&g, &u, d, nu, Some(&nt), kp, &mut row);
                per_face(&g, &u, d, nu, Some(&nt), kp, &mut face);
                match d {
                    0 => eddy_rows::<0>(&g, &u, nu, &nt, kp, &mut base_row),
                    1 => eddy_rows::<1>(&g, &u, nu, &nt, kp, &mut base_row),
                    _ => eddy_rows::<2>(&g, &u, nu, &nt, kp, &mut base_row),
                }
                for ((a, b), f) in row.iter().zip(&base_row).zip(&face) {
                    assert_eq!(a.to_bits(), f.to_bits(), "component {d}, plane {kp}");
                    assert_eq!(b.to_bits(), f.to_bits(), "component {d}, plane {kp}");
                }
            }
        }
    }

    /// Smagorinsky row loops = per-cell form, bit for bit, in the AVX2 build and the baseline
    /// build, on a stretched grid with rows longer than one run (140 cells).
    #[test]
    fn smagorinsky_rows_are_bit_identical_to_per_cell_form() {
        let edges = crate::test_support::stretched_edges;
        let g = Grid::from_edges(
            [
                edges(140, -0.4, 1.01),
                edges(7, 0.0, 1.1),
                edges(6, -0.3, 1.12),
            ],
            [[Side::FarField; 2]; 3],
        );
        let mut seed = 99u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let u: [Vec<f64>; 3] = [0, 1, 2].map(|_| (0..g.len).map(|_| rnd()).collect());
        let plane = g.stride[2];
        for kp in PAD..PAD + g.n[2] {
            let start: Vec<f64> = (0..plane).map(|_| rnd()).collect();
            let (mut row, mut base_row, mut cell) = (start.clone(), start.clone(), start);
            smagorinsky(&g, &u, 0.17, kp, &mut row);
            smagorinsky_rows(&g, &u, 0.17, kp, &mut base_row);
            smagorinsky_per_cell(&g, &u, 0.17, kp, &mut cell);
            for ((a, b), c) in row.iter().zip(&base_row).zip(&cell) {
                assert_eq!(a.to_bits(), c.to_bits(), "plane {kp}");
                assert_eq!(b.to_bits(), c.to_bits(), "plane {kp}");
            }
        }
    }
}
