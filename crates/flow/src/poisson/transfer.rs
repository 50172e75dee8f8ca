//! Grid transfers of the V-cycle: the fine residual fused with its restriction (summed over
//! the fine cells of each coarse cell), and the piecewise-constant prolongation.

use super::level::{Coarsening, Level, Run, ROW};
use super::smoother::{irr_ijk, offdiag_cell, offdiag_row, row_ctx, volume, RowCtx};
use crate::simd::{isa_kernels, Isa};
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
    let body = |(kc, out): (usize, &mut [f32])| {
        residual_restrict_plane_isa(isa, fine, nc, map, x, b, kc, out)
    };
    let plane = nc[0] * nc[1];
    if par {
        bc.par_chunks_mut(plane).enumerate().for_each(body);
    } else {
        bc.chunks_mut(plane).enumerate().for_each(body);
    }
}

isa_kernels! {
    /// [`residual_restrict_plane`] in the build `isa`.
    #[allow(clippy::too_many_arguments)]
    fn residual_restrict_plane_isa(
        fine: &Level,
        nc: [usize; 3],
        map: &Coarsening,
        x: &[f32],
        b: &[f32],
        kc: usize,
        out: &mut [f32],
    ) => residual_restrict_plane;

    /// [`prolong_plane`] in the build `isa`.
    fn prolong_plane_isa(
        nf: [usize; 3],
        nc: [usize; 3],
        map: &Coarsening,
        xc: &[f32],
        kf: usize,
        xp: &mut [f32],
    ) => prolong_plane;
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
    let mut s = [0f32; ROW];
    for k in st[2][kc]..st[2][kc + 1] {
        let mut q = irr.plane_start[k];
        let q_end = irr.plane_start[k + 1];
        for j in 0..ny {
            let r = row_ctx(t, n, j, k);
            let out_row = &mut out[nc[0] * pa[1][j]..][..nc[0]];
            // The first fine row of each coarse row stores 0 + its sums instead of adding to
            // a zeroed plane: the same bits (0 + v, not v, so that −0 still becomes +0)
            // without a pass that clears the plane first.
            let first = k == st[2][kc] && j == st[1][pa[1][j]];
            let mut i0 = 0;
            while i0 < nx {
                // Segments end at the first fine cell of a coarse cell, so that no coarse
                // cell is split between two segments: if fine cell i0 + ROW is not one, it is
                // the second of a pair, and i0 + ROW − 1 is.
                let mut end = (i0 + ROW).min(nx);
                if end < nx && st[0][pa[0][end]] != end {
                    end -= 1;
                }
                let s = &mut s[..end - i0];
                residual_segment(fine, &r, x, b, k, i0, &mut q, q_end, s);
                // The coarse cells of this segment (`end` is a coarse cell's first).
                let cc = [pa[0][i0], if end < nx { pa[0][end] } else { nc[0] }];
                if first {
                    restrict_segment::<true>(&map.runs_x, cc, i0, s, out_row);
                } else {
                    restrict_segment::<false>(&map.runs_x, cc, i0, s, out_row);
                }
                i0 = end;
            }
        }
    }
}

/// The fine residual b − V(diag x − Σ off x_nb) of the x-row segment i0..i0 + s.len() of
/// row `r` (plane k) into `s`; `q` walks the plane's irregular cells (up to `q_end`) in
/// cell order across the row's segments. `x`, `b` are whole level vectors (the callers
/// assert their lengths).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn residual_segment(
    fine: &Level,
    r: &RowCtx<f32>,
    x: &[f32],
    b: &[f32],
    k: usize,
    i0: usize,
    q: &mut usize,
    q_end: usize,
    s: &mut [f32],
) {
    let (n, t, irr) = (fine.n, &fine.t32, &fine.irr);
    let len = s.len();
    // SAFETY: x is a whole level vector.
    unsafe { offdiag_row(t, n[0], r, x.as_ptr(), i0, s) };
    let xx = &x[r.c0 + i0..r.c0 + i0 + len];
    let bb = &b[r.c0 + i0..r.c0 + i0 + len];
    let (w, dx) = (&t.width[0][i0..i0 + len], &t.diag[0][i0..i0 + len]);
    for i in 0..len {
        s[i] = bb[i] - w[i] * r.vyz * ((dx[i] + r.dyz) * xx[i] - s[i]);
    }
    // Irregular cells of this segment.
    while *q < q_end && irr.cell[*q] < r.c0 + i0 + len {
        let c = irr.cell[*q];
        let row = &irr.row32[*q];
        let ijk = irr_ijk(irr, *q, k);
        // SAFETY: as above.
        let o = unsafe { offdiag_cell(n, row, x.as_ptr(), c, ijk) };
        s[c - r.c0 - i0] = if row[6] > 0.0 {
            b[c] - volume(t, ijk) * (row[6] * x[c] - o)
        } else {
            0.0
        };
        *q += 1;
    }
}

/// out[c] += Σ s over the fine cells of coarse cell c, for the coarse cells cs..ce of one
/// row, whose fine cells are i0..i0 + s.len(), in increasing fine order: the sum
/// ((out + s_2m) + s_2m+1) of a pair is the one the cell-by-cell scatter
/// `out[parent[i]] += s[i]` gives, with the pair's two cells read as even and odd lanes
/// (vector loads and a deinterleave instead of a scalar load-add-store per fine cell).
/// `FIRST`: out is taken as +0 (not read), the first contribution to these coarse cells.
#[inline(always)]
fn restrict_segment<const FIRST: bool>(
    runs: &[Run],
    [cs, ce]: [usize; 2],
    i0: usize,
    s: &[f32],
    out: &mut [f32],
) {
    for r in runs {
        let (ca, cb) = (r.coarse.max(cs), (r.coarse + r.len).min(ce));
        if ca >= cb {
            continue;
        }
        let f = r.fine + r.ratio * (ca - r.coarse) - i0;
        let o = &mut out[ca..cb];
        if r.ratio == 1 {
            for (o, v) in o.iter_mut().zip(&s[f..f + (cb - ca)]) {
                *o = if FIRST { 0.0 } else { *o } + *v;
            }
        } else {
            debug_assert_eq!(r.ratio, 2);
            for (o, p) in o.iter_mut().zip(s[f..f + 2 * (cb - ca)].chunks_exact(2)) {
                *o = if FIRST { 0.0 } else { *o } + p[0] + p[1];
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
    let body = |(kf, xp): (usize, &mut [f32])| prolong_plane_isa(isa, nf, nc, map, xc, kf, xp);
    let plane = nf[0] * nf[1];
    if par {
        x.par_chunks_mut(plane).enumerate().for_each(body);
    } else {
        x.chunks_mut(plane).enumerate().for_each(body);
    }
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
        let row = &xc[nc[0] * (pa[1][jf] + nc[1] * kc)..][..nc[0]];
        let xr = &mut xp[nf[0] * jf..nf[0] * (jf + 1)];
        // Run by run along x: a 1:1 run is a contiguous vector add, a 2:1 run adds each
        // coarse value to both cells of its pair (duplicated into even and odd lanes). Each
        // fine cell receives exactly one addition, as from the gather x[i] += row[parent[i]].
        for r in &map.runs_x {
            let cr = &row[r.coarse..r.coarse + r.len];
            let xf = &mut xr[r.fine..r.fine + r.ratio * r.len];
            if r.ratio == 1 {
                for (v, &c) in xf.iter_mut().zip(cr) {
                    *v += c;
                }
            } else {
                debug_assert_eq!(r.ratio, 2);
                for (p, &c) in xf.chunks_exact_mut(2).zip(cr) {
                    p[0] += c;
                    p[1] += c;
                }
            }
        }
    }
}
