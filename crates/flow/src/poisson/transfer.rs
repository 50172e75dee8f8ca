//! Grid transfers of the V-cycle: the fine residual fused with its restriction (summed over
//! the fine cells of each coarse cell), and the piecewise-constant prolongation.

use super::level::{Coarsening, Level, ROW};
use super::smoother::{irr_ijk, offdiag_cell, offdiag_row, row_ctx, volume, Isa};
use rayon::prelude::*;

/// Coarse b = Σ over the fine cells each coarse cell covers of the fine residual
/// b − V(diag x − Σ off x_nb), summed in fixed order (parallel over coarse planes).
pub(super) fn residual_restrict(
    fine: &Level,
    nc: [usize; 3],
    map: &Coarsening,
    x: &[f32],
    b: &[f32],
    bc: &mut [f32],
    par: bool,
) {
    residual_restrict_isa(Isa::detect(), fine, nc, map, x, b, bc, par);
}

/// [`residual_restrict`] with the build chosen by the caller (tests compare the builds).
#[allow(clippy::too_many_arguments)]
pub(super) fn residual_restrict_isa(
    isa: Isa,
    fine: &Level,
    nc: [usize; 3],
    map: &Coarsening,
    x: &[f32],
    b: &[f32],
    bc: &mut [f32],
    par: bool,
) {
    assert!(x.len() == fine.cells() && b.len() == fine.cells());
    let body = |(kc, out): (usize, &mut [f32])| match isa {
        Isa::Baseline => residual_restrict_plane(fine, nc, map, x, b, kc, out),
        // SAFETY: the CPU has AVX2 (`Isa::detect`).
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { residual_restrict_plane_avx2(fine, nc, map, x, b, kc, out) },
    };
    let plane = nc[0] * nc[1];
    if par {
        bc.par_chunks_mut(plane).enumerate().for_each(body);
    } else {
        bc.chunks_mut(plane).enumerate().for_each(body);
    }
}

/// [`residual_restrict_plane`] compiled with AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn residual_restrict_plane_avx2(
    fine: &Level,
    nc: [usize; 3],
    map: &Coarsening,
    x: &[f32],
    b: &[f32],
    kc: usize,
    out: &mut [f32],
) {
    residual_restrict_plane(fine, nc, map, x, b, kc, out);
}

/// Coarse plane kc of [`residual_restrict`]; `x`, `b` are whole fine-level vectors.
#[inline(always)]
fn residual_restrict_plane(
    fine: &Level,
    nc: [usize; 3],
    map: &Coarsening,
    x: &[f32],
    b: &[f32],
    kc: usize,
    out: &mut [f32],
) {
    let n = fine.n;
    let [nx, ny, _] = n;
    let t = &fine.t32;
    let irr = &fine.irr;
    let st = &map.start;
    let pa = &map.parent;
    out.iter_mut().for_each(|v| *v = 0.0);
    let mut s = [0f32; ROW];
    for k in st[2][kc]..st[2][kc + 1] {
        let mut q = irr.plane_start[k];
        let q_end = irr.plane_start[k + 1];
        for j in 0..ny {
            let r = row_ctx(t, n, j, k);
            let row_c = nc[0] * pa[1][j];
            let mut i0 = 0;
            while i0 < nx {
                let len = ROW.min(nx - i0);
                let s = &mut s[..len];
                // SAFETY: x is a whole level vector (asserted by the caller's lengths).
                unsafe { offdiag_row(t, nx, &r, x.as_ptr(), i0, s) };
                let xx = &x[r.c0 + i0..r.c0 + i0 + len];
                let bb = &b[r.c0 + i0..r.c0 + i0 + len];
                let (w, dx) = (&t.width[0][i0..i0 + len], &t.diag[0][i0..i0 + len]);
                for i in 0..len {
                    s[i] = bb[i] - w[i] * r.vyz * ((dx[i] + r.dyz) * xx[i] - s[i]);
                }
                // Irregular cells of this segment.
                while q < q_end && irr.cell[q] < r.c0 + i0 + len {
                    let c = irr.cell[q];
                    let row = &irr.row32[q];
                    // SAFETY: as above.
                    let ijk = irr_ijk(irr, q, k);
                    let o = unsafe { offdiag_cell(n, row, x.as_ptr(), c, ijk) };
                    s[c - r.c0 - i0] = if row[6] > 0.0 {
                        b[c] - volume(t, ijk) * (row[6] * x[c] - o)
                    } else {
                        0.0
                    };
                    q += 1;
                }
                let px = &pa[0][i0..i0 + len];
                for i in 0..len {
                    out[row_c + px[i]] += s[i];
                }
                i0 += len;
            }
        }
    }
}

/// Fine x += coarse x of the covering coarse cell.
pub(super) fn prolong_add(
    nf: [usize; 3],
    nc: [usize; 3],
    map: &Coarsening,
    xc: &[f32],
    x: &mut [f32],
    par: bool,
) {
    prolong_add_isa(Isa::detect(), nf, nc, map, xc, x, par);
}

/// [`prolong_add`] with the build chosen by the caller (tests compare the builds).
pub(super) fn prolong_add_isa(
    isa: Isa,
    nf: [usize; 3],
    nc: [usize; 3],
    map: &Coarsening,
    xc: &[f32],
    x: &mut [f32],
    par: bool,
) {
    let body = |(kf, xp): (usize, &mut [f32])| match isa {
        Isa::Baseline => prolong_plane(nf, nc, map, xc, kf, xp),
        // SAFETY: the CPU has AVX2 (`Isa::detect`).
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { prolong_plane_avx2(nf, nc, map, xc, kf, xp) },
    };
    let plane = nf[0] * nf[1];
    if par {
        x.par_chunks_mut(plane).enumerate().for_each(body);
    } else {
        x.chunks_mut(plane).enumerate().for_each(body);
    }
}

/// [`prolong_plane`] compiled with AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn prolong_plane_avx2(
    nf: [usize; 3],
    nc: [usize; 3],
    map: &Coarsening,
    xc: &[f32],
    kf: usize,
    xp: &mut [f32],
) {
    prolong_plane(nf, nc, map, xc, kf, xp);
}

/// Fine plane kf of [`prolong_add`].
#[inline(always)]
fn prolong_plane(
    nf: [usize; 3],
    nc: [usize; 3],
    map: &Coarsening,
    xc: &[f32],
    kf: usize,
    xp: &mut [f32],
) {
    let pa = &map.parent;
    let kc = pa[2][kf];
    for jf in 0..nf[1] {
        let row = &xc[nc[0] * (pa[1][jf] + nc[1] * kc)..];
        let xr = &mut xp[nf[0] * jf..nf[0] * (jf + 1)];
        for (v, &p) in xr.iter_mut().zip(&pa[0]) {
            *v += row[p];
        }
    }
}
