//! Conjugate gradients on M = −A in double precision, preconditioned by one single-precision
//! multigrid V-cycle per iteration.
//!
//! The V-cycle is symmetric in exact arithmetic but not to the last bit in f32, so the
//! direction update uses the flexible (Polak–Ribière) β = z_{k+1}·(r_{k+1} − r_k)/(z_k·r_k)
//! = −α_k (z_{k+1}·q_k)/(z_k·r_k) (q_k = M d_k), which equals the classical r·z ratio for an
//! exactly symmetric preconditioner and keeps CG's convergence when it is not.

use super::level::{Level, PAR_MIN_CELLS};
use super::multigrid::Multigrid;
use super::reduce::{
    direction_f32, dot_isa, dots_f32, map_planes, map_planes3, neg_sub, norm2_to_f32, sum_planes,
    update, update_energy, Step,
};
#[cfg(test)]
use super::reduce::{dot, map_planes2};
use super::smoother::apply_plane;
use super::{Boundary, PoissonError, PoissonGrid, SolveStats};
use crate::simd::Isa;

/// The pressure solver: owns its work arrays, so `solve` allocates nothing.
pub struct Poisson {
    grid: PoissonGrid,
    mg: Multigrid,
    singular: bool,
    r: Vec<f64>,
    z: Vec<f64>,
    d: Vec<f64>,
    q: Vec<f64>,
    partials: Vec<[f64; 2]>,
}

impl Poisson {
    /// Build the solver for `grid` with face coefficients β (see module docs for layout).
    pub fn new(grid: PoissonGrid, face_coef: [&[f64]; 3]) -> Self {
        for (d, beta) in face_coef.iter().enumerate() {
            assert_eq!(
                beta.len(),
                grid.faces(d),
                "face coefficient count, direction {d}"
            );
        }
        let nc = grid.cells();
        let singular = grid
            .boundary
            .iter()
            .flatten()
            .all(|b| *b == Boundary::Neumann);
        Self {
            mg: Multigrid::new(&grid, face_coef),
            singular,
            r: vec![0.0; nc],
            // Only the singular case stores z (its mean is removed); otherwise CG reads it
            // as the V-cycle's f32 result.
            z: vec![0.0; if singular { nc } else { 0 }],
            d: vec![0.0; nc],
            q: vec![0.0; nc],
            partials: vec![[0.0; 2]; grid.n[2]],
            grid,
        }
    }

    /// The grid this solver was built for.
    pub fn grid(&self) -> &PoissonGrid {
        &self.grid
    }

    /// Number of multigrid levels (the finest included).
    pub fn levels(&self) -> usize {
        self.mg.levels.len()
    }

    /// Replace the face coefficients (the body moved). Rebuilds every multigrid level.
    pub fn set_coefficients(&mut self, face_coef: [&[f64]; 3]) {
        *self = Self::new(self.grid.clone(), face_coef);
    }

    fn plane(&self) -> usize {
        self.grid.n[0] * self.grid.n[1]
    }

    fn par(&self) -> bool {
        self.grid.cells() >= PAR_MIN_CELLS
    }

    /// out = A p.
    pub fn apply(&self, p: &[f64], out: &mut [f64]) {
        let lv = &self.mg.levels[0];
        let mut partials = vec![[0.0; 1]; self.grid.n[2]];
        map_planes(out, self.plane(), self.par(), &mut partials, |k, o| {
            apply_plane(lv, p, k, o);
            o.iter_mut().for_each(|v| *v = -*v);
            [0.0]
        });
    }

    /// Cells per multigrid level, finest first (operator complexity = Σ / finest).
    pub fn level_sizes(&self) -> Vec<[usize; 3]> {
        self.mg.levels.iter().map(|lv| lv.n).collect()
    }

    /// Whether cell c has any open face (inactive cells, inside the body, keep p = 0).
    pub fn is_active(&self, cell: usize) -> bool {
        self.mg.levels[0].is_active(cell)
    }

    /// One multigrid V-cycle: z ≈ (−A)⁻¹ r (the preconditioner; public for benchmarks).
    pub fn vcycle(&mut self, r: &[f64], z: &mut [f64]) {
        self.mg
            .rhs_mut()
            .iter_mut()
            .zip(r)
            .for_each(|(b, r)| *b = *r as f32);
        self.mg.vcycle();
        z.iter_mut()
            .zip(self.mg.result())
            .for_each(|(z, x)| *z = f64::from(*x));
    }

    /// Solve A p = rhs to ‖rhs − A p‖ ≤ rel_tol‖rhs‖, starting from the given p.
    ///
    /// Inactive cells (all faces β = 0) get p = 0 and are excluded from the residual. With
    /// all sides Neumann the mean over active cells is projected out of the residual and of
    /// p (the solution is defined up to a constant).
    pub fn solve(
        &mut self,
        rhs: &[f64],
        p: &mut [f64],
        rel_tol: f64,
        max_iter: usize,
    ) -> Result<SolveStats, PoissonError> {
        self.solve_to(rhs, p, Stop::Residual(rel_tol), max_iter)
    }

    /// Solve A p = rhs until the energy norm of the error is below `energy_tol` of that of
    /// p: ‖e‖_M ≤ energy_tol·‖p‖_M, M = −A. For the pressure of a projection this is the
    /// relative error of the velocity correction (Δt/ρ)Gp in kinetic energy
    /// (Σ_f W_f (G e)_f² = eᵀMe), and it bounds the relative error of the pressure force of
    /// the added-mass response (docs/numerics.md, "Pressure solve: when to stop").
    ///
    /// The error is estimated from CG's own terms: α_k (r_k·z_k) = ‖e_k‖²_M − ‖e_{k+1}‖²_M,
    /// which is ≥ 3‖e_{k+1}‖²_M while an iteration contracts the error by ≤ ½ (MG-PCG here:
    /// 0.1–0.3), and ‖p‖²_M = −p·rhs − p·r ≈ −p·rhs.
    pub fn solve_to_energy(
        &mut self,
        rhs: &[f64],
        p: &mut [f64],
        energy_tol: f64,
        max_iter: usize,
    ) -> Result<SolveStats, PoissonError> {
        self.solve_to(rhs, p, Stop::Energy(energy_tol), max_iter)
    }

    fn solve_to(
        &mut self,
        rhs: &[f64],
        p: &mut [f64],
        stop: Stop,
        max_iter: usize,
    ) -> Result<SolveStats, PoissonError> {
        // Run the whole solve as one job on the rayon pool: its parallel loops then spawn
        // from a worker thread (local deque, no allocation) instead of each being injected
        // from outside (rayon's injector queue allocates a block every 63 injected jobs).
        rayon::scope(|_| self.solve_on_pool(Isa::detect(), rhs, p, stop, max_iter))
    }

    /// Solve to `stop` with the vector kernels of build `isa` (both builds give the same
    /// bits; the tests compare them).
    ///
    /// Per iteration: V-cycle; [r·z, z·q] (z read as the V-cycle's f32 result, not stored);
    /// d = z + βd; q = Md with d·q; p += αd, r −= αq with r·r and the next V-cycle's f32
    /// right-hand side written from r in the same pass. The singular case keeps z in an f64
    /// array, as its mean is removed before the dot products.
    fn solve_on_pool(
        &mut self,
        isa: Isa,
        rhs: &[f64],
        p: &mut [f64],
        stop: Stop,
        max_iter: usize,
    ) -> Result<SolveStats, PoissonError> {
        let n = self.grid.cells();
        assert!(
            rhs.len() == n && p.len() == n,
            "rhs and p must have grid.cells() entries"
        );
        let plane = self.plane();
        let par = self.par();
        let nz = self.grid.n[2];
        let norm_b = sum_planes(nz, par, &mut self.partials, |k| {
            let b = &rhs[k * plane..(k + 1) * plane];
            [dot_isa(isa, b, b), 0.0]
        })[0]
            .sqrt();
        if norm_b == 0.0 {
            p.iter_mut().for_each(|x| *x = 0.0);
            return Ok(SolveStats {
                iterations: 0,
                rel_residual: 0.0,
            });
        }
        // CG on M p = −rhs with M = −A: residual r = −rhs − M p.
        zero_inactive(&self.mg.levels[0], p);
        let lv = &self.mg.levels[0];
        {
            let p_ref: &[f64] = p;
            map_planes(&mut self.r, plane, par, &mut self.partials, |k, r| {
                apply_plane(lv, p_ref, k, r);
                neg_sub(isa, r, &rhs[k * plane..(k + 1) * plane]);
                [0.0; 2]
            });
        }
        zero_inactive(lv, &mut self.r);
        if self.singular {
            remove_mean(lv, &mut self.r, plane, par, &mut self.partials);
        }
        // r·r, with r as f32 into the first V-cycle's right-hand side. From here on that array
        // is written only where r is (here and in the update below): this relies on
        // `Multigrid::vcycle` leaving its finest right-hand side as it found it (multigrid.rs
        // reads b₀ only), which the bit-for-bit test against the unfused solve checks.
        let mut rr = {
            let r = &self.r;
            map_planes(self.mg.rhs_mut(), plane, par, &mut self.partials, |k, b| {
                [norm2_to_f32(isa, &r[k * plane..(k + 1) * plane], b), 0.0]
            })[0]
        };
        let mut rel = rr.sqrt() / norm_b;
        let mut it = 0;
        let (mut rz, mut alpha) = (0.0, 0.0);
        let mut converged = match stop {
            Stop::Residual(tol) => rel <= tol,
            // A warm start can be exact (a repeated right-hand side).
            Stop::Energy(_) => rel == 0.0,
        };
        let update_kernel = match stop {
            Stop::Residual(_) => update,
            Stop::Energy(_) => update_energy,
        };
        while !converged && it < max_iter {
            // z = V(r) (f32 inside; its right-hand side holds r, written where r was formed),
            // then r·z and z·q_{k−1}.
            self.mg.vcycle();
            let [rz_new, zq] = if self.singular {
                let x0 = self.mg.result();
                map_planes(&mut self.z, plane, par, &mut self.partials, |k, z| {
                    let x = &x0[k * plane..(k + 1) * plane];
                    z.iter_mut().zip(x).for_each(|(z, x)| *z = f64::from(*x));
                    [0.0; 2]
                });
                let lv = &self.mg.levels[0];
                remove_mean(lv, &mut self.z, plane, par, &mut self.partials);
                let (r, q, z) = (&self.r, &self.q, &self.z);
                sum_planes(nz, par, &mut self.partials, |k| {
                    let s = k * plane..(k + 1) * plane;
                    let z = &z[s.clone()];
                    [dot_isa(isa, z, &r[s.clone()]), dot_isa(isa, z, &q[s])]
                })
            } else {
                let (x0, r, q) = (self.mg.result(), &self.r, &self.q);
                sum_planes(nz, par, &mut self.partials, |k| {
                    let s = k * plane..(k + 1) * plane;
                    dots_f32(isa, &x0[s.clone()], &r[s.clone()], &q[s])
                })
            };
            let beta = if it == 0 { 0.0 } else { -alpha * zq / rz };
            rz = rz_new;
            // d = z + β d, then q = M d and d·q.
            if self.singular {
                let z = &self.z;
                map_planes(&mut self.d, plane, par, &mut self.partials, |k, d| {
                    let z = &z[k * plane..(k + 1) * plane];
                    for (d, z) in d.iter_mut().zip(z) {
                        *d = z + beta * *d;
                    }
                    [0.0; 2]
                });
            } else {
                let x0 = self.mg.result();
                map_planes(&mut self.d, plane, par, &mut self.partials, |k, d| {
                    direction_f32(isa, d, &x0[k * plane..(k + 1) * plane], beta);
                    [0.0; 2]
                });
            }
            let lv = &self.mg.levels[0];
            let d = &self.d;
            let dq = map_planes(&mut self.q, plane, par, &mut self.partials, |k, q| {
                [apply_plane(lv, d, k, q), 0.0]
            })[0];
            if dq.is_nan() || dq <= 0.0 {
                // Direction of zero or negative curvature: cannot happen for SPD M and an SPD
                // preconditioner except by round-off at convergence; stop with what we have.
                break;
            }
            alpha = rz / dq;
            // p += α d, r −= α q, r·r (and p·rhs), the next V-cycle's right-hand side.
            let (d, q) = (&self.d, &self.q);
            let vectors = (&mut *p, &mut self.r[..], self.mg.rhs_mut());
            let [rr_new, p_rhs] =
                map_planes3(vectors, plane, par, &mut self.partials, |k, p, r, b| {
                    let s = k * plane..(k + 1) * plane;
                    let (d, q, rhs) = (&d[s.clone()], &q[s.clone()], &rhs[s]);
                    update_kernel(isa, p, r, b, Step { d, q, rhs, alpha })
                });
            rr = rr_new;
            rel = rr.sqrt() / norm_b;
            it += 1;
            converged = match stop {
                Stop::Residual(tol) => rel <= tol,
                Stop::Energy(tol) => alpha * rz <= tol * tol * p_rhs.abs(),
            };
        }
        self.finish(p, it, rel, converged)
    }

    /// The end of a solve after `it` iterations at relative residual `rel`: the mean taken
    /// out of p in the all-Neumann case, the statistics, an error where it did not converge.
    fn finish(
        &mut self,
        p: &mut [f64],
        it: usize,
        rel: f64,
        converged: bool,
    ) -> Result<SolveStats, PoissonError> {
        if self.singular {
            let (plane, par) = (self.plane(), self.par());
            remove_mean(&self.mg.levels[0], p, plane, par, &mut self.partials);
        }
        if converged {
            Ok(SolveStats {
                iterations: it,
                rel_residual: rel,
            })
        } else {
            Err(PoissonError {
                iterations: it,
                rel_residual: rel,
            })
        }
    }

    /// The solve with the kernels of build `isa` (`energy`: stop on the energy norm, else on
    /// the residual).
    #[cfg(test)]
    pub(super) fn solve_isa(
        &mut self,
        isa: Isa,
        rhs: &[f64],
        p: &mut [f64],
        tol: f64,
        max_iter: usize,
        energy: bool,
    ) -> Result<SolveStats, PoissonError> {
        let stop = Stop::new(tol, energy);
        rayon::scope(|_| self.solve_on_pool(isa, rhs, p, stop, max_iter))
    }

    /// As [`Self::solve_isa`] with the unfused reference copy of the solve.
    #[cfg(test)]
    pub(super) fn solve_reference(
        &mut self,
        rhs: &[f64],
        p: &mut [f64],
        tol: f64,
        max_iter: usize,
        energy: bool,
    ) -> Result<SolveStats, PoissonError> {
        let stop = Stop::new(tol, energy);
        rayon::scope(|_| self.solve_on_pool_reference(rhs, p, stop, max_iter))
    }

    /// The solve as it was before the fused kernels (a copy kept for the tests, which check
    /// that [`Self::solve_on_pool`] gives its bits).
    #[cfg(test)]
    fn solve_on_pool_reference(
        &mut self,
        rhs: &[f64],
        p: &mut [f64],
        stop: Stop,
        max_iter: usize,
    ) -> Result<SolveStats, PoissonError> {
        let n = self.grid.cells();
        // The unfused solve stores z in every case.
        self.z.resize(n, 0.0);
        assert!(
            rhs.len() == n && p.len() == n,
            "rhs and p must have grid.cells() entries"
        );
        let plane = self.plane();
        let par = self.par();
        let nz = self.grid.n[2];
        let norm_b = sum_planes(nz, par, &mut self.partials, |k| {
            let b = &rhs[k * plane..(k + 1) * plane];
            [dot(b, b), 0.0]
        })[0]
            .sqrt();
        if norm_b == 0.0 {
            p.iter_mut().for_each(|x| *x = 0.0);
            return Ok(SolveStats {
                iterations: 0,
                rel_residual: 0.0,
            });
        }
        // CG on M p = −rhs with M = −A: residual r = −rhs − M p.
        zero_inactive(&self.mg.levels[0], p);
        let lv = &self.mg.levels[0];
        {
            let p_ref: &[f64] = p;
            map_planes(&mut self.r, plane, par, &mut self.partials, |k, r| {
                apply_plane(lv, p_ref, k, r);
                let b = &rhs[k * plane..(k + 1) * plane];
                for (r, b) in r.iter_mut().zip(b) {
                    *r = -b - *r;
                }
                [0.0; 2]
            });
        }
        zero_inactive(lv, &mut self.r);
        if self.singular {
            remove_mean(lv, &mut self.r, plane, par, &mut self.partials);
        }
        let mut rr = sum_planes(nz, par, &mut self.partials, |k| {
            let r = &self.r[k * plane..(k + 1) * plane];
            [dot(r, r), 0.0]
        })[0];
        let mut rel = rr.sqrt() / norm_b;
        let mut it = 0;
        let (mut rz, mut alpha) = (0.0, 0.0);
        let mut converged = match stop {
            Stop::Residual(tol) => rel <= tol,
            // A warm start can be exact (a repeated right-hand side).
            Stop::Energy(_) => rel == 0.0,
        };
        while !converged && it < max_iter {
            // z = V(r) (f32 inside), then r·z and z·q_{k−1}.
            {
                let (r, b0) = (&self.r, self.mg.rhs_mut());
                let fill = |(b, r): (&mut [f32], &[f64])| {
                    b.iter_mut().zip(r).for_each(|(b, r)| *b = *r as f32)
                };
                if par {
                    use rayon::prelude::*;
                    b0.par_chunks_mut(plane)
                        .zip(r.par_chunks(plane))
                        .for_each(fill);
                } else {
                    b0.chunks_mut(plane).zip(r.chunks(plane)).for_each(fill);
                }
            }
            self.mg.vcycle();
            let (x0, r, q) = (self.mg.result(), &self.r, &self.q);
            let [mut rz_new, mut zq] =
                map_planes(&mut self.z, plane, par, &mut self.partials, |k, z| {
                    let s = k * plane..(k + 1) * plane;
                    z.iter_mut()
                        .zip(&x0[s.clone()])
                        .for_each(|(z, x)| *z = f64::from(*x));
                    [dot(z, &r[s.clone()]), dot(z, &q[s])]
                });
            if self.singular {
                let lv = &self.mg.levels[0];
                remove_mean(lv, &mut self.z, plane, par, &mut self.partials);
                let (r, q, z) = (&self.r, &self.q, &self.z);
                [rz_new, zq] = sum_planes(nz, par, &mut self.partials, |k| {
                    let s = k * plane..(k + 1) * plane;
                    [dot(&z[s.clone()], &r[s.clone()]), dot(&z[s.clone()], &q[s])]
                });
            }
            let beta = if it == 0 { 0.0 } else { -alpha * zq / rz };
            rz = rz_new;
            // d = z + β d, then q = M d and d·q.
            {
                let z = &self.z;
                map_planes(&mut self.d, plane, par, &mut self.partials, |k, d| {
                    let z = &z[k * plane..(k + 1) * plane];
                    for (d, z) in d.iter_mut().zip(z) {
                        *d = z + beta * *d;
                    }
                    [0.0; 2]
                });
            }
            let lv = &self.mg.levels[0];
            let d = &self.d;
            let dq = map_planes(&mut self.q, plane, par, &mut self.partials, |k, q| {
                [apply_plane(lv, d, k, q), 0.0]
            })[0];
            if dq.is_nan() || dq <= 0.0 {
                // Direction of zero or negative curvature: cannot happen for SPD M and an SPD
                // preconditioner except by round-off at convergence; stop with what we have.
                break;
            }
            alpha = rz / dq;
            let (d, q) = (&self.d, &self.q);
            let energy = matches!(stop, Stop::Energy(_));
            let [rr_new, p_rhs] =
                map_planes2(p, &mut self.r, plane, par, &mut self.partials, |k, p, r| {
                    let s = k * plane..(k + 1) * plane;
                    let (d, q) = (&d[s.clone()], &q[s.clone()]);
                    for c in 0..p.len() {
                        p[c] += alpha * d[c];
                        r[c] -= alpha * q[c];
                    }
                    [dot(r, r), if energy { dot(p, &rhs[s]) } else { 0.0 }]
                });
            rr = rr_new;
            rel = rr.sqrt() / norm_b;
            it += 1;
            converged = match stop {
                Stop::Residual(tol) => rel <= tol,
                Stop::Energy(tol) => alpha * rz <= tol * tol * p_rhs.abs(),
            };
        }
        self.finish(p, it, rel, converged)
    }
}

/// Set the inactive cells of v to 0.
fn zero_inactive(lv: &Level, v: &mut [f64]) {
    let irr = &lv.irr;
    for (q, &c) in irr.cell.iter().enumerate() {
        if irr.row64[q][6] <= 0.0 {
            v[c] = 0.0;
        }
    }
}

/// Subtract the mean over the active cells from v (inactive cells hold 0 and keep it).
fn remove_mean(lv: &Level, v: &mut [f64], plane: usize, par: bool, partials: &mut [[f64; 2]]) {
    if lv.active_cells == 0 {
        return;
    }
    let nz = v.len() / plane;
    let s = {
        let v: &[f64] = v;
        sum_planes(nz, par, partials, |k| {
            [v[k * plane..(k + 1) * plane].iter().sum::<f64>(), 0.0]
        })
    };
    let mean = s[0] / lv.active_cells as f64;
    map_planes(v, plane, par, partials, |_, o| {
        o.iter_mut().for_each(|x| *x -= mean);
        [0.0; 2]
    });
    zero_inactive(lv, v);
}

/// When CG stops.
#[derive(Clone, Copy)]
enum Stop {
    /// ‖rhs − A p‖₂ ≤ tol·‖rhs‖₂.
    Residual(f64),
    /// ‖e‖_M ≤ tol·‖p‖_M (estimated, see `Poisson::solve_to_energy`).
    Energy(f64),
}

#[cfg(test)]
impl Stop {
    fn new(tol: f64, energy: bool) -> Self {
        if energy {
            Self::Energy(tol)
        } else {
            Self::Residual(tol)
        }
    }
}
