//! Dense Cholesky factorisation for the coarsest multigrid level (a few hundred unknowns).

/// L·Lᵀ factor of an SPD matrix, stored row-major in a buffer allocated once.
pub(super) struct DenseCholesky {
    n: usize,
    l: Vec<f64>,
    work: Vec<f64>,
}

impl DenseCholesky {
    pub fn with_capacity(n_max: usize) -> Self {
        Self {
            n: 0,
            l: vec![0.0; n_max * n_max],
            work: vec![0.0; n_max],
        }
    }

    /// Factor the n×n matrix given row-major in `self.matrix_mut(n)` (lower triangle used).
    /// A pivot below `1e-13·max diagonal` (an unknown in a component with no Dirichlet
    /// face) is replaced by the diagonal itself, which leaves that unknown smoothed but
    /// never divides by ~0.
    pub fn factor(&mut self, n: usize) {
        self.n = n;
        let l = &mut self.l[..n * n];
        let dmax = (0..n).map(|i| l[i * n + i]).fold(0.0, f64::max);
        for j in 0..n {
            let mut djj = l[j * n + j];
            for p in 0..j {
                djj -= l[j * n + p] * l[j * n + p];
            }
            if djj <= 1e-13 * dmax {
                djj = l[j * n + j].max(f64::MIN_POSITIVE);
            }
            let ljj = djj.sqrt();
            l[j * n + j] = ljj;
            for i in j + 1..n {
                let mut s = l[i * n + j];
                for p in 0..j {
                    s -= l[i * n + p] * l[j * n + p];
                }
                l[i * n + j] = s / ljj;
            }
        }
    }

    /// The matrix buffer for an n×n system (zeroed), to be filled before `factor`.
    pub fn matrix_mut(&mut self, n: usize) -> &mut [f64] {
        let m = &mut self.l[..n * n];
        m.iter_mut().for_each(|v| *v = 0.0);
        m
    }

    /// Solve in place: b ← (L Lᵀ)⁻¹ b.
    pub fn solve(&mut self, b: &mut [f64]) {
        let n = self.n;
        let l = &self.l[..n * n];
        let y = &mut self.work[..n];
        for i in 0..n {
            let mut s = b[i];
            for p in 0..i {
                s -= l[i * n + p] * y[p];
            }
            y[i] = s / l[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = y[i];
            for p in i + 1..n {
                s -= l[p * n + i] * b[p];
            }
            b[i] = s / l[i * n + i];
        }
    }
}
