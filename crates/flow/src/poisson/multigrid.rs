//! Geometric multigrid V-cycle for M = −A, used as the preconditioner of CG, in single
//! precision (CG stays in double: the preconditioner only has to approximate M⁻¹, which a
//! V-cycle does to ~0.1, far coarser than f32's 1e-7; halving the bytes halves the
//! V-cycle's memory traffic).
//!
//! Levels by 2:1 agglomeration (`Level::coarsen`), piecewise-constant prolongation P
//! (a coarse value is added to every fine cell it covers), restriction R = Pᵀ (sum of the
//! fine residuals: the equations are in volume-integrated flux form) fused with the residual,
//! red-black Gauss–Seidel smoothing in symmetric order, dense Cholesky (f64) on the coarsest
//! level. With an SPD coarsest solve and post-smoother = adjoint of pre-smoother, the cycle
//! is an SPD operator up to the f32 rounding (CG therefore uses the flexible β, pcg.rs).

use super::dense::DenseCholesky;
use super::level::{Coarsening, Level, PAR_MIN_CELLS};
use super::smoother::smooth;
use super::transfer::{prolong_add, residual_restrict};
use super::{Boundary, PoissonGrid};
use rayon::prelude::*;

/// Stop coarsening at this many cells; the coarsest level is solved directly.
const COARSEST_MAX_CELLS: usize = 512;

/// A cell pair merges on the step to level l+1 if its merged width is at most
/// `MERGE_SLACK · 2^(l+1) · h_min` (h_min: the smallest fine cell width, all directions).
const MERGE_SLACK: f64 = 1.25;

/// Smoothing sweeps (red+black) before and after the coarse-grid correction.
pub(super) const SWEEPS: usize = 2;

struct Work {
    x: Vec<f32>,
    b: Vec<f32>,
}

pub(super) struct Multigrid {
    pub levels: Vec<Level>,
    /// `maps[l]`: fine→coarse map from level l to l+1.
    maps: Vec<Coarsening>,
    /// Work arrays per level (level 0's b is the f32 copy of CG's residual, its x the
    /// f32 result).
    work: Vec<Work>,
    coarse: DenseCholesky,
    /// Coarsest level: cell index of each dense unknown.
    coarse_cells: Vec<usize>,
    coarse_rhs: Vec<f64>,
    /// All sides Neumann: the operator is singular (constant null space).
    singular: bool,
}

impl Multigrid {
    /// Build every level from the fine face fractions β and factor the coarsest.
    pub fn new(grid: &PoissonGrid, face_coef: [&[f64]; 3]) -> Self {
        let mut levels = vec![Level::finest(
            grid.n,
            grid.widths.clone(),
            grid.boundary,
            face_coef,
        )];
        let mut maps = Vec::new();
        let h_min = grid
            .widths
            .iter()
            .flatten()
            .fold(f64::INFINITY, |a, b| a.min(*b));
        let mut max_width = MERGE_SLACK * 2.0 * h_min;
        while levels.last().map_or(0, Level::cells) > COARSEST_MAX_CELLS {
            match levels.last().and_then(|lv| lv.coarsen(max_width)) {
                Some((lv, map)) => {
                    levels.push(lv);
                    maps.push(map);
                }
                None => break,
            }
            max_width *= 2.0;
        }
        let work = levels
            .iter()
            .map(|lv| Work {
                x: vec![0.0; lv.cells()],
                b: vec![0.0; lv.cells()],
            })
            .collect();
        let nc = levels.last().map_or(0, Level::cells);
        let singular = grid
            .boundary
            .iter()
            .flatten()
            .all(|b| *b == Boundary::Neumann);
        let mut mg = Self {
            levels,
            maps,
            work,
            coarse: DenseCholesky::with_capacity(nc),
            coarse_cells: Vec::with_capacity(nc),
            coarse_rhs: vec![0.0; nc],
            singular,
        };
        mg.factor_coarsest();
        mg
    }

    fn factor_coarsest(&mut self) {
        let lv = self.levels.last().expect("at least one level");
        let [nx, ny, nz] = lv.n;
        self.coarse_cells.clear();
        // Dense index of each coarse cell (usize::MAX: inactive).
        let mut index = vec![usize::MAX; lv.cells()];
        let rows: Vec<_> = (0..lv.cells()).map(|c| (lv.row(c), lv.volume(c))).collect();
        for (c, slot) in index.iter_mut().enumerate() {
            if rows[c].0[6] > 0.0 {
                *slot = self.coarse_cells.len();
                self.coarse_cells.push(c);
            }
        }
        let m = self.coarse_cells.len();
        let a = self.coarse.matrix_mut(m);
        let mut dsum = 0.0;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let c = i + nx * (j + ny * k);
                    let r = index[c];
                    if r == usize::MAX {
                        continue;
                    }
                    // Volume-integrated row: V·(diag, −off).
                    let (row, vol) = rows[c];
                    a[r * m + r] = vol * row[6];
                    dsum += vol * row[6];
                    let mut couple = |nb: usize, g: f64| {
                        let s = index[nb];
                        if s != usize::MAX {
                            a[r * m + s] -= vol * g;
                        }
                    };
                    if i > 0 {
                        couple(c - 1, row[0]);
                    }
                    if i + 1 < nx {
                        couple(c + 1, row[1]);
                    }
                    if j > 0 {
                        couple(c - nx, row[2]);
                    }
                    if j + 1 < ny {
                        couple(c + nx, row[3]);
                    }
                    if k > 0 {
                        couple(c - nx * ny, row[4]);
                    }
                    if k + 1 < nz {
                        couple(c + nx * ny, row[5]);
                    }
                }
            }
        }
        if self.singular && m > 0 {
            // M + α eeᵀ is SPD and, for a right-hand side with zero sum, gives the solution
            // of M x = b with zero sum (eᵀ(M x) = 0 forces eᵀx = 0).
            let alpha = dsum / (m * m) as f64;
            a.iter_mut().for_each(|v| *v += alpha);
        }
        self.coarse.factor(m);
    }

    /// The finest level's right-hand side (to be filled by the caller before `vcycle`).
    pub fn rhs_mut(&mut self) -> &mut [f32] {
        &mut self.work[0].b
    }

    /// The finest level's result of the last `vcycle`.
    pub fn result(&self) -> &[f32] {
        &self.work[0].x
    }

    /// x₀ ≈ M⁻¹ b₀ by one V-cycle on the finest level's work arrays.
    pub fn vcycle(&mut self) {
        self.cycle(0);
    }

    /// V-cycle on level l for M_l x = b (work arrays of level l), from x = 0.
    fn cycle(&mut self, l: usize) {
        let mut x = std::mem::take(&mut self.work[l].x);
        let b = std::mem::take(&mut self.work[l].b);
        if l + 1 == self.levels.len() {
            self.solve_coarsest(&b, &mut x);
        } else {
            let lv = &self.levels[l];
            smooth(lv, &mut x, &b, SWEEPS, true);
            // Taking the Vecs out (and back) moves pointers only; nothing is allocated.
            let mut bc = std::mem::take(&mut self.work[l + 1].b);
            let nc = self.levels[l + 1].n;
            let par_c = self.levels[l + 1].cells() >= PAR_MIN_CELLS;
            residual_restrict(lv, nc, &self.maps[l], &x, &b, &mut bc, par_c);
            self.work[l + 1].b = bc;
            self.cycle(l + 1);
            let lv = &self.levels[l];
            let par = lv.cells() >= PAR_MIN_CELLS;
            prolong_add(lv.n, nc, &self.maps[l], &self.work[l + 1].x, &mut x, par);
            smooth(lv, &mut x, &b, SWEEPS, false);
        }
        self.work[l].x = x;
        self.work[l].b = b;
    }

    fn solve_coarsest(&mut self, b: &[f32], x: &mut [f32]) {
        let m = self.coarse_cells.len();
        for (q, &c) in self.coarse_cells.iter().enumerate() {
            self.coarse_rhs[q] = f64::from(b[c]);
        }
        if self.singular && m > 0 {
            // Project onto the range of M (zero sum), the same in exact arithmetic.
            let mean = self.coarse_rhs[..m].iter().sum::<f64>() / m as f64;
            self.coarse_rhs[..m].iter_mut().for_each(|v| *v -= mean);
        }
        self.coarse.solve(&mut self.coarse_rhs[..m]);
        let fill = |v: &mut f32| *v = 0.0;
        if x.len() >= PAR_MIN_CELLS {
            x.par_iter_mut().for_each(fill);
        } else {
            x.iter_mut().for_each(fill);
        }
        for (q, &c) in self.coarse_cells.iter().enumerate() {
            x[c] = self.coarse_rhs[q] as f32;
        }
    }
}
