//! Thin trapezoidal fin with a symmetric NACA 00xx section, standing radially off the x axis.
//!
//! Fin frame: span direction e_s = (0, cos φ, sin φ), thickness direction
//! e_t = (0, −sin φ, cos φ), φ = `angle_deg` about body x (0° starboard, 90° down, 180° port,
//! 270° up). Radial station s = x·e_s. The exposed fin runs from s = `root_radius` (the hull
//! surface at the post) to s = root_radius + span with the chord tapering linearly from
//! `root_chord` to `tip_chord`; below the root it continues at the root chord down to
//! `inner_radius` (buried in the hull, so that a union with a tapering hull leaves no gap).
//! The post (rotation axis, radial line at x = `x_post`) lies at `post_chord_fraction` of the
//! chord aft of the leading edge (unswept line), so LE = x_post + f·c(s), TE = LE − c(s).

use casefile::FieldError;
use serde::{Deserialize, Serialize};

/// Fin geometry [m, degrees]; see the module doc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FinPlanform {
    pub root_chord: f64,
    pub tip_chord: f64,
    /// Exposed span, measured radially from `root_radius`.
    pub span: f64,
    /// Radial position of the root station (the hull surface at the post).
    pub root_radius: f64,
    /// The fin continues at the root chord inward to this radius (≥ 0, < root_radius).
    pub inner_radius: f64,
    /// Body-frame x of the fin post.
    pub x_post: f64,
    /// Chordwise position of the post aft of the leading edge, as a fraction of the chord.
    pub post_chord_fraction: f64,
    /// Thickness-to-chord ratio of the NACA 00xx section (0.12 for NACA 0012).
    pub thickness_ratio: f64,
    /// Orientation about body x [degrees].
    pub angle_deg: f64,
    /// The axes, lean factor and bounding box, computed once: every distance query needs
    /// them (a sine and cosine each time cost a REMUS mask a sixth of its time).
    #[serde(skip)]
    pub(crate) derived: DerivedCache,
}

/// What [`FinPlanform`] derives from its fields, with the bits of the fields it came from.
#[derive(Clone, Copy, Debug)]
struct Derived {
    key: [u64; 9],
    axes: ([f64; 2], [f64; 2]),
    lean: f64,
    bbox: ([f64; 3], [f64; 3]),
}

/// A once-filled [`Derived`]. It holds the very values the fields give (same arithmetic), so
/// a fin equals, prints and serialises as its fields alone; a fin whose fields were changed
/// after it was filled sees another key and computes afresh.
#[derive(Clone, Default)]
pub(crate) struct DerivedCache(std::sync::OnceLock<Derived>);

impl PartialEq for DerivedCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for DerivedCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("DerivedCache")
    }
}

/// NACA 4-digit half-thickness polynomial in u = √(x/c): y/(5 t c) as a function of u.
fn naca_half_thickness_u(u: f64) -> (f64, f64) {
    let u2 = u * u;
    let u4 = u2 * u2;
    let u6 = u4 * u2;
    let u8 = u4 * u4;
    let y = 0.2969 * u - 0.1260 * u2 - 0.3516 * u4 + 0.2843 * u6 - 0.1015 * u8;
    let dy = 0.2969 - 0.2520 * u - 1.4064 * u2 * u + 1.7058 * u4 * u - 0.8120 * u6 * u;
    (y, dy)
}

/// ∫₀¹ y dξ and ∫₀¹ ξ y dξ of the NACA polynomial (ξ = x/c), per unit 5t.
const NACA_AREA: f64 =
    0.2969 * 2.0 / 3.0 - 0.1260 / 2.0 - 0.3516 / 3.0 + 0.2843 / 4.0 - 0.1015 / 5.0;
const NACA_MOMENT: f64 =
    0.2969 * 2.0 / 5.0 - 0.1260 / 3.0 - 0.3516 / 4.0 + 0.2843 / 5.0 - 0.1015 / 6.0;

impl FinPlanform {
    pub fn tip_radius(&self) -> f64 {
        self.root_radius + self.span
    }
    /// Exposed planform area span·(root + tip)/2.
    pub fn planform_area(&self) -> f64 {
        self.span * 0.5 * (self.root_chord + self.tip_chord)
    }
    fn chord(&self, s: f64) -> f64 {
        let t = ((s - self.root_radius) / self.span).clamp(0.0, 1.0);
        self.root_chord + (self.tip_chord - self.root_chord) * t
    }
    fn key(&self) -> [u64; 9] {
        [
            self.root_chord,
            self.tip_chord,
            self.span,
            self.root_radius,
            self.inner_radius,
            self.x_post,
            self.post_chord_fraction,
            self.thickness_ratio,
            self.angle_deg,
        ]
        .map(f64::to_bits)
    }
    /// `f` of the derived values (from the cache when its key is the fields' bits).
    fn with_derived<R>(&self, f: impl FnOnce(&Derived) -> R) -> R {
        let key = self.key();
        if let Some(d) = self.derived.0.get() {
            // Branch-free comparison (an array `==` calls memcmp: a fifth of a REMUS mask).
            if d.key.iter().zip(&key).fold(0, |acc, (a, b)| acc | (a ^ b)) == 0 {
                return f(d);
            }
        }
        let d = Derived {
            key,
            axes: self.axes_uncached(),
            lean: self.lean_factor_uncached(),
            bbox: self.bounding_box_uncached(),
        };
        let _ = self.derived.0.set(d);
        f(&d)
    }
    fn axes(&self) -> ([f64; 2], [f64; 2]) {
        self.with_derived(|d| d.axes)
    }
    fn axes_uncached(&self) -> ([f64; 2], [f64; 2]) {
        let (sin, cos) = self.angle_deg.to_radians().sin_cos();
        ([cos, sin], [-sin, cos])
    }

    /// Surface point at radial station `s`, chordwise parameter u = √(x/c) ∈ [0, 1] (the LE
    /// at 0, the blunt TE at 1), on the side `side` = +1 (+e_t) or −1: the surface that
    /// [`FinPlanform::distance`] describes, for tessellation.
    pub(crate) fn surface_point(&self, s: f64, u: f64, side: f64) -> [f64; 3] {
        let (es, et) = self.axes();
        let c = self.chord(s);
        let x = self.x_post + self.post_chord_fraction * c - c * u * u;
        let t = side * 5.0 * self.thickness_ratio * c * naca_half_thickness_u(u).0;
        [x, s * es[0] + t * et[0], s * es[1] + t * et[1]]
    }

    /// Factor making the extruded-section distance a lower bound of the true distance: the
    /// leading/trailing edges lean by at most `lean` (dx/ds) over the tapered part.
    fn lean_factor(&self) -> f64 {
        self.with_derived(|d| d.lean)
    }
    fn lean_factor_uncached(&self) -> f64 {
        let dc = (self.root_chord - self.tip_chord).abs() / self.span;
        let f = self.post_chord_fraction;
        let lean = dc * f.max(1.0 - f) + dc * 5.0 * self.thickness_ratio * 0.2;
        1.0 / (1.0 + lean * lean).sqrt()
    }

    /// [`Shape::distance_lower_bound`](super::Shape::distance_lower_bound): the distance is
    /// the lean factor times the distance to the prism of the point's own station (section ×
    /// span), and that prism lies in the bounding box (chord within the box's chord range,
    /// NACA half-thickness ≤ 0.501·t·c < the box's 0.6·t·c_max).
    pub(crate) fn distance_lower_bound(&self, p: [f64; 3]) -> f64 {
        self.with_derived(|d| super::shape::box_distance(d.bbox, p) * d.lean)
    }

    /// Signed distance [m]. Sign exact (inside ⇔ inner < s < tip, 0 < chordwise < c(s),
    /// |t| < y_t). Magnitude: distance to the section at the point's own station, combined
    /// with the span limits as for an extrusion, times cos(max edge lean) so that it is a
    /// lower bound; exact for an untapered fin, within the lean factor (≈ 4 % for REMUS)
    /// otherwise.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        let (es, et) = self.axes();
        let s = p[1] * es[0] + p[2] * es[1];
        let t = p[1] * et[0] + p[2] * et[1];
        let chord = self.chord(s);
        let x_le = self.x_post + self.post_chord_fraction * chord;
        let d_section = self.section_distance(x_le - p[0], t.abs(), chord);
        let d_span = (self.inner_radius - s).max(s - self.tip_radius());
        let d = if d_section < 0.0 && d_span < 0.0 {
            d_section.max(d_span)
        } else {
            (d_section.max(0.0).powi(2) + d_span.max(0.0).powi(2)).sqrt()
        };
        d * self.lean_factor()
    }

    /// Signed 2-D distance from (q aft of LE, |t|) to the section of chord `chord`.
    fn section_distance(&self, q: f64, t_abs: f64, chord: f64) -> f64 {
        let k = 5.0 * self.thickness_ratio * chord;
        let inside =
            q > 0.0 && q < chord && t_abs < k * naca_half_thickness_u((q / chord).sqrt()).0;
        // Upper surface as a smooth curve of u: (c u², k y(u)), u ∈ [0, 1].
        let dist2 =
            |u: f64| (chord * u * u - q).powi(2) + (k * naca_half_thickness_u(u).0 - t_abs).powi(2);
        let g = |u: f64| {
            let (y, dy) = naca_half_thickness_u(u);
            (chord * u * u - q) * 2.0 * chord * u + (k * y - t_abs) * k * dy
        };
        const SCAN: usize = 12;
        let mut best = f64::INFINITY;
        let mut best_k = 0;
        for i in 0..=SCAN {
            let v = dist2(i as f64 / SCAN as f64);
            if v < best {
                best = v;
                best_k = i;
            }
        }
        let left = best_k.saturating_sub(1) as f64 / SCAN as f64;
        let right = ((best_k + 1) as f64 / SCAN as f64).min(1.0);
        let (gl, gr) = (g(left), g(right));
        if gl < 0.0 && gr > 0.0 {
            let u = super::revolution::illinois(&g, left, right, gl, gr, 1e-13);
            best = best.min(dist2(u));
        }
        // Blunt trailing edge: segment q = c, 0 ≤ t ≤ y_t(1).
        let y_te = k * naca_half_thickness_u(1.0).0;
        best = best.min((q - chord).powi(2) + (t_abs - y_te).max(0.0).powi(2));
        let d = best.sqrt();
        if inside {
            -d
        } else {
            d
        }
    }

    /// Volume and centroid (body frame) of the whole fin including the buried part: the
    /// section area 10 t c² ∫y and its chordwise centroid are closed-form; the span integral
    /// (a polynomial of degree ≤ 3 on each part) by Gauss–Legendre.
    pub fn volume_and_centroid(&self) -> (f64, [f64; 3]) {
        let area = |c: f64| 10.0 * self.thickness_ratio * c * c * NACA_AREA;
        let xbar_frac = NACA_MOMENT / NACA_AREA;
        let (mut v, mut ms, mut mx) = (0.0, 0.0, 0.0);
        for (lo, hi) in [
            (self.inner_radius, self.root_radius),
            (self.root_radius, self.tip_radius()),
        ] {
            let (pv, pm) =
                super::revolution::gauss_legendre_moments(lo, hi, 1, |s| area(self.chord(s)));
            let (px, _) = super::revolution::gauss_legendre_moments(lo, hi, 1, |s| {
                let c = self.chord(s);
                area(c) * (self.x_post + self.post_chord_fraction * c - xbar_frac * c)
            });
            v += pv;
            ms += pm;
            mx += px;
        }
        let (es, _) = self.axes();
        let sbar = ms / v;
        (v, [mx / v, sbar * es[0], sbar * es[1]])
    }

    /// Axis-aligned bounding box (body frame).
    pub fn bounding_box(&self) -> ([f64; 3], [f64; 3]) {
        self.with_derived(|d| d.bbox)
    }
    fn bounding_box_uncached(&self) -> ([f64; 3], [f64; 3]) {
        let (es, et) = self.axes_uncached();
        let c_max = self.root_chord.max(self.tip_chord);
        let half_t = 0.6 * self.thickness_ratio * c_max;
        let f = self.post_chord_fraction;
        let x_hi = self.x_post + f * c_max;
        let x_lo = self.x_post - (1.0 - f) * c_max;
        let mut lo = [x_lo, f64::INFINITY, f64::INFINITY];
        let mut hi = [x_hi, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for s in [self.inner_radius, self.tip_radius()] {
            for t in [-half_t, half_t] {
                for k in 0..2 {
                    let v = s * es[k] + t * et[k];
                    lo[k + 1] = lo[k + 1].min(v);
                    hi[k + 1] = hi[k + 1].max(v);
                }
            }
        }
        (lo, hi)
    }

    pub fn validate(&self, field: &str) -> Result<(), FieldError> {
        use casefile::{require_finite, require_positive};
        let f = |name: &str| format!("{field}.{name}");
        require_positive(&f("root_chord"), self.root_chord)?;
        require_positive(&f("tip_chord"), self.tip_chord)?;
        require_positive(&f("span"), self.span)?;
        require_positive(&f("root_radius"), self.root_radius)?;
        require_positive(&f("thickness_ratio"), self.thickness_ratio)?;
        require_finite(&f("x_post"), self.x_post)?;
        require_finite(&f("angle_deg"), self.angle_deg)?;
        if !(self.inner_radius >= 0.0 && self.inner_radius < self.root_radius) {
            return Err(FieldError::new(
                f("inner_radius"),
                "must be in [0, root_radius)",
            ));
        }
        if !(0.0..=1.0).contains(&self.post_chord_fraction) {
            return Err(FieldError::new(
                f("post_chord_fraction"),
                "must be in [0, 1]",
            ));
        }
        if self.thickness_ratio > 0.4 {
            return Err(FieldError::new(
                f("thickness_ratio"),
                "must be ≤ 0.4 (thin section)",
            ));
        }
        Ok(())
    }
}
