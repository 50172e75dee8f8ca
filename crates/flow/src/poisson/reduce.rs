//! Deterministic parallel vector kernels: fixed-size chunks (independent of the thread
//! count), per-chunk partial sums written to a preallocated buffer and added serially in
//! chunk order, so every reduction gives the same bits on any number of threads.

use rayon::prelude::*;

/// Cells per chunk of a reduction.
pub(super) const CHUNK: usize = 8192;

pub(super) fn chunks(n: usize) -> usize {
    n.div_ceil(CHUNK)
}

fn serial_sum(partials: &[f64]) -> f64 {
    partials.iter().fold(0.0, |s, v| s + v)
}

/// Σ a·b.
pub(super) fn dot(a: &[f64], b: &[f64], partials: &mut [f64]) -> f64 {
    a.par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .zip(partials.par_iter_mut())
        .for_each(|((a, b), s)| *s = a.iter().zip(b).fold(0.0, |s, (x, y)| s + x * y));
    serial_sum(&partials[..chunks(a.len())])
}

/// p += α d; r −= α q; returns Σ r² (after the update).
pub(super) fn cg_update(
    alpha: f64,
    p: &mut [f64],
    d: &[f64],
    r: &mut [f64],
    q: &[f64],
    partials: &mut [f64],
) -> f64 {
    let n = p.len();
    p.par_chunks_mut(CHUNK)
        .zip(d.par_chunks(CHUNK))
        .zip(r.par_chunks_mut(CHUNK))
        .zip(q.par_chunks(CHUNK))
        .zip(partials.par_iter_mut())
        .for_each(|((((p, d), r), q), s)| {
            let mut acc = 0.0;
            for c in 0..p.len() {
                p[c] += alpha * d[c];
                r[c] -= alpha * q[c];
                acc += r[c] * r[c];
            }
            *s = acc;
        });
    serial_sum(&partials[..chunks(n)])
}

/// d = z + β d.
pub(super) fn xpby(z: &[f64], beta: f64, d: &mut [f64]) {
    d.par_chunks_mut(CHUNK)
        .zip(z.par_chunks(CHUNK))
        .for_each(|(d, z)| {
            for c in 0..d.len() {
                d[c] = z[c] + beta * d[c];
            }
        });
}

/// Subtract the mean over active cells (`diag > 0`) from the active entries of v.
pub(super) fn remove_mean(v: &mut [f64], diag: &[f64], active_cells: usize, partials: &mut [f64]) {
    if active_cells == 0 {
        return;
    }
    v.par_chunks(CHUNK)
        .zip(diag.par_chunks(CHUNK))
        .zip(partials.par_iter_mut())
        .for_each(|((v, g), s)| {
            *s = v
                .iter()
                .zip(g)
                .fold(0.0, |s, (x, g)| if *g > 0.0 { s + x } else { s })
        });
    let mean = serial_sum(&partials[..chunks(v.len())]) / active_cells as f64;
    v.par_chunks_mut(CHUNK)
        .zip(diag.par_chunks(CHUNK))
        .for_each(|(v, g)| {
            for (x, g) in v.iter_mut().zip(g) {
                if *g > 0.0 {
                    *x -= mean;
                }
            }
        });
}
