//! The `Shape` enum read from case files: signed distance, validation, bounds, volume.

use super::ellipsoid::ellipsoid_distance;
use super::fin::FinPlanform;
use super::mesh::MeshBody;
use super::myring::MyringHull;
use super::placement::Placement;
use super::suboff::SuboffHull;
use casefile::FieldError;
use serde::{Deserialize, Serialize};

/// A rigid body's shape in body-frame coordinates [m]; primitives are centred on the origin.
///
/// RON: `Sphere(radius: 0.5)`, `Cuboid(size: (1, 1, 1))`, `Ellipsoid(semi_axes: (1, .5, .5))`,
/// `Myring((a: 0.191, …))`, `Suboff(())`, `Fin((root_chord: …))`, `Union([…])`,
/// `Translated(offset: (0, 0, 1), shape: Sphere(radius: 1))`,
/// `Mesh(MeshBody(file: "hull.stl", units: Millimetre))`,
/// `Placed(Placement(shape: …, scale: 1, rotate_deg: (0, 0, 90), translate: (0, 0, 0),
/// origin: Centroid))`. Meshes and placements need [`Shape::prepare`] before use.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shape {
    Sphere {
        radius: f64,
    },
    /// Box with the given full side lengths (a cube when equal).
    Cuboid {
        size: [f64; 3],
    },
    Ellipsoid {
        semi_axes: [f64; 3],
    },
    /// Body of revolution along x (Myring profile), nose forward.
    Myring(MyringHull),
    /// The DARPA SUBOFF bare hull (AFF-1, 4.356 m), nose forward (`body::suboff`).
    Suboff(SuboffHull),
    /// Thin NACA 00xx fin.
    Fin(FinPlanform),
    /// Union of shapes (distance = min; exact outside, a lower bound of |d| inside overlaps).
    Union(Vec<Shape>),
    Translated {
        offset: [f64; 3],
        shape: Box<Shape>,
    },
    /// A closed triangle mesh from an STL or OBJ file (`body::mesh`).
    Mesh(MeshBody),
    /// Any shape scaled, rotated, translated, with its origin chosen (`body::placement`).
    Placed(Placement),
}

impl Shape {
    /// Signed distance [m], negative inside. Sign exact for every shape; magnitude exact
    /// (sphere, cuboid, translated), converged root finding (ellipsoid, Myring, SUBOFF), a lower
    /// bound within a few per cent (fin, see `FinPlanform::distance`), min for unions.
    pub fn distance(&self, x: [f64; 3]) -> f64 {
        match self {
            Shape::Sphere { radius } => norm(x) - radius,
            Shape::Cuboid { size } => {
                let q = [
                    x[0].abs() - 0.5 * size[0],
                    x[1].abs() - 0.5 * size[1],
                    x[2].abs() - 0.5 * size[2],
                ];
                let outside = norm([q[0].max(0.0), q[1].max(0.0), q[2].max(0.0)]);
                outside + q[0].max(q[1]).max(q[2]).min(0.0)
            }
            Shape::Ellipsoid { semi_axes } => ellipsoid_distance(*semi_axes, x),
            Shape::Myring(hull) => hull.distance(x),
            Shape::Suboff(hull) => hull.distance(x),
            Shape::Fin(fin) => fin.distance(x),
            Shape::Union(parts) => {
                // A part whose bounding box is farther than the best distance so far cannot
                // be the nearest (box distance ≤ true distance outside the box).
                let mut best = f64::INFINITY;
                for part in parts {
                    if best < f64::INFINITY && box_distance(part.bounding_box(), x) >= best {
                        continue;
                    }
                    best = best.min(part.distance(x));
                }
                best
            }
            Shape::Translated { offset, shape } => {
                shape.distance([x[0] - offset[0], x[1] - offset[1], x[2] - offset[2]])
            }
            Shape::Mesh(m) => m.loaded().map_or(f64::INFINITY, |l| l.distance(x)),
            Shape::Placed(p) => p.distance(x),
        }
    }

    /// A cheap bound b on [`Shape::distance`] for the mask's far field: where b > 0,
    /// `distance(x) ≥ b` (a value ≤ 0 says nothing). The distance to the bounding box for the
    /// shapes whose distance is exact or converged to a point on the surface (sphere, cuboid,
    /// ellipsoid, Myring, SUBOFF: every candidate distance is to a point of the body, which
    /// lies in the box), scaled by the lean factor for a fin (its distance is the prism
    /// distance of its own station times that factor, and the prism lies in the box); the
    /// smallest part's for a union (the union takes the minimum over a subset of its parts),
    /// the shells' box distance for a mesh (beyond the exact range it returns exactly that),
    /// the inner shape's at the same turned point for a placement. Unresolved meshes and
    /// placements: −∞ (their distance is +∞ anyway).
    pub fn distance_lower_bound(&self, x: [f64; 3]) -> f64 {
        match self {
            Shape::Sphere { .. }
            | Shape::Cuboid { .. }
            | Shape::Ellipsoid { .. }
            | Shape::Myring(_)
            | Shape::Suboff(_) => box_distance(self.bounding_box(), x),
            Shape::Fin(fin) => fin.distance_lower_bound(x),
            Shape::Union(parts) => parts
                .iter()
                .map(|p| p.distance_lower_bound(x))
                .fold(f64::INFINITY, f64::min),
            Shape::Translated { offset, shape } => {
                shape.distance_lower_bound([x[0] - offset[0], x[1] - offset[1], x[2] - offset[2]])
            }
            Shape::Mesh(m) => m
                .loaded()
                .map_or(f64::NEG_INFINITY, |l| l.distance_lower_bound(x)),
            Shape::Placed(p) => p.distance_lower_bound(x),
        }
    }

    /// Read the mesh files (relative paths from `base`, the case file's folder) and resolve
    /// the placements, innermost first. The error names the shape's field and the file.
    pub fn prepare(&mut self, base: &std::path::Path) -> Result<(), FieldError> {
        self.prepare_at("", base)
    }

    fn prepare_at(&mut self, prefix: &str, base: &std::path::Path) -> Result<(), FieldError> {
        let dot = if prefix.is_empty() {
            String::new()
        } else {
            format!("{prefix}.")
        };
        match self {
            Shape::Union(parts) => {
                for (i, p) in parts.iter_mut().enumerate() {
                    p.prepare_at(&format!("{dot}Union[{i}]"), base)?;
                }
            }
            Shape::Translated { shape, .. } => shape.prepare_at(&format!("{dot}shape"), base)?,
            Shape::Mesh(m) if m.loaded().is_none() => {
                m.load(base)
                    .map_err(|e| FieldError::new(format!("{dot}Mesh.file"), e.to_string()))?;
            }
            Shape::Placed(p) => {
                p.shape.prepare_at(&format!("{dot}Placed.shape"), base)?;
                // Checked before the frame is resolved: a centroid of a bad shape means nothing.
                p.shape.validate_at(&format!("{dot}Placed.shape"))?;
                p.resolve(1e-5);
            }
            _ => {}
        }
        Ok(())
    }

    /// Every mesh in the shape, in order, to change (e.g. their recorded file names).
    pub fn meshes_mut(&mut self) -> Vec<&mut MeshBody> {
        match self {
            Shape::Union(parts) => parts.iter_mut().flat_map(|p| p.meshes_mut()).collect(),
            Shape::Translated { shape, .. } => shape.meshes_mut(),
            Shape::Placed(p) => p.shape.meshes_mut(),
            Shape::Mesh(m) => vec![m],
            _ => Vec::new(),
        }
    }

    /// Every mesh in the shape, in order.
    pub fn meshes(&self) -> Vec<&MeshBody> {
        match self {
            Shape::Union(parts) => parts.iter().flat_map(|p| p.meshes()).collect(),
            Shape::Translated { shape, .. } => shape.meshes(),
            Shape::Placed(p) => p.shape.meshes(),
            Shape::Mesh(m) => vec![m],
            _ => Vec::new(),
        }
    }

    /// Check every parameter; the error names the field (`radius`, `Union[1].semi_axes[2]`,
    /// `Myring.c_offset`, …).
    pub fn validate(&self) -> Result<(), FieldError> {
        self.validate_at("")
    }

    pub(crate) fn validate_at(&self, prefix: &str) -> Result<(), FieldError> {
        use casefile::{require_finite, require_positive};
        let dot = if prefix.is_empty() {
            String::new()
        } else {
            format!("{prefix}.")
        };
        match self {
            Shape::Sphere { radius } => require_positive(&format!("{dot}radius"), *radius),
            Shape::Cuboid { size } => {
                (0..3).try_for_each(|i| require_positive(&format!("{dot}size[{i}]"), size[i]))
            }
            Shape::Ellipsoid { semi_axes } => (0..3)
                .try_for_each(|i| require_positive(&format!("{dot}semi_axes[{i}]"), semi_axes[i])),
            Shape::Myring(h) => h.validate(&format!("{dot}Myring")),
            Shape::Suboff(h) => h.validate(&format!("{dot}Suboff")),
            Shape::Fin(f) => f.validate(&format!("{dot}Fin")),
            Shape::Union(parts) => {
                if parts.is_empty() {
                    return Err(FieldError::new(
                        format!("{dot}Union"),
                        "must hold at least one shape",
                    ));
                }
                parts
                    .iter()
                    .enumerate()
                    .try_for_each(|(i, s)| s.validate_at(&format!("{dot}Union[{i}]")))
            }
            Shape::Translated { offset, shape } => {
                (0..3).try_for_each(|i| require_finite(&format!("{dot}offset[{i}]"), offset[i]))?;
                shape.validate_at(&format!("{dot}shape"))
            }
            Shape::Mesh(m) => match m.loaded() {
                Some(_) => Ok(()),
                None => Err(FieldError::new(
                    format!("{dot}Mesh.file"),
                    format!("{} has not been read (Shape::prepare)", m.file.display()),
                )),
            },
            Shape::Placed(p) => {
                require_positive(&format!("{dot}Placed.scale"), p.scale)?;
                for i in 0..3 {
                    require_finite(&format!("{dot}Placed.rotate_deg[{i}]"), p.rotate_deg[i])?;
                    require_finite(&format!("{dot}Placed.translate[{i}]"), p.translate[i])?;
                    if let super::placement::Origin::Point(o) = p.origin {
                        require_finite(&format!("{dot}Placed.origin[{i}]"), o[i])?;
                    }
                }
                p.shape.validate_at(&format!("{dot}Placed.shape"))?;
                if p.frame.is_none() {
                    return Err(FieldError::new(
                        format!("{dot}Placed"),
                        "placement not resolved (Shape::prepare)",
                    ));
                }
                Ok(())
            }
        }
    }

    /// Axis-aligned bounding box (lo, hi), body frame.
    pub fn bounding_box(&self) -> ([f64; 3], [f64; 3]) {
        let sym = |h: [f64; 3]| ([-h[0], -h[1], -h[2]], h);
        match self {
            Shape::Sphere { radius } => sym([*radius; 3]),
            Shape::Cuboid { size } => sym([0.5 * size[0], 0.5 * size[1], 0.5 * size[2]]),
            Shape::Ellipsoid { semi_axes } => sym(*semi_axes),
            Shape::Myring(h) => {
                let r = 0.5 * h.d;
                (
                    [h.cb_aft_of_nose - h.length(), -r, -r],
                    [h.cb_aft_of_nose, r, r],
                )
            }
            Shape::Suboff(h) => h.bounding_box(),
            Shape::Fin(f) => f.bounding_box(),
            Shape::Union(parts) => {
                let mut lo = [f64::INFINITY; 3];
                let mut hi = [f64::NEG_INFINITY; 3];
                for p in parts {
                    let (l, h) = p.bounding_box();
                    for k in 0..3 {
                        lo[k] = lo[k].min(l[k]);
                        hi[k] = hi[k].max(h[k]);
                    }
                }
                (lo, hi)
            }
            Shape::Translated { offset, shape } => {
                let (l, h) = shape.bounding_box();
                (
                    [l[0] + offset[0], l[1] + offset[1], l[2] + offset[2]],
                    [h[0] + offset[0], h[1] + offset[1], h[2] + offset[2]],
                )
            }
            Shape::Mesh(m) => m.loaded().map_or(([0.0; 3], [0.0; 3]), |l| l.stats.bbox),
            Shape::Placed(p) => p.frame.map_or(([0.0; 3], [0.0; 3]), |f| f.bbox),
        }
    }

    /// Volume [m³] and volume centroid (body frame). Closed form for sphere, cuboid,
    /// ellipsoid and fin; exact from the triangles for a mesh of non-overlapping shells; profile quadrature for Myring (exact for n = 2) and SUBOFF; a union adds the
    /// parts, the overlapping ones as part ∖ earlier parts integrated numerically (adaptive
    /// octree with plane-clipped leaves, `tol` ≈ relative volume tolerance).
    pub fn volume_and_centroid(&self, tol: f64) -> (f64, [f64; 3]) {
        use std::f64::consts::PI;
        match self {
            Shape::Sphere { radius } => (4.0 / 3.0 * PI * radius.powi(3), [0.0; 3]),
            Shape::Cuboid { size } => (size[0] * size[1] * size[2], [0.0; 3]),
            Shape::Ellipsoid { semi_axes: a } => (4.0 / 3.0 * PI * a[0] * a[1] * a[2], [0.0; 3]),
            Shape::Myring(h) => {
                let (v, xi) = h.volume_and_centroid_xi();
                (v, [h.cb_aft_of_nose - xi, 0.0, 0.0])
            }
            Shape::Suboff(h) => {
                let (v, xi, _) = SuboffHull::volume_centroid_area();
                (v, [h.origin_aft_of_nose - xi, 0.0, 0.0])
            }
            Shape::Fin(f) => f.volume_and_centroid(),
            Shape::Union(parts) => super::fraction::union_volume_and_centroid(parts, tol),
            Shape::Translated { offset, shape } => {
                let (v, c) = shape.volume_and_centroid(tol);
                (v, [c[0] + offset[0], c[1] + offset[1], c[2] + offset[2]])
            }
            Shape::Mesh(m) => match m.loaded() {
                // Exact from the triangles (divergence theorem) unless shells may overlap.
                Some(l) if !l.stats.shells_overlap => (l.stats.volume_sum, l.stats.centroid_sum),
                Some(_) => super::fraction::integrate_solid(self, tol),
                None => (0.0, [0.0; 3]),
            },
            Shape::Placed(p) => p.volume_and_centroid(tol),
        }
    }
}

/// Distance from x to an axis-aligned box (0 inside it).
pub(crate) fn box_distance((lo, hi): ([f64; 3], [f64; 3]), x: [f64; 3]) -> f64 {
    let d = [0, 1, 2].map(|k| (lo[k] - x[k]).max(x[k] - hi[k]).max(0.0));
    norm(d)
}

fn norm(x: [f64; 3]) -> f64 {
    (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt()
}
