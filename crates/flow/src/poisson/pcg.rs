//! Preconditioned conjugate gradients for the pressure equation (placeholder preconditioner:
//! diagonal; the multigrid preconditioner replaces it).

use super::{Boundary, PoissonError, PoissonGrid, SolveStats};

/// The pressure solver: owns its work arrays, so `solve` allocates nothing.
pub struct Poisson {
    grid: PoissonGrid,
    /// Face conductances β·area/dist per direction, same layout as the face coefficients.
    cond: [Vec<f64>; 3],
    diag: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    d: Vec<f64>,
    q: Vec<f64>,
}

impl Poisson {
    /// Build the solver for `grid` with face coefficients β (see module docs for layout).
    pub fn new(grid: PoissonGrid, face_coef: [&[f64]; 3]) -> Self {
        let nc = grid.cells();
        let mut s = Self {
            cond: [
                vec![0.0; grid.faces(0)],
                vec![0.0; grid.faces(1)],
                vec![0.0; grid.faces(2)],
            ],
            diag: vec![0.0; nc],
            r: vec![0.0; nc],
            z: vec![0.0; nc],
            d: vec![0.0; nc],
            q: vec![0.0; nc],
            grid,
        };
        s.set_coefficients(face_coef);
        s
    }

    /// The grid this solver was built for.
    pub fn grid(&self) -> &PoissonGrid {
        &self.grid
    }

    /// Replace the face coefficients (the body moved).
    pub fn set_coefficients(&mut self, face_coef: [&[f64]; 3]) {
        let g = &self.grid;
        let [nx, ny, nz] = g.n;
        for d in 0..3 {
            let nd = g.n[d];
            let mut m = g.n;
            m[d] += 1;
            let (a, b) = ((d + 1) % 3, (d + 2) % 3);
            for k in 0..m[2] {
                for j in 0..m[1] {
                    for i in 0..m[0] {
                        let idx = [i, j, k];
                        let f = i + m[0] * (j + m[1] * k);
                        let s = idx[d];
                        let area = g.widths[a][idx[a]] * g.widths[b][idx[b]];
                        let dist = if s == 0 {
                            match g.boundary[d][0] {
                                Boundary::Neumann => f64::INFINITY,
                                Boundary::Dirichlet => 0.5 * g.widths[d][0],
                            }
                        } else if s == nd {
                            match g.boundary[d][1] {
                                Boundary::Neumann => f64::INFINITY,
                                Boundary::Dirichlet => 0.5 * g.widths[d][nd - 1],
                            }
                        } else {
                            0.5 * (g.widths[d][s - 1] + g.widths[d][s])
                        };
                        self.cond[d][f] = face_coef[d][f] * area / dist;
                    }
                }
            }
        }
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let c = i + nx * (j + ny * k);
                    self.diag[c] = self.cond[0][i + (nx + 1) * (j + ny * k)]
                        + self.cond[0][i + 1 + (nx + 1) * (j + ny * k)]
                        + self.cond[1][i + nx * (j + (ny + 1) * k)]
                        + self.cond[1][i + nx * (j + 1 + (ny + 1) * k)]
                        + self.cond[2][c]
                        + self.cond[2][c + nx * ny];
                }
            }
        }
    }

    /// out = A p.
    pub fn apply(&self, p: &[f64], out: &mut [f64]) {
        let [nx, ny, nz] = self.grid.n;
        let cx = &self.cond[0];
        let cy = &self.cond[1];
        let cz = &self.cond[2];
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let c = i + nx * (j + ny * k);
                    let pc = p[c];
                    let fx = i + (nx + 1) * (j + ny * k);
                    let fy = i + nx * (j + (ny + 1) * k);
                    let mut s = -self.diag[c] * pc;
                    if i > 0 {
                        s += cx[fx] * p[c - 1];
                    }
                    if i + 1 < nx {
                        s += cx[fx + 1] * p[c + 1];
                    }
                    if j > 0 {
                        s += cy[fy] * p[c - nx];
                    }
                    if j + 1 < ny {
                        s += cy[fy + nx] * p[c + nx];
                    }
                    if k > 0 {
                        s += cz[c] * p[c - nx * ny];
                    }
                    if k + 1 < nz {
                        s += cz[c + nx * ny] * p[c + nx * ny];
                    }
                    out[c] = s;
                }
            }
        }
    }

    /// Solve A p = rhs to ‖rhs − A p‖ ≤ rel_tol‖rhs‖, starting from the given p.
    pub fn solve(&mut self, rhs: &[f64], p: &mut [f64], rel_tol: f64, max_iter: usize) -> Result<SolveStats, PoissonError> {
        // CG on −A (symmetric positive semi-definite), diagonal preconditioner.
        let singular = self.grid.boundary.iter().flatten().all(|b| *b == Boundary::Neumann);
        let norm_b = dot(rhs, rhs).sqrt();
        if norm_b == 0.0 {
            p.iter_mut().for_each(|x| *x = 0.0);
            return Ok(SolveStats { iterations: 0, rel_residual: 0.0 });
        }
        let mut q = std::mem::take(&mut self.q);
        self.apply(p, &mut q);
        let mut r = std::mem::take(&mut self.r);
        for c in 0..r.len() {
            // r = (−rhs) − (−A p)
            r[c] = if self.diag[c] > 0.0 { q[c] - rhs[c] } else { 0.0 };
        }
        if singular {
            remove_mean(&mut r, &self.diag);
        }
        let mut z = std::mem::take(&mut self.z);
        let mut d = std::mem::take(&mut self.d);
        let precond = |r: &[f64], z: &mut [f64], diag: &[f64]| {
            for c in 0..r.len() {
                z[c] = if diag[c] > 0.0 { r[c] / diag[c] } else { 0.0 };
            }
        };
        precond(&r, &mut z, &self.diag);
        d.copy_from_slice(&z);
        let mut rz = dot(&r, &z);
        let mut it = 0;
        let mut rel = dot(&r, &r).sqrt() / norm_b;
        while rel > rel_tol && it < max_iter {
            self.apply(&d, &mut q);
            q.iter_mut().for_each(|x| *x = -*x);
            let alpha = rz / dot(&d, &q);
            for c in 0..p.len() {
                p[c] += alpha * d[c];
                r[c] -= alpha * q[c];
            }
            rel = dot(&r, &r).sqrt() / norm_b;
            precond(&r, &mut z, &self.diag);
            let rz_new = dot(&r, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            for c in 0..d.len() {
                d[c] = z[c] + beta * d[c];
            }
            it += 1;
        }
        for c in 0..p.len() {
            if self.diag[c] == 0.0 {
                p[c] = 0.0;
            }
        }
        if singular {
            remove_mean(p, &self.diag);
        }
        self.q = q;
        self.r = r;
        self.z = z;
        self.d = d;
        let stats = SolveStats { iterations: it, rel_residual: rel };
        if rel <= rel_tol {
            Ok(stats)
        } else {
            Err(PoissonError { iterations: it, rel_residual: rel })
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn remove_mean(v: &mut [f64], diag: &[f64]) {
    let (mut s, mut n) = (0.0, 0.0);
    for (x, d) in v.iter().zip(diag) {
        if *d > 0.0 {
            s += x;
            n += 1.0;
        }
    }
    if n > 0.0 {
        let m = s / n;
        for (x, d) in v.iter_mut().zip(diag) {
            if *d > 0.0 {
                *x -= m;
            }
        }
    }
}
