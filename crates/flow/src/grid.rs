//! Tensor-product stretched MAC grid: uniform cells h in a box around the pivot, geometric
//! stretching beyond it out to the far field, optional mirror planes through the pivot.
//!
//! Coordinates are body-frame metres. Every field is stored on one padded index space with
//! [`PAD`] ghost layers on each side (and one extra slot on the high side, so that the faces
//! `0..=n` of a direction fit): padded index `ip = i + PAD` for cell `i` or face `i` (face i lies
//! between cells i−1 and i).

use crate::poisson::{Boundary, PoissonGrid};
use crate::GridSpec;
use casefile::FieldError;

/// Ghost layers on each side (the upwind-biased convection stencil reaches two cells).
pub const PAD: usize = 2;

/// What bounds the domain on one side of one direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// Mirror plane: zero normal velocity, mirrored tangential velocity, Neumann pressure.
    Symmetry,
    /// Still fluid: u = 0 outside, p = 0 on the boundary face (Dirichlet).
    FarField,
}

/// The grid and its padded coordinate tables.
#[derive(Clone, Debug)]
pub struct Grid {
    /// Cells per direction.
    pub n: [usize; 3],
    /// Padded extents (`n + 2·PAD + 1`).
    pub dim: [usize; 3],
    /// Strides of the padded index space.
    pub stride: [usize; 3],
    /// Length of one padded field.
    pub len: usize,
    /// Edge (face) coordinates at padded index ip, ghosts mirrored.
    pub edge: [Vec<f64>; 3],
    /// Cell widths at padded index ip.
    pub width: [Vec<f64>; 3],
    /// Cell-centre coordinates at padded index ip.
    pub centre: [Vec<f64>; 3],
    /// Distance between the cell centres either side of face ip (half a width at a boundary
    /// face, as in the Poisson operator's Dirichlet condition).
    pub link: [Vec<f64>; 3],
    /// Boundary kind, `[d][0]` low side, `[d][1]` high side.
    pub side: [[Side; 2]; 3],
}

/// Cell edges along each axis and the boundary kind at each end ([`Grid::edges`]).
pub type Edges = ([Vec<f64>; 3], [[Side; 2]; 3]);

impl Grid {
    /// Grid from the case's [`GridSpec`], centred on `pivot`.
    pub fn from_spec(spec: &GridSpec, pivot: [f64; 3]) -> Result<Self, FieldError> {
        let (edges, side) = Self::edges(spec, pivot)?;
        Ok(Self::from_edges(edges, side))
    }

    /// The cell edges along each axis and the boundary kinds of [`Grid::from_spec`], without
    /// the grid's arrays: what a size estimate needs (a few kB even for a large grid).
    pub fn edges(spec: &GridSpec, pivot: [f64; 3]) -> Result<Edges, FieldError> {
        spec.validate()?;
        let mut edges: [Vec<f64>; 3] = Default::default();
        let mut side = [[Side::FarField; 2]; 3];
        for d in 0..3 {
            let n_uniform = (spec.uniform_half_size[d] / spec.h - 1e-9).ceil().max(1.0) as usize;
            let box_edge = n_uniform as f64 * spec.h;
            if spec.far_field <= box_edge * (1.0 + 1e-12) {
                return Err(FieldError::new(
                    "grid.far_field",
                    format!(
                        "must lie beyond the uniform box ({box_edge} m from the pivot in direction {d}), got {}",
                        spec.far_field
                    ),
                ));
            }
            if !spec.refine.is_empty() {
                let lo = if spec.symmetry[d] {
                    side[d][0] = Side::Symmetry;
                    pivot[d]
                } else {
                    pivot[d] - spec.far_field
                };
                edges[d] = graded_edges(spec, d, pivot[d], box_edge, lo)?;
                continue;
            }
            // Half-line from the pivot outwards: uniform cells, then geometric growth.
            let mut half = vec![0.0];
            for m in 1..=n_uniform {
                half.push(m as f64 * spec.h);
            }
            let mut w = spec.h;
            while *half.last().unwrap_or(&0.0) < spec.far_field * (1.0 - 1e-12) {
                w *= spec.stretch;
                let last = *half.last().unwrap_or(&0.0);
                half.push(last + w);
            }
            let e: Vec<f64> = if spec.symmetry[d] {
                side[d][0] = Side::Symmetry;
                half.iter().map(|x| pivot[d] + x).collect()
            } else {
                let mut e: Vec<f64> = half.iter().rev().map(|x| pivot[d] - x).collect();
                e.extend(half.iter().skip(1).map(|x| pivot[d] + x));
                e
            };
            edges[d] = e;
        }
        Ok((edges, side))
    }

    /// Grid from explicit edge coordinates (`n + 1` per direction) and boundary kinds.
    pub fn from_edges(edges: [Vec<f64>; 3], side: [[Side; 2]; 3]) -> Self {
        let n = [edges[0].len() - 1, edges[1].len() - 1, edges[2].len() - 1];
        let dim = [n[0] + 2 * PAD + 1, n[1] + 2 * PAD + 1, n[2] + 2 * PAD + 1];
        let stride = [1, dim[0], dim[0] * dim[1]];
        let len = dim[0] * dim[1] * dim[2];
        let mut edge: [Vec<f64>; 3] = Default::default();
        let mut width: [Vec<f64>; 3] = Default::default();
        let mut centre: [Vec<f64>; 3] = Default::default();
        let mut link: [Vec<f64>; 3] = Default::default();
        for d in 0..3 {
            let e = &edges[d];
            let nd = n[d];
            // Padded edges: ghost edges mirror the first/last cells' widths.
            let mut ep = vec![0.0; dim[d]];
            ep[PAD..=PAD + nd].copy_from_slice(&e[..=nd]);
            for g in 1..=PAD {
                ep[PAD - g] = 2.0 * e[0] - e[g.min(nd)];
            }
            for g in 1..=(dim[d] - PAD - nd - 1) {
                ep[PAD + nd + g] = 2.0 * e[nd] - e[nd - g.min(nd)];
            }
            let mut wp = vec![0.0; dim[d]];
            let mut cp = vec![0.0; dim[d]];
            for ip in 0..dim[d] - 1 {
                wp[ip] = ep[ip + 1] - ep[ip];
                cp[ip] = 0.5 * (ep[ip + 1] + ep[ip]);
            }
            wp[dim[d] - 1] = wp[dim[d] - 2];
            cp[dim[d] - 1] = ep[dim[d] - 1] + 0.5 * wp[dim[d] - 1];
            let mut lp = vec![0.0; dim[d]];
            for ip in 1..dim[d] {
                // Same rounding as the Poisson operator's 0.5·(w_{i−1} + w_i).
                lp[ip] = 0.5 * (wp[ip - 1] + wp[ip]);
            }
            lp[0] = lp[1];
            // Boundary faces: half a cell, as the Poisson operator's Dirichlet distance.
            lp[PAD] = 0.5 * wp[PAD];
            lp[PAD + nd] = 0.5 * wp[PAD + nd - 1];
            edge[d] = ep;
            width[d] = wp;
            centre[d] = cp;
            link[d] = lp;
        }
        Self {
            n,
            dim,
            stride,
            len,
            edge,
            width,
            centre,
            link,
            side,
        }
    }

    /// Number of (physical) cells.
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Padded index of (padded) coordinates.
    #[inline(always)]
    pub fn at(&self, ip: usize, jp: usize, kp: usize) -> usize {
        ip + self.stride[1] * jp + self.stride[2] * kp
    }

    /// Smallest cell width.
    pub fn h_min(&self) -> f64 {
        (0..3)
            .map(|d| {
                (PAD..PAD + self.n[d])
                    .map(|i| self.width[d][i])
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The Poisson solver's view of this grid.
    pub fn poisson_grid(&self) -> PoissonGrid {
        let widths = [0, 1, 2].map(|d| self.width[d][PAD..PAD + self.n[d]].to_vec());
        let boundary = self.side.map(|s| {
            s.map(|x| match x {
                Side::Symmetry => Boundary::Neumann,
                Side::FarField => Boundary::Dirichlet,
            })
        });
        PoissonGrid {
            n: self.n,
            widths,
            boundary,
        }
    }

    /// Physical domain bounds `[lo, hi]` per direction.
    pub fn bounds(&self) -> [[f64; 2]; 3] {
        [0, 1, 2].map(|d| [self.edge[d][PAD], self.edge[d][PAD + self.n[d]]])
    }

    /// Exclusive upper padded index per axis of the faces normal to `d` (one more face than
    /// cells along `d`).
    #[inline(always)]
    pub fn face_end(&self, d: usize) -> [usize; 3] {
        [
            PAD + self.n[0] + usize::from(d == 0),
            PAD + self.n[1] + usize::from(d == 1),
            PAD + self.n[2] + usize::from(d == 2),
        ]
    }

    /// Whether the face normal to `d` at padded index `pd` along `d` lies on a mirror plane
    /// (its normal velocity is zero there).
    pub fn on_symmetry_face(&self, d: usize, pd: usize) -> bool {
        (pd == PAD && self.side[d][0] == Side::Symmetry)
            || (pd == PAD + self.n[d] && self.side[d][1] == Side::Symmetry)
    }

    pub fn cell_index(&self, i: usize, j: usize, k: usize) -> usize {
        self.at(i + PAD, j + PAD, k + PAD)
    }

    /// Physical cell range in padded indices for direction d.
    pub fn cell_range(&self, d: usize) -> std::ops::Range<usize> {
        PAD..PAD + self.n[d]
    }

    /// The x-rows of padded plane `kp` of the box `PAD..hi` (exclusive), in storage order:
    /// each row's padded jp and the padded index of its first point (ip = PAD); a row holds
    /// `hi[0] − PAD` points. The step's kernels loop over these rows (through
    /// [`Grid::face_rows`] and [`Grid::cell_rows`]) and run each row as one slice loop,
    /// which vectorises; the point iterator ([`Grid::points`]) serves the loops outside the
    /// step, where an index per point costs nothing that matters.
    #[inline(always)]
    pub fn rows(&self, hi: [usize; 3], kp: usize) -> impl Iterator<Item = (usize, usize)> {
        let (s1, s2) = (self.stride[1], self.stride[2]);
        (PAD..hi[1]).map(move |jp| (jp, PAD + s1 * jp + s2 * kp))
    }

    /// The rows of the faces normal to `d` in padded plane `kp` ([`Grid::rows`]).
    #[inline(always)]
    pub fn face_rows(&self, d: usize, kp: usize) -> impl Iterator<Item = (usize, usize)> {
        self.rows(self.face_end(d), kp)
    }

    /// The rows of the physical cells in padded plane `kp` ([`Grid::rows`]).
    #[inline(always)]
    pub fn cell_rows(&self, kp: usize) -> impl Iterator<Item = (usize, usize)> {
        self.rows([PAD + self.n[0], PAD + self.n[1], PAD + self.n[2]], kp)
    }

    /// The points of the padded box `lo..hi` (exclusive) in storage order, x fastest.
    pub fn points(&self, lo: [usize; 3], hi: [usize; 3]) -> Points {
        Points::new(lo, hi, self.stride)
    }

    /// The physical cells (padded position and index), x fastest.
    pub fn cell_points(&self) -> Points {
        self.points([PAD; 3], [0, 1, 2].map(|d| PAD + self.n[d]))
    }

    /// The physical cells of padded plane `kp` (none outside the physical planes).
    pub fn cell_points_in_plane(&self, kp: usize) -> Points {
        let hi = [PAD + self.n[0], PAD + self.n[1], PAD + self.n[2]];
        self.plane_of(hi, kp)
    }

    /// The faces normal to `d` (padded position and index), x fastest: the cells' low faces
    /// and the last one beyond the last cell along `d` (`face_end`).
    pub fn face_points(&self, d: usize) -> Points {
        self.points([PAD; 3], self.face_end(d))
    }

    /// The faces normal to `d` in padded plane `kp` (none outside the face planes).
    pub fn face_points_in_plane(&self, d: usize, kp: usize) -> Points {
        self.plane_of(self.face_end(d), kp)
    }

    /// Plane `kp` of the box `PAD..hi` (empty where `kp` is not one of its planes).
    fn plane_of(&self, hi: [usize; 3], kp: usize) -> Points {
        let k_end = if (PAD..hi[2]).contains(&kp) {
            kp + 1
        } else {
            kp
        };
        self.points([PAD, PAD, kp], [hi[0], hi[1], k_end])
    }

    /// The first padded index of every grid line along `dir` (ghosts included): the index of
    /// each point of the padded plane normal to `dir` through index 0 along `dir`.
    pub fn line_starts(&self, dir: usize) -> impl Iterator<Item = usize> {
        let mut hi = self.dim;
        hi[dir] = 1;
        self.points([0; 3], hi).map(|(_, idx)| idx)
    }

    /// Padded position of padded index `idx` (the inverse of [`Grid::at`]).
    pub fn position(&self, idx: usize) -> [usize; 3] {
        [
            idx % self.stride[1],
            (idx % self.stride[2]) / self.stride[1],
            idx / self.stride[2],
        ]
    }
}

/// The `n` values of `v` from padded index `row + o` on: one stencil neighbour (offset `o`)
/// of an x-row run starting at `row`, as a slice, so that the row kernels' loops need no
/// bounds checks.
#[inline(always)]
pub(crate) fn row_slice(v: &[f64], row: usize, o: isize, n: usize) -> &[f64] {
    &v[(row as isize + o) as usize..][..n]
}

/// One of the grid's 1-D tables (`edge`, `width`, `centre`, `link`) read along an x-row of
/// `n` points whose first is at padded `p`: entry p_t + `off` of direction `t`, as a function
/// of the point i of the row. Along x it varies from point to point (a slice of the row's
/// length, no bounds checks), along y and z it is the row's constant; `t` is a constant of
/// the row kernels, so the test folds away and the loop stays branch-free.
#[inline(always)]
pub(crate) fn along_row(
    tab: &[Vec<f64>; 3],
    t: usize,
    p: [usize; 3],
    off: isize,
    n: usize,
) -> impl Fn(usize) -> f64 + '_ {
    let at = |q: usize| (q as isize + off) as usize;
    let xs = &tab[0][at(p[0])..][..n];
    let c = tab[t][at(p[t])];
    move |i| if t == 0 { xs[i] } else { c }
}

/// The points of a padded box, k slowest and i fastest (the storage order, so that a loop
/// over them reads and writes memory in sequence and a reduction over them keeps the order of
/// the triple loop it replaces): `(padded position [ip, jp, kp], padded index)`. For the
/// set-up, ghost, output and check loops; the step's row kernels (convection, diffusion,
/// smoother) and its bulk face and cell loops (u*, projection, divergence, ν̃) keep their
/// own row loops, which the compiler does more with (+2.5 % of the step's instructions
/// through this iterator, docs/performance.md).
#[derive(Clone, Debug)]
pub struct Points {
    lo: [usize; 3],
    hi: [usize; 3],
    at: [usize; 3],
    stride: [usize; 3],
}

impl Points {
    fn new(lo: [usize; 3], hi: [usize; 3], stride: [usize; 3]) -> Self {
        let empty = (0..3).any(|d| lo[d] >= hi[d]);
        // An empty box starts past its end.
        let at = if empty { [lo[0], lo[1], hi[2]] } else { lo };
        Self { lo, hi, at, stride }
    }
}

impl Iterator for Points {
    type Item = ([usize; 3], usize);

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        let p = self.at;
        if p[2] >= self.hi[2] {
            return None;
        }
        self.at[0] += 1;
        if self.at[0] == self.hi[0] {
            self.at[0] = self.lo[0];
            self.at[1] += 1;
            if self.at[1] == self.hi[1] {
                self.at[1] = self.lo[1];
                self.at[2] += 1;
            }
        }
        Some((p, p[0] + self.stride[1] * p[1] + self.stride[2] * p[2]))
    }

    /// The triple loop itself (what `for_each`, `map(…).collect()`, `sum` and the like run):
    /// no per-point carry test, so a loop written with `for_each` compiles as the hand
    /// loop did (`next` above serves `for` loops, in the set-up and checks).
    #[inline]
    fn fold<B, F: FnMut(B, Self::Item) -> B>(self, init: B, mut f: F) -> B {
        let mut acc = init;
        let (lo, hi, s) = (self.lo, self.hi, self.stride);
        // From the current position (a partly consumed iterator goes on where it stopped).
        let [mut i0, mut j0, k0] = self.at;
        for kp in k0..hi[2] {
            for jp in j0..hi[1] {
                let row = s[1] * jp + s[2] * kp;
                for ip in i0..hi[0] {
                    acc = f(acc, ([ip, jp, kp], row + ip));
                }
                i0 = lo[0];
            }
            j0 = lo[1];
        }
        acc
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = if self.at[2] >= self.hi[2] {
            0
        } else {
            let w = [0, 1].map(|d| self.hi[d] - self.lo[d]);
            let whole_planes = self.hi[2] - self.at[2] - 1;
            let rows_left = self.hi[1] - self.at[1] - 1;
            whole_planes * w[0] * w[1] + rows_left * w[0] + (self.hi[0] - self.at[0])
        };
        (n, Some(n))
    }
}

impl ExactSizeIterator for Points {}

/// Most cells a graded grid may have along one axis. The march allocates an edge per cell, and
/// this keeps that below a megabyte per axis whatever the input (no grid 10⁵ cells long on an
/// axis fits in memory); whether the whole grid fits is checked later, by the case's estimate
/// and by `Mask::new`.
const MAX_GRADED_CELLS_PER_AXIS: usize = 100_000;

/// Edges along axis `d` of a grid with refinement boxes (`GridSpec::refine`), from `lo` (the
/// pivot under a mirror plane, else the far field below it) to the far field above it.
///
/// The width wanted at x is the smallest of the constraints, each a cone that grows by
/// (stretch − 1) per unit distance, the rate of a geometric growth by `stretch` per cell:
/// h over the uniform box, each box's h over its interval. The edges are marched outwards
/// from the pivot, each cell no wider than the smallest wanted width over it, so that no cell
/// is wider than a constraint anywhere inside it and neighbours differ by about `stretch` at
/// most. A march that passes [`MAX_GRADED_CELLS_PER_AXIS`] stops and names the finest box.
fn graded_edges(
    spec: &GridSpec,
    d: usize,
    pivot: f64,
    box_edge: f64,
    lo: f64,
) -> Result<Vec<f64>, FieldError> {
    let slope = spec.stretch - 1.0;
    // The smallest wanted width over [p, q]: each cone's value at the gap between [p, q]
    // and its interval [a, b] (exact, so that no interval narrower than a cell is missed).
    let cone = |p: f64, q: f64, a: f64, b: f64, h: f64| h + slope * (a - q).max(p - b).max(0.0);
    let wanted = |p: f64, q: f64| {
        let (p, q) = (p.min(q), p.max(q));
        spec.refine
            .iter()
            .map(|r| cone(p, q, r.lo[d], r.hi[d], r.h))
            .fold(
                cone(p, q, pivot - box_edge, pivot + box_edge, spec.h),
                f64::min,
            )
    };
    let too_many = || {
        let (i, finest) = spec
            .refine
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.h.total_cmp(&b.1.h))
            .map_or((0, spec.h), |(i, r)| (i, r.h));
        FieldError::new(
            format!("grid.refine[{i}].h"),
            format!(
                "the grid would have more than {MAX_GRADED_CELLS_PER_AXIS} cells along axis {d} (finest box h = {finest} m, grid.h = {} m)",
                spec.h
            ),
        )
    };
    let march = |dir: f64, end: f64| {
        let mut xs = vec![pivot];
        let mut x = pivot;
        while (end - x) * dir > 1e-12 * spec.far_field {
            if xs.len() > MAX_GRADED_CELLS_PER_AXIS {
                return Err(too_many());
            }
            // Narrow the cell until it is no wider than what is wanted anywhere over it (the
            // wanted width over a cell falls as the cell grows, so this stops at once or after
            // a few narrowings).
            let mut w = wanted(x, x);
            for _ in 0..100 {
                let over = wanted(x, x + dir * w);
                if over >= w * (1.0 - 1e-12) {
                    break;
                }
                w = over;
            }
            x += dir * w;
            xs.push(x);
        }
        Ok(xs)
    };
    let mut e: Vec<f64> = if lo < pivot {
        march(-1.0, lo)?.into_iter().rev().collect()
    } else {
        vec![pivot]
    };
    e.extend(march(1.0, pivot + spec.far_field)?.into_iter().skip(1));
    if e.len() > MAX_GRADED_CELLS_PER_AXIS + 1 {
        return Err(too_many());
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> GridSpec {
        GridSpec {
            h: 0.1,
            uniform_half_size: [0.5, 0.3, 0.3],
            far_field: 3.0,
            stretch: 1.1,
            symmetry: [false, true, true],
            refine: Vec::new(),
        }
    }

    #[test]
    fn stretched_grid_reaches_far_field_and_grows_geometrically() {
        let g = Grid::from_spec(&spec(), [0.0; 3]).unwrap();
        let b = g.bounds();
        assert!(b[0][0] <= -3.0 && b[0][1] >= 3.0);
        assert_eq!(b[1][0], 0.0);
        assert!(b[1][1] >= 3.0);
        // Uniform cells in the box, ratio 1.1 beyond.
        let w = &g.width[0];
        let mid = PAD + g.n[0] / 2;
        assert!((w[mid] - 0.1).abs() < 1e-12);
        assert!((w[mid + 6] / w[mid + 5] - 1.1).abs() < 1e-12);
        assert_eq!(g.side[1][0], Side::Symmetry);
    }

    /// A refinement box: every cell that overlaps the box's interval on an axis is at most the
    /// box's h wide along it, every cell overlapping the uniform box at most h, and the widths
    /// change between neighbours by the stretch ratio (1.1) at most, either way, up to the 1 % of
    /// marching a width that varies along the cell: each cell is the wanted width over itself,
    /// whose cones have the slope s = stretch − 1 (measured: 1.1023 and 1/1.1 on the SUBOFF
    /// stern box's x axis). At the pivot, where the two marches meet, the cell below may be
    /// the one above times 1 − s (here 1/1.111).
    #[test]
    fn refined_grid_keeps_every_box_fine_and_grades_by_stretch() {
        let mut spec = spec();
        spec.refine = vec![crate::Refinement {
            lo: [-0.45, 0.0, 0.05],
            hi: [-0.2, 0.13, 0.2],
            h: 0.013,
        }];
        let pivot = [0.01, 0.0, 0.0];
        let g = Grid::from_spec(&spec, pivot).unwrap();
        let b = g.bounds();
        assert!(b[0][0] <= pivot[0] - 3.0 && b[0][1] >= pivot[0] + 3.0);
        assert_eq!(b[1][0], 0.0, "the mirror plane stays an edge");
        assert_eq!(g.side[1][0], Side::Symmetry);
        let r = &spec.refine[0];
        for d in 0..3 {
            let e = &g.edge[d][PAD..=PAD + g.n[d]];
            assert!(e.contains(&pivot[d]), "the pivot is an edge along {d}");
            let mut in_box = 0;
            for c in 0..g.n[d] {
                let (a, z) = (e[c], e[c + 1]);
                let w = z - a;
                if z > r.lo[d] && a < r.hi[d] {
                    assert!(
                        w <= r.h * (1.0 + 1e-9),
                        "axis {d}, cell {c}: {w} in the box"
                    );
                    in_box += 1;
                }
                let half = (spec.uniform_half_size[d] / spec.h - 1e-9).ceil() * spec.h;
                if z > pivot[d] - half && a < pivot[d] + half {
                    assert!(
                        w <= spec.h * (1.0 + 1e-9),
                        "axis {d}, cell {c}: {w} in the uniform box"
                    );
                }
                if c > 0 {
                    let ratio = w / (e[c] - e[c - 1]);
                    assert!(
                        (0.9 / 1.01..=1.01 / 0.9).contains(&ratio),
                        "axis {d}, cell {c}: width ratio {ratio}"
                    );
                }
            }
            assert!(
                in_box as f64 >= (r.hi[d] - r.lo[d]) / r.h - 1e-9,
                "axis {d}: {in_box}"
            );
        }
        // The same spec without the box is the plain grid, and a box cannot coarsen it.
        let plain = Grid::from_spec(&super::tests::spec(), pivot).unwrap();
        for d in 0..3 {
            assert!(g.n[d] >= plain.n[d], "axis {d}");
        }
    }

    #[test]
    fn bad_refinement_is_refused_by_field() {
        let mut s = spec();
        s.refine = vec![crate::Refinement {
            lo: [0.0; 3],
            hi: [0.1; 3],
            h: 0.1,
        }];
        let e = Grid::from_spec(&s, [0.0; 3]).unwrap_err();
        assert_eq!(e.field, "grid.refine[0].h", "{e}");
        s.refine[0].h = 0.05;
        s.refine[0].hi[2] = 0.0;
        let e = Grid::from_spec(&s, [0.0; 3]).unwrap_err();
        assert_eq!(e.field, "grid.refine[0].hi[2]", "{e}");
        s.refine[0].hi[2] = 0.1;
        s.refine[0].lo[1] = f64::NAN;
        let e = Grid::from_spec(&s, [0.0; 3]).unwrap_err();
        assert_eq!(e.field, "grid.refine[0].lo[1]", "{e}");
        // A box that would make an axis absurdly long is refused before the march allocates.
        s.refine[0].lo[1] = 0.0;
        s.refine[0].h = 1e-9;
        let e = Grid::from_spec(&s, [0.0; 3]).unwrap_err();
        assert_eq!(e.field, "grid.refine[0].h", "{e}");
    }

    /// The point iterators visit what the triple loops they replace visit, in the same order.
    #[test]
    fn points_follow_the_triple_loop() {
        let g = Grid::from_spec(&spec(), [0.0; 3]).unwrap();
        for d in 0..3 {
            let hi = g.face_end(d);
            let mut want = Vec::new();
            for kp in PAD..hi[2] {
                for jp in PAD..hi[1] {
                    for ip in PAD..hi[0] {
                        want.push(([ip, jp, kp], g.at(ip, jp, kp)));
                    }
                }
            }
            assert_eq!(g.face_points(d).collect::<Vec<_>>(), want);
            assert_eq!(g.face_points(d).len(), want.len());
            // `fold` (internal iteration) = `next`, also from a partly consumed iterator.
            let mut by_next = Vec::new();
            for x in g.face_points(d) {
                by_next.push(x);
            }
            assert_eq!(by_next, want);
            for skip in [1, g.n[0] + 3, want.len() / 2, want.len() - 1] {
                let mut it = g.face_points(d);
                for _ in 0..skip {
                    it.next();
                }
                assert_eq!(it.len(), want.len() - skip);
                let mut rest = Vec::new();
                it.for_each(|x| rest.push(x));
                assert_eq!(rest, want[skip..]);
            }
            let by_plane: Vec<_> = (0..g.dim[2])
                .flat_map(|kp| g.face_points_in_plane(d, kp))
                .collect();
            assert_eq!(by_plane, want);
            for (p, idx) in &want {
                assert_eq!(g.position(*idx), *p);
            }
            let starts: Vec<usize> = g.line_starts(d).collect();
            assert_eq!(starts.len(), g.len / g.dim[d]);
            assert!(starts.iter().all(|&s| g.position(s)[d] == 0));
        }
        let cells: Vec<_> = (0..g.dim[2])
            .flat_map(|kp| g.cell_points_in_plane(kp))
            .collect();
        assert_eq!(cells.len(), g.cells());
        assert_eq!(g.cell_points().collect::<Vec<_>>(), cells);
        assert_eq!(g.points([3, 1, 1], [3, 4, 4]).count(), 0);
    }

    #[test]
    fn bad_spec_names_field() {
        let mut s = spec();
        s.stretch = 1.2;
        assert_eq!(
            Grid::from_spec(&s, [0.0; 3]).unwrap_err().field,
            "grid.stretch"
        );
        let mut s = spec();
        s.far_field = 0.4;
        assert_eq!(
            Grid::from_spec(&s, [0.0; 3]).unwrap_err().field,
            "grid.far_field"
        );
        let mut s = spec();
        s.h = 0.0;
        assert_eq!(Grid::from_spec(&s, [0.0; 3]).unwrap_err().field, "grid.h");
    }
}
