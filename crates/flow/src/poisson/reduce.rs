//! Deterministic vector kernels of CG over the z-planes of the cell layout: every plane is
//! one task writing its own slices, reductions form one partial per plane into a
//! preallocated buffer and add them serially in plane order, so every result gives the same
//! bits on any number of threads.

use rayon::prelude::*;

use crate::simd::isa_kernels;

fn serial_sum<const N: usize>(partials: &[[f64; N]]) -> [f64; N] {
    let mut total = [0.0; N];
    for s in partials {
        for (t, x) in total.iter_mut().zip(s) {
            *t += x;
        }
    }
    total
}

/// Σ_k f(k, plane k of `out`) with `out` written plane by plane.
pub(super) fn map_planes<T: Send, const N: usize, F>(
    out: &mut [T],
    plane: usize,
    par: bool,
    partials: &mut [[f64; N]],
    f: F,
) -> [f64; N]
where
    F: Fn(usize, &mut [T]) -> [f64; N] + Sync + Send,
{
    let nz = out.len() / plane;
    let parts = &mut partials[..nz];
    let body = |((k, o), s): ((usize, &mut [T]), &mut [f64; N])| *s = f(k, o);
    if par {
        out.par_chunks_mut(plane)
            .enumerate()
            .zip(parts.par_iter_mut())
            .for_each(body);
    } else {
        out.chunks_mut(plane)
            .enumerate()
            .zip(parts.iter_mut())
            .for_each(body);
    }
    serial_sum(parts)
}

/// As [`map_planes`] with two vectors written plane by plane (the reference copy of the
/// unfused CG in pcg.rs uses it).
#[cfg(test)]
pub(super) fn map_planes2<const N: usize, F>(
    a: &mut [f64],
    b: &mut [f64],
    plane: usize,
    par: bool,
    partials: &mut [[f64; N]],
    f: F,
) -> [f64; N]
where
    F: Fn(usize, &mut [f64], &mut [f64]) -> [f64; N] + Sync + Send,
{
    let nz = a.len() / plane;
    let parts = &mut partials[..nz];
    type Task<'a, const N: usize> = (((usize, &'a mut [f64]), &'a mut [f64]), &'a mut [f64; N]);
    let body = |(((k, a), b), s): Task<'_, N>| *s = f(k, a, b);
    if par {
        a.par_chunks_mut(plane)
            .enumerate()
            .zip(b.par_chunks_mut(plane))
            .zip(parts.par_iter_mut())
            .for_each(body);
    } else {
        a.chunks_mut(plane)
            .enumerate()
            .zip(b.chunks_mut(plane))
            .zip(parts.iter_mut())
            .for_each(body);
    }
    serial_sum(parts)
}

/// As [`map_planes`] with three vectors written plane by plane.
pub(super) fn map_planes3<A: Send, B: Send, C: Send, const N: usize, F>(
    (a, b, c): (&mut [A], &mut [B], &mut [C]),
    plane: usize,
    par: bool,
    partials: &mut [[f64; N]],
    f: F,
) -> [f64; N]
where
    F: Fn(usize, &mut [A], &mut [B], &mut [C]) -> [f64; N] + Sync + Send,
{
    let nz = a.len() / plane;
    let parts = &mut partials[..nz];
    type Task<'a, A, B, C, const N: usize> = (
        (((usize, &'a mut [A]), &'a mut [B]), &'a mut [C]),
        &'a mut [f64; N],
    );
    let body = |((((k, a), b), c), s): Task<'_, A, B, C, N>| *s = f(k, a, b, c);
    if par {
        a.par_chunks_mut(plane)
            .enumerate()
            .zip(b.par_chunks_mut(plane))
            .zip(c.par_chunks_mut(plane))
            .zip(parts.par_iter_mut())
            .for_each(body);
    } else {
        a.chunks_mut(plane)
            .enumerate()
            .zip(b.chunks_mut(plane))
            .zip(c.chunks_mut(plane))
            .zip(parts.iter_mut())
            .for_each(body);
    }
    serial_sum(parts)
}

/// Σ_k f(k) (read-only kernels).
pub(super) fn sum_planes<const N: usize, F>(
    nz: usize,
    par: bool,
    partials: &mut [[f64; N]],
    f: F,
) -> [f64; N]
where
    F: Fn(usize) -> [f64; N] + Sync + Send,
{
    let parts = &mut partials[..nz];
    if par {
        parts
            .par_iter_mut()
            .enumerate()
            .for_each(|(k, s)| *s = f(k));
    } else {
        parts.iter_mut().enumerate().for_each(|(k, s)| *s = f(k));
    }
    serial_sum(parts)
}

/// Σ a·b over one plane's slices: the summation order of every CG dot product (this is the
/// unfused form, kept for the reference copy of the solve in pcg.rs; the solve itself uses
/// [`dot_isa`] and the fused kernels, which sum in the same order).
#[cfg(test)]
#[inline(always)]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    // Four interleaved partial sums: the loop vectorises (fixed order, so still
    // deterministic).
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

// The fused per-plane kernels of CG (pcg.rs). Each performs the IEEE operations of the
// separate passes it replaces, in the same order, and every dot product in it is summed
// exactly as `dot` sums it (four interleaved partials over the blocks of 4, a serial tail,
// then (a₀ + a₁) + (a₂ + a₃) + tail), so the fused solve gives the bits of the unfused one.
// Fusing saves memory traffic (the V-cycle's result is read as f32 instead of through an f64
// copy, r is converted to the V-cycle's f32 right-hand side while it is in registers); the
// AVX2 twins give 4 f64 lanes instead of SSE2's 2 (no FMA is enabled, so the same bits).

/// The partial sums of one dot product: four lanes over the blocks of 4, and the serial tail.
#[derive(Clone, Copy)]
struct Acc {
    lanes: [f64; 4],
    tail: f64,
}

impl Acc {
    const ZERO: Self = Self {
        lanes: [0.0; 4],
        tail: 0.0,
    };

    #[inline(always)]
    fn total(self) -> f64 {
        // Seen through `black_box` (an identity), the final (a₀ + a₁) + (a₂ + a₃) no longer
        // leads LLVM's SLP vectoriser to pack the lanes as (a₀, a₂), (a₁, a₃) in 2-wide
        // registers with shuffles in the loop; the loop then keeps a₀..a₃ in one 4-lane
        // AVX2 register (checked in the assembly of rustc 1.95). The values are the same.
        let a = std::hint::black_box(self.lanes);
        (a[0] + a[1]) + (a[2] + a[3]) + self.tail
    }
}

/// The read-only operands of the CG update on one plane: direction d, q = M d, the
/// right-hand side (for p·rhs) and the step length α.
#[derive(Clone, Copy)]
pub(super) struct Step<'a> {
    pub d: &'a [f64],
    pub q: &'a [f64],
    pub rhs: &'a [f64],
    pub alpha: f64,
}

isa_kernels! {
    /// Σ a·b, summed as `dot` sums it.
    pub(super) fn dot_isa(a: &[f64], b: &[f64]) -> f64 => dot_body;

    /// r = −b − r (r holds M p on entry: the initial residual of M p = −rhs).
    pub(super) fn neg_sub(r: &mut [f64], b: &[f64]) => neg_sub_body;

    /// rhs32 = r as f32 (the V-cycle's right-hand side); returns r·r.
    pub(super) fn norm2_to_f32(r: &[f64], rhs32: &mut [f32]) -> f64 => norm2_to_f32_body;

    /// [z·r, z·q] with z = f64(x) (x the V-cycle's f32 result).
    pub(super) fn dots_f32(x: &[f32], r: &[f64], q: &[f64]) -> [f64; 2] => dots_f32_body;

    /// d = f64(x) + β d.
    pub(super) fn direction_f32(d: &mut [f64], x: &[f32], beta: f64) => direction_f32_body;

    /// The CG update p += α d, r −= α q, rhs32 = r as f32; returns [r·r, 0].
    pub(super) fn update(
        p: &mut [f64],
        r: &mut [f64],
        rhs32: &mut [f32],
        step: Step<'_>,
    ) -> [f64; 2] => update_body_res;

    /// As [`update`], returning [r·r, p·rhs] (the energy stop needs p·rhs).
    pub(super) fn update_energy(
        p: &mut [f64],
        r: &mut [f64],
        rhs32: &mut [f32],
        step: Step<'_>,
    ) -> [f64; 2] => update_body_energy;
}

#[inline(always)]
fn dot_body(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len();
    let b = &b[..n];
    let mut s = Acc::ZERO;
    let m = n - n % 4;
    for (x, y) in a[..m].chunks_exact(4).zip(b[..m].chunks_exact(4)) {
        for l in 0..4 {
            s.lanes[l] += x[l] * y[l];
        }
    }
    for c in m..n {
        s.tail += a[c] * b[c];
    }
    s.total()
}

#[inline(always)]
fn neg_sub_body(r: &mut [f64], b: &[f64]) {
    for (r, b) in r.iter_mut().zip(b) {
        *r = -b - *r;
    }
}

#[inline(always)]
fn norm2_to_f32_body(r: &[f64], rhs32: &mut [f32]) -> f64 {
    for (b, r) in rhs32.iter_mut().zip(r) {
        *b = *r as f32;
    }
    dot_body(r, r)
}

#[inline(always)]
fn dots_f32_body(x: &[f32], r: &[f64], q: &[f64]) -> [f64; 2] {
    let n = x.len();
    let (r, q) = (&r[..n], &q[..n]);
    let (mut zr, mut zq) = (Acc::ZERO, Acc::ZERO);
    let m = n - n % 4;
    let blocks = x[..m].chunks_exact(4).zip(r[..m].chunks_exact(4));
    for ((x, r), q) in blocks.zip(q[..m].chunks_exact(4)) {
        for l in 0..4 {
            let z = f64::from(x[l]);
            zr.lanes[l] += z * r[l];
            zq.lanes[l] += z * q[l];
        }
    }
    for c in m..n {
        let z = f64::from(x[c]);
        zr.tail += z * r[c];
        zq.tail += z * q[c];
    }
    [zr.total(), zq.total()]
}

#[inline(always)]
fn direction_f32_body(d: &mut [f64], x: &[f32], beta: f64) {
    for (d, x) in d.iter_mut().zip(x) {
        *d = f64::from(*x) + beta * *d;
    }
}

#[inline(always)]
fn update_body_res(p: &mut [f64], r: &mut [f64], rhs32: &mut [f32], step: Step<'_>) -> [f64; 2] {
    update_body::<false>(p, r, rhs32, step)
}

#[inline(always)]
fn update_body_energy(p: &mut [f64], r: &mut [f64], rhs32: &mut [f32], step: Step<'_>) -> [f64; 2] {
    update_body::<true>(p, r, rhs32, step)
}

/// p += α d, r −= α q, rhs32 = r as f32, with r·r (and p·rhs if `ENERGY`, else 0) summed
/// as `dot` sums them, block by block as the block is updated.
#[inline(always)]
fn update_body<const ENERGY: bool>(
    p: &mut [f64],
    r: &mut [f64],
    rhs32: &mut [f32],
    step: Step<'_>,
) -> [f64; 2] {
    let n = p.len();
    let Step { d, q, rhs, alpha } = step;
    let (r, rhs32, d, q, rhs) = (&mut r[..n], &mut rhs32[..n], &d[..n], &q[..n], &rhs[..n]);
    let (mut rr, mut pb) = (Acc::ZERO, Acc::ZERO);
    let m = n - n % 4;
    let blocks = p[..m].chunks_exact_mut(4).zip(r[..m].chunks_exact_mut(4));
    let blocks = blocks.zip(rhs32[..m].chunks_exact_mut(4));
    let inputs = d[..m].chunks_exact(4).zip(q[..m].chunks_exact(4));
    let inputs = inputs.zip(rhs[..m].chunks_exact(4));
    for (((p, r), b), ((d, q), rhs)) in blocks.zip(inputs) {
        for l in 0..4 {
            p[l] += alpha * d[l];
            r[l] -= alpha * q[l];
            b[l] = r[l] as f32;
            rr.lanes[l] += r[l] * r[l];
            if ENERGY {
                pb.lanes[l] += p[l] * rhs[l];
            }
        }
    }
    for c in m..n {
        p[c] += alpha * d[c];
        r[c] -= alpha * q[c];
        rhs32[c] = r[c] as f32;
        rr.tail += r[c] * r[c];
        if ENERGY {
            pb.tail += p[c] * rhs[c];
        }
    }
    [rr.total(), if ENERGY { pb.total() } else { 0.0 }]
}
