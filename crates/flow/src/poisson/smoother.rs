//! Row kernels of the operator (tables + irregular rows, `level.rs`): red-black Gauss–Seidel
//! and the SPD product for CG (the residual fused with the restriction is in `transfer.rs`).
//!
//! The operator computes each row whole into a stack buffer from the 1-D
//! tables (contiguous loads, so the loop vectorises), then recompute the irregular cells of
//! that row from their own rows. Colour of cell (i, j, k) = (i + j + k) mod 2; the 7-point
//! operator couples only cells of opposite colour. A half-sweep writes the cells of one
//! colour, computed from the other colour only, so it gives the same bits for any order and
//! any thread count; it computes only its colour's cells (the AVX2 build 8 of them from 16
//! loaded cells, deinterleaved by shuffles). Its vector stores rewrite the other colour's
//! cells of the row with their own bits, and those are what the neighbouring planes read:
//! the planes are therefore done in two waves, even then odd, so that no plane is read
//! while another thread writes it.
//! Pre-smoothing runs red then black, post-smoothing black then red, so the V-cycle is a
//! symmetric operator (post-smoother = adjoint of the pre-smoother), as CG requires.

use super::level::{Irregular, Level, Row, Tables, PAR_MIN_CELLS, ROW};
use crate::simd::Isa;
use rayon::prelude::*;
use std::ops::{Add, AddAssign, Div, Mul, Sub};

/// The two precisions the kernels run in (f64 for CG, f32 inside the preconditioner).
pub(super) trait Real:
    Copy
    + Default
    + PartialOrd
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + AddAssign
{
    fn tables(level: &Level) -> &Tables<Self>;
    fn row(level: &Level, i: usize) -> &Row<Self>;
}

impl Real for f32 {
    fn tables(level: &Level) -> &Tables<f32> {
        &level.t32
    }
    fn row(level: &Level, i: usize) -> &Row<f32> {
        &level.irr.row32[i]
    }
}

impl Real for f64 {
    fn tables(level: &Level) -> &Tables<f64> {
        &level.t64
    }
    fn row(level: &Level, i: usize) -> &Row<f64> {
        &level.irr.row64[i]
    }
}

#[cfg(test)]
/// All ones at even indices, 0 at odd: `ALTERNATE[first..]` selects the cells i with
/// i mod 2 = first of a row segment.
static ALTERNATE: [u32; ROW + 1] = {
    let mut a = [0; ROW + 1];
    let mut i = 0;
    while i <= ROW {
        if i % 2 == 0 {
            a[i] = u32::MAX;
        }
        i += 1;
    }
    a
};

/// Raw pointer shared by the threads of one wave of a half-sweep (see module docs).
#[derive(Clone, Copy)]
struct SharedMut<T>(*mut T);
// SAFETY: used only inside one wave of a half-sweep, where each thread writes cells of its
// own plane and reads its own plane and the two neighbouring planes, which no thread writes
// during that wave (planes of one parity per wave).
unsafe impl<T> Send for SharedMut<T> {}
unsafe impl<T> Sync for SharedMut<T> {}
impl<T> SharedMut<T> {
    fn get(self) -> *mut T {
        self.0
    }
}

/// Per-row constants: indices of the four neighbour rows (the row itself where there is
/// none: its coefficient is 0) and the y/z table entries.
pub(super) struct RowCtx<T> {
    pub(super) c0: usize,
    ym: usize,
    yp: usize,
    zm: usize,
    zp: usize,
    oy: [T; 2],
    oz: [T; 2],
    /// diag_y[j] + diag_z[k], w_y[j]·w_z[k], 1/(w_y[j]·w_z[k]).
    pub(super) dyz: T,
    pub(super) vyz: T,
    ivyz: T,
}

#[inline(always)]
pub(super) fn row_ctx<T: Real>(t: &Tables<T>, n: [usize; 3], j: usize, k: usize) -> RowCtx<T> {
    let [nx, ny, nz] = n;
    let plane = nx * ny;
    let c0 = nx * (j + ny * k);
    RowCtx {
        c0,
        ym: if j > 0 { c0 - nx } else { c0 },
        yp: if j + 1 < ny { c0 + nx } else { c0 },
        zm: if k > 0 { c0 - plane } else { c0 },
        zp: if k + 1 < nz { c0 + plane } else { c0 },
        oy: [t.off_lo[1][j], t.off_hi[1][j]],
        oz: [t.off_lo[2][k], t.off_hi[2][k]],
        dyz: t.diag[1][j] + t.diag[2][k],
        vyz: t.width[1][j] * t.width[2][k],
        ivyz: t.inv_width[1][j] * t.inv_width[2][k],
    }
}

/// s[i] = Σ off·x_nb for the cells i0..i0+s.len() of the row (regular coefficients).
///
/// # Safety
/// `x` must point to a level vector (all `n[0]·n[1]·n[2]` cells readable).
#[inline(always)]
pub(super) unsafe fn offdiag_row<T: Real>(
    t: &Tables<T>,
    nx: usize,
    r: &RowCtx<T>,
    x: *const T,
    i0: usize,
    s: &mut [T],
) {
    let len = s.len();
    let at = |base: usize| std::slice::from_raw_parts(x.add(base + i0), len);
    let (ym, yp, zm, zp) = (at(r.ym), at(r.yp), at(r.zm), at(r.zp));
    let (ol, oh) = (&t.off_lo[0][i0..i0 + len], &t.off_hi[0][i0..i0 + len]);
    // x-neighbours inside the row: cells lo.. have a low one, cells ..hi a high one. Every
    // cell's sum is ((y⁻ + y⁺ + z⁻ + z⁺) + x⁻) + x⁺, the terms it lacks left out (not
    // added as 0, which could turn −0 into +0).
    let lo = usize::from(i0 == 0);
    let hi = len - usize::from(i0 + len == nx);
    if lo < hi {
        // Cells with both x-neighbours: one pass over contiguous slices.
        let m = hi - lo;
        let xm = std::slice::from_raw_parts(x.add(r.c0 + i0 + lo - 1), m);
        let xp = std::slice::from_raw_parts(x.add(r.c0 + i0 + lo + 1), m);
        let (ym, yp, zm, zp) = (&ym[lo..hi], &yp[lo..hi], &zm[lo..hi], &zp[lo..hi]);
        let (ol, oh, sm) = (&ol[lo..hi], &oh[lo..hi], &mut s[lo..hi]);
        for i in 0..m {
            sm[i] = r.oy[0] * ym[i]
                + r.oy[1] * yp[i]
                + r.oz[0] * zm[i]
                + r.oz[1] * zp[i]
                + ol[i] * xm[i]
                + oh[i] * xp[i];
        }
    }
    // The row's end cells (first: no low neighbour, last: no high one).
    for i in (0..lo).chain(hi.max(lo)..len) {
        let mut v = r.oy[0] * ym[i] + r.oy[1] * yp[i] + r.oz[0] * zm[i] + r.oz[1] * zp[i];
        if i >= lo {
            v += ol[i] * *x.add(r.c0 + i0 + i - 1);
        }
        if i < hi {
            v += oh[i] * *x.add(r.c0 + i0 + i + 1);
        }
        s[i] = v;
    }
}

/// Σ off·x_nb of irregular cell c = (i, j, k) with row `row`.
///
/// # Safety
/// As [`offdiag_row`].
#[inline(always)]
pub(super) unsafe fn offdiag_cell<T: Real>(
    n: [usize; 3],
    row: &Row<T>,
    x: *const T,
    c: usize,
    [i, j, k]: [usize; 3],
) -> T {
    let [nx, ny, nz] = n;
    let plane = nx * ny;
    let nb = |ok: bool, o: usize, up: bool| {
        if !ok {
            c
        } else if up {
            c + o
        } else {
            c - o
        }
    };
    row[0] * *x.add(nb(i > 0, 1, false))
        + row[1] * *x.add(nb(i + 1 < nx, 1, true))
        + row[2] * *x.add(nb(j > 0, nx, false))
        + row[3] * *x.add(nb(j + 1 < ny, nx, true))
        + row[4] * *x.add(nb(k > 0, plane, false))
        + row[5] * *x.add(nb(k + 1 < nz, plane, true))
}

/// (i, j, k) of irregular entry q, which lies in plane k.
#[inline(always)]
pub(super) fn irr_ijk(irr: &Irregular, q: usize, k: usize) -> [usize; 3] {
    let [i, j] = irr.ij[q];
    [i as usize, j as usize, k]
}

/// 1/V of cell (i, j, k), with the rounding the row kernels use.
#[inline(always)]
fn inv_volume<T: Real>(t: &Tables<T>, [i, j, k]: [usize; 3]) -> T {
    t.inv_width[0][i] * (t.inv_width[1][j] * t.inv_width[2][k])
}

#[inline(always)]
pub(super) fn volume<T: Real>(t: &Tables<T>, [i, j, k]: [usize; 3]) -> T {
    t.width[0][i] * (t.width[1][j] * t.width[2][k])
}

/// Run `f(k)` for every plane k, in two waves (even, odd) when `waves`, in parallel for
/// large levels.
fn for_planes(level: &Level, waves: bool, f: impl Fn(usize) + Sync + Send) {
    let nz = level.n[2];
    let par = level.cells() >= PAR_MIN_CELLS;
    let run = |start: usize, step: usize| {
        if par {
            (start..nz).into_par_iter().step_by(step).for_each(&f);
        } else {
            (start..nz).step_by(step).for_each(&f);
        }
    };
    if waves {
        run(0, 2);
        run(1, 2);
    } else {
        run(0, 1);
    }
}

/// Update all cells of `colour` (0 red, 1 black): x_c = (b_c/V_c + Σ off·x_nb) / diag_c.
/// `zero_start`: x is garbage and is taken as 0 (the first half-sweep of a V-cycle): the
/// other colour is set to 0 and the update reads no neighbours.
pub(super) fn half_sweep(level: &Level, x: &mut [f32], b: &[f32], colour: usize, zero_start: bool) {
    half_sweep_isa(Isa::detect(), level, x, b, colour, zero_start);
}

/// [`half_sweep`] with the build chosen by the caller (tests compare the builds).
pub(super) fn half_sweep_isa(
    isa: Isa,
    level: &Level,
    x: &mut [f32],
    b: &[f32],
    colour: usize,
    zero_start: bool,
) {
    assert!(x.len() == level.cells() && b.len() == level.cells());
    let xp = SharedMut(x.as_mut_ptr());
    let plane = |k: usize| {
        // SAFETY: x holds the level's cells (asserted above); see SharedMut for the
        // threads. AVX2 only when the CPU has it (`Isa::detect`).
        unsafe {
            match isa {
                Isa::Baseline => {
                    half_sweep_plane::<false>(level, xp.get(), b, colour, zero_start, k)
                }
                #[cfg(target_arch = "x86_64")]
                Isa::Avx2 => half_sweep_plane_avx2(level, xp.get(), b, colour, zero_start, k),
            }
        }
    };
    for_planes(level, !zero_start, plane);
}

/// [`half_sweep_plane`] compiled with AVX2.
///
/// # Safety
/// As [`half_sweep_plane`]; the CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn half_sweep_plane_avx2(
    level: &Level,
    x: *mut f32,
    b: &[f32],
    colour: usize,
    zero_start: bool,
    k: usize,
) {
    half_sweep_plane::<true>(level, x, b, colour, zero_start, k);
}

/// One plane k of a half-sweep: each row's cells of `colour` from the 1-D tables (the
/// other colour is only read, or set to 0 from a zero start), then the plane's irregular
/// cells of `colour` from their own rows.
///
/// # Safety
/// `x` points to a level vector; no other thread writes planes k−1..=k+1 or reads plane k
/// meanwhile (the waves of `for_planes`). With `avx2` the CPU must support AVX2.
#[inline(always)]
unsafe fn half_sweep_plane<const AVX2: bool>(
    level: &Level,
    x: *mut f32,
    b: &[f32],
    colour: usize,
    zero_start: bool,
    k: usize,
) {
    let n = level.n;
    let [nx, ny, _] = n;
    let t = &level.t32;
    for j in 0..ny {
        let r = row_ctx(t, n, j, k);
        if zero_start {
            // The other colour is taken as 0 (x is garbage); this colour is overwritten.
            std::ptr::write_bytes(x.add(r.c0), 0, nx);
        }
        let first = (colour + j + k) & 1;
        #[cfg(target_arch = "x86_64")]
        if AVX2 {
            colour_row_avx2(t, nx, &r, x, b, first, zero_start);
            continue;
        }
        colour_row(t, nx, &r, x, b, first, zero_start);
    }
    irregular_cells(level, x, b, colour, zero_start, k);
}

/// The irregular cells of plane k of colour `colour`, each from its own row (after the
/// rows from the tables, which wrote them with the tables' coefficients).
///
/// # Safety
/// As [`half_sweep_plane`].
#[inline(always)]
unsafe fn irregular_cells(
    level: &Level,
    x: *mut f32,
    b: &[f32],
    colour: usize,
    zero_start: bool,
    k: usize,
) {
    let (n, t, irr) = (level.n, &level.t32, &level.irr);
    for q in irr.plane_start[k]..irr.plane_start[k + 1] {
        let c = irr.cell[q];
        let ijk = irr_ijk(irr, q, k);
        if (ijk[0] + ijk[1] + k) & 1 != colour {
            continue;
        }
        let row = &irr.row32[q];
        let s = if zero_start {
            0.0
        } else {
            offdiag_cell(n, row, x, c, ijk)
        };
        *x.add(c) = if row[6] > 0.0 {
            (b[c] * inv_volume(t, ijk) + s) / row[6]
        } else {
            0.0
        };
    }
}

/// Gauss–Seidel update of cell i of a row from the tables:
/// x_i = (b_i/V_i + s_i)/diag_i with s_i = ((((y⁻ + y⁺) + z⁻) + z⁺) + x⁻) + x⁺ (each term
/// off·x_nb, the x-terms the row's end cells lack left out), s_i = +0 from a zero start.
///
/// # Safety
/// As [`half_sweep_plane`]; i < nx.
#[inline(always)]
unsafe fn colour_cell(
    t: &Tables<f32>,
    nx: usize,
    r: &RowCtx<f32>,
    x: *mut f32,
    b: &[f32],
    i: usize,
    zero_start: bool,
) {
    let s = if zero_start {
        0.0
    } else {
        let mut v = r.oy[0] * *x.add(r.ym + i)
            + r.oy[1] * *x.add(r.yp + i)
            + r.oz[0] * *x.add(r.zm + i)
            + r.oz[1] * *x.add(r.zp + i);
        if i > 0 {
            v += t.off_lo[0][i] * *x.add(r.c0 + i - 1);
        }
        if i + 1 < nx {
            v += t.off_hi[0][i] * *x.add(r.c0 + i + 1);
        }
        v
    };
    *x.add(r.c0 + i) = (b[r.c0 + i] * (t.inv_width[0][i] * r.ivyz) + s) / (t.diag[0][i] + r.dyz);
}

/// The cells first, first + 2, … of a row, one at a time (the baseline build).
///
/// # Safety
/// As [`half_sweep_plane`].
#[inline(always)]
unsafe fn colour_row(
    t: &Tables<f32>,
    nx: usize,
    r: &RowCtx<f32>,
    x: *mut f32,
    b: &[f32],
    first: usize,
    zero_start: bool,
) {
    for i in (first..nx).step_by(2) {
        colour_cell(t, nx, r, x, b, i, zero_start);
    }
}

/// [`colour_row`] with 8 cells of the colour per AVX2 block: a block covers the 16 cells
/// e..e+16 (e of the colour, 1 ≤ e, e + 16 ≤ nx, so all 8 have both x-neighbours).
/// `_mm256_shuffle_ps` with 0x88 picks the even cells of two 8-cell loads in the lane order
/// e + (0, 2, 8, 10 | 4, 6, 12, 14); the same shuffle of the loads at e − 1 gives their x⁻
/// neighbours, 0xDD of the loads at e their x⁺ neighbours (the other colour, odd cells),
/// and `unpacklo/hi` interleave the results with those odd cells back into row order. The
/// operations are [`colour_cell`]'s, lane by lane, in the same order (no FMA), so the bits
/// are the baseline build's. The other colour is rewritten with its own bits: only this
/// thread reads or writes plane k during the wave.
///
/// # Safety
/// As [`half_sweep_plane`]; the CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn colour_row_avx2(
    t: &Tables<f32>,
    nx: usize,
    r: &RowCtx<f32>,
    x: *mut f32,
    b: &[f32],
    first: usize,
    zero_start: bool,
) {
    use std::arch::x86_64::*;
    // Even cells of the 16 from p, in the block's lane order.
    macro_rules! evens {
        ($p:expr) => {{
            let p: *const f32 = $p;
            _mm256_shuffle_ps::<0x88>(_mm256_loadu_ps(p), _mm256_loadu_ps(p.add(8)))
        }};
    }
    let row = x.add(r.c0);
    let bp = b.as_ptr().add(r.c0);
    let [oy0, oy1] = r.oy.map(|v| _mm256_set1_ps(v));
    let [oz0, oz1] = r.oz.map(|v| _mm256_set1_ps(v));
    let (dyz, ivyz) = (_mm256_set1_ps(r.dyz), _mm256_set1_ps(r.ivyz));
    // x[e − 1..e + 7] and x[e + 7..e + 15] (the x⁻ neighbours of a block) are formed from
    // the block's own loads of x[e..e + 16] shifted by one cell, the cell before carried in
    // lane 0 of `carry` (a value of the other colour, which no store changes). Loading them
    // from memory instead read 4 bytes the previous block had just stored with a 32-byte
    // store: a load that overlaps a recent store only in part cannot take its data from the
    // store buffer, so every block waited for the previous one's division and store (perf:
    // most of the smoother's time on that load, 2026-12-24).
    let shift = _mm256_setr_epi32(7, 0, 1, 2, 3, 4, 5, 6);
    // One block of 8 cells of the colour from e, with x[e − 1] in lane 0 of `carry`; gives
    // x[e + 15] in lane 0 (the next block's carry). A macro: a closure might not be compiled
    // with this function's AVX2.
    macro_rules! block {
        ($e:expr, $carry:expr) => {{
            let e: usize = $e;
            if zero_start {
                let iw = evens!(t.inv_width[0].as_ptr().add(e));
                let bv = _mm256_mul_ps(evens!(bp.add(e)), _mm256_mul_ps(iw, ivyz));
                let rhs = _mm256_add_ps(bv, _mm256_setzero_ps());
                let diag = _mm256_add_ps(evens!(t.diag[0].as_ptr().add(e)), dyz);
                let v = _mm256_div_ps(rhs, diag);
                let zero = _mm256_setzero_ps();
                _mm256_storeu_ps(row.add(e), _mm256_unpacklo_ps(v, zero));
                _mm256_storeu_ps(row.add(e + 8), _mm256_unpackhi_ps(v, zero));
                zero
            } else {
                let (lo, hi) = (_mm256_loadu_ps(row.add(e)), _mm256_loadu_ps(row.add(e + 8)));
                let (lo_r, hi_r) = (
                    _mm256_permutevar8x32_ps(lo, shift),
                    _mm256_permutevar8x32_ps(hi, shift),
                );
                let before_lo = _mm256_blend_ps::<1>(lo_r, $carry);
                let before_hi = _mm256_blend_ps::<1>(hi_r, lo_r);
                let other = _mm256_shuffle_ps::<0xDD>(lo, hi);
                let xm = _mm256_shuffle_ps::<0x88>(before_lo, before_hi);
                let mut s = _mm256_mul_ps(oy0, evens!(x.add(r.ym + e)));
                s = _mm256_add_ps(s, _mm256_mul_ps(oy1, evens!(x.add(r.yp + e))));
                s = _mm256_add_ps(s, _mm256_mul_ps(oz0, evens!(x.add(r.zm + e))));
                s = _mm256_add_ps(s, _mm256_mul_ps(oz1, evens!(x.add(r.zp + e))));
                let ol = evens!(t.off_lo[0].as_ptr().add(e));
                s = _mm256_add_ps(s, _mm256_mul_ps(ol, xm));
                let oh = evens!(t.off_hi[0].as_ptr().add(e));
                s = _mm256_add_ps(s, _mm256_mul_ps(oh, other));
                let iw = evens!(t.inv_width[0].as_ptr().add(e));
                let bv = _mm256_mul_ps(evens!(bp.add(e)), _mm256_mul_ps(iw, ivyz));
                let rhs = _mm256_add_ps(bv, s);
                let diag = _mm256_add_ps(evens!(t.diag[0].as_ptr().add(e)), dyz);
                let v = _mm256_div_ps(rhs, diag);
                _mm256_storeu_ps(row.add(e), _mm256_unpacklo_ps(v, other));
                _mm256_storeu_ps(row.add(e + 8), _mm256_unpackhi_ps(v, other));
                hi_r
            }
        }};
    }
    // x[i − 1] in lane 0 (a cell of the other colour: not yet stored in this half-sweep).
    macro_rules! before {
        ($i:expr) => {
            _mm256_set1_ps(*row.add($i - 1))
        };
    }
    let mut e = first;
    if e == 0 {
        // Cell 0 has no x⁻ neighbour.
        colour_cell(t, nx, r, x, b, 0, zero_start);
        e = 2;
    }
    // The blocks: from e on, and one more moved back to end at nx − 1 or nx − 2 (by the
    // colour's parity) where the row does not split into whole blocks. The moved block
    // overlaps its neighbour, which only recomputes cells of the colour from the same
    // other-colour cells, giving the same bits: it is idempotent. It runs first, so that
    // the others' loads do not meet its fresh stores.
    let blocks_end = if nx >= e + 16 {
        let last = nx - 16 - ((nx - 16 - e) & 1);
        if !(last - e).is_multiple_of(16) {
            block!(last, before!(last));
        }
        let mut carry = before!(e);
        while e <= last {
            carry = block!(e, carry);
            e += 16;
        }
        last + 16
    } else {
        e
    };
    e = blocks_end;
    while e < nx {
        colour_cell(t, nx, r, x, b, e, zero_start);
        e += 2;
    }
}

/// One plane k of a half-sweep as it was computed before the colour-only rows: each row
/// segment whole (both colours) into a buffer, then blended. Kept as the reference of the
/// bit-for-bit test.
///
/// # Safety
/// `x` points to a level vector; no other thread writes planes k−1..=k+1 or reads plane k
/// meanwhile (the waves of `for_planes`).
#[cfg(test)]
unsafe fn half_sweep_plane_full_rows(
    level: &Level,
    x: *mut f32,
    b: &[f32],
    colour: usize,
    zero_start: bool,
    k: usize,
) {
    let n = level.n;
    let [nx, ny, _] = n;
    let t = &level.t32;
    let mut s = [0f32; ROW];
    for j in 0..ny {
        let r = row_ctx(t, n, j, k);
        let mut i0 = 0;
        while i0 < nx {
            let len = ROW.min(nx - i0);
            let s = &mut s[..len];
            if zero_start {
                s.iter_mut().for_each(|v| *v = 0.0);
            } else {
                offdiag_row(t, nx, &r, x, i0, s);
            }
            let bb = &b[r.c0 + i0..r.c0 + i0 + len];
            let (iw, dx) = (&t.inv_width[0][i0..i0 + len], &t.diag[0][i0..i0 + len]);
            let first = (colour + i0 + j + k) & 1;
            // The whole segment is stored, the other colour with its own value (or 0 from a
            // zero start), blended by a bit mask: vector stores instead of stride-2 scalar
            // ones. Only this thread reads or writes plane k during the wave, so rewriting
            // the other colour's unchanged values is invisible.
            let mask = &ALTERNATE[first..first + len];
            let out = std::slice::from_raw_parts_mut(x.add(r.c0 + i0), len);
            if zero_start {
                for i in 0..len {
                    let v = (bb[i] * (iw[i] * r.ivyz) + s[i]) / (dx[i] + r.dyz);
                    out[i] = f32::from_bits(v.to_bits() & mask[i]);
                }
            } else {
                for i in 0..len {
                    let v = (bb[i] * (iw[i] * r.ivyz) + s[i]) / (dx[i] + r.dyz);
                    out[i] = f32::from_bits(v.to_bits() & mask[i] | out[i].to_bits() & !mask[i]);
                }
            }
            i0 += len;
        }
    }
    irregular_cells(level, x, b, colour, zero_start, k);
}

/// [`half_sweep`] through [`half_sweep_plane_full_rows`] (serial), the test's reference.
#[cfg(test)]
pub(super) fn half_sweep_full_rows(
    level: &Level,
    x: &mut [f32],
    b: &[f32],
    colour: usize,
    zero_start: bool,
) {
    assert!(x.len() == level.cells() && b.len() == level.cells());
    for k in 0..level.n[2] {
        // SAFETY: x holds the level's cells; one thread.
        unsafe { half_sweep_plane_full_rows(level, x.as_mut_ptr(), b, colour, zero_start, k) };
    }
}

/// `sweeps` symmetric-order passes: pre-smoothing (red, black; the first from x = 0) or
/// post-smoothing (black, red).
pub(super) fn smooth(level: &Level, x: &mut [f32], b: &[f32], sweeps: usize, pre: bool) {
    let order = if pre { [0, 1] } else { [1, 0] };
    for s in 0..sweeps {
        for (h, colour) in order.into_iter().enumerate() {
            half_sweep(level, x, b, colour, pre && s == 0 && h == 0);
        }
    }
}

/// out = M x (SPD form, volume-integrated) on one z-plane k; returns Σ x·out over it.
/// Inactive cells give 0.
pub(super) fn apply_plane<T: Real>(level: &Level, x: &[T], k: usize, out: &mut [T]) -> T {
    apply_plane_isa(Isa::detect(), level, x, k, out)
}

/// [`apply_plane`] with the build chosen by the caller (tests compare the builds).
pub(super) fn apply_plane_isa<T: Real>(
    isa: Isa,
    level: &Level,
    x: &[T],
    k: usize,
    out: &mut [T],
) -> T {
    assert!(x.len() == level.cells() && out.len() == level.n[0] * level.n[1]);
    match isa {
        Isa::Baseline => apply_plane_body(level, x, k, out),
        // SAFETY: the CPU has AVX2 (`Isa::detect`).
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { apply_plane_avx2(level, x, k, out) },
    }
}

/// [`apply_plane_body`] compiled with AVX2.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn apply_plane_avx2<T: Real>(level: &Level, x: &[T], k: usize, out: &mut [T]) -> T {
    apply_plane_body(level, x, k, out)
}

/// [`apply_plane`]'s work (lengths checked by the caller).
#[inline(always)]
fn apply_plane_body<T: Real>(level: &Level, x: &[T], k: usize, out: &mut [T]) -> T {
    let n = level.n;
    let [nx, ny, _] = n;
    let t = T::tables(level);
    let irr = &level.irr;
    let mut s = [T::default(); ROW];
    for j in 0..ny {
        let r = row_ctx(t, n, j, k);
        let mut i0 = 0;
        while i0 < nx {
            let len = ROW.min(nx - i0);
            let s = &mut s[..len];
            // SAFETY: x is a whole level vector (asserted above).
            unsafe { offdiag_row(t, nx, &r, x.as_ptr(), i0, s) };
            let xx = &x[r.c0 + i0..r.c0 + i0 + len];
            let o = &mut out[r.c0 - nx * ny * k + i0..][..len];
            let (w, dx) = (&t.width[0][i0..i0 + len], &t.diag[0][i0..i0 + len]);
            for i in 0..len {
                o[i] = w[i] * r.vyz * ((dx[i] + r.dyz) * xx[i] - s[i]);
            }
            i0 += len;
        }
    }
    let base = nx * ny * k;
    for q in irr.plane_start[k]..irr.plane_start[k + 1] {
        let c = irr.cell[q];
        let row = T::row(level, q);
        // SAFETY: as above.
        let ijk = irr_ijk(irr, q, k);
        let o = unsafe { offdiag_cell(n, row, x.as_ptr(), c, ijk) };
        out[c - base] = volume(t, ijk) * (row[6] * x[c] - o);
    }
    let xx = &x[base..base + nx * ny];
    let mut acc = T::default();
    for (a, b) in xx.iter().zip(out.iter()) {
        acc += *a * *b;
    }
    acc
}
