//! Projection onto the cut-cell divergence constraint D_β u + q(V) = 0 (team brief):
//!
//! ```text
//! L p = (ρ/Δt)(D_β u* + q(V^{n+1})),   u^{n+1} = u* − (Δt/ρ) G p  on wet faces,
//! (D_β u)_c = Σ_f β_f area_f u_f·n_f,out,   (G p)_f = (p_nb − p_c)/δ_f   (δ_f: fluid-volume dual distance, mask.rs),
//! ```
//!
//! so that D_β G = L is exactly the Poisson operator of poisson/ (same β, areas, distances,
//! Dirichlet p = 0 half a cell beyond the far-field face).
//!
//! Both bulk loops run row by row (x-rows, contiguous in the padded and in the Poisson
//! layout): every neighbour is a slice of the row's length and the per-face branches are
//! selects, so the compiler vectorises them (under callgrind the per-face forms of these two
//! and of predict's u* cost 641 of the step's 3 097 instructions per cell, the row forms 34;
//! profile_step, issue 11). They form the same IEEE operations in the same order as the
//! per-face forms (kept in the tests as the reference), so the result is the same to the
//! bit; compiled for AVX2 where the CPU has it (no FMA: the same bits on 2 lanes or 4).

use crate::grid::{row_slice, Grid, PAD};
use crate::mask::Mask;
use crate::par;
use crate::simd::avx2_or_baseline;

/// out_c = scale · (D_β u)_c on the Poisson (unpadded) cell layout.
pub fn divergence(g: &Grid, mask: &Mask, u: &[Vec<f64>; 3], scale: f64, out: &mut [f64]) {
    let [nx, ny, _] = g.n;
    par::for_planes(out, nx * ny, 0..g.n[2], |k, o| {
        divergence_plane(g, mask, u, scale, k, o)
    });
}

avx2_or_baseline! {
    /// [`divergence_rows`], compiled for AVX2 where the CPU has it (no FMA: the same bits).
    fn divergence_plane(
        g: &Grid,
        mask: &Mask,
        u: &[Vec<f64>; 3],
        scale: f64,
        k: usize,
        o: &mut [f64],
    ) => divergence_rows
}

/// [`divergence`] of unpadded plane `k` (`o`: that plane), row by row: the β u of the cell's
/// low and high faces along d are the row's slices at offsets 0 and s_d, the y- and z-widths
/// row constants, so the loop has no index arithmetic and no bounds checks and vectorises.
/// The sum runs d = 0, 1, 2 from 0.0, as the per-face form's.
#[inline(always)]
fn divergence_rows(g: &Grid, mask: &Mask, u: &[Vec<f64>; 3], scale: f64, k: usize, o: &mut [f64]) {
    let nx = g.n[0];
    let s = g.stride;
    let kp = k + PAD;
    let wx = &g.width[0][PAD..][..nx];
    let wz = g.width[2][kp];
    for ((jp, row), o) in g.cell_rows(kp).zip(o.chunks_exact_mut(nx)) {
        let wy = g.width[1][jp];
        // β and u at the low (offset 0) and high (offset s_d) d-face of each cell of the row.
        let (lo, hi) = ([row; 3], [row + s[0], row + s[1], row + s[2]]);
        let (b_lo, b_hi) = (spans(&mask.beta, lo, nx), spans(&mask.beta, hi, nx));
        let (v_lo, v_hi) = (spans(u, lo, nx), spans(u, hi, nx));
        for i in 0..nx {
            // area_d = w_{d+1} w_{d+2} (indices mod 3), as the per-face form multiplies them.
            let area = [wy * wz, wz * wx[i], wx[i] * wy];
            let mut div = 0.0;
            for d in 0..3 {
                div += area[d] * (b_hi[d][i] * v_hi[d][i] - b_lo[d][i] * v_lo[d][i]);
            }
            o[i] = scale * div;
        }
    }
}

/// out_c += scale · q_c(v), q_c = Σ_j v_j g_{c,j} (sparse over the cut cells).
pub fn add_body_flux(mask: &Mask, v: &[f64; 6], scale: f64, out: &mut [f64]) {
    for bc in &mask.body_cells {
        let q: f64 = (0..6).map(|j| v[j] * bc.g[j]).sum();
        out[bc.cell] += scale * q;
    }
}

/// u = u* − (Δt/ρ) G p on the faces with β > 0 (symmetry faces stay 0). `p` in the Poisson
/// (unpadded) cell layout, read where the solver wrote it; beyond a far-field face p = 0.
pub fn correct(
    g: &Grid,
    mask: &Mask,
    ustar: &[Vec<f64>; 3],
    p: &[f64],
    dt_over_rho: f64,
    u: &mut [Vec<f64>; 3],
) {
    let plane = g.stride[2];
    for (d, u_d) in u.iter_mut().enumerate() {
        let f = FaceArrays {
            ustar: &ustar[d],
            beta: &mask.beta[d],
            inv_dist: &mask.inv_dist[d],
        };
        par::for_planes(u_d, plane, PAD..g.face_end(d)[2], |kp, o| match d {
            0 => correct_plane::<0>(g, &f, p, dt_over_rho, kp, o),
            1 => correct_plane::<1>(g, &f, p, dt_over_rho, kp, o),
            _ => correct_plane::<2>(g, &f, p, dt_over_rho, kp, o),
        });
    }
}

/// The face arrays of one component that [`correct`] reads (padded layout).
struct FaceArrays<'a> {
    ustar: &'a [f64],
    beta: &'a [f64],
    inv_dist: &'a [f64],
}

avx2_or_baseline! {
    /// [`correct_rows`], compiled for AVX2 where the CPU has it.
    fn correct_plane<const D: usize>(
        g: &Grid,
        f: &FaceArrays,
        p: &[f64],
        dt_over_rho: f64,
        kp: usize,
        o: &mut [f64],
    ) => correct_rows
}

/// [`correct`] for the D-faces of padded plane `kp` (`o`: that plane), row by row. Along a
/// row the pressures of the cells above and below the faces are contiguous slices of `p`;
/// where one lies beyond the domain it is exactly 0.0, as the per-face form's `p_at` gave:
/// for D = 0 the row's first face (no cell below) and last (no cell above), handled apart,
/// for D = 1, 2 whole rows. A mirror-plane row is 0 (D = 1, 2); for D = 0 its end faces.
#[inline(always)]
fn correct_rows<const D: usize>(
    g: &Grid,
    f: &FaceArrays,
    p: &[f64],
    dt_over_rho: f64,
    kp: usize,
    o: &mut [f64],
) {
    let end = g.face_end(D);
    let [nx, ny, _] = g.n;
    let n = end[0] - PAD;
    let base = kp * g.stride[2];
    // Pressure of the physical cells of padded row (jp, kp).
    let cells = |jp: usize, kp: usize| row_slice(p, nx * ((jp - PAD) + ny * (kp - PAD)), 0, nx);
    let sym = |pd: usize| g.on_symmetry_face(D, pd);
    for (jp, row) in g.face_rows(D, kp) {
        let o = &mut o[row - base..][..n];
        let (us, beta, inv) = (
            row_slice(f.ustar, row, 0, n),
            row_slice(f.beta, row, 0, n),
            row_slice(f.inv_dist, row, 0, n),
        );
        let face = |i: usize, p_c: f64, p_lo: f64| {
            corrected(us[i], beta[i], inv[i], p_c, p_lo, dt_over_rho)
        };
        if D == 0 {
            let pr = cells(jp, kp);
            o[0] = if sym(PAD) { 0.0 } else { face(0, pr[0], 0.0) };
            o[nx] = if sym(PAD + nx) {
                0.0
            } else {
                face(nx, 0.0, pr[nx - 1])
            };
            // Interior faces 1..nx: cell i above, cell i − 1 below.
            let (us, beta, inv) = (&us[1..nx], &beta[1..nx], &inv[1..nx]);
            let (p_c, p_lo) = (&pr[1..], &pr[..nx - 1]);
            row_of(&mut o[1..nx], |i| {
                corrected(us[i], beta[i], inv[i], p_c[i], p_lo[i], dt_over_rho)
            });
            continue;
        }
        let pd = if D == 1 { jp } else { kp };
        // The cells above and below the row's faces: the same x-row, one apart along D.
        let (j_lo, k_lo) = if D == 1 { (jp - 1, kp) } else { (jp, kp - 1) };
        if sym(pd) {
            o.fill(0.0);
        } else if pd == PAD {
            let p_c = cells(jp, kp);
            row_of(o, |i| face(i, p_c[i], 0.0));
        } else if pd == PAD + g.n[D] {
            let p_lo = cells(j_lo, k_lo);
            row_of(o, |i| face(i, 0.0, p_lo[i]));
        } else {
            let (p_c, p_lo) = (cells(jp, kp), cells(j_lo, k_lo));
            row_of(o, |i| face(i, p_c[i], p_lo[i]));
        }
    }
}

/// [`row_slice`] of each component's array (written out: `[0, 1, 2].map` stayed a call per row).
#[inline(always)]
fn spans(a: &[Vec<f64>; 3], start: [usize; 3], n: usize) -> [&[f64]; 3] {
    [
        row_slice(&a[0], start[0], 0, n),
        row_slice(&a[1], start[1], 0, n),
        row_slice(&a[2], start[2], 0, n),
    ]
}

/// o[i] = value(i) along a row (one loop per form of the pressure pair, each vectorised).
#[inline(always)]
fn row_of(o: &mut [f64], value: impl Fn(usize) -> f64) {
    for (i, x) in o.iter_mut().enumerate() {
        *x = value(i);
    }
}

/// The corrected velocity of one face: u* − (Δt/ρ)(p_c − p_lo)/δ where β > 0, u* on a dry
/// face (both formed, one selected: no branch in the row loops).
#[inline(always)]
fn corrected(us: f64, beta: f64, inv_dist: f64, p_c: f64, p_lo: f64, dt_over_rho: f64) -> f64 {
    let wet = us - dt_over_rho * (p_c - p_lo) * inv_dist;
    if beta > 0.0 {
        wet
    } else {
        us
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{body_cases, random_field};

    /// The per-cell divergence the row loops replaced: the reference they must reproduce.
    fn divergence_per_face(g: &Grid, mask: &Mask, u: &[Vec<f64>; 3], scale: f64) -> Vec<f64> {
        let [nx, ny, nz] = g.n;
        let s = g.stride;
        let mut out = vec![0.0; g.cells()];
        for k in 0..nz {
            let kp = k + PAD;
            for j in 0..ny {
                let jp = j + PAD;
                for i in 0..nx {
                    let ip = i + PAD;
                    let c = g.at(ip, jp, kp);
                    let w = [g.width[0][ip], g.width[1][jp], g.width[2][kp]];
                    let mut div = 0.0;
                    for d in 0..3 {
                        let area = w[(d + 1) % 3] * w[(d + 2) % 3];
                        let (b, v) = (&mask.beta[d], &u[d]);
                        div += area * (b[c + s[d]] * v[c + s[d]] - b[c] * v[c]);
                    }
                    out[i + nx * (j + ny * k)] = scale * div;
                }
            }
        }
        out
    }

    /// The per-face correction the row loops replaced (p = 0 outside the domain through
    /// `p_at`, a branch per face): the reference they must reproduce.
    fn correct_per_face(
        g: &Grid,
        mask: &Mask,
        ustar: &[Vec<f64>; 3],
        p: &[f64],
        dt_over_rho: f64,
        u: &mut [Vec<f64>; 3],
    ) {
        let [nx, ny, _] = g.n;
        let p_at = |q: [usize; 3]| -> f64 {
            if (0..3).all(|e| q[e] >= PAD && q[e] < PAD + g.n[e]) {
                p[(q[0] - PAD) + nx * ((q[1] - PAD) + ny * (q[2] - PAD))]
            } else {
                0.0
            }
        };
        for d in 0..3 {
            let (us, beta, inv_dist) = (&ustar[d], &mask.beta[d], &mask.inv_dist[d]);
            for ([ip, jp, kp], idx) in g.face_points(d) {
                let pd = [ip, jp, kp][d];
                u[d][idx] = if g.on_symmetry_face(d, pd) {
                    0.0
                } else if beta[idx] > 0.0 {
                    let mut lo = [ip, jp, kp];
                    lo[d] -= 1;
                    us[idx] - dt_over_rho * (p_at([ip, jp, kp]) - p_at(lo)) * inv_dist[idx]
                } else {
                    us[idx]
                };
            }
        }
    }

    fn assert_same_bits(a: &[f64], b: &[f64], what: &str) {
        assert_eq!(a.len(), b.len());
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert_eq!(x.to_bits(), y.to_bits(), "{what} at {i}: {x} vs {y}");
        }
    }

    /// Row forms = per-face forms, bit for bit, in the dispatched (AVX2 where present) and
    /// the baseline-target builds, on stretched grids with a cut body, with and without
    /// mirror planes (every end case of the rows: `body_cases`), for random fields and for
    /// signed zeros alone (every sum then hangs on its start value and its order).
    #[test]
    fn row_forms_are_bit_identical_to_per_face_forms() {
        let zeros = |v: Vec<f64>| -> Vec<f64> {
            v.iter()
                .map(|x| if *x < 0.0 { -0.0 } else { 0.0 })
                .collect()
        };
        for (g, mask) in body_cases() {
            // Dry and cut faces both present (the select's two sides).
            let b = &mask.beta[0];
            assert!(b.contains(&0.0) && b.iter().any(|&b| b > 0.0 && b < 1.0));
            let u: [Vec<f64>; 3] = std::array::from_fn(|d| random_field(g.len, 11 + d as u64));
            let p = random_field(g.cells(), 7);
            check_rows(&g, &mask, &u, &p);
            check_rows(&g, &mask, &u.map(zeros), &zeros(p));
        }
    }

    fn check_rows(g: &Grid, mask: &Mask, u: &[Vec<f64>; 3], p: &[f64]) {
        let scale = 1.0e3 / 3.7e-3;
        let want = divergence_per_face(g, mask, u, scale);
        let mut got = vec![f64::NAN; g.cells()];
        divergence(g, mask, u, scale, &mut got);
        assert_same_bits(&got, &want, "divergence");
        let plane = g.n[0] * g.n[1];
        for (k, o) in got.chunks_exact_mut(plane).enumerate() {
            o.fill(f64::NAN);
            divergence_rows(g, mask, u, scale, k, o);
        }
        assert_same_bits(&got, &want, "divergence, baseline build");

        let dt_over_rho = 3.7e-3 / 1.0e3;
        // NaN where a loop should write: a face it missed shows.
        let nan = || std::array::from_fn(|_| vec![f64::NAN; g.len]);
        let mut want: [Vec<f64>; 3] = nan();
        correct_per_face(g, mask, u, p, dt_over_rho, &mut want);
        let mut got: [Vec<f64>; 3] = nan();
        correct(g, mask, u, p, dt_over_rho, &mut got);
        let mut base: [Vec<f64>; 3] = nan();
        for d in 0..3 {
            assert_same_bits(&got[d], &want[d], &format!("correct, component {d}"));
            let f = FaceArrays {
                ustar: &u[d],
                beta: &mask.beta[d],
                inv_dist: &mask.inv_dist[d],
            };
            for (kp, o) in base[d].chunks_exact_mut(g.stride[2]).enumerate() {
                if (PAD..g.face_end(d)[2]).contains(&kp) {
                    match d {
                        0 => correct_rows::<0>(g, &f, p, dt_over_rho, kp, o),
                        1 => correct_rows::<1>(g, &f, p, dt_over_rho, kp, o),
                        _ => correct_rows::<2>(g, &f, p, dt_over_rho, kp, o),
                    }
                }
            }
            assert_same_bits(&base[d], &want[d], &format!("correct baseline, {d}"));
        }
    }
}
