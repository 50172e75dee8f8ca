//! Fluid fractions of axis-aligned faces and cells, from the signed distance alone.
//!
//! Method: adaptive quadtree (faces) / octree (cells). A node whose centre distance exceeds
//! its half-diagonal is wholly fluid or solid (the SDF is 1-Lipschitz and never overestimates
//! |d|). Otherwise the corners are sampled; when the SDF is linear to within `tol_e` over the
//! node (|d_centre − mean(d_corners)| ≤ tol_e, a measure of (s²/8)·trace of the Hessian) or
//! the depth limit is reached, the node is a leaf: the SDF is replaced by its first-order
//! Taylor plane at the centre (gradient from the corner differences) and the node is clipped
//! exactly against that plane (polygon clipping for faces; for cells the exact integral over
//! the box of the clipped cross-section, which is piecewise quadratic in the third
//! coordinate, by Simpson's rule between its breakpoints). Otherwise the node is split.
//!
//! Accuracy: a leaf of size s cut by a surface of curvature κ errs by ≈ κ s³/24 (faces) or
//! ≈ κ s⁴/24 (cells), i.e. ≈ e·s/3 with e the nonlinearity above; with tol_e = 3·TOL·h the
//! total is ≲ TOL = 1e-4 of the face area / cell volume. Measured (tests/geometry.rs):
//! sphere R = 8h, Σ cell fractions → volume within 1.5e-5; disc sections of that sphere from
//! face fractions within 2.5e-5 (≈ 6e-5 of a face per cut face); REMUS hull section on a
//! 5 mm grid within 3.7e-5 of a face per cut face; plane cuts exact to rounding.
//! Cut cells cost far more than faces (≈ 60 µs for a sphere at R = 16h, ≈ 200 µs for the
//! REMUS hull at h = 10 mm): the solver should rely on face apertures. Depth is
//! capped at 4 (leaves h/16), where a kink (edge, fin, union seam) ends the refinement.
//! Cost: one SDF evaluation for a face or cell away from the surface; for a cut face the
//! SDF on at most a 33 × 33 lattice, typically 20–120 evaluations (sphere R = 16h: ≈ 5 µs
//! per cut face; REMUS hull at h = 5 mm ≈ 20 µs, with fins ≈ 50 µs, one core).

use super::Shape;

/// Target accuracy of the fractions, relative to the face area or cell volume.
pub const FRACTION_TOL: f64 = 1e-4;
const MAX_DEPTH: u32 = 4;

/// Fraction of the axis-aligned rectangular face with centre `centre`, normal along
/// `normal_axis` (0, 1, 2) and side lengths `size` (along the other two axes in increasing
/// axis order) lying in fluid (d > 0), and the centroid of its wet part (the face centre when
/// the face is dry). Accurate to ~1e-4 of the face area.
pub fn face_fluid_fraction(
    shape: &Shape,
    centre: [f64; 3],
    normal_axis: usize,
    size: [f64; 2],
) -> (f64, [f64; 3]) {
    let (i, j) = match normal_axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let half = [0.5 * size[0], 0.5 * size[1]];
    let d_centre = shape.distance(centre);
    if d_centre.abs() >= (half[0] * half[0] + half[1] * half[1]).sqrt() {
        return (if d_centre > 0.0 { 1.0 } else { 0.0 }, centre);
    }
    // SDF samples on the (2^(D+1) + 1)² lattice that the quadtree's centres and corners lie on,
    // evaluated once each (siblings share corners, a parent's corners are its children's).
    let mut cache = FaceLattice {
        values: [f64::NAN; LATTICE * LATTICE],
        centre,
        axes: (i, j),
        step: [
            size[0] / (LATTICE - 1) as f64,
            size[1] / (LATTICE - 1) as f64,
        ],
        shape,
    };
    let mid = (LATTICE / 2) as i32;
    cache.values[mid as usize * (LATTICE + 1)] = d_centre;
    let tol_e = FACE_TOL_FACTOR * FRACTION_TOL * size[0].min(size[1]);
    let mut acc = [0.0; 3];
    face_node(&mut cache, [mid, mid], mid, 0, tol_e, &mut acc);
    let area = size[0] * size[1];
    let mut centroid = centre;
    if acc[0] > 0.0 {
        centroid[i] += acc[1] / acc[0];
        centroid[j] += acc[2] / acc[0];
    }
    ((acc[0] / area).clamp(0.0, 1.0), centroid)
}

/// Cell leaf tolerance factor: tol_e = FACTOR·TOL·h. A leaf errs by ≈ s²·e/3, the cut
/// patches of a cell total ≈ h², so the cell errs by ≈ e·h²/3: FACTOR 3 is that bound
/// (6 was tried: sphere volume error 1.5e-5 → 6.1e-5 for no real saving).
const CELL_TOL_FACTOR: f64 = 3.0;

/// Points per side of the face lattice: leaves at depth MAX_DEPTH have half-size one step.
const LATTICE: usize = (2 << MAX_DEPTH) + 1;
/// Face leaf tolerance: tol_e = FACTOR·TOL·h. A leaf errs by ≈ e·s/3, the leaves along a
/// chord by ≈ e·h/3; the factor 3 is that bound (measured errors are ~10× below TOL).
const FACE_TOL_FACTOR: f64 = 3.0;

struct FaceLattice<'a> {
    values: [f64; LATTICE * LATTICE],
    centre: [f64; 3],
    axes: (usize, usize),
    step: [f64; 2],
    shape: &'a Shape,
}

impl FaceLattice<'_> {
    fn get(&mut self, iu: i32, iv: i32) -> f64 {
        let k = iu as usize + LATTICE * iv as usize;
        let v = self.values[k];
        if !v.is_nan() {
            return v;
        }
        let mut x = self.centre;
        let mid = (LATTICE / 2) as f64;
        x[self.axes.0] += (iu as f64 - mid) * self.step[0];
        x[self.axes.1] += (iv as f64 - mid) * self.step[1];
        let d = self.shape.distance(x);
        self.values[k] = d;
        d
    }
    /// The cached value, NaN when not sampled yet.
    fn peek(&self, iu: i32, iv: i32) -> f64 {
        self.values[iu as usize + LATTICE * iv as usize]
    }
    /// Local (u, v) of a lattice point, relative to the face centre.
    fn uv(&self, iu: i32, iv: i32) -> [f64; 2] {
        let mid = (LATTICE / 2) as f64;
        [
            (iu as f64 - mid) * self.step[0],
            (iv as f64 - mid) * self.step[1],
        ]
    }
}

/// Fraction of the axis-aligned box cell (centre, full side lengths `size`) lying in fluid.
/// Accurate to ~1e-4 of the cell volume.
pub fn cell_fluid_fraction(shape: &Shape, centre: [f64; 3], size: [f64; 3]) -> f64 {
    let at = |r: [f64; 3]| [centre[0] + r[0], centre[1] + r[1], centre[2] + r[2]];
    let tol_e = CELL_TOL_FACTOR * FRACTION_TOL * size[0].min(size[1]).min(size[2]);
    let mut acc = [0.0; 4];
    let half = [0.5 * size[0], 0.5 * size[1], 0.5 * size[2]];
    // The octree asks for most points several times (a node's corners are its parent's
    // corners, centre, edge and face midpoints, shared with its siblings): each distinct
    // point is evaluated once (`SdfMemo`), which changes no bit of the result.
    if cheap_distance(shape) {
        let mut sdf = |r: [f64; 3]| shape.distance(at(r));
        cell_node(&mut sdf, [0.0; 3], half, 0, MAX_DEPTH, tol_e, &mut acc);
        return (acc[0] / (size[0] * size[1] * size[2])).clamp(0.0, 1.0);
    }
    SDF_MEMO.with(|memo| match memo.try_borrow_mut() {
        Ok(mut memo) => {
            memo.begin();
            let mut sdf = MemoSdf {
                memo: &mut memo,
                shape,
                centre,
            };
            cell_node(&mut sdf, [0.0; 3], half, 0, MAX_DEPTH, tol_e, &mut acc);
        }
        // Only a distance that itself asked for a cell fraction could get here.
        Err(_) => {
            let mut sdf = |r: [f64; 3]| shape.distance(at(r));
            cell_node(&mut sdf, [0.0; 3], half, 0, MAX_DEPTH, tol_e, &mut acc);
        }
    });
    (acc[0] / (size[0] * size[1] * size[2])).clamp(0.0, 1.0)
}

/// Whether the distance costs less than a memo look-up (a few ns: a norm or a box
/// distance), so that [`cell_fluid_fraction`] evaluates it every time it is asked for.
fn cheap_distance(shape: &Shape) -> bool {
    match shape {
        Shape::Sphere { .. } | Shape::Cuboid { .. } => true,
        Shape::Translated { shape, .. } => cheap_distance(shape),
        Shape::Placed(p) => cheap_distance(&p.shape),
        _ => false,
    }
}

/// The plain octree of [`cell_fluid_fraction`], every point evaluated where it is asked for:
/// the reference the memoised one is checked against (bit for bit).
#[cfg(test)]
pub(crate) fn cell_fluid_fraction_unmemoised(
    shape: &Shape,
    centre: [f64; 3],
    size: [f64; 3],
) -> f64 {
    let mut sdf =
        |r: [f64; 3]| shape.distance([centre[0] + r[0], centre[1] + r[1], centre[2] + r[2]]);
    let tol_e = CELL_TOL_FACTOR * FRACTION_TOL * size[0].min(size[1]).min(size[2]);
    let mut acc = [0.0; 4];
    let half = [0.5 * size[0], 0.5 * size[1], 0.5 * size[2]];
    cell_node(&mut sdf, [0.0; 3], half, 0, MAX_DEPTH, tol_e, &mut acc);
    (acc[0] / (size[0] * size[1] * size[2])).clamp(0.0, 1.0)
}

/// The distance of the octree's points (relative to the cell centre): one point, or a node's
/// eight corners at once (which a memo may evaluate together).
trait Sdf {
    fn at(&mut self, r: [f64; 3]) -> f64;
    fn corners(&mut self, r: &[[f64; 3]; 8]) -> [f64; 8] {
        let mut d = [0.0; 8];
        for k in 0..8 {
            d[k] = self.at(r[k]);
        }
        d
    }
}

impl<F: FnMut([f64; 3]) -> f64> Sdf for F {
    fn at(&mut self, r: [f64; 3]) -> f64 {
        self(r)
    }
}

/// [`Shape::distance`] at `centre + r` through the memo; an ellipsoid's missing corners are
/// evaluated four at a time (`ellipsoid_distance_lanes`: the same bits as one by one).
struct MemoSdf<'a> {
    memo: &'a mut SdfMemo,
    shape: &'a Shape,
    centre: [f64; 3],
}

impl MemoSdf<'_> {
    fn point(&self, r: [f64; 3]) -> [f64; 3] {
        let c = self.centre;
        [c[0] + r[0], c[1] + r[1], c[2] + r[2]]
    }
}

impl Sdf for MemoSdf<'_> {
    fn at(&mut self, r: [f64; 3]) -> f64 {
        let x = self.point(r);
        let shape = self.shape;
        self.memo.get(x, |x| shape.distance(x))
    }
    fn corners(&mut self, r: &[[f64; 3]; 8]) -> [f64; 8] {
        let Shape::Ellipsoid { semi_axes } = self.shape else {
            let mut d = [0.0; 8];
            for k in 0..8 {
                d[k] = self.at(r[k]);
            }
            return d;
        };
        let x = r.map(|rk| self.point(rk));
        let mut d = [0.0; 8];
        let mut missing = [0usize; 8];
        let mut n = 0;
        for k in 0..8 {
            match self.memo.lookup(x[k]) {
                Some(v) => d[k] = v,
                None => {
                    missing[n] = k;
                    n += 1;
                }
            }
        }
        for group in missing[..n].chunks(4) {
            // A short group repeats its last point (evaluated, not used).
            let pts = [0, 1, 2, 3].map(|i| x[group[i.min(group.len() - 1)]]);
            let v = super::ellipsoid::ellipsoid_distance_lanes(*semi_axes, &pts);
            for (i, &k) in group.iter().enumerate() {
                d[k] = v[i];
                self.memo.insert(x[k], v[i]);
            }
        }
        d
    }
}

/// Slots of the distance memo (a power of two): a cut cell's octree asks for a few hundred
/// distinct points, up to 33³ at full depth everywhere (then the later points go unstored).
const MEMO_SLOTS: usize = 1 << 12;
/// Linear-probing length before a point is evaluated without being stored.
const MEMO_PROBES: usize = 8;

/// Signed distances of one octree, keyed by the exact bits of the point passed to
/// `Shape::distance`: a hit returns the very value that call returned, so the fraction is
/// the same bits as without the memo, whatever the hit rate (a point reached by two
/// roundings that differ in the last bit is simply evaluated twice). One per thread, reused
/// from call to call (no allocation per cell); a generation stamp empties it in O(1).
struct SdfMemo {
    keys: Vec<[u64; 3]>,
    values: Vec<f64>,
    stamps: Vec<u32>,
    generation: u32,
}

impl SdfMemo {
    fn new() -> Self {
        Self {
            keys: vec![[0; 3]; MEMO_SLOTS],
            values: vec![0.0; MEMO_SLOTS],
            stamps: vec![0; MEMO_SLOTS],
            generation: 0,
        }
    }

    /// Forget every stored point.
    fn begin(&mut self) {
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamps.fill(0);
            self.generation = 1;
        }
    }

    fn get(&mut self, x: [f64; 3], eval: impl FnOnce([f64; 3]) -> f64) -> f64 {
        let key = x.map(f64::to_bits);
        let mut slot = Self::slot(key);
        for _ in 0..MEMO_PROBES {
            if self.stamps[slot] != self.generation {
                let v = eval(x);
                self.stamps[slot] = self.generation;
                self.keys[slot] = key;
                self.values[slot] = v;
                return v;
            }
            if self.keys[slot] == key {
                return self.values[slot];
            }
            slot = (slot + 1) % MEMO_SLOTS;
        }
        eval(x)
    }

    /// The stored value of x, if any.
    fn lookup(&self, x: [f64; 3]) -> Option<f64> {
        let key = x.map(f64::to_bits);
        let mut slot = Self::slot(key);
        for _ in 0..MEMO_PROBES {
            if self.stamps[slot] != self.generation {
                return None;
            }
            if self.keys[slot] == key {
                return Some(self.values[slot]);
            }
            slot = (slot + 1) % MEMO_SLOTS;
        }
        None
    }

    /// Store x's value (dropped when its probes are all taken).
    fn insert(&mut self, x: [f64; 3], v: f64) {
        let key = x.map(f64::to_bits);
        let mut slot = Self::slot(key);
        for _ in 0..MEMO_PROBES {
            if self.stamps[slot] != self.generation {
                self.stamps[slot] = self.generation;
                self.keys[slot] = key;
                self.values[slot] = v;
                return;
            }
            if self.keys[slot] == key {
                return;
            }
            slot = (slot + 1) % MEMO_SLOTS;
        }
    }

    fn slot(key: [u64; 3]) -> usize {
        let mixed = key[0] ^ key[1].rotate_left(21) ^ key[2].rotate_left(42);
        (mixed.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 40) as usize % MEMO_SLOTS
    }
}

thread_local! {
    static SDF_MEMO: std::cell::RefCell<SdfMemo> = std::cell::RefCell::new(SdfMemo::new());
}

/// Solid volume and centroid of `shape` by the cell octree over its (cubified) bounding box,
/// independent of the closed forms (used to check them); `tol` ≈ relative volume error.
pub fn integrate_solid(shape: &Shape, tol: f64) -> (f64, [f64; 3]) {
    let (lo, hi) = shape.bounding_box();
    let half_max = (0..3).map(|k| 0.5 * (hi[k] - lo[k])).fold(0.0, f64::max);
    let half_min = (0..3)
        .map(|k| 0.5 * (hi[k] - lo[k]))
        .fold(f64::INFINITY, f64::min);
    let c = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];
    let half = half_max * 1.01;
    // Per-leaf error ≈ s²·e/3 summed over the surface S: ≈ S·tol_e/3 ≲ tol·V for V/S ≳ r/4.
    solid_octree(
        &|x| shape.distance(x),
        [c[0] - half, c[1] - half, c[2] - half],
        [c[0] + half, c[1] + half, c[2] + half],
        0.25 * tol * half_min,
        11,
    )
}

/// Volume and centroid of a union without double counting overlaps:
/// V = Σ_k V(part_k ∖ (part_0 ∪ … ∪ part_{k−1})); part 0 and parts whose box meets no earlier
/// part use their own closed forms, the others the octree on their box with the SDF
/// max(d_k, −min_{j<k} d_j), with an error allowance tol·V/n each.
pub(crate) fn union_volume_and_centroid(parts: &[Shape], tol: f64) -> (f64, [f64; 3]) {
    let own: Vec<(f64, [f64; 3])> = parts.iter().map(|s| s.volume_and_centroid(tol)).collect();
    let v_estimate: f64 = own.iter().map(|p| p.0).sum();
    let allowance = tol * v_estimate / parts.len() as f64;
    let (mut v, mut m) = (0.0, [0.0; 3]);
    for (k, part) in parts.iter().enumerate() {
        let (lo, hi) = part.bounding_box();
        let overlaps = parts[..k].iter().any(|q| {
            let (l2, h2) = q.bounding_box();
            (0..3).all(|a| l2[a] < hi[a] && lo[a] < h2[a])
        });
        let (vk, ck) = if !overlaps {
            own[k]
        } else {
            let earlier = &parts[..k];
            let sdf = |x: [f64; 3]| {
                let d_prev = earlier
                    .iter()
                    .map(|q| q.distance(x))
                    .fold(f64::INFINITY, f64::min);
                part.distance(x).max(-d_prev)
            };
            let ext: Vec<f64> = (0..3).map(|a| hi[a] - lo[a]).collect();
            let surface = 2.0 * (ext[0] * ext[1] + ext[1] * ext[2] + ext[2] * ext[0]);
            let pad = 0.01 * ext.iter().cloned().fold(0.0, f64::max);
            solid_octree(
                &sdf,
                lo.map(|l| l - pad),
                hi.map(|h| h + pad),
                3.0 * allowance / surface,
                9,
            )
        };
        v += vk;
        for a in 0..3 {
            m[a] += vk * ck[a];
        }
    }
    (v, m.map(|x| x / v))
}

/// Solid volume and centroid of {sdf < 0} within the box [lo, hi].
fn solid_octree(
    sdf: &impl Fn([f64; 3]) -> f64,
    lo: [f64; 3],
    hi: [f64; 3],
    tol_e: f64,
    max_depth: u32,
) -> (f64, [f64; 3]) {
    let c = [
        0.5 * (lo[0] + hi[0]),
        0.5 * (lo[1] + hi[1]),
        0.5 * (lo[2] + hi[2]),
    ];
    let half = [
        0.5 * (hi[0] - lo[0]),
        0.5 * (hi[1] - lo[1]),
        0.5 * (hi[2] - lo[2]),
    ];
    let mut rel = |r: [f64; 3]| sdf([c[0] + r[0], c[1] + r[1], c[2] + r[2]]);
    let mut acc = [0.0; 4];
    cell_node(&mut rel, [0.0; 3], half, 0, max_depth, tol_e, &mut acc);
    let v_box = 8.0 * half[0] * half[1] * half[2];
    let v_solid = v_box - acc[0];
    if v_solid <= 0.0 {
        return (0.0, c);
    }
    // Fluid moments are about the box centre; the box's own moment about it is 0.
    let centroid = [
        c[0] - acc[1] / v_solid,
        c[1] - acc[2] / v_solid,
        c[2] - acc[3] / v_solid,
    ];
    (v_solid, centroid)
}

fn face_node(
    lat: &mut FaceLattice,
    c: [i32; 2],
    half: i32,
    depth: u32,
    tol_e: f64,
    acc: &mut [f64; 3],
) {
    let h = [half as f64 * lat.step[0], half as f64 * lat.step[1]];
    let cuv = lat.uv(c[0], c[1]);
    let half_diagonal = (h[0] * h[0] + h[1] * h[1]).sqrt();
    let a = 4.0 * h[0] * h[1];
    // A corner already sampled (the parent's centre or corner) decides the node without a
    // new evaluation when it is farther from the surface than the node's diagonal.
    let mut d0 = f64::NAN;
    for (su, sv) in [(-1, -1), (1, -1), (-1, 1), (1, 1)] {
        let dk = lat.peek(c[0] + su * half, c[1] + sv * half);
        if dk.abs() >= 2.0 * half_diagonal {
            d0 = dk;
            break;
        }
    }
    if d0.is_nan() {
        d0 = lat.get(c[0], c[1]);
    }
    if d0 >= half_diagonal {
        acc[0] += a;
        acc[1] += a * cuv[0];
        acc[2] += a * cuv[1];
        return;
    }
    if d0 <= -half_diagonal {
        return;
    }
    let dmm = lat.get(c[0] - half, c[1] - half);
    let dpm = lat.get(c[0] + half, c[1] - half);
    let dmp = lat.get(c[0] - half, c[1] + half);
    let dpp = lat.get(c[0] + half, c[1] + half);
    let nonlinearity = (d0 - 0.25 * (dmm + dpm + dmp + dpp)).abs();
    if depth >= MAX_DEPTH || nonlinearity <= tol_e {
        let gu = ((dpm + dpp) - (dmm + dmp)) / (4.0 * h[0]);
        let gv = ((dmp + dpp) - (dmm + dpm)) / (4.0 * h[1]);
        let (area, mu, mv) = clip_rect(h, d0, gu, gv);
        acc[0] += area;
        acc[1] += mu + area * cuv[0];
        acc[2] += mv + area * cuv[1];
        return;
    }
    let q = half / 2;
    for (su, sv) in [(-1, -1), (1, -1), (-1, 1), (1, 1)] {
        face_node(
            lat,
            [c[0] + su * q, c[1] + sv * q],
            q,
            depth + 1,
            tol_e,
            acc,
        );
    }
}

/// Area and first moments (about the rectangle's centre) of {d0 + gu·u + gv·v > 0} within
/// [−h0, h0] × [−h1, h1], by exact polygon clipping.
fn clip_rect(h: [f64; 2], d0: f64, gu: f64, gv: f64) -> (f64, f64, f64) {
    let reach = gu.abs() * h[0] + gv.abs() * h[1];
    if d0 - reach >= 0.0 {
        return (4.0 * h[0] * h[1], 0.0, 0.0);
    }
    if d0 + reach <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let verts = [[-h[0], -h[1]], [h[0], -h[1]], [h[0], h[1]], [-h[0], h[1]]];
    let phi = verts.map(|p| d0 + gu * p[0] + gv * p[1]);
    let mut poly = [[0.0f64; 2]; 8];
    let mut n = 0;
    for k in 0..4 {
        let (p, fp) = (verts[k], phi[k]);
        let (q, fq) = (verts[(k + 1) % 4], phi[(k + 1) % 4]);
        if fp > 0.0 {
            poly[n] = p;
            n += 1;
        }
        if (fp > 0.0) != (fq > 0.0) {
            let t = fp / (fp - fq);
            poly[n] = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
            n += 1;
        }
    }
    let (mut a2, mut mx6, mut my6) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let p = poly[k];
        let q = poly[(k + 1) % n];
        let cross = p[0] * q[1] - q[0] * p[1];
        a2 += cross;
        mx6 += (p[0] + q[0]) * cross;
        my6 += (p[1] + q[1]) * cross;
    }
    (0.5 * a2, mx6 / 6.0, my6 / 6.0)
}

fn cell_node(
    sdf: &mut impl Sdf,
    c: [f64; 3],
    h: [f64; 3],
    depth: u32,
    max_depth: u32,
    tol_e: f64,
    acc: &mut [f64; 4],
) {
    let d0 = sdf.at(c);
    let half_diagonal = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
    let v = 8.0 * h[0] * h[1] * h[2];
    if d0 >= half_diagonal {
        acc[0] += v;
        for k in 0..3 {
            acc[k + 1] += v * c[k];
        }
        return;
    }
    if d0 <= -half_diagonal {
        return;
    }
    // Corner k has signs (bit 0 → x, bit 1 → y, bit 2 → z).
    let corners = std::array::from_fn(|k| {
        let s = corner_signs(k);
        [c[0] + s[0] * h[0], c[1] + s[1] * h[1], c[2] + s[2] * h[2]]
    });
    let d = sdf.corners(&corners);
    let mean = d.iter().sum::<f64>() / 8.0;
    if depth >= max_depth || (d0 - mean).abs() <= tol_e {
        let mut g = [0.0; 3];
        for (k, dk) in d.iter().enumerate() {
            let s = corner_signs(k);
            for a in 0..3 {
                g[a] += s[a] * dk;
            }
        }
        for a in 0..3 {
            g[a] /= 8.0 * h[a];
        }
        let (vf, m) = box_halfspace(h, d0, g);
        acc[0] += vf;
        for k in 0..3 {
            acc[k + 1] += m[k] + vf * c[k];
        }
        return;
    }
    let q = [0.5 * h[0], 0.5 * h[1], 0.5 * h[2]];
    for k in 0..8 {
        let s = corner_signs(k);
        let child = [c[0] + s[0] * q[0], c[1] + s[1] * q[1], c[2] + s[2] * q[2]];
        cell_node(sdf, child, q, depth + 1, max_depth, tol_e, acc);
    }
}

fn corner_signs(k: usize) -> [f64; 3] {
    [
        if k & 1 == 0 { -1.0 } else { 1.0 },
        if k & 2 == 0 { -1.0 } else { 1.0 },
        if k & 4 == 0 { -1.0 } else { 1.0 },
    ]
}

/// Volume and first moments (about the box centre) of {d0 + g·x > 0} within the box of half
/// sizes h. The cross-section normal to axis `a` has an area (moments) piecewise quadratic
/// (cubic) in x_a with breakpoints where the plane passes an edge parallel to a, so
/// Simpson's rule on each piece is exact. `a` is the axis of the smallest |g_a|: the
/// in-section gradient is then nonzero and the area continuous (for a plane normal to a
/// the area would jump, and Simpson's rule would see the jump at a node).
fn box_halfspace(h: [f64; 3], d0: f64, g: [f64; 3]) -> (f64, [f64; 3]) {
    let reach = g[0].abs() * h[0] + g[1].abs() * h[1] + g[2].abs() * h[2];
    if d0 - reach >= 0.0 {
        return (8.0 * h[0] * h[1] * h[2], [0.0; 3]);
    }
    if d0 + reach <= 0.0 {
        return (0.0, [0.0; 3]);
    }
    let a = (0..3).fold(0, |m, k| if g[k].abs() < g[m].abs() { k } else { m });
    let (p, q) = ((a + 1) % 3, (a + 2) % 3);
    let mut nodes = [0.0f64; 6];
    let mut n = 0;
    nodes[n] = -h[a];
    n += 1;
    if g[a] != 0.0 {
        for (sp, sq) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            let z = -(d0 + g[p] * sp * h[p] + g[q] * sq * h[q]) / g[a];
            if z > -h[a] && z < h[a] {
                nodes[n] = z;
                n += 1;
            }
        }
    }
    nodes[n] = h[a];
    n += 1;
    nodes[..n].sort_by(f64::total_cmp);
    let section = |z: f64| {
        let (area, mp, mq) = clip_rect([h[p], h[q]], d0 + g[a] * z, g[p], g[q]);
        [area, mp, mq, area * z]
    };
    let mut out = [0.0; 4];
    let mut fa = section(nodes[0]);
    for k in 0..n - 1 {
        let (za, zb) = (nodes[k], nodes[k + 1]);
        if zb <= za {
            continue;
        }
        let fm = section(0.5 * (za + zb));
        let fb = section(zb);
        for i in 0..4 {
            out[i] += (zb - za) / 6.0 * (fa[i] + 4.0 * fm[i] + fb[i]);
        }
        fa = fb;
    }
    let mut m = [0.0; 3];
    m[p] = out[1];
    m[q] = out[2];
    m[a] = out[3];
    (out[0], m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn memoised_cell_fractions_are_the_plain_octree_bit_for_bit() {
        // Cells cut by the surfaces whose distances are memoised (ellipsoid: Newton; REMUS:
        // Myring root finding and fins), at sizes and offsets whose relative corner
        // coordinates round differently: the memo may miss a shared point, never change it.
        for shape in [
            Shape::Ellipsoid {
                semi_axes: [0.665, 0.0955, 0.0955],
            },
            Shape::remus100(true),
        ] {
            let mut cut = 0;
            for k in 0..400 {
                let t = k as f64 / 400.0;
                let a = 23.0 * t;
                let r = 0.09 + 0.02 * (7.0 * a).sin();
                let c = [-0.65 + 1.3 * t, r * a.cos(), r * a.sin()];
                let size = [0.0137 + 0.01 * t, 0.0129, 0.0211 - 0.008 * t];
                let f = cell_fluid_fraction(&shape, c, size);
                let g = cell_fluid_fraction_unmemoised(&shape, c, size);
                assert_eq!(f.to_bits(), g.to_bits(), "cell at {c:?}: {f} vs {g}");
                cut += usize::from(f > 0.0 && f < 1.0);
            }
            assert!(cut > 50, "only {cut} cut cells tested");
        }
    }

    #[test]
    fn box_halfspace_axis_aligned_planes_are_exact() {
        let h = [0.5, 0.3, 0.7];
        for a in 0..3 {
            let mut g = [0.0; 3];
            g[a] = 1.0;
            let (v, m) = box_halfspace(h, 0.1, g);
            // {x_a > −0.1}: slab of thickness h_a + 0.1.
            let area = 4.0 * h[(a + 1) % 3] * h[(a + 2) % 3];
            assert!((v - area * (h[a] + 0.1)).abs() < 1e-14, "axis {a}: {v}");
            assert!((m[a] - area * 0.5 * (h[a] * h[a] - 0.01)).abs() < 1e-14);
        }
    }

    #[test]
    fn box_halfspace_matches_brute_force() {
        let h = [0.5, 0.3, 0.7];
        let g = [0.3, -0.8, 0.52];
        let d0 = 0.1;
        let (v, m) = box_halfspace(h, d0, g);
        let n = 200;
        let (mut vb, mut mb) = (0.0, [0.0; 3]);
        let dv = 8.0 * h[0] * h[1] * h[2] / (n * n * n) as f64;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let x = [
                        -h[0] + 2.0 * h[0] * (i as f64 + 0.5) / n as f64,
                        -h[1] + 2.0 * h[1] * (j as f64 + 0.5) / n as f64,
                        -h[2] + 2.0 * h[2] * (k as f64 + 0.5) / n as f64,
                    ];
                    if d0 + g[0] * x[0] + g[1] * x[1] + g[2] * x[2] > 0.0 {
                        vb += dv;
                        for a in 0..3 {
                            mb[a] += dv * x[a];
                        }
                    }
                }
            }
        }
        // Midpoint sampling of a plane-cut box errs by O(1/n) of the cut area: 200³ → ~1e-3.
        assert!((v - vb).abs() < 2e-3 * vb, "{v} vs {vb}");
        for a in 0..3 {
            assert!(
                (m[a] - mb[a]).abs() < 2e-3 * vb,
                "moment {a}: {} vs {}",
                m[a],
                mb[a]
            );
        }
    }
}
