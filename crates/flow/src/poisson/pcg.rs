//! Conjugate gradients on M = −A, preconditioned by one multigrid V-cycle per iteration.

use super::level::PAR_MIN_CELLS;
use super::multigrid::Multigrid;
use super::reduce::{self, chunks};
use super::{Boundary, PoissonError, PoissonGrid, SolveStats};
use rayon::prelude::*;

/// The pressure solver: owns its work arrays, so `solve` allocates nothing.
pub struct Poisson {
    grid: PoissonGrid,
    mg: Multigrid,
    active_cells: usize,
    singular: bool,
    r: Vec<f64>,
    z: Vec<f64>,
    d: Vec<f64>,
    q: Vec<f64>,
    partials: Vec<f64>,
}

impl Poisson {
    /// Build the solver for `grid` with face coefficients β (see module docs for layout).
    pub fn new(grid: PoissonGrid, face_coef: [&[f64]; 3]) -> Self {
        let nc = grid.cells();
        let mut s = Self {
            mg: Multigrid::new(&grid),
            active_cells: 0,
            singular: grid
                .boundary
                .iter()
                .flatten()
                .all(|b| *b == Boundary::Neumann),
            r: vec![0.0; nc],
            z: vec![0.0; nc],
            d: vec![0.0; nc],
            q: vec![0.0; nc],
            partials: vec![0.0; chunks(nc)],
            grid,
        };
        s.set_coefficients(face_coef);
        s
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
        for (d, beta) in face_coef.iter().enumerate() {
            assert_eq!(
                beta.len(),
                self.grid.faces(d),
                "face coefficient count, direction {d}"
            );
        }
        self.mg.set_coefficients(face_coef);
        self.active_cells = self.mg.levels[0].diag.iter().filter(|g| **g > 0.0).count();
    }

    /// out = A p.
    pub fn apply(&self, p: &[f64], out: &mut [f64]) {
        let lv = &self.mg.levels[0];
        let plane = lv.n[0] * lv.n[1];
        let body = |(k, o): (usize, &mut [f64])| {
            lv.residual_plane(p, None, k, o);
            o.iter_mut().for_each(|v| *v = -*v);
        };
        if lv.cells() >= PAR_MIN_CELLS {
            out.par_chunks_mut(plane).enumerate().for_each(body);
        } else {
            out.chunks_mut(plane).enumerate().for_each(body);
        }
    }

    /// Cells per multigrid level, finest first (operator complexity = Σ / finest).
    pub fn level_sizes(&self) -> Vec<[usize; 3]> {
        self.mg.levels.iter().map(|lv| lv.n).collect()
    }

    /// Whether cell c has any open face (inactive cells, inside the body, keep p = 0).
    pub fn is_active(&self, cell: usize) -> bool {
        self.mg.levels[0].diag[cell] > 0.0
    }

    /// One multigrid V-cycle: z ≈ (−A)⁻¹ r (the preconditioner; public for benchmarks).
    pub fn vcycle(&mut self, r: &[f64], z: &mut [f64]) {
        self.mg.vcycle(r, z);
    }

    /// (−A) p into `out` (SPD form), parallel over z-planes.
    fn apply_spd(&self, p: &[f64], out: &mut [f64]) {
        let lv = &self.mg.levels[0];
        let plane = lv.n[0] * lv.n[1];
        let body = |(k, o): (usize, &mut [f64])| lv.residual_plane(p, None, k, o);
        if lv.cells() >= PAR_MIN_CELLS {
            out.par_chunks_mut(plane).enumerate().for_each(body);
        } else {
            out.chunks_mut(plane).enumerate().for_each(body);
        }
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
        // Run the whole solve as one job on the rayon pool: its ~40 parallel loops per
        // iteration then spawn from a worker thread (local deque, no allocation) instead
        // of each being injected from outside (rayon's injector queue allocates a block
        // every 63 injected jobs).
        rayon::scope(|_| self.solve_on_pool(rhs, p, rel_tol, max_iter))
    }

    fn solve_on_pool(
        &mut self,
        rhs: &[f64],
        p: &mut [f64],
        rel_tol: f64,
        max_iter: usize,
    ) -> Result<SolveStats, PoissonError> {
        let n = self.grid.cells();
        assert!(
            rhs.len() == n && p.len() == n,
            "rhs and p must have grid.cells() entries"
        );
        let norm_b = reduce::dot(rhs, rhs, &mut self.partials).sqrt();
        if norm_b == 0.0 {
            p.iter_mut().for_each(|x| *x = 0.0);
            return Ok(SolveStats {
                iterations: 0,
                rel_residual: 0.0,
            });
        }
        // CG on M p = −rhs with M = −A: residual r = −rhs − M p.
        let mut r = std::mem::take(&mut self.r);
        let mut z = std::mem::take(&mut self.z);
        let mut d = std::mem::take(&mut self.d);
        let mut q = std::mem::take(&mut self.q);
        let diag = &self.mg.levels[0].diag;
        p.par_chunks_mut(reduce::CHUNK)
            .zip(diag.par_chunks(reduce::CHUNK))
            .for_each(|(p, g)| {
                p.iter_mut().zip(g).for_each(|(x, g)| {
                    if *g == 0.0 {
                        *x = 0.0
                    }
                })
            });
        self.apply_spd(p, &mut q);
        let diag = &self.mg.levels[0].diag;
        r.par_chunks_mut(reduce::CHUNK)
            .zip(q.par_chunks(reduce::CHUNK))
            .zip(rhs.par_chunks(reduce::CHUNK))
            .zip(diag.par_chunks(reduce::CHUNK))
            .for_each(|(((r, q), b), g)| {
                for c in 0..r.len() {
                    r[c] = if g[c] > 0.0 { -b[c] - q[c] } else { 0.0 };
                }
            });
        if self.singular {
            reduce::remove_mean(&mut r, diag, self.active_cells, &mut self.partials);
        }
        let mut rel = reduce::dot(&r, &r, &mut self.partials).sqrt() / norm_b;
        let mut it = 0;
        let mut rz = 0.0;
        while rel > rel_tol && it < max_iter {
            self.mg.vcycle(&r, &mut z);
            if self.singular {
                reduce::remove_mean(
                    &mut z,
                    &self.mg.levels[0].diag,
                    self.active_cells,
                    &mut self.partials,
                );
            }
            let rz_new = reduce::dot(&r, &z, &mut self.partials);
            if it == 0 {
                d.copy_from_slice(&z);
            } else {
                reduce::xpby(&z, rz_new / rz, &mut d);
            }
            rz = rz_new;
            self.apply_spd(&d, &mut q);
            let dq = reduce::dot(&d, &q, &mut self.partials);
            if dq.is_nan() || dq <= 0.0 {
                // Direction of zero or negative curvature: cannot happen for SPD M and an SPD
                // preconditioner except by round-off at convergence; stop with what we have.
                break;
            }
            let alpha = rz / dq;
            rel = reduce::cg_update(alpha, p, &d, &mut r, &q, &mut self.partials).sqrt() / norm_b;
            it += 1;
        }
        if self.singular {
            reduce::remove_mean(
                p,
                &self.mg.levels[0].diag,
                self.active_cells,
                &mut self.partials,
            );
        }
        self.r = r;
        self.z = z;
        self.d = d;
        self.q = q;
        let stats = SolveStats {
            iterations: it,
            rel_residual: rel,
        };
        if rel <= rel_tol {
            Ok(stats)
        } else {
            Err(PoissonError {
                iterations: it,
                rel_residual: rel,
            })
        }
    }
}
