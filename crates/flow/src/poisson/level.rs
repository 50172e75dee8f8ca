//! One level of the multigrid hierarchy: a tensor-product grid, its SPD operator M = −A and
//! the 2:1 agglomeration that builds the next coarser level.
//!
//! **Storage: tensor-product tables plus sparse irregular rows.** Away from the body every
//! face is fully open, so the operator divided by the cell volume V_c is separable:
//! the conductance of the low d-face of cell i per unit volume is
//! `a_lo[d][i] = g_lo[d][i] / w_d[i]` (g = 1/centre distance, 2/w at a Dirichlet face, 0 at a
//! Neumann face), a 1-D table. Only the cells next to a face with a fraction β < 1 (the cut
//! cells, the cells inside the body and, on coarse levels, the cells covering them: O(n²)
//! of n³) carry their own row, stored sparsely. A sweep therefore reads the vectors only,
//! no coefficient arrays: the smoother's memory traffic per cell falls from 7 arrays to 2.
//!
//! Conductance of face f: `cond_f = wet_f / dist_f`, `wet_f = β_f·area_f` on the finest
//! level and, on a coarse level, the sum of the wet areas of the fine faces that make up the
//! coarse face, held as the face's "deficit" Σ(area − wet) over the irregular fine faces
//! (deficits add, so a coarse face is irregular exactly when a fine face under it is).
//! `dist_f` is the coarse level's own centre distance. This is the rediscretisation of the
//! flux with the body's apertures summed; it equals ½ of the Galerkin product PᵀMP for
//! piecewise-constant P on a uniform grid (the factor WaterLily uses as well).

use super::Boundary;

/// Levels with at least this many cells run their loops on rayon; smaller levels run
/// serially (the arithmetic is the same, so the result does not depend on it).
pub(super) const PAR_MIN_CELLS: usize = 16 * 1024;

/// A face fraction within this of 1 counts as fully open (the caller's β·link/δ is 1 up to
/// the rounding of link·(1/link) away from the body; 1e-12 is far below the fractions'
/// own accuracy of 1e-4).
const OPEN: f64 = 1e-12;

/// Row kernels work on stack buffers of this many cells (longer rows go in segments).
pub(super) const ROW: usize = 512;

/// Fine→coarse cell map of one coarsening step, per direction.
#[derive(Default)]
pub(super) struct Coarsening {
    /// Coarse index of each fine cell.
    pub parent: [Vec<usize>; 3],
    /// First fine cell of each coarse cell, plus the fine count at the end.
    pub start: [Vec<usize>; 3],
    /// Along x, the coarse cells grouped into runs of equal ratio, in increasing order: the
    /// grid transfers (transfer.rs) then work on whole runs with contiguous vector loads
    /// instead of looking up `parent[0]` cell by cell.
    pub runs_x: Vec<Run>,
}

/// Coarse cells `coarse..coarse + len` along one direction, covering the fine cells
/// `fine..fine + ratio·len`, `ratio` (1 or 2) consecutive fine cells each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Run {
    pub fine: usize,
    pub coarse: usize,
    pub len: usize,
    pub ratio: usize,
}

/// The runs of one direction's map from its `start` table (first fine cell of each coarse
/// cell, plus the fine count).
fn runs(start: &[usize]) -> Vec<Run> {
    let mut runs: Vec<Run> = Vec::new();
    for (c, w) in start.windows(2).enumerate() {
        let ratio = w[1] - w[0];
        // `coarsen` merges pairs only; the transfers know ratios 1 and 2.
        assert!(
            ratio == 1 || ratio == 2,
            "coarse cell {c} covers {ratio} fine cells"
        );
        match runs.last_mut() {
            Some(r) if r.ratio == ratio => r.len += 1,
            _ => runs.push(Run {
                fine: w[0],
                coarse: c,
                len: 1,
                ratio,
            }),
        }
    }
    runs
}

/// The separable part of the operator per unit volume, per direction and cell index along
/// it: off-diagonal conductances to the low/high neighbour (0 where there is none),
/// diagonal share (Dirichlet faces included) and the width.
#[derive(Clone, Default)]
pub(super) struct Tables<T> {
    pub off_lo: [Vec<T>; 3],
    pub off_hi: [Vec<T>; 3],
    /// Conductances per volume of the low/high faces, boundary faces included.
    pub a_lo: [Vec<T>; 3],
    pub a_hi: [Vec<T>; 3],
    pub diag: [Vec<T>; 3],
    pub width: [Vec<T>; 3],
    pub inv_width: [Vec<T>; 3],
}

/// Row of an irregular cell per unit volume: off-diagonals x−, x+, y−, y+, z−, z+ (0 where
/// there is no neighbour), then the diagonal (0: inactive cell, its value is held at 0).
pub(super) type Row<T> = [T; 7];

/// The cells whose row differs from the tables, sorted by cell index, with the first entry
/// of each z-plane.
#[derive(Clone, Default)]
pub(super) struct Irregular {
    pub cell: Vec<usize>,
    /// (i, j) of each cell (k is its plane): the kernels need them for the neighbours and
    /// the volume, and dividing the index by n_x and n_y per cell cost more than the row
    /// arithmetic of a whole half-sweep segment.
    pub ij: Vec<[u32; 2]>,
    pub row64: Vec<Row<f64>>,
    pub row32: Vec<Row<f32>>,
    /// `plane_start[k]..plane_start[k+1]`: the entries of plane k.
    pub plane_start: Vec<usize>,
}

/// A face with a fraction below 1: direction, linear face index (module layout) and its
/// deficit Σ(area − wet area).
#[derive(Clone, Copy)]
pub(super) struct OpenDeficit {
    pub d: usize,
    pub face: usize,
    pub deficit: f64,
}

pub(super) struct Level {
    pub n: [usize; 3],
    pub widths: [Vec<f64>; 3],
    pub boundary: [[Boundary; 2]; 3],
    pub t64: Tables<f64>,
    pub t32: Tables<f32>,
    pub irr: Irregular,
    /// The faces with a fraction below 1 (to build the next level), sorted by (d, face).
    pub faces: Vec<OpenDeficit>,
    /// Cells with an open face.
    pub active_cells: usize,
}

/// Index of face (i, j, k) normal to d on a grid of n cells.
#[inline(always)]
pub(super) fn face_index(n: [usize; 3], d: usize, idx: [usize; 3]) -> usize {
    let mut m = n;
    m[d] += 1;
    idx[0] + m[0] * (idx[1] + m[1] * idx[2])
}

/// Face position along each axis from a linear face index normal to d.
fn face_position(n: [usize; 3], d: usize, f: usize) -> [usize; 3] {
    let mut m = n;
    m[d] += 1;
    [f % m[0], (f / m[0]) % m[1], f / (m[0] * m[1])]
}

fn tables(widths: &[Vec<f64>; 3], boundary: &[[Boundary; 2]; 3]) -> Tables<f64> {
    let mut t = Tables::<f64>::default();
    for d in 0..3 {
        let w = &widths[d];
        let n = w.len();
        let g_bnd = |s: usize, i: usize| match boundary[d][s] {
            Boundary::Neumann => 0.0,
            Boundary::Dirichlet => 2.0 / w[i],
        };
        for i in 0..n {
            let g_lo = if i == 0 {
                g_bnd(0, 0)
            } else {
                2.0 / (w[i - 1] + w[i])
            };
            let g_hi = if i + 1 == n {
                g_bnd(1, n - 1)
            } else {
                2.0 / (w[i] + w[i + 1])
            };
            let (a_lo, a_hi) = (g_lo / w[i], g_hi / w[i]);
            t.off_lo[d].push(if i == 0 { 0.0 } else { a_lo });
            t.off_hi[d].push(if i + 1 == n { 0.0 } else { a_hi });
            t.a_lo[d].push(a_lo);
            t.a_hi[d].push(a_hi);
            t.diag[d].push(a_lo + a_hi);
            t.width[d].push(w[i]);
            t.inv_width[d].push(1.0 / w[i]);
        }
    }
    t
}

fn to_f32(t: &Tables<f64>) -> Tables<f32> {
    let c = |v: &[Vec<f64>; 3]| v.each_ref().map(|x| x.iter().map(|&y| y as f32).collect());
    Tables {
        off_lo: c(&t.off_lo),
        off_hi: c(&t.off_hi),
        a_lo: c(&t.a_lo),
        a_hi: c(&t.a_hi),
        diag: c(&t.diag),
        width: c(&t.width),
        inv_width: c(&t.inv_width),
    }
}

impl Level {
    /// A level whose faces with fraction < 1 are `faces` (sorted by (d, face)).
    fn build(
        n: [usize; 3],
        widths: [Vec<f64>; 3],
        boundary: [[Boundary; 2]; 3],
        faces: Vec<OpenDeficit>,
    ) -> Self {
        let t64 = tables(&widths, &boundary);
        let t32 = to_f32(&t64);
        let mut lv = Self {
            n,
            widths,
            boundary,
            t64,
            t32,
            irr: Irregular::default(),
            faces,
            active_cells: 0,
        };
        lv.build_rows();
        lv
    }

    /// The finest level from face fractions β (module layout of `poisson`).
    pub fn finest(
        n: [usize; 3],
        widths: [Vec<f64>; 3],
        boundary: [[Boundary; 2]; 3],
        face_coef: [&[f64]; 3],
    ) -> Self {
        let mut faces = Vec::new();
        for d in 0..3 {
            let (a, b) = ((d + 1) % 3, (d + 2) % 3);
            for (f, &beta) in face_coef[d].iter().enumerate() {
                if (beta - 1.0).abs() > OPEN {
                    let idx = face_position(n, d, f);
                    let area = widths[a][idx[a]] * widths[b][idx[b]];
                    faces.push(OpenDeficit {
                        d,
                        face: f,
                        deficit: area * (1.0 - beta),
                    });
                }
            }
        }
        Self::build(n, widths, boundary, faces)
    }

    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Fraction of face f normal to d (1 unless listed).
    fn fraction(&self, d: usize, f: usize) -> f64 {
        match self.faces.binary_search_by(|x| (x.d, x.face).cmp(&(d, f))) {
            Ok(i) => {
                let idx = face_position(self.n, d, f);
                let (a, b) = ((d + 1) % 3, (d + 2) % 3);
                let area = self.widths[a][idx[a]] * self.widths[b][idx[b]];
                // A coarse face's deficit is a sum of fine areas and its own area a product of
                // summed widths: a closed face comes out at ±1e-16 instead of 0, which would
                // leave a cell inside the body with a diagonal of round-off (and an f32 V-cycle
                // dividing by it). Fractions within OPEN of 0 are closed.
                let beta = 1.0 - self.faces[i].deficit / area;
                if beta < OPEN {
                    0.0
                } else {
                    beta
                }
            }
            Err(_) => 1.0,
        }
    }

    /// Rows of the cells next to a face with fraction < 1.
    fn build_rows(&mut self) {
        let n = self.n;
        let mut cells: Vec<usize> = Vec::with_capacity(2 * self.faces.len());
        for f in &self.faces {
            let idx = face_position(n, f.d, f.face);
            let c = idx[0] + n[0] * (idx[1] + n[1] * idx[2]);
            let s = [1, n[0], n[0] * n[1]][f.d];
            if idx[f.d] < n[f.d] {
                cells.push(c);
            }
            if idx[f.d] > 0 {
                cells.push(c - s);
            }
        }
        cells.sort_unstable();
        cells.dedup();
        let t = &self.t64;
        let mut rows = Vec::with_capacity(cells.len());
        for &c in &cells {
            let idx = [c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])];
            let mut row = [0.0; 7];
            for d in 0..3 {
                let i = idx[d];
                // The low face has the cell's own index, the high face the next one.
                let mut hi = idx;
                hi[d] += 1;
                let beta_lo = self.fraction(d, face_index(n, d, idx));
                let beta_hi = self.fraction(d, face_index(n, d, hi));
                row[2 * d] = beta_lo * t.off_lo[d][i];
                row[2 * d + 1] = beta_hi * t.off_hi[d][i];
                row[6] += beta_lo * t.a_lo[d][i] + beta_hi * t.a_hi[d][i];
            }
            rows.push(row);
        }
        let mut plane_start = vec![0; n[2] + 1];
        for &c in &cells {
            plane_start[c / (n[0] * n[1]) + 1] += 1;
        }
        for k in 0..n[2] {
            plane_start[k + 1] += plane_start[k];
        }
        let inactive = rows.iter().filter(|r| r[6] <= 0.0).count();
        self.active_cells = self.cells() - inactive;
        // A level whose n_x or n_y exceeds u32 cannot be allocated (n_x n_y n_z cells of f64).
        let ij = cells
            .iter()
            .map(|&c| [(c % n[0]) as u32, ((c / n[0]) % n[1]) as u32])
            .collect();
        self.irr = Irregular {
            ij,
            row32: rows.iter().map(|r| r.map(|v| v as f32)).collect(),
            row64: rows,
            cell: cells,
            plane_start,
        };
    }

    /// Whether cell c has an open face.
    pub fn is_active(&self, c: usize) -> bool {
        match self.irr.cell.binary_search(&c) {
            Ok(i) => self.irr.row64[i][6] > 0.0,
            Err(_) => true,
        }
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
        map.runs_x = runs(&map.start[0]);
        // Fine face position along d → coarse face position (faces inside a coarse cell
        // vanish).
        let face_map: [Vec<Option<usize>>; 3] = [0, 1, 2].map(|d| {
            let mut m = vec![None; self.n[d] + 1];
            for (sc, &sf) in map.start[d].iter().enumerate() {
                m[sf] = Some(sc);
            }
            m
        });
        let mut faces: Vec<OpenDeficit> = self
            .faces
            .iter()
            .filter_map(|f| {
                let idx = face_position(self.n, f.d, f.face);
                let sd = face_map[f.d][idx[f.d]]?;
                let mut ic = [0; 3];
                for e in 0..3 {
                    ic[e] = if e == f.d { sd } else { map.parent[e][idx[e]] };
                }
                Some(OpenDeficit {
                    d: f.d,
                    face: face_index(n, f.d, ic),
                    deficit: f.deficit,
                })
            })
            .collect();
        // Stable: the fine order within a coarse face fixes the summation order.
        faces.sort_by_key(|f| (f.d, f.face));
        let mut merged: Vec<OpenDeficit> = Vec::with_capacity(faces.len());
        for f in faces {
            match merged.last_mut() {
                Some(m) if m.d == f.d && m.face == f.face => m.deficit += f.deficit,
                _ => merged.push(f),
            }
        }
        Some((Level::build(n, widths, self.boundary, merged), map))
    }

    /// The full row of cell c per unit volume (diagnostics and the coarsest dense matrix).
    pub fn row(&self, c: usize) -> Row<f64> {
        if let Ok(i) = self.irr.cell.binary_search(&c) {
            return self.irr.row64[i];
        }
        let n = self.n;
        let idx = [c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])];
        let t = &self.t64;
        let mut row = [0.0; 7];
        for d in 0..3 {
            row[2 * d] = t.off_lo[d][idx[d]];
            row[2 * d + 1] = t.off_hi[d][idx[d]];
            row[6] += t.diag[d][idx[d]];
        }
        row
    }

    /// Volume of cell c.
    pub fn volume(&self, c: usize) -> f64 {
        let n = self.n;
        let idx = [c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])];
        self.widths[0][idx[0]] * self.widths[1][idx[1]] * self.widths[2][idx[2]]
    }
}
