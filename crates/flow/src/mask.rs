//! The body on the grid: face apertures β, the body-flux vectors g_{c,j}, the faces that carry
//! the rigid velocity, and the no-slip wall links.
//!
//! Body flux (team brief): for the rigid velocity V = (U, Ω) about the pivot, the flux the body
//! surface pushes into cell c is q_c = Σ_j V_j g_{c,j} with
//!
//! ```text
//! g_{c,j} = −Σ_{faces f of c} β_f area_f (e_j(x_f) · n_f,out),
//! e_j(x) = unit vector j (j < 3),   e_j(x) = e_{j−3} × (x − x_pivot) (j ≥ 3),
//! ```
//!
//! x_f the wet centroid of the face. A rigid field is divergence-free, so the closed surface
//! (wet faces + body surface inside c) carries zero net flux and g_{c,j} is exactly the flux of
//! e_j through the body surface inside c: continuity reads D_β u + q = 0. The same vectors give
//! the pressure force F_j = Σ_c p_c g_{c,j} (force.rs).

use crate::grid::{Grid, PAD};
use casefile::FieldError;

/// What the mask needs from a body shape (body-frame coordinates, metres).
pub trait Geometry: Sync {
    /// Signed distance, negative inside.
    fn distance(&self, x: [f64; 3]) -> f64;
    /// Wet fraction of the axis-aligned face centred at `centre`, normal to `axis`, with side
    /// lengths `size` along the two other axes in increasing axis order, and its wet centroid.
    fn face_fraction(&self, centre: [f64; 3], axis: usize, size: [f64; 2]) -> (f64, [f64; 3]);
    /// Fluid volume fraction of the axis-aligned cell (centre, side lengths).
    fn cell_fraction(&self, centre: [f64; 3], size: [f64; 3]) -> f64;
    /// A cheap bound b on [`Geometry::distance`], 1-Lipschitz, with `distance(x) ≥ b(x)`
    /// wherever b(x) > 0 (a value ≤ 0 says nothing). The mask skips `distance` for the faces
    /// and cells that the bound alone puts far in the fluid, where the distance's value is
    /// never read (`Mask::new`), so an honest bound changes no bit of the mask; −∞ (the
    /// default) evaluates everything.
    fn distance_lower_bound(&self, _x: [f64; 3]) -> f64 {
        f64::NEG_INFINITY
    }
}

/// A case file's body as the mask sees it (the distance bound: [`Shape::distance_lower_bound`]).
impl Geometry for crate::Shape {
    fn distance(&self, x: [f64; 3]) -> f64 {
        crate::Shape::distance(self, x)
    }
    fn face_fraction(&self, centre: [f64; 3], axis: usize, size: [f64; 2]) -> (f64, [f64; 3]) {
        crate::body::face_fluid_fraction(self, centre, axis, size)
    }
    fn cell_fraction(&self, centre: [f64; 3], size: [f64; 3]) -> f64 {
        crate::body::cell_fluid_fraction(self, centre, size)
    }
    fn distance_lower_bound(&self, x: [f64; 3]) -> f64 {
        crate::Shape::distance_lower_bound(self, x)
    }
}

/// No body at all (periodic-like verification boxes).
pub struct NoBody;

impl Geometry for NoBody {
    fn distance(&self, _x: [f64; 3]) -> f64 {
        f64::INFINITY
    }
    fn face_fraction(&self, centre: [f64; 3], _axis: usize, _size: [f64; 2]) -> (f64, [f64; 3]) {
        (1.0, centre)
    }
    fn cell_fraction(&self, _centre: [f64; 3], _size: [f64; 3]) -> f64 {
        1.0
    }
}

/// A cut cell: its padded index, its Poisson index and its six body-flux components.
#[derive(Clone, Debug)]
pub struct BodyCell {
    pub padded: usize,
    pub cell: usize,
    pub g: [f64; 6],
}

/// A face whose velocity is the rigid-body velocity (solid, or under no-slip a face whose
/// centre lies inside the body).
#[derive(Clone, Debug)]
pub struct RigidFace {
    pub padded: usize,
    pub x: [f64; 3],
}

/// A stencil link from a fluid velocity node to a node inside the body (no-slip): the
/// diffusion uses the wall at fraction `theta` of the link instead of the inner node.
#[derive(Clone, Debug)]
pub struct WallLink {
    /// Velocity component and padded face index of the fluid node.
    pub comp: usize,
    pub padded: usize,
    /// Padded index offset to the inner neighbour (same component).
    pub offset: isize,
    /// Direction of the link and its distance between nodes.
    pub dir: usize,
    pub dist: f64,
    /// Wall position along the link, as a fraction of `dist` (φ_f / (φ_f − φ_nb)).
    pub theta: f64,
    /// Link area over the momentum-cell volume [1/m], and the link area [m²].
    pub area_over_volume: f64,
    pub area: f64,
    /// Wall point (where the rigid velocity is taken).
    pub x_wall: [f64; 3],
    /// Centre of the fluid node's face [m].
    pub x_face: [f64; 3],
    /// Signed wall distance of the fluid node's face centre (φ_f) [m].
    pub wall_distance: f64,
    /// |n · e_dir| estimated from the signed distances at the link's ends, (φ_f − φ_nb)/dist
    /// in [0, 1]: the wall area the link stands for is `area · normal_cos` (wall model).
    pub normal_cos: f64,
}

/// Wall-clock seconds of the phases of [`Mask::new_timed`], in order.
#[derive(Clone, Copy, Debug, Default)]
pub struct MaskTimings {
    /// Signed distances and wet fractions of every face.
    pub faces: f64,
    /// Fluid volume fractions of the cells near the surface and the wholly solid cells
    /// (their faces dried).
    pub cells: f64,
    /// Dual volumes 1/δ_f (half-cell fractions next to cut faces).
    pub dual_volumes: f64,
    /// Body-flux vectors of the cut cells.
    pub body_cells: f64,
    /// Wall links (and the free-slip wall crossings).
    pub links: f64,
}

impl MaskTimings {
    /// Sum of the phases [s].
    pub fn total(&self) -> f64 {
        self.faces + self.cells + self.dual_volumes + self.body_cells + self.links
    }
}

/// The body's imprint on the grid.
#[derive(Clone, Debug)]
pub struct Mask {
    /// Face apertures per direction, padded layout.
    pub beta: [Vec<f64>; 3],
    /// 1/δ_f per face: the gradient (G p)_f = (p_nb − p_c)/δ_f uses the fluid-volume dual
    /// distance δ_f = W_f/(β_f A_f) (see [`Mask::new`]); 0 on dry faces.
    pub inv_dist: [Vec<f64>; 3],
    /// Fluid volume fraction of each cell (padded; 1 away from the body).
    pub volume_fraction: Vec<f64>,
    /// Cut cells with their body-flux vectors.
    pub body_cells: Vec<BodyCell>,
    /// Faces set to the rigid velocity, per component.
    pub rigid: [Vec<RigidFace>; 3],
    /// No-slip wall links (under free slip: the links into dry faces, which carry no stress).
    pub wall_links: Vec<WallLink>,
    /// Under free slip, the links where φ changes sign (the wall model's wall points); empty
    /// under no-slip, where they are `wall_links` ([`Mask::crossing_links`]).
    pub wall_crossings: Vec<WallLink>,
    /// Fluid volume of the cut cells minus full volume (sum), for diagnostics [m³]: the
    /// body volume the apertures imply is not needed by the method; kept for reports.
    pub cut_cells: usize,
}

/// Face centre of component-d face at padded (ip, jp, kp).
#[inline]
pub fn face_centre(g: &Grid, d: usize, p: [usize; 3]) -> [f64; 3] {
    let mut x = [0.0; 3];
    for e in 0..3 {
        x[e] = if e == d {
            g.edge[e][p[e]]
        } else {
            g.centre[e][p[e]]
        };
    }
    x
}

/// Rigid unit field j at x (translation e_j or rotation e_{j−3} × (x − pivot)).
#[inline]
pub fn unit_field(j: usize, x: [f64; 3], pivot: [f64; 3]) -> [f64; 3] {
    let mut v = [0.0; 3];
    if j < 3 {
        v[j] = 1.0;
    } else {
        let r = [x[0] - pivot[0], x[1] - pivot[1], x[2] - pivot[2]];
        let a = j - 3;
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        // e_a × r: component b = −r_c, component c = r_b.
        v[b] = -r[c];
        v[c] = r[b];
    }
    v
}

/// Rigid velocity U + Ω × (x − pivot), component d.
#[inline]
pub fn rigid_velocity(v: &[f64; 6], x: [f64; 3], pivot: [f64; 3], d: usize) -> f64 {
    let r = [x[0] - pivot[0], x[1] - pivot[1], x[2] - pivot[2]];
    let (e, f) = ((d + 1) % 3, (d + 2) % 3);
    v[d] + v[3 + e] * r[f] - v[3 + f] * r[e]
}

impl Mask {
    /// Build the mask of `body` on `grid`. Under `no_slip` faces whose centre is inside the
    /// body are rigid and the wall links carry the wall distance; otherwise (free slip) only
    /// the solid faces are rigid and the links into them carry no stress.
    ///
    /// The grid's size is checked before anything is allocated: a grid whose padded length
    /// overflows, or whose mask arrays cannot be allocated, is refused with field `grid`
    /// (a `--cells-per-length 1e7` REMUS grid panicked with "capacity overflow" here).
    pub fn new(
        grid: &Grid,
        body: &dyn Geometry,
        pivot: [f64; 3],
        no_slip: bool,
    ) -> Result<Self, FieldError> {
        Self::new_timed(grid, body, pivot, no_slip).map(|(m, _)| m)
    }

    /// [`Mask::new`] with the wall-clock time of each phase (set-up profiling).
    pub fn new_timed(
        grid: &Grid,
        body: &dyn Geometry,
        pivot: [f64; 3],
        no_slip: bool,
    ) -> Result<(Self, MaskTimings), FieldError> {
        let mut timings = MaskTimings::default();
        let mut clock = std::time::Instant::now();
        let mut lap = |slot: &mut f64| {
            let now = std::time::Instant::now();
            *slot = (now - clock).as_secs_f64();
            clock = now;
        };
        check_size(grid)?;
        let mut beta: [Vec<f64>; 3] = [
            filled(grid.len, 1.0)?,
            filled(grid.len, 1.0)?,
            filled(grid.len, 1.0)?,
        ];
        let mut centroid: [Vec<[f64; 3]>; 3] = Default::default();
        let mut rigid: [Vec<RigidFace>; 3] = Default::default();
        let mut phi: [Vec<f64>; 3] = Default::default();
        let n = grid.n;
        // Largest cell width within two cells of each index, per axis: around a face at p,
        // `reach` bounds its half-diagonal, the length of each of its links and the distance
        // from a neighbour face to the centres of that face's cells.
        let reach: [Vec<f64>; 3] = std::array::from_fn(|e| {
            let w = &grid.width[e];
            (0..w.len())
                .map(|i| {
                    w[i.saturating_sub(2)..(i + 3).min(w.len())]
                        .iter()
                        .fold(0.0, |m: f64, x| m.max(*x))
                })
                .collect()
        });
        for d in 0..3 {
            centroid[d] = filled(grid.len, [0.0; 3])?;
            phi[d] = filled(grid.len, f64::INFINITY)?;
            let (a, b) = ((d + 1) % 3, (d + 2) % 3);
            let mut hi = [PAD + n[0], PAD + n[1], PAD + n[2]];
            hi[d] += 1;
            // A wholly wet face's wet centroid is its centre: the faces the bound settles
            // below are not returned by the plane loop at all (most of the grid).
            for kp in PAD..hi[2] {
                for jp in PAD..hi[1] {
                    for ip in PAD..hi[0] {
                        centroid[d][grid.at(ip, jp, kp)] = face_centre(grid, d, [ip, jp, kp]);
                    }
                }
            }
            // Fractions in parallel over planes, scattered in plane order (deterministic).
            let rows = crate::par::map_planes(PAD..hi[2], |kp| {
                let mut out = Vec::new();
                for jp in PAD..hi[1] {
                    for ip in PAD..hi[0] {
                        let p = [ip, jp, kp];
                        let idx = grid.at(ip, jp, kp);
                        let x = face_centre(grid, d, p);
                        // Far in the fluid by the bound (1-Lipschitz): the face is wet
                        // (distance > 3s > its half-diagonal), so are its link neighbours
                        // (> 2s) and the cells next to them (centres > 1.5s): no cell here is
                        // solid, no face is rigid or dry, no link starts or ends here, and φ
                        // (left at +∞ instead of the distance) is never read. β = 1 and the
                        // centroid are set already.
                        let s = reach[0][ip].max(reach[1][jp]).max(reach[2][kp]);
                        if body.distance_lower_bound(x) > 3.0 * s {
                            continue;
                        }
                        let (lo, hi_axis) = (a.min(b), a.max(b));
                        let size = [grid.width[lo][p[lo]], grid.width[hi_axis][p[hi_axis]]];
                        let dist = body.distance(x);
                        let half_diag = 0.5 * (size[0] * size[0] + size[1] * size[1]).sqrt();
                        let (frac, xc) = if dist > half_diag * 1.01 {
                            (1.0, x)
                        } else if dist < -half_diag * 1.01 {
                            (0.0, x)
                        } else {
                            body.face_fraction(x, d, size)
                        };
                        // Slivers below 1e-9 of the face carry nothing measurable and would
                        // only make the operator stiff.
                        let frac = if frac < 1e-9 { 0.0 } else { frac.min(1.0) };
                        out.push((idx, frac, xc, dist, x));
                    }
                }
                out
            });
            for (idx, frac, xc, dist, x) in rows.into_iter().flatten() {
                phi[d][idx] = dist;
                beta[d][idx] = frac;
                centroid[d][idx] = xc;
                if frac == 0.0 || (no_slip && dist <= 0.0) {
                    rigid[d].push(RigidFace { padded: idx, x });
                }
            }
        }
        lap(&mut timings.faces);
        // Fluid volume fractions of the cells near the surface, and the wholly solid cells: a
        // face that borders a wholly solid cell carries no flux, whatever its own fraction.
        // This settles faces lying exactly in a plane of the surface (a cube's faces on grid
        // planes), which the face fraction alone counts as wet. One pass: the solid test
        // needs the very fraction the volume fraction is.
        let rows = crate::par::map_planes(PAD..PAD + n[2], |kp| {
            let mut out = Vec::new();
            for jp in PAD..PAD + n[1] {
                for ip in PAD..PAD + n[0] {
                    let x = [grid.centre[0][ip], grid.centre[1][jp], grid.centre[2][kp]];
                    let size = [grid.width[0][ip], grid.width[1][jp], grid.width[2][kp]];
                    let half_diag =
                        0.5 * (size[0] * size[0] + size[1] * size[1] + size[2] * size[2]).sqrt();
                    // The bound puts the distance above the half-diagonal: wholly fluid.
                    if body.distance_lower_bound(x) > 1.5 * half_diag {
                        continue;
                    }
                    let dist = body.distance(x);
                    if dist > half_diag * 1.01 {
                        continue;
                    }
                    let vf = if dist < -half_diag * 1.01 {
                        0.0
                    } else {
                        body.cell_fraction(x, size)
                    };
                    // Centre within half a cell of the fluid: the cell holds fluid; deeper
                    // than the half-diagonal: its faces are dry already.
                    let solid = !(dist > -0.5 * (1.0 - 1e-6) * size[0].min(size[1]).min(size[2])
                        || dist < -half_diag * 1.01)
                        && vf < 1e-9;
                    out.push((grid.at(ip, jp, kp), vf, solid));
                }
            }
            out
        });
        let mut volume_fraction = filled(grid.len, 1.0)?;
        for &(c, vf, solid) in rows.iter().flatten() {
            volume_fraction[c] = vf;
            if !solid {
                continue;
            }
            for d in 0..3 {
                for f in [c, c + grid.stride[d]] {
                    if beta[d][f] > 0.0 {
                        beta[d][f] = 0.0;
                        let p = [
                            f % grid.stride[1],
                            (f % grid.stride[2]) / grid.stride[1],
                            f / grid.stride[2],
                        ];
                        rigid[d].push(RigidFace {
                            padded: f,
                            x: face_centre(grid, d, p),
                        });
                    }
                }
            }
        }
        lap(&mut timings.cells);
        // Dual (momentum) volume of each face for the pressure gradient: every cell hands the
        // fluid in its half next to a d-face to that face (all its fluid if the opposite face
        // is dry), so the kinetic
        // energy ½ρ Σ_f W_f u_f² counts all the fluid, also the layer between a wall and the
        // first cell centre (without this a wall lying in a grid plane loses that layer and
        // the added mass is biased by O(h)). Away from the body W_f = A_f·link_f exactly.
        // D_β G with G = (p_nb − p_c)/δ_f stays the Poisson operator (coefficients β·link/δ).
        let mut inv_dist: [Vec<f64>; 3] = [
            filled(grid.len, 0.0)?,
            filled(grid.len, 0.0)?,
            filled(grid.len, 0.0)?,
        ];
        for d in 0..3 {
            let sd = grid.stride[d];
            let mut hi = [PAD + n[0], PAD + n[1], PAD + n[2]];
            hi[d] += 1;
            let beta = &beta;
            let volume_fraction = &volume_fraction;
            // Each plane writes its own slice (no per-face list to scatter).
            let plane_len = grid.stride[2];
            crate::par::for_planes(&mut inv_dist[d], plane_len, PAD..hi[2], |kp, plane| {
                for jp in PAD..hi[1] {
                    for ip in PAD..hi[0] {
                        let p = [ip, jp, kp];
                        let f = grid.at(ip, jp, kp);
                        let link = grid.link[d][p[d]];
                        let b = beta[d][f];
                        if b == 0.0 {
                            continue;
                        }
                        // Share of cell c towards its face `own` (the other d-face `other`):
                        // the fluid in the half of c next to `own`, and all of c's fluid if
                        // `other` is dry (that fluid can only move through `own`).
                        let share =
                            |c: usize, own_is_high: bool, other: usize, width: f64| -> f64 {
                                let vf = volume_fraction[c];
                                if vf == 1.0 && beta[d][other] == 1.0 {
                                    return 0.5 * width;
                                }
                                if beta[d][other] == 0.0 {
                                    return vf * width;
                                }
                                let q = [
                                    c % grid.stride[1],
                                    (c % grid.stride[2]) / grid.stride[1],
                                    c / grid.stride[2],
                                ];
                                let mut x = [
                                    grid.centre[0][q[0]],
                                    grid.centre[1][q[1]],
                                    grid.centre[2][q[2]],
                                ];
                                let mut size = [
                                    grid.width[0][q[0]],
                                    grid.width[1][q[1]],
                                    grid.width[2][q[2]],
                                ];
                                x[d] += if own_is_high {
                                    0.25 * width
                                } else {
                                    -0.25 * width
                                };
                                size[d] = 0.5 * width;
                                0.5 * width * body.cell_fraction(x, size)
                            };
                        let mut w_over_a = 0.0;
                        if p[d] > PAD {
                            w_over_a += share(f - sd, true, f - sd, grid.width[d][p[d] - 1]);
                        }
                        if p[d] < PAD + n[d] {
                            w_over_a += share(f, false, f + sd, grid.width[d][p[d]]);
                        }
                        // δ = W/(β A), kept within [¼, 4]·link so that slivers cannot make
                        // the operator stiff (any positive δ keeps the scheme consistent).
                        let delta = (w_over_a / b).clamp(0.25 * link, 4.0 * link);
                        plane[f - kp * plane_len] = 1.0 / delta;
                    }
                }
            });
        }
        lap(&mut timings.dual_volumes);
        // Body-flux vectors of the cut cells.
        let mut body_cells = Vec::new();
        let s = grid.stride;
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let c = grid.cell_index(i, j, k);
                    let mut any_cut = false;
                    let mut any_wet = false;
                    for d in 0..3 {
                        for f in [c, c + s[d]] {
                            any_cut |= beta[d][f] < 1.0;
                            any_wet |= beta[d][f] > 0.0;
                        }
                    }
                    if !(any_cut && any_wet) {
                        continue;
                    }
                    let mut gc = [0.0; 6];
                    let pc = [i + PAD, j + PAD, k + PAD];
                    for d in 0..3 {
                        let (a, b) = ((d + 1) % 3, (d + 2) % 3);
                        let area = grid.width[a][pc[a]] * grid.width[b][pc[b]];
                        for (f, sign) in [(c, -1.0), (c + s[d], 1.0)] {
                            let wet = beta[d][f] * area;
                            if wet == 0.0 {
                                continue;
                            }
                            for (j6, gj) in gc.iter_mut().enumerate() {
                                *gj -= wet * sign * unit_field(j6, centroid[d][f], pivot)[d];
                            }
                        }
                    }
                    body_cells.push(BodyCell {
                        padded: c,
                        cell: i + n[0] * (j + n[1] * k),
                        g: gc,
                    });
                }
            }
        }
        lap(&mut timings.body_cells);
        let wall_links = build_links(grid, &beta, &phi, no_slip);
        // The wall model counts the wall where φ changes sign along a grid line (the no-slip
        // rule): under free slip a line grazing the body may hold no dry face at all, and the
        // free-slip links then miss 13 % of a sphere's area at 16 cells/D.
        let wall_crossings = if no_slip {
            Vec::new()
        } else {
            build_links(grid, &beta, &phi, true)
        };
        lap(&mut timings.links);
        let cut_cells = body_cells.len();
        let mask = Self {
            beta,
            inv_dist,
            volume_fraction,
            body_cells,
            rigid,
            wall_links,
            wall_crossings,
            cut_cells,
        };
        Ok((mask, timings))
    }

    /// The links at which the wall crosses the grid lines (φ_f > 0 ≥ φ_nb or a dry
    /// neighbour): `wall_links` under no-slip, `wall_crossings` otherwise.
    pub fn crossing_links(&self) -> &[WallLink] {
        if self.wall_crossings.is_empty() {
            &self.wall_links
        } else {
            &self.wall_crossings
        }
    }

    /// The cut cells that are long across the wall: whose width along the surface normal
    /// exceeds `max_aspect` times their shortest side, and the worst of them. The normal is
    /// the cell's area-weighted one, g_{c,0..3} (the flux of e_j through the body surface in
    /// c is ∫ n_j dA), and the width along it Σ_d |n_d| w_d. A graded grid
    /// ([`crate::GridSpec::refine`]) makes such cells where a box's slab crosses the body
    /// outside the box with the surface facing the long side (a nose, a tail): the sliver
    /// cells among them are weakly tied to their neighbours in the pressure equation, and their
    /// pressure alternates from step to step (docs/towing.md, "A refined stern"). Cells long
    /// along the wall (a parallel middle body in the same slab) are not counted.
    pub fn elongated_cut_cells(&self, grid: &Grid, max_aspect: f64) -> ElongatedCutCells {
        let mut out = ElongatedCutCells::default();
        for bc in &self.body_cells {
            let p = grid.position(bc.padded);
            let w = [0, 1, 2].map(|d| grid.width[d][p[d]]);
            let area = (bc.g[0] * bc.g[0] + bc.g[1] * bc.g[1] + bc.g[2] * bc.g[2]).sqrt();
            if area == 0.0 {
                continue;
            }
            let across: f64 = (0..3).map(|d| bc.g[d].abs() / area * w[d]).sum();
            let aspect = across / w.iter().fold(f64::INFINITY, |m, x| m.min(*x));
            if aspect > max_aspect {
                out.count += 1;
                if aspect > out.worst_aspect {
                    out.worst_aspect = aspect;
                    out.worst_centre = [0, 1, 2].map(|d| grid.centre[d][p[d]]);
                }
            }
        }
        out
    }
}

/// What [`Mask::elongated_cut_cells`] found.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ElongatedCutCells {
    /// Cut cells long across the wall beyond the aspect ratio asked for.
    pub count: usize,
    /// The largest ratio among them (0 if none), width along the normal over the shortest
    /// side, and that cell's centre [m].
    pub worst_aspect: f64,
    pub worst_centre: [f64; 3],
}

/// Wall links from every wet fluid node to its inner neighbours (module doc): inner is a dry
/// face, and under `no_slip` also a face whose centre lies inside the body (φ ≤ 0), which
/// is then not a fluid node itself.
fn build_links(
    grid: &Grid,
    beta: &[Vec<f64>; 3],
    phi: &[Vec<f64>; 3],
    no_slip: bool,
) -> Vec<WallLink> {
    let n = grid.n;
    let s = grid.stride;
    let mut wall_links = Vec::new();
    for d in 0..3 {
        let mut hi = [PAD + n[0], PAD + n[1], PAD + n[2]];
        hi[d] += 1;
        for kp in PAD..hi[2] {
            for jp in PAD..hi[1] {
                for ip in PAD..hi[0] {
                    let p = [ip, jp, kp];
                    let idx = grid.at(ip, jp, kp);
                    let pf = phi[d][idx];
                    if beta[d][idx] == 0.0 || (no_slip && pf <= 0.0) {
                        continue;
                    }
                    for dir in 0..3 {
                        for sgn in [-1isize, 1] {
                            // Stay inside the physical face range.
                            let lim = if dir == d {
                                n[dir] + PAD
                            } else {
                                n[dir] + PAD - 1
                            };
                            let qd = p[dir] as isize + sgn;
                            if qd < PAD as isize || qd as usize > lim {
                                continue;
                            }
                            // grid.at(q) for q = p ± e_dir.
                            let nb = (idx as isize + sgn * s[dir] as isize) as usize;
                            let pn = phi[d][nb];
                            let inner = beta[d][nb] == 0.0 || (no_slip && pn <= 0.0);
                            if !inner {
                                continue;
                            }
                            let mut q = p;
                            q[dir] = qd as usize;
                            let theta = if pf > 0.0 && pn < pf {
                                (pf / (pf - pn)).clamp(1e-3, 1.0)
                            } else {
                                1e-3
                            };
                            let (dist, area, vol) = link_geometry(grid, d, dir, p, sgn);
                            let area_over_volume = area / vol;
                            let xf = face_centre(grid, d, p);
                            let xn = face_centre(grid, d, q);
                            let x_wall = [0, 1, 2].map(|e| xf[e] + theta * (xn[e] - xf[e]));
                            let normal_cos = if pn.is_finite() && pf.is_finite() {
                                ((pf - pn) / dist).clamp(0.0, 1.0)
                            } else {
                                0.0
                            };
                            wall_links.push(WallLink {
                                comp: d,
                                padded: idx,
                                offset: sgn * s[dir] as isize,
                                dir,
                                dist,
                                theta,
                                area_over_volume,
                                area,
                                x_wall,
                                x_face: xf,
                                wall_distance: pf,
                                normal_cos,
                            });
                        }
                    }
                }
            }
        }
    }
    wall_links
}

/// Bytes the mask holds per padded grid point while it is built: apertures, wall distances,
/// face centroids (3 × f64), signed distances, the volume fraction.
pub const MASK_BYTES_PER_POINT: usize = 3 * 8 + 3 * 8 + 3 * 24 + 3 * 8 + 8;

fn too_big(grid: &Grid, what: String) -> FieldError {
    FieldError::new(
        "grid",
        format!(
            "{} × {} × {} cells: {what}; use a coarser resolution or a nearer far field",
            grid.n[0], grid.n[1], grid.n[2]
        ),
    )
}

/// Refuse a grid whose padded length overflows or whose mask could not be addressed, before
/// anything is allocated (`grid.len` itself may have wrapped in a release build).
fn check_size(grid: &Grid) -> Result<(), FieldError> {
    let len = grid
        .dim
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .ok_or_else(|| too_big(grid, "the number of grid points overflows".into()))?;
    if len != grid.len {
        return Err(too_big(
            grid,
            format!(
                "the padded length {} is inconsistent with the extents {:?}",
                grid.len, grid.dim
            ),
        ));
    }
    let bytes = len
        .checked_mul(MASK_BYTES_PER_POINT)
        .filter(|b| *b <= isize::MAX as usize)
        .ok_or_else(|| too_big(grid, format!("{len} grid points cannot be addressed")))?;
    let _ = bytes;
    Ok(())
}

/// `len` copies of `v`, or an error where the memory cannot be had (instead of an abort).
fn filled<T: Clone>(len: usize, v: T) -> Result<Vec<T>, FieldError> {
    let mut out = Vec::new();
    out.try_reserve_exact(len).map_err(|e| {
        FieldError::new(
            "grid",
            format!(
                "{len} grid points: {} bytes per array cannot be allocated ({e}); use a coarser resolution or a nearer far field",
                len.saturating_mul(std::mem::size_of::<T>())
            ),
        )
    })?;
    out.resize(len, v);
    Ok(out)
}

/// Distance between velocity nodes of component d along `dir` from padded face p towards
/// `sgn`, the link's area and the momentum-cell volume (as diffusion.rs uses them).
pub fn link_geometry(g: &Grid, d: usize, dir: usize, p: [usize; 3], sgn: isize) -> (f64, f64, f64) {
    // Momentum cell of face p: spans centre_{i−1}..centre_i in d, one cell width elsewhere.
    let ext = |e: usize| {
        if e == d {
            g.link[e][p[e]]
        } else {
            g.width[e][p[e]]
        }
    };
    let vol = ext(0) * ext(1) * ext(2);
    let area = vol / ext(dir);
    let dist = if dir == d {
        // Nodes are faces: distance = cell width between them.
        if sgn > 0 {
            g.width[d][p[d]]
        } else {
            g.width[d][p[d] - 1]
        }
    } else if sgn > 0 {
        g.link[dir][p[dir] + 1]
    } else {
        g.link[dir][p[dir]]
    };
    (dist, area, vol)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Side;
    use crate::{GridSpec, Shape};

    /// The mask's former path: every face and cell asks for its distance (no bound), every
    /// octree point is evaluated where it is asked for (no memo).
    struct Reference<'a>(&'a Shape);

    impl Geometry for Reference<'_> {
        fn distance(&self, x: [f64; 3]) -> f64 {
            self.0.distance(x)
        }
        fn face_fraction(&self, c: [f64; 3], axis: usize, size: [f64; 2]) -> (f64, [f64; 3]) {
            crate::body::face_fluid_fraction(self.0, c, axis, size)
        }
        fn cell_fraction(&self, centre: [f64; 3], size: [f64; 3]) -> f64 {
            crate::body::cell_fluid_fraction_unmemoised(self.0, centre, size)
        }
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    fn link_bits(links: &[WallLink]) -> Vec<Vec<u64>> {
        links
            .iter()
            .map(|l| {
                let mut v = vec![
                    l.comp as u64,
                    l.padded as u64,
                    l.offset as u64,
                    l.dir as u64,
                ];
                for x in [l.dist, l.theta, l.area_over_volume, l.area]
                    .into_iter()
                    .chain(l.x_wall)
                    .chain(l.x_face)
                    .chain([l.wall_distance, l.normal_cos])
                {
                    v.push(x.to_bits());
                }
                v
            })
            .collect()
    }

    /// Every field of two masks, bit for bit.
    fn assert_same_bits(a: &Mask, b: &Mask, what: &str) {
        for d in 0..3 {
            assert_eq!(bits(&a.beta[d]), bits(&b.beta[d]), "{what}: beta[{d}]");
            assert_eq!(
                bits(&a.inv_dist[d]),
                bits(&b.inv_dist[d]),
                "{what}: 1/δ[{d}]"
            );
            let rigid = |m: &Mask| {
                m.rigid[d]
                    .iter()
                    .map(|r| (r.padded, r.x.map(f64::to_bits)))
                    .collect::<Vec<_>>()
            };
            assert_eq!(rigid(a), rigid(b), "{what}: rigid[{d}]");
        }
        assert_eq!(
            bits(&a.volume_fraction),
            bits(&b.volume_fraction),
            "{what}: volume fractions"
        );
        let cells = |m: &Mask| {
            m.body_cells
                .iter()
                .map(|c| (c.padded, c.cell, c.g.map(f64::to_bits)))
                .collect::<Vec<_>>()
        };
        assert_eq!(cells(a), cells(b), "{what}: body cells");
        assert_eq!(
            link_bits(&a.wall_links),
            link_bits(&b.wall_links),
            "{what}: links"
        );
        assert_eq!(
            link_bits(&a.wall_crossings),
            link_bits(&b.wall_crossings),
            "{what}: crossings"
        );
        assert_eq!(a.cut_cells, b.cut_cells, "{what}: cut cells");
    }

    #[test]
    fn far_field_bound_and_distance_memo_change_no_bit_of_the_mask() {
        // Every kind of shape the case files ship (a mesh from a tessellated body: same code
        // path as an STL), both wall conditions, on coarse whole-domain grids with stretched
        // far fields (the bound's reach covers uneven widths). Equality is exact: the bound
        // only skips distances that are never read, the memo returns the value it stored.
        let mut placed = Shape::Placed(crate::body::Placement::new(
            Shape::Ellipsoid {
                semi_axes: [0.3, 0.2, 0.1],
            },
            1.0,
            [20.0, 30.0, 40.0],
            [0.01, 0.0, 0.0],
        ));
        placed.prepare(std::path::Path::new(".")).unwrap();
        let ball = Shape::Ellipsoid {
            semi_axes: [0.2, 0.1, 0.1],
        };
        let mesh = crate::body::tessellate::tessellate(&ball, 0.04);
        let mesh = Shape::Mesh(crate::body::MeshBody::from_mesh(mesh, "ball.stl").unwrap());
        let bodies = [
            Shape::Sphere { radius: 0.31 },
            Shape::Ellipsoid {
                semi_axes: [0.665, 0.0955, 0.0955],
            },
            Shape::Translated {
                offset: [0.013, 0.004, -0.002],
                shape: Box::new(Shape::Cuboid {
                    size: [0.1, 0.08, 0.06],
                }),
            },
            Shape::Suboff(Default::default()),
            Shape::remus100(true),
            placed,
            mesh,
        ];
        for body in &bodies {
            let (lo, hi) = body.bounding_box();
            let length = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
            let h = length / 10.0;
            let pivot = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
            let spec = GridSpec {
                h,
                uniform_half_size: [0, 1, 2].map(|k| 0.5 * (hi[k] - lo[k]) + 2.0 * h),
                far_field: 1.2 * length,
                stretch: 1.1,
                symmetry: [false; 3],
                refine: Vec::new(),
            };
            let grid = Grid::from_spec(&spec, pivot).unwrap();
            for no_slip in [false, true] {
                let fast = Mask::new(&grid, body, pivot, no_slip).unwrap();
                let reference = Mask::new(&grid, &Reference(body), pivot, no_slip).unwrap();
                assert!(fast.cut_cells > 0);
                let what = format!("{body:?}, no_slip {no_slip}");
                assert_same_bits(&fast, &reference, &what[..what.len().min(60)]);
            }
        }
    }

    #[test]
    fn a_grid_too_large_to_hold_is_refused_not_a_panic() {
        // 10⁵ cells a side: 10¹⁵ points, 8 PB per array. Built with the real constructor;
        // the mask must say no instead of aborting on the allocation.
        let edges: Vec<f64> = (0..=100_000).map(|i| i as f64).collect();
        let grid = Grid::from_edges(
            [edges.clone(), edges.clone(), edges],
            [[Side::FarField; 2]; 3],
        );
        let e = Mask::new(&grid, &NoBody, [0.0; 3], false).err().unwrap();
        assert_eq!(e.field, "grid");
        assert!(e.message.contains("cannot be allocated"), "{}", e.message);
    }

    #[test]
    fn an_overflowing_grid_is_refused_before_allocating() {
        // What `--cells-per-length 1e7` makes: extents whose product overflows usize (in a
        // release build `len` wraps). The arrays are left empty: nothing may be touched.
        let edges: Vec<f64> = (0..=4).map(|i| i as f64).collect();
        let mut grid = Grid::from_edges(
            [edges.clone(), edges.clone(), edges],
            [[Side::FarField; 2]; 3],
        );
        grid.dim = [3_000_000; 3];
        grid.n = [2_999_995; 3];
        grid.len = grid.dim[0]
            .wrapping_mul(grid.dim[1])
            .wrapping_mul(grid.dim[2]);
        let e = Mask::new(&grid, &NoBody, [0.0; 3], false).err().unwrap();
        assert!(e.message.contains("overflows"), "{}", e.message);
    }
}
