//! One level of the multigrid hierarchy: a tensor-product grid with face conductances, the
//! SPD operator M = −A on it, and the 2:1 agglomeration that builds the next coarser level.
//!
//! Conductance of face f: `cond_f = wet_area_f / dist_f`, with `wet_area_f = β_f·area_f` on
//! the finest level and, on a coarse level, the sum of the wet areas of the fine faces that
//! make up the coarse face. `dist_f` is the coarse level's own centre-to-centre distance
//! (half the cell width at a Dirichlet face; Neumann faces get 0). This is the
//! rediscretisation of the flux with the body's apertures summed, so a coarse level "sees"
//! the body through its face areas, and it equals ½ of the Galerkin product PᵀMP for
//! piecewise-constant P on a uniform grid (the factor WaterLily uses as well).

use super::Boundary;

/// Cells with at least this many unknowns run their loops on rayon; smaller levels run
/// serially (the arithmetic is the same, so the result does not depend on it).
pub(super) const PAR_MIN_CELLS: usize = 16 * 1024;

/// Fine→coarse cell map of one coarsening step, per direction.
#[derive(Default)]
pub(super) struct Coarsening {
    /// Coarse index of each fine cell.
    pub parent: [Vec<usize>; 3],
    /// First fine cell of each coarse cell, plus the fine count at the end.
    pub start: [Vec<usize>; 3],
}

pub(super) struct Level {
    pub n: [usize; 3],
    pub widths: [Vec<f64>; 3],
    pub boundary: [[Boundary; 2]; 3],
    /// Face conductances per direction (module layout of `poisson`).
    pub cond: [Vec<f64>; 3],
    /// Σ of the six face conductances of each cell (Dirichlet faces included).
    pub diag: Vec<f64>,
    /// 1/diag, 0 for inactive cells (diag = 0).
    pub inv_diag: Vec<f64>,
}

/// Index of face (i, j, k) normal to d on a grid of n cells.
#[inline(always)]
pub(super) fn face_index(n: [usize; 3], d: usize, idx: [usize; 3]) -> usize {
    let mut m = n;
    m[d] += 1;
    idx[0] + m[0] * (idx[1] + m[1] * idx[2])
}

impl Level {
    pub fn new(n: [usize; 3], widths: [Vec<f64>; 3], boundary: [[Boundary; 2]; 3]) -> Self {
        let nc = n[0] * n[1] * n[2];
        let faces = |d: usize| {
            let mut m = n;
            m[d] += 1;
            m[0] * m[1] * m[2]
        };
        Self {
            cond: [
                vec![0.0; faces(0)],
                vec![0.0; faces(1)],
                vec![0.0; faces(2)],
            ],
            diag: vec![0.0; nc],
            inv_diag: vec![0.0; nc],
            n,
            widths,
            boundary,
        }
    }

    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// The next coarser level and the fine→coarse map, or None if no cell pair merges.
    ///
    /// Along each direction, neighbouring cells are merged in pairs (greedy from the low
    /// side) where the merged width stays ≤ `max_width`; wider cells are kept as they are.
    /// On a stretched grid this coarsens the small core cells first and leaves the long
    /// stretched cells alone until the coarse cells catch up: in the stretched region the
    /// long direction is the weakly coupled one, where point smoothing does not smooth the
    /// error, so it must not be coarsened there (semi-coarsening, done cell by cell on the
    /// tensor-product grid). The coarse grids become more isotropic with every level.
    pub fn coarsen(&self, max_width: f64) -> Option<(Level, Coarsening)> {
        let mut map = Coarsening::default();
        let mut widths: [Vec<f64>; 3] = Default::default();
        let mut n = [0; 3];
        for d in 0..3 {
            let w = &self.widths[d];
            let (parent, start, wc) = (&mut map.parent[d], &mut map.start[d], &mut widths[d]);
            let mut i = 0;
            while i < w.len() {
                start.push(i);
                let pair = i + 1 < w.len() && w[i] + w[i + 1] <= max_width;
                let m = if pair { 2 } else { 1 };
                wc.push(w[i..i + m].iter().sum());
                for _ in 0..m {
                    parent.push(wc.len() - 1);
                }
                i += m;
            }
            start.push(w.len());
            n[d] = wc.len();
        }
        if n == self.n {
            return None;
        }
        Some((Level::new(n, widths, self.boundary), map))
    }

    /// Finest level: wet areas β·area into `cond` (turned into conductances by `finish`).
    pub fn set_wet_areas(&mut self, face_coef: [&[f64]; 3]) {
        for d in 0..3 {
            let (a, b) = ((d + 1) % 3, (d + 2) % 3);
            let mut m = self.n;
            m[d] += 1;
            for k in 0..m[2] {
                for j in 0..m[1] {
                    for i in 0..m[0] {
                        let idx = [i, j, k];
                        let f = face_index(self.n, d, idx);
                        let area = self.widths[a][idx[a]] * self.widths[b][idx[b]];
                        self.cond[d][f] = face_coef[d][f] * area;
                    }
                }
            }
        }
    }

    /// Coarse level: wet area of each coarse face = Σ wet areas of the fine faces covering it
    /// (`fine.cond` must still hold wet areas).
    pub fn sum_wet_areas(&mut self, fine: &Level, map: &Coarsening) {
        let nf = fine.n;
        for d in 0..3 {
            let mut m = self.n;
            m[d] += 1;
            for k in 0..m[2] {
                for j in 0..m[1] {
                    for i in 0..m[0] {
                        let idx = [i, j, k];
                        // Fine index ranges covering this coarse face: along d the one fine
                        // face at the coarse face's position, across d the merged cells.
                        let mut lo = [0usize; 3];
                        let mut hi = [0usize; 3];
                        for e in 0..3 {
                            if e == d {
                                lo[e] = map.start[e][idx[e]];
                                hi[e] = lo[e] + 1;
                            } else {
                                lo[e] = map.start[e][idx[e]];
                                hi[e] = map.start[e][idx[e] + 1];
                            }
                        }
                        let mut s = 0.0;
                        for kk in lo[2]..hi[2] {
                            for jj in lo[1]..hi[1] {
                                for ii in lo[0]..hi[0] {
                                    s += fine.cond[d][face_index(nf, d, [ii, jj, kk])];
                                }
                            }
                        }
                        self.cond[d][face_index(self.n, d, idx)] = s;
                    }
                }
            }
        }
    }

    /// Turn wet areas into conductances (divide by this level's centre distance) and build
    /// the diagonal.
    pub fn finish(&mut self) {
        for d in 0..3 {
            let nd = self.n[d];
            let mut m = self.n;
            m[d] += 1;
            let w = &self.widths[d];
            // 1/dist for each face position s along d.
            let inv_dist = |s: usize| -> f64 {
                if s == 0 {
                    match self.boundary[d][0] {
                        Boundary::Neumann => 0.0,
                        Boundary::Dirichlet => 2.0 / w[0],
                    }
                } else if s == nd {
                    match self.boundary[d][1] {
                        Boundary::Neumann => 0.0,
                        Boundary::Dirichlet => 2.0 / w[nd - 1],
                    }
                } else {
                    2.0 / (w[s - 1] + w[s])
                }
            };
            for k in 0..m[2] {
                for j in 0..m[1] {
                    for i in 0..m[0] {
                        let idx = [i, j, k];
                        let f = face_index(self.n, d, idx);
                        self.cond[d][f] *= inv_dist(idx[d]);
                    }
                }
            }
        }
        let [nx, ny, nz] = self.n;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let c = i + nx * (j + ny * k);
                    let fx = i + (nx + 1) * (j + ny * k);
                    let fy = i + nx * (j + (ny + 1) * k);
                    let dg = self.cond[0][fx]
                        + self.cond[0][fx + 1]
                        + self.cond[1][fy]
                        + self.cond[1][fy + nx]
                        + self.cond[2][c]
                        + self.cond[2][c + nx * ny];
                    self.diag[c] = dg;
                    self.inv_diag[c] = if dg > 0.0 { 1.0 / dg } else { 0.0 };
                }
            }
        }
        // Boundary faces are now in the diagonal; zero them so `offdiag_sum` can read a
        // missing neighbour times 0. (`set_wet_areas` rewrites them on the next update.)
        for d in 0..3 {
            let mut m = self.n;
            m[d] += 1;
            for k in 0..m[2] {
                for j in 0..m[1] {
                    for i in 0..m[0] {
                        let idx = [i, j, k];
                        if idx[d] == 0 || idx[d] == self.n[d] {
                            self.cond[d][face_index(self.n, d, idx)] = 0.0;
                        }
                    }
                }
            }
        }
    }

    /// Σ over interior faces of cond·x_nb for cell (i, j, k) = c.
    ///
    /// # Safety
    /// `x` must point to `self.cells()` readable values.
    #[inline(always)]
    pub unsafe fn offdiag_sum(&self, x: *const f64, i: usize, j: usize, k: usize, c: usize) -> f64 {
        let [nx, ny, nz] = self.n;
        let fx = i + (nx + 1) * (j + ny * k);
        let fy = i + nx * (j + (ny + 1) * k);
        let (cx, cy, cz) = (&self.cond[0], &self.cond[1], &self.cond[2]);
        let plane = nx * ny;
        // Boundary faces carry cond = 0 (see `finish`), so a missing neighbour is replaced
        // by the cell itself times 0: no branches in the hot loop.
        let oim = (i > 0) as usize;
        let oip = (i + 1 < nx) as usize;
        let ojm = nx * (j > 0) as usize;
        let ojp = nx * (j + 1 < ny) as usize;
        let okm = plane * (k > 0) as usize;
        let okp = plane * (k + 1 < nz) as usize;
        cx[fx] * *x.add(c - oim)
            + cx[fx + 1] * *x.add(c + oip)
            + cy[fy] * *x.add(c - ojm)
            + cy[fy + nx] * *x.add(c + ojp)
            + cz[c] * *x.add(c - okm)
            + cz[c + plane] * *x.add(c + okp)
    }

    /// One z-plane of out = b − M x (b = None: out = M x).
    pub fn residual_plane(&self, x: &[f64], b: Option<&[f64]>, k: usize, out_plane: &mut [f64]) {
        let [nx, ny, _] = self.n;
        assert!(x.len() == self.cells() && out_plane.len() == nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let c = i + nx * (j + ny * k);
                // SAFETY: x has self.cells() values (asserted above).
                let s = unsafe { self.offdiag_sum(x.as_ptr(), i, j, k, c) };
                let mx = self.diag[c] * x[c] - s;
                out_plane[i + nx * j] = match b {
                    Some(b) => {
                        if self.diag[c] > 0.0 {
                            b[c] - mx
                        } else {
                            0.0
                        }
                    }
                    None => mx,
                };
            }
        }
    }
}
