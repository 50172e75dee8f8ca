//! Geometric multigrid V-cycle for M = −A, used as the preconditioner of CG.
//!
//! Levels by 2:1 agglomeration (`Level::coarsen`), piecewise-constant prolongation P
//! (a coarse value is added to every fine cell it covers), restriction R = Pᵀ (sum of the
//! fine residuals: the equations are in volume-integrated flux form), red-black Gauss–Seidel
//! smoothing in symmetric order, dense Cholesky on the coarsest level. With an SPD coarsest
//! solve and post-smoother = adjoint of pre-smoother, the cycle is an SPD operator.

use super::dense::DenseCholesky;
use super::level::{Coarsening, Level, PAR_MIN_CELLS};
use super::smoother::smooth;
use super::{Boundary, PoissonGrid};
use rayon::prelude::*;

/// Stop coarsening at this many cells; the coarsest level is solved directly.
const COARSEST_MAX_CELLS: usize = 512;

/// A cell pair merges on the step to level l+1 if its merged width is at most
/// `MERGE_SLACK · 2^(l+1) · h_min` (h_min: the smallest fine cell width, all directions).
const MERGE_SLACK: f64 = 1.25;

/// Smoothing sweeps (red+black) before and after the coarse-grid correction.
const SWEEPS: usize = 2;

struct Work {
    x: Vec<f64>,
    b: Vec<f64>,
    r: Vec<f64>,
}

pub(super) struct Multigrid {
    pub levels: Vec<Level>,
    /// `maps[l]`: fine→coarse map from level l to l+1.
    maps: Vec<Coarsening>,
    /// Work arrays per level (level 0 uses only `r`; its x and b are the caller's).
    work: Vec<Work>,
    coarse: DenseCholesky,
    /// Coarsest level: cell index of each dense unknown.
    coarse_cells: Vec<usize>,
    coarse_rhs: Vec<f64>,
    /// All sides Neumann: the operator is singular (constant null space).
    singular: bool,
}

impl Multigrid {
    pub fn new(grid: &PoissonGrid) -> Self {
        let mut levels = vec![Level::new(grid.n, grid.widths.clone(), grid.boundary)];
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
            .enumerate()
            .map(|(l, lv)| {
                let n = if l == 0 { 0 } else { lv.cells() };
                Work {
                    x: vec![0.0; n],
                    b: vec![0.0; n],
                    r: vec![0.0; lv.cells()],
                }
            })
            .collect();
        let nc = levels.last().map_or(0, Level::cells);
        let singular = grid
            .boundary
            .iter()
            .flatten()
            .all(|b| *b == Boundary::Neumann);
        Self {
            levels,
            maps,
            work,
            coarse: DenseCholesky::with_capacity(nc),
            coarse_cells: Vec::with_capacity(nc),
            coarse_rhs: vec![0.0; nc],
            singular,
        }
    }

    /// Build all levels' conductances from the fine face coefficients β and factor the
    /// coarsest level.
    pub fn set_coefficients(&mut self, face_coef: [&[f64]; 3]) {
        self.levels[0].set_wet_areas(face_coef);
        for l in 1..self.levels.len() {
            let (fine, coarse) = self.levels.split_at_mut(l);
            coarse[0].sum_wet_areas(&fine[l - 1], &self.maps[l - 1]);
        }
        for lv in &mut self.levels {
            lv.finish();
        }
        self.factor_coarsest();
    }

    fn factor_coarsest(&mut self) {
        let lv = self.levels.last().expect("at least one level");
        let [nx, ny, nz] = lv.n;
        self.coarse_cells.clear();
        // Dense index of each coarse cell (usize::MAX: inactive).
        let mut index = vec![usize::MAX; lv.cells()];
        for (c, slot) in index.iter_mut().enumerate() {
            if lv.diag[c] > 0.0 {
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
                    a[r * m + r] = lv.diag[c];
                    dsum += lv.diag[c];
                    let fx = i + (nx + 1) * (j + ny * k);
                    let fy = i + nx * (j + (ny + 1) * k);
                    let mut couple = |nb: usize, g: f64| {
                        let s = index[nb];
                        if s != usize::MAX {
                            a[r * m + s] -= g;
                        }
                    };
                    if i > 0 {
                        couple(c - 1, lv.cond[0][fx]);
                    }
                    if i + 1 < nx {
                        couple(c + 1, lv.cond[0][fx + 1]);
                    }
                    if j > 0 {
                        couple(c - nx, lv.cond[1][fy]);
                    }
                    if j + 1 < ny {
                        couple(c + nx, lv.cond[1][fy + nx]);
                    }
                    if k > 0 {
                        couple(c - nx * ny, lv.cond[2][c]);
                    }
                    if k + 1 < nz {
                        couple(c + nx * ny, lv.cond[2][c + nx * ny]);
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

    /// z ≈ M⁻¹ r by one V-cycle (z is overwritten).
    pub fn vcycle(&mut self, r: &[f64], z: &mut [f64]) {
        self.cycle(0, r, z);
    }

    /// V-cycle on level l for M_l x = b, from x = 0.
    fn cycle(&mut self, l: usize, b: &[f64], x: &mut [f64]) {
        if l + 1 == self.levels.len() {
            self.solve_coarsest(b, x);
            return;
        }
        let lv = &self.levels[l];
        fill_zero(x);
        smooth(lv, x, b, SWEEPS, true);
        // Residual, restricted into the coarse right-hand side.
        let r = &mut self.work[l].r;
        let plane = lv.n[0] * lv.n[1];
        let body = |(k, out): (usize, &mut [f64])| lv.residual_plane(x, Some(b), k, out);
        if lv.cells() >= PAR_MIN_CELLS {
            r.par_chunks_mut(plane).enumerate().for_each(body);
        } else {
            r.chunks_mut(plane).enumerate().for_each(body);
        }
        // Taking the Vecs out (and back) moves pointers only; nothing is allocated.
        let mut bc = std::mem::take(&mut self.work[l + 1].b);
        let mut xc = std::mem::take(&mut self.work[l + 1].x);
        let (nf, nc, map) = (lv.n, self.levels[l + 1].n, &self.maps[l]);
        let par_c = self.levels[l + 1].cells() >= PAR_MIN_CELLS;
        restrict(nf, nc, map, &self.work[l].r, &mut bc, par_c);
        self.cycle(l + 1, &bc, &mut xc);
        let lv = &self.levels[l];
        prolong_add(nf, nc, &self.maps[l], &xc, x, lv.cells() >= PAR_MIN_CELLS);
        smooth(lv, x, b, SWEEPS, false);
        self.work[l + 1].b = bc;
        self.work[l + 1].x = xc;
    }

    fn solve_coarsest(&mut self, b: &[f64], x: &mut [f64]) {
        let m = self.coarse_cells.len();
        for (q, &c) in self.coarse_cells.iter().enumerate() {
            self.coarse_rhs[q] = b[c];
        }
        if self.singular && m > 0 {
            // Project onto the range of M (zero sum), the same in exact arithmetic.
            let mean = self.coarse_rhs[..m].iter().sum::<f64>() / m as f64;
            self.coarse_rhs[..m].iter_mut().for_each(|v| *v -= mean);
        }
        self.coarse.solve(&mut self.coarse_rhs[..m]);
        fill_zero(x);
        for (q, &c) in self.coarse_cells.iter().enumerate() {
            x[c] = self.coarse_rhs[q];
        }
    }
}

fn fill_zero(x: &mut [f64]) {
    x.iter_mut().for_each(|v| *v = 0.0);
}

/// Coarse b = Σ of fine r over the fine cells each coarse cell covers (fixed order).
fn restrict(nf: [usize; 3], nc: [usize; 3], map: &Coarsening, r: &[f64], b: &mut [f64], par: bool) {
    let st = &map.start;
    let body = |(kc, bp): (usize, &mut [f64])| {
        for jc in 0..nc[1] {
            for ic in 0..nc[0] {
                let mut s = 0.0;
                for kf in st[2][kc]..st[2][kc + 1] {
                    for jf in st[1][jc]..st[1][jc + 1] {
                        let row = nf[0] * (jf + nf[1] * kf);
                        for i_f in st[0][ic]..st[0][ic + 1] {
                            s += r[i_f + row];
                        }
                    }
                }
                bp[ic + nc[0] * jc] = s;
            }
        }
    };
    let plane = nc[0] * nc[1];
    if par {
        b.par_chunks_mut(plane).enumerate().for_each(body);
    } else {
        b.chunks_mut(plane).enumerate().for_each(body);
    }
}

/// Fine x += coarse x of the covering coarse cell.
fn prolong_add(
    nf: [usize; 3],
    nc: [usize; 3],
    map: &Coarsening,
    xc: &[f64],
    x: &mut [f64],
    par: bool,
) {
    let pa = &map.parent;
    let body = |(kf, xp): (usize, &mut [f64])| {
        let kc = pa[2][kf];
        for jf in 0..nf[1] {
            let row = nc[0] * (pa[1][jf] + nc[1] * kc);
            for i_f in 0..nf[0] {
                xp[i_f + nf[0] * jf] += xc[row + pa[0][i_f]];
            }
        }
    };
    let plane = nf[0] * nf[1];
    if par {
        x.par_chunks_mut(plane).enumerate().for_each(body);
    } else {
        x.chunks_mut(plane).enumerate().for_each(body);
    }
}
