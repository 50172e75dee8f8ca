//! Placing a shape in the body frame: scale, rotate (roll, pitch, yaw in degrees, ZYX as in
//! `sim6dof`), translate, and choose the body origin (as placed, the volume centroid, or a
//! given point).
//!
//! A point x_s of the inner shape goes to x = s R x_s + t − o, with R = Rz(ψ) Ry(θ) Rx(φ)
//! (Fossen eq. 2.18, the matrix sim6dof turns body axes into NED with), s the scale, t the
//! translation and o the origin (0, the placed shape's volume centroid, or the point given, in
//! the placed frame before the shift). A uniform scale keeps the distance exact:
//! d(x) = s d_s(Rᵀ(x − t + o)/s).

use super::shape::Shape;
use serde::{Deserialize, Serialize};

/// Where the body frame's origin goes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Origin {
    /// Keep the placed coordinates.
    #[default]
    AsPlaced,
    /// The volume centroid of the placed shape (the centre of buoyancy of a fully submerged
    /// body): exact from the triangles for a mesh, closed form or quadrature otherwise.
    Centroid,
    /// This point of the placed frame [m] (a CG, a sensor, the nose).
    Point([f64; 3]),
}

/// A shape scaled, rotated, translated and re-origined. RON:
/// `Placed((shape: Mesh(file: "auv.stl", units: Millimetre), rotate_deg: (0, 0, 180),
/// origin: Centroid))`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    pub shape: Box<Shape>,
    /// Uniform scale factor (> 0).
    #[serde(default = "one")]
    pub scale: f64,
    /// Roll, pitch, yaw [deg], applied Z-Y-X (yaw last).
    #[serde(default)]
    pub rotate_deg: [f64; 3],
    /// Translation [m], after scaling and rotating.
    #[serde(default)]
    pub translate: [f64; 3],
    #[serde(default)]
    pub origin: Origin,
    #[serde(skip)]
    pub(crate) frame: Option<Frame>,
}

fn one() -> f64 {
    1.0
}

impl PartialEq for Placement {
    fn eq(&self, o: &Self) -> bool {
        self.shape == o.shape
            && self.scale == o.scale
            && self.rotate_deg == o.rotate_deg
            && self.translate == o.translate
            && self.origin == o.origin
    }
}

/// The placement resolved: rotation, total shift and the exact bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Frame {
    pub r: [[f64; 3]; 3],
    pub shift: [f64; 3],
    pub bbox: ([f64; 3], [f64; 3]),
}

impl Placement {
    /// A placement of `shape` (resolve it with `Shape::prepare` before use).
    pub fn new(shape: Shape, scale: f64, rotate_deg: [f64; 3], translate: [f64; 3]) -> Self {
        Self {
            shape: Box::new(shape),
            scale,
            rotate_deg,
            translate,
            origin: Origin::AsPlaced,
            frame: None,
        }
    }

    /// Rotation matrix R = Rz(ψ) Ry(θ) Rx(φ).
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        let [f, t, p] = self.rotate_deg.map(f64::to_radians);
        rotation_zyx(f, t, p)
    }

    /// Point of the inner shape → body frame, before the origin shift.
    fn place(&self, r: &[[f64; 3]; 3], x: [f64; 3]) -> [f64; 3] {
        let y = mat_vec(r, x);
        [0, 1, 2].map(|d| self.scale * y[d] + self.translate[d])
    }

    /// Resolve the frame (the inner shape must be prepared already). `tol` is the relative
    /// tolerance of a numerically integrated centroid.
    pub(crate) fn resolve(&mut self, tol: f64) {
        let r = self.rotation();
        let placed_bbox = self.placed_bbox(&r);
        let o = match self.origin {
            Origin::AsPlaced => [0.0; 3],
            Origin::Point(p) => p,
            Origin::Centroid => {
                let (_, c) = self.shape.volume_and_centroid(tol);
                self.place(&r, c)
            }
        };
        let shift = [0, 1, 2].map(|d| self.translate[d] - o[d]);
        let bbox = (
            [0, 1, 2].map(|d| placed_bbox.0[d] - o[d]),
            [0, 1, 2].map(|d| placed_bbox.1[d] - o[d]),
        );
        self.frame = Some(Frame { r, shift, bbox });
    }

    /// Bounding box of the placed shape (before the origin shift): exact for meshes (the
    /// vertices turned), ellipsoids and spheres, the turned box's corners otherwise.
    fn placed_bbox(&self, r: &[[f64; 3]; 3]) -> ([f64; 3], [f64; 3]) {
        let s = self.scale;
        let t = self.translate;
        match self.shape.as_ref() {
            Shape::Mesh(m) if m.loaded().is_some() => {
                let mut lo = [f64::INFINITY; 3];
                let mut hi = [f64::NEG_INFINITY; 3];
                if let Some(l) = m.loaded() {
                    for v in &l.mesh.vertices {
                        let p = self.place(r, *v);
                        for d in 0..3 {
                            lo[d] = lo[d].min(p[d]);
                            hi[d] = hi[d].max(p[d]);
                        }
                    }
                }
                (lo, hi)
            }
            Shape::Ellipsoid { semi_axes } => {
                // Extent along x_i of {Σ (y_j/a_j)² ≤ 1} turned by R: √Σ_j (R_ij a_j)².
                let e = [0, 1, 2].map(|i| {
                    s * (0..3)
                        .map(|j| (r[i][j] * semi_axes[j]).powi(2))
                        .sum::<f64>()
                        .sqrt()
                });
                (
                    [0, 1, 2].map(|d| t[d] - e[d]),
                    [0, 1, 2].map(|d| t[d] + e[d]),
                )
            }
            Shape::Sphere { radius } => (t.map(|x| x - s * radius), t.map(|x| x + s * radius)),
            inner => {
                let (l, h) = inner.bounding_box();
                let mut lo = [f64::INFINITY; 3];
                let mut hi = [f64::NEG_INFINITY; 3];
                for k in 0..8 {
                    let c = [0, 1, 2].map(|d| if k >> d & 1 == 0 { l[d] } else { h[d] });
                    let p = self.place(r, c);
                    for d in 0..3 {
                        lo[d] = lo[d].min(p[d]);
                        hi[d] = hi[d].max(p[d]);
                    }
                }
                (lo, hi)
            }
        }
    }

    /// [`Shape::distance_lower_bound`] of the inner shape at the very point (same arithmetic)
    /// at which [`Placement::distance`] asks for its distance, times the scale.
    pub(crate) fn distance_lower_bound(&self, x: [f64; 3]) -> f64 {
        let Some(f) = &self.frame else {
            return f64::NEG_INFINITY;
        };
        let y = [0, 1, 2].map(|d| (x[d] - f.shift[d]) / self.scale);
        self.scale * self.shape.distance_lower_bound(mat_t_vec(&f.r, y))
    }

    /// Signed distance in the body frame (INFINITY while unresolved: `validate` refuses that).
    pub(crate) fn distance(&self, x: [f64; 3]) -> f64 {
        let Some(f) = &self.frame else {
            return f64::INFINITY;
        };
        let y = [0, 1, 2].map(|d| (x[d] - f.shift[d]) / self.scale);
        self.scale * self.shape.distance(mat_t_vec(&f.r, y))
    }

    /// Volume and centroid, from the inner shape's.
    pub(crate) fn volume_and_centroid(&self, tol: f64) -> (f64, [f64; 3]) {
        let (v, c) = self.shape.volume_and_centroid(tol);
        let r = self.frame.map_or_else(|| self.rotation(), |f| f.r);
        let shift = self.frame.map_or(self.translate, |f| f.shift);
        let y = mat_vec(&r, c);
        (
            v * self.scale.powi(3),
            [0, 1, 2].map(|d| self.scale * y[d] + shift[d]),
        )
    }
}

/// R = Rz(ψ) Ry(θ) Rx(φ) (Fossen eq. 2.18), angles in radians.
pub fn rotation_zyx(phi: f64, theta: f64, psi: f64) -> [[f64; 3]; 3] {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    [
        [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
        [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
        [-st, ct * sf, ct * cf],
    ]
}

pub(crate) fn mat_vec(r: &[[f64; 3]; 3], x: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[i][0] * x[0] + r[i][1] * x[1] + r[i][2] * x[2])
}

pub(crate) fn mat_t_vec(r: &[[f64; 3]; 3], x: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[0][i] * x[0] + r[1][i] * x[1] + r[2][i] * x[2])
}
