//! Convection of the absolute velocity by the relative velocity u − w in the body frame, plus
//! the frame-rotation term Ω × u (team brief formulation):
//!
//! ```text
//! ∂u/∂t|grid = −∇·((u − w) u) − Ω × u + …,   w = U + Ω × (x − x_pivot)
//! ```
//!
//! (∇·w = 0, so the conservative and advective forms agree). Face values are upwind-biased
//! QUICK with WaterLily's median limiter (third-order on smooth data, bounded at extrema).

use crate::grid::{row_slice, Grid, PAD};
use crate::simd::avx2_or_baseline;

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

/// The median of a, b, c as `a.max(b).min(a.min(b).max(c))`, with [`max`] and [`min`] for
/// `f64::max` and `f64::min`.
#[inline(always)]
fn median(a: f64, b: f64, c: f64) -> f64 {
    min(max(a, b), max(min(a, b), c))
}

/// `x.max(y)` for operands that are not NaN, bit for bit, ±0 ties included: the x86 code of
/// `f64::max` (LLVM's maxnum) is `isnan(x) ? y : (y > x ? y : x)`, and this is its second
/// half, one `maxpd` where `f64::max` adds a NaN test and a blend (half of the AVX2
/// convection's instructions were the limiter's; a unit test compares the two on ties of
/// signed zeros and on random operands). A NaN operand can give another result than
/// `f64::max` (a NaN in u is caught by the step's max-|u| scan either way).
#[inline(always)]
fn max(x: f64, y: f64) -> f64 {
    if y > x {
        y
    } else {
        x
    }
}

/// `x.min(y)` for operands that are not NaN, bit for bit (as [`max`]: `y < x ? y : x`).
#[inline(always)]
fn min(x: f64, y: f64) -> f64 {
    if y < x {
        y
    } else {
        x
    }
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
///
/// Both face values are formed and one is selected (no branch), so that the row loops of
/// [`add`] vectorise; the selected value and the product are those of the upwind branch.
#[inline(always)]
fn flux(a: f64, m2: f64, m1: f64, p1: f64, p2: f64) -> f64 {
    let from_low = quick(m2, m1, p1);
    let from_high = quick(p2, p1, m1);
    a * if a > 0.0 { from_low } else { from_high }
}

/// out[plane] −= ∇·((u − w) u_d) + (Ω × u)_d for component d, padded plane kp.
pub fn add(g: &Grid, u: &[Vec<f64>; 3], d: usize, frame: &Frame, kp: usize, out: &mut [f64]) {
    let rotating = frame.v[3..6] != [0.0; 3];
    match (d, rotating) {
        (0, false) => add_d::<0, false>(g, u, frame, kp, out),
        (0, true) => add_d::<0, true>(g, u, frame, kp, out),
        (1, false) => add_d::<1, false>(g, u, frame, kp, out),
        (1, true) => add_d::<1, true>(g, u, frame, kp, out),
        (2, false) => add_d::<2, false>(g, u, frame, kp, out),
        _ => add_d::<2, true>(g, u, frame, kp, out),
    }
}

avx2_or_baseline! {
    /// [`add`] for component `D`: the row loops compiled for AVX2 where the CPU has it (4 lanes
    /// instead of SSE2's 2; the same IEEE operations, no FMA, so the same bits), else for the
    /// baseline target.
    fn add_d<const D: usize, const ROT: bool>(
        g: &Grid,
        u: &[Vec<f64>; 3],
        frame: &Frame,
        kp: usize,
        out: &mut [f64],
    ) => add_rows
}

/// Faces per row segment of [`add_rows`], plus one: the fluxes of one segment live in stack
/// buffers of this length (5 × 2 KiB, in L1), so rows of any length need no heap.
const SEG: usize = 256;

/// [`add`] for component `D`, row by row (x-rows, contiguous), each face flux formed once.
///
/// A momentum cell's low-side flux along t is its t-neighbour's high-side flux: the same
/// operands in the same order (w_t does not depend on x_t, so the neighbour's coordinate
/// gives the same bits), so each flux is formed once and differenced twice. Along x the
/// segment's n + 1 fluxes are one buffer; along y the previous row's fluxes are kept; along z
/// (planes are separate tasks) both sides are formed. That is 4 fluxes per face instead of 6.
/// Every stencil neighbour is a slice of the segment's length, so the loops are free of bounds
/// checks and branches and vectorise; w comes from the 1-D coordinate tables. The
/// floating-point operations and their order per value are those of the per-face form, so the
/// result is bit-identical to it.
#[inline(always)]
fn add_rows<const D: usize, const ROT: bool>(
    g: &Grid,
    u: &[Vec<f64>; 3],
    frame: &Frame,
    kp: usize,
    out: &mut [f64],
) {
    add_rows_in::<D, ROT, SEG>(g, u, frame, kp, out);
}

/// [`add_rows`] with segments of at most `S − 1` faces (a parameter so that the tests can
/// split short rows too).
#[inline(always)]
fn add_rows_in<const D: usize, const ROT: bool, const S: usize>(
    g: &Grid,
    u: &[Vec<f64>; 3],
    frame: &Frame,
    kp: usize,
    out: &mut [f64],
) {
    let e = (D + 1) % 3;
    let f = (D + 2) % 3;
    let s = g.stride;
    let base = kp * s[2];
    let lo = PAD;
    let hi_x = PAD + g.n[0] + usize::from(D == 0);
    let n = hi_x - lo;
    let omega = [frame.v[3], frame.v[4], frame.v[5]];
    let (ue, uf) = (&u[e][..], &u[f][..]);
    let (sd, se, sf) = (s[D] as isize, s[e] as isize, s[f] as isize);
    // Flux buffers: along x (n + 1 per segment), y (this row and the one below), z (this
    // plane's high and low sides).
    let (mut bx, mut by_a, mut by_b, mut bz_hi, mut bz_lo) =
        ([0.0; S], [0.0; S], [0.0; S], [0.0; S], [0.0; S]);
    let mut seg = 0;
    while seg < n {
        let m = (n - seg).min(S - 1);
        let ip0 = lo + seg;
        // Metric of direction t at the segment's faces: x from its table, y and z per row.
        let width_x = &g.width[0][ip0..][..m];
        let link_x = &g.link[0][ip0..][..m];
        let (mut by_lo, mut by_hi) = (&mut by_a[..m], &mut by_b[..m]);
        // The y-fluxes below the first row.
        flux_row::<D, 1>(
            g,
            u,
            frame,
            g.at(ip0, lo, kp) - s[1],
            ip0,
            lo - 1,
            kp,
            by_lo,
        );
        for (jp, row) in g.face_rows(D, kp) {
            let row = row + seg;
            flux_row::<D, 0>(g, u, frame, row - 1, ip0 - 1, jp, kp, &mut bx[..m + 1]);
            flux_row::<D, 1>(g, u, frame, row, ip0, jp, kp, by_hi);
            flux_row::<D, 2>(g, u, frame, row, ip0, jp, kp, &mut bz_hi[..m]);
            flux_row::<D, 2>(g, u, frame, row - s[2], ip0, jp, kp - 1, &mut bz_lo[..m]);
            // Flux pair (high, low) and length of direction t at face i.
            let (bx_lo, bx_hi) = (&bx[..m], &bx[1..m + 1]);
            let pair = |t: usize, i: usize| -> (f64, f64) {
                match t {
                    0 => (bx_hi[i], bx_lo[i]),
                    1 => (by_hi[i], by_lo[i]),
                    _ => (bz_hi[i], bz_lo[i]),
                }
            };
            let p_yz = [jp, kp];
            let link_d = |i: usize| {
                if D == 0 {
                    link_x[i]
                } else {
                    g.link[D][p_yz[D - 1]]
                }
            };
            let width = |t: usize, i: usize| {
                if t == 0 {
                    width_x[i]
                } else {
                    g.width[t][p_yz[t - 1]]
                }
            };
            let sl = |v, o| row_slice(v, row, o, m);
            let (te_0, te_p, te_m, te_pm) = (sl(ue, 0), sl(ue, se), sl(ue, -sd), sl(ue, se - sd));
            let (tf_0, tf_p, tf_m, tf_pm) = (sl(uf, 0), sl(uf, sf), sl(uf, -sd), sl(uf, sf - sd));
            let o = &mut out[row - base..][..m];
            for i in 0..m {
                let (hi, lo) = pair(D, i);
                let mut c = (hi - lo) / link_d(i);
                let (hi, lo) = pair(e, i);
                c += (hi - lo) / width(e, i);
                let (hi, lo) = pair(f, i);
                c += (hi - lo) / width(f, i);
                // Ω × u, other components averaged to the face.
                if ROT {
                    let ue_f = 0.25 * (te_0[i] + te_p[i] + te_m[i] + te_pm[i]);
                    let uf_f = 0.25 * (tf_0[i] + tf_p[i] + tf_m[i] + tf_pm[i]);
                    c += omega[e] * uf_f - omega[f] * ue_f;
                }
                o[i] -= c;
            }
            std::mem::swap(&mut by_lo, &mut by_hi);
        }
        seg += m;
    }
}

/// The high-side flux along `T` of component `D`'s momentum cells at padded indices
/// `start..start + out.len()` (an x-row run whose first cell has padded indices (ip0, jp, kp)):
/// transport a = ½(two faces of u_T) − w_T at the face, QUICK value of u_D upwind of it.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn flux_row<const D: usize, const T: usize>(
    g: &Grid,
    u: &[Vec<f64>; 3],
    frame: &Frame,
    start: usize,
    ip0: usize,
    jp: usize,
    kp: usize,
    out: &mut [f64],
) {
    let m = out.len();
    let st = g.stride[T] as isize;
    let sd = g.stride[D] as isize;
    let ud = &u[D][..];
    let sl = |v, o| row_slice(v, start, o, m);
    let (m1, c0, p1, p2) = (sl(ud, -st), sl(ud, 0), sl(ud, st), sl(ud, 2 * st));
    // Transport: u_D at the cell centres either side along D; u_T at the two faces of the
    // edge otherwise.
    let (ta, tb) = if T == D {
        (sl(ud, 0), sl(ud, sd))
    } else {
        (sl(&u[T][..], st - sd), sl(&u[T][..], st))
    };
    // Where w_T is taken (the per-face form's points): x_D on the cell's low edge, x_T on
    // its high edge (T ≠ D), the rest at centres.
    let coords = |t: usize, pt: usize| -> &[f64] {
        if t == T && T != D {
            &g.edge[t][pt + 1..]
        } else if t == D {
            &g.edge[t][pt..]
        } else {
            &g.centre[t][pt..]
        }
    };
    let xs = &coords(0, ip0)[..m];
    let (y, z) = (coords(1, jp)[0], coords(2, kp)[0]);
    for i in 0..m {
        let w = frame.w(T, [xs[i], y, z]);
        let a = 0.5 * (ta[i] + tb[i]) - w;
        out[i] = flux(a, m1[i], c0[i], p1[i], p2[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Side;

    /// The limiter's median through `f64::max`/`f64::min`, as it was written before.
    #[inline(always)]
    fn median_std(a: f64, b: f64, c: f64) -> f64 {
        a.max(b).min(a.min(b).max(c))
    }

    /// Both medians over arrays (loops that vectorise), one after the other.
    #[inline(always)]
    fn medians(a: &[f64], b: &[f64], c: &[f64], fast: &mut [f64], std: &mut [f64]) {
        for i in 0..a.len() {
            fast[i] = median(a[i], b[i], c[i]);
        }
        for i in 0..a.len() {
            std[i] = median_std(a[i], b[i], c[i]);
        }
    }

    crate::simd::avx2_or_baseline! {
        fn medians_best(a: &[f64], b: &[f64], c: &[f64], fast: &mut [f64], std: &mut [f64])
            => medians
    }

    #[test]
    /// The limiter's `max`/`min` give the bits of `f64::max`/`f64::min` for every ordering
    /// of values with ties, signed zeros among them (+0 against −0 is where a select and
    /// IEEE maxNum may differ), and for random operands (`test_support::random_field`, with
    /// signed zeros of its own): scalar, in the baseline build's vector loop and in the AVX2
    /// build's.
    fn limiter_min_max_match_the_std_ones_bit_for_bit() {
        let vals = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-300,
            -1e-300,
            2.5,
            -7.0,
            f64::MAX,
            f64::MIN,
        ];
        let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
        for &x in &vals {
            for &y in &vals {
                assert_eq!(max(x, y).to_bits(), x.max(y).to_bits(), "max({x:?}, {y:?})");
                assert_eq!(min(x, y).to_bits(), x.min(y).to_bits(), "min({x:?}, {y:?})");
                for &z in &vals {
                    a.push(x);
                    b.push(y);
                    c.push(z);
                }
            }
        }
        for (v, seed) in [(&mut a, 1), (&mut b, 2), (&mut c, 3)] {
            v.extend(crate::test_support::random_field(4096, seed));
        }
        let n = a.len();
        for run in [medians, medians_best] {
            let (mut fast, mut std) = (vec![0.0; n], vec![0.0; n]);
            run(&a, &b, &c, &mut fast, &mut std);
            for i in 0..n {
                assert_eq!(
                    fast[i].to_bits(),
                    std[i].to_bits(),
                    "median({:?}, {:?}, {:?})",
                    a[i],
                    b[i],
                    c[i]
                );
            }
        }
    }

    /// The per-face form the row loops replaced (one face at a time, w from the frame at each
    /// face, a branch per flux): the reference the row form must reproduce bit for bit.
    fn add_per_face(
        g: &Grid,
        u: &[Vec<f64>; 3],
        d: usize,
        frame: &Frame,
        kp: usize,
        out: &mut [f64],
    ) {
        let e = (d + 1) % 3;
        let f = (d + 2) % 3;
        let s = g.stride;
        let (sd, se, sf) = (s[d] as isize, s[e] as isize, s[f] as isize);
        let (ud, ue, uf) = (&u[d], &u[e], &u[f]);
        let omega = [frame.v[3], frame.v[4], frame.v[5]];
        let base = kp * s[2];
        let mut hi = [PAD + g.n[0], PAD + g.n[1], PAD + g.n[2]];
        hi[d] += 1;
        let branch_flux = |a: f64, m2: f64, m1: f64, p1: f64, p2: f64| {
            if a > 0.0 {
                a * quick(m2, m1, p1)
            } else {
                a * quick(p2, p1, m1)
            }
        };
        for jp in PAD..hi[1] {
            for ip in PAD..hi[0] {
                let p = [ip, jp, kp];
                let idx = g.at(ip, jp, kp) as isize;
                let at = |o: isize| ud[(idx + o) as usize];
                let mut x = [0.0; 3];
                x[d] = g.edge[d][p[d]];
                x[e] = g.centre[e][p[e]];
                x[f] = g.centre[f][p[f]];
                let wd = frame.w(d, x);
                let a_hi = 0.5 * (at(0) + at(sd)) - wd;
                let a_lo = 0.5 * (at(-sd) + at(0)) - wd;
                let f_hi = branch_flux(a_hi, at(-sd), at(0), at(sd), at(2 * sd));
                let f_lo = branch_flux(a_lo, at(-2 * sd), at(-sd), at(0), at(sd));
                let mut c = (f_hi - f_lo) / g.link[d][p[d]];
                for (t, st, ut) in [(e, se, ue), (f, sf, uf)] {
                    let mut xe = x;
                    xe[t] = g.edge[t][p[t] + 1];
                    let w_hi = frame.w(t, xe);
                    xe[t] = g.edge[t][p[t]];
                    let w_lo = frame.w(t, xe);
                    let a_hi =
                        0.5 * (ut[(idx + st - sd) as usize] + ut[(idx + st) as usize]) - w_hi;
                    let a_lo = 0.5 * (ut[(idx - sd) as usize] + ut[idx as usize]) - w_lo;
                    let f_hi = branch_flux(a_hi, at(-st), at(0), at(st), at(2 * st));
                    let f_lo = branch_flux(a_lo, at(-2 * st), at(-st), at(0), at(st));
                    c += (f_hi - f_lo) / g.width[t][p[t]];
                }
                if omega != [0.0; 3] {
                    let avg = |v: &Vec<f64>, st: isize| {
                        0.25 * (v[idx as usize]
                            + v[(idx + st) as usize]
                            + v[(idx - sd) as usize]
                            + v[(idx - sd + st) as usize])
                    };
                    c += omega[e] * avg(uf, sf) - omega[f] * avg(ue, se);
                }
                out[idx as usize - base] -= c;
            }
        }
    }

    /// The baseline-target build of the row loops with segments of `S − 1` faces.
    fn rows_in<const S: usize>(
        g: &Grid,
        u: &[Vec<f64>; 3],
        d: usize,
        frame: &Frame,
        kp: usize,
        out: &mut [f64],
    ) {
        match (d, frame.v[3..6] != [0.0; 3]) {
            (0, false) => add_rows_in::<0, false, S>(g, u, frame, kp, out),
            (0, true) => add_rows_in::<0, true, S>(g, u, frame, kp, out),
            (1, false) => add_rows_in::<1, false, S>(g, u, frame, kp, out),
            (1, true) => add_rows_in::<1, true, S>(g, u, frame, kp, out),
            (2, false) => add_rows_in::<2, false, S>(g, u, frame, kp, out),
            _ => add_rows_in::<2, true, S>(g, u, frame, kp, out),
        }
    }

    /// Row form = per-face form, bit for bit, for every component, on a stretched grid with
    /// a field that changes sign (both upwind sides and the limiter's branches are taken),
    /// translating and rotating frames.
    #[test]
    fn row_form_is_bit_identical_to_per_face_form() {
        let edges = crate::test_support::stretched_edges;
        let g = Grid::from_edges(
            [
                edges(9, -0.4, 1.07),
                edges(7, -0.3, 1.0),
                edges(6, 0.0, 1.12),
            ],
            [
                [Side::FarField; 2],
                [Side::FarField; 2],
                [Side::Symmetry, Side::FarField],
            ],
        );
        let mut seed = 12345u64;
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
        let frames = [
            Frame {
                v: [0.3, -0.1, 0.05, 0.0, 0.0, 0.0],
                pivot: [0.01, 0.0, 0.0],
            },
            Frame {
                v: [0.3, -0.1, 0.05, 0.2, -0.7, 0.4],
                pivot: [0.01, -0.02, 0.03],
            },
        ];
        let plane = g.stride[2];
        for frame in &frames {
            for d in 0..3 {
                for kp in PAD..PAD + g.n[2] + usize::from(d == 2) {
                    let mut row = vec![0.0; plane];
                    let mut face = vec![0.0; plane];
                    add(&g, &u, d, frame, kp, &mut row);
                    add_per_face(&g, &u, d, frame, kp, &mut face);
                    for (a, b) in row.iter().zip(&face) {
                        assert_eq!(a.to_bits(), b.to_bits(), "component {d}, plane {kp}");
                    }
                    // The baseline-target build of the row loops too (`add` takes the AVX2
                    // build where the CPU has it).
                    let mut base_row = vec![0.0; plane];
                    rows_in::<SEG>(&g, &u, d, frame, kp, &mut base_row);
                    for (a, b) in base_row.iter().zip(&face) {
                        assert_eq!(a.to_bits(), b.to_bits(), "component {d}, plane {kp}");
                    }
                    // Rows split into segments of 3 faces (and of 1): the buffers carried
                    // across segment ends.
                    let mut base_row = vec![0.0; plane];
                    rows_in::<4>(&g, &u, d, frame, kp, &mut base_row);
                    for (a, b) in base_row.iter().zip(&face) {
                        assert_eq!(a.to_bits(), b.to_bits(), "component {d}, plane {kp}");
                    }
                    let mut base_row = vec![0.0; plane];
                    rows_in::<2>(&g, &u, d, frame, kp, &mut base_row);
                    for (a, b) in base_row.iter().zip(&face) {
                        assert_eq!(a.to_bits(), b.to_bits(), "component {d}, plane {kp}");
                    }
                }
            }
        }
    }
}
