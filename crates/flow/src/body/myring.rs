//! Myring body of revolution (the REMUS 100 hull), axis along body x, nose forward.
//!
//! Profile (Prestero Table 2.1; `remus100.md`), ξ measured aft from the truncated nose tip:
//!
//! ```text
//! nose (0 ≤ ξ ≤ a − a_offset):  r = (d/2) [1 − ((ξ + a_offset − a)/a)²]^(1/n)
//! mid  (… ≤ ξ ≤ l_f):           r = d/2,             l_f = a + b − a_offset (exact, not 0.828)
//! tail (l_f < ξ ≤ l):           r = d/2 − (3d/(2c²) − tanθ/c) τ² + (d/c³ − tanθ/c²) τ³,  τ = ξ − l_f
//! ```
//!
//! with l = l_f + c − c_offset. Both ends are flat discs. Body x = `cb_aft_of_nose` − ξ, so
//! the nose is at x = +cb_aft_of_nose and the origin is the centre of buoyancy.

use super::revolution::{gauss_legendre_moments, meridian_distance, Piece, Profile as _};
use casefile::FieldError;
use serde::{Deserialize, Serialize};

fn default_cb_aft_of_nose() -> f64 {
    super::remus::CB_AFT_OF_NOSE
}

/// Myring hull parameters [m, rad]; see the module doc for the profile.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MyringHull {
    /// Full Myring nose length.
    pub a: f64,
    /// Missing length of the (blunt) nose.
    pub a_offset: f64,
    /// Mid-body (cylinder) length.
    pub b: f64,
    /// Full Myring tail length.
    pub c: f64,
    /// Missing length of the (truncated) tail.
    pub c_offset: f64,
    /// Nose exponent.
    pub n: f64,
    /// Included tail angle [rad].
    pub theta: f64,
    /// Maximum diameter.
    pub d: f64,
    /// Distance of the body origin (CB) aft of the nose tip; default 0.611 m (Prestero).
    #[serde(default = "default_cb_aft_of_nose")]
    pub cb_aft_of_nose: f64,
    /// The profile's numbers (lengths, tail coefficients, end radii, pieces), computed once:
    /// every distance query needs them (a tangent each time: 7 % of a REMUS mask).
    #[serde(skip)]
    pub(crate) derived: ProfileCache,
}

/// The profile's numbers with the bits of the fields they came from.
#[derive(Clone, Copy, Debug)]
struct ProfileNumbers {
    key: [u64; 9],
    xn: f64,
    lf: f64,
    l: f64,
    ca: f64,
    cb: f64,
    r0: f64,
    rl: f64,
    pieces: [Piece; 3],
}

/// A once-filled [`ProfileNumbers`]: the very values the fields give (same arithmetic), so a
/// hull equals, prints and serialises as its fields alone; a hull whose fields were changed
/// after it was filled sees another key and computes afresh.
#[derive(Clone, Default)]
pub(crate) struct ProfileCache(std::sync::OnceLock<ProfileNumbers>);

impl PartialEq for ProfileCache {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for ProfileCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ProfileCache")
    }
}

impl MyringHull {
    /// Nose length actually present, a − a_offset.
    pub fn nose_length(&self) -> f64 {
        self.a - self.a_offset
    }
    /// Forward length l_f = a + b − a_offset (0.8285 m for REMUS; the table rounds to 0.828).
    pub fn forward_length(&self) -> f64 {
        self.a + self.b - self.a_offset
    }
    /// Total length l = l_f + c − c_offset.
    pub fn length(&self) -> f64 {
        self.forward_length() + self.c - self.c_offset
    }
    fn tail_coefficients(&self) -> (f64, f64) {
        let t = self.theta.tan();
        let c = self.c;
        (
            3.0 * self.d / (2.0 * c * c) - t / c,
            self.d / (c * c * c) - t / (c * c),
        )
    }

    /// Radius r(ξ) of the profile; 0 outside [0, l].
    pub fn radius(&self, xi: f64) -> f64 {
        if xi < 0.0 || xi > self.length() {
            return 0.0;
        }
        self.radius_and_slope(xi).0
    }

    /// Nose flat-end radius r(0).
    pub fn nose_end_radius(&self) -> f64 {
        self.radius_and_slope(0.0).0
    }
    /// Tail flat-end radius r(l).
    pub fn tail_end_radius(&self) -> f64 {
        self.radius_and_slope(self.length()).0
    }

    fn key(&self) -> [u64; 9] {
        [
            self.a,
            self.a_offset,
            self.b,
            self.c,
            self.c_offset,
            self.n,
            self.theta,
            self.d,
            self.cb_aft_of_nose,
        ]
        .map(f64::to_bits)
    }

    fn profile(&self) -> Profile<'_> {
        let key = self.key();
        if let Some(q) = self.derived.0.get() {
            // Branch-free comparison (an array `==` calls memcmp).
            if q.key.iter().zip(&key).fold(0, |acc, (a, b)| acc | (a ^ b)) == 0 {
                return Profile { h: self, n: *q };
            }
        }
        let p = self.profile_uncached(key);
        let _ = self.derived.0.set(p.n);
        p
    }

    fn profile_uncached(&self, key: [u64; 9]) -> Profile<'_> {
        let (ca, cb) = self.tail_coefficients();
        let (xn, lf, l) = (self.nose_length(), self.forward_length(), self.length());
        let mut p = Profile {
            h: self,
            n: ProfileNumbers {
                key,
                xn,
                lf,
                l,
                ca,
                cb,
                r0: 0.0,
                rl: 0.0,
                pieces: [Piece {
                    lo: 0.0,
                    hi: 0.0,
                    r_min: 0.0,
                    r_max: 0.0,
                    cylinder: false,
                }; 3],
            },
        };
        let half_d = 0.5 * self.d;
        p.n.r0 = p.radius_and_slope(0.0).0;
        p.n.rl = p.radius_and_slope(l).0;
        // Validation guarantees r is monotone on the nose and the tail, so r ∈ [end, d/2].
        p.n.pieces = [
            Piece {
                lo: 0.0,
                hi: xn,
                r_min: p.n.r0,
                r_max: half_d,
                cylinder: false,
            },
            Piece {
                lo: xn,
                hi: lf,
                r_min: half_d,
                r_max: half_d,
                cylinder: true,
            },
            Piece {
                lo: lf,
                hi: l,
                r_min: p.n.rl,
                r_max: half_d,
                cylinder: false,
            },
        ];
        p
    }

    /// r and dr/dξ on the closed profile (no range check).
    fn radius_and_slope(&self, xi: f64) -> (f64, f64) {
        self.profile().radius_and_slope(xi)
    }

    /// ξ (aft of the nose tip) of a body-frame x.
    pub fn xi_of_x(&self, x_body: f64) -> f64 {
        self.cb_aft_of_nose - x_body
    }

    /// Signed distance [m] of a body-frame point: the distance in the meridian plane to the
    /// profile curve and the two flat end discs (exact for a body of revolution, up to the
    /// closest-point root finding, converged to ~1e-12 m). Sign exact: ρ < r(ξ), 0 < ξ < l.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        let xi = self.xi_of_x(p[0]);
        let rho = (p[1] * p[1] + p[2] * p[2]).sqrt();
        meridian_distance(&self.profile(), xi, rho)
    }

    /// Volume and the centroid's ξ (aft of the nose tip): π∫r² dξ and π∫ξ r² dξ by composite
    /// 8-point Gauss–Legendre (exact for n = 2, where r² is a polynomial on each piece).
    pub fn volume_and_centroid_xi(&self) -> (f64, f64) {
        let pieces = [
            (0.0, self.nose_length()),
            (self.nose_length(), self.forward_length()),
            (self.forward_length(), self.length()),
        ];
        let (mut v, mut m) = (0.0, 0.0);
        for (lo, hi) in pieces {
            let (pv, pm) = gauss_legendre_moments(lo, hi, 64, |s| {
                let r = self.radius_and_slope(s).0;
                std::f64::consts::PI * r * r
            });
            v += pv;
            m += pm;
        }
        (v, m / v)
    }

    /// Check the parameters, naming the offending field (prefixed by `field`).
    pub fn validate(&self, field: &str) -> Result<(), FieldError> {
        use casefile::{require_finite, require_positive};
        let f = |name: &str| format!("{field}.{name}");
        require_positive(&f("a"), self.a)?;
        require_positive(&f("b"), self.b)?;
        require_positive(&f("c"), self.c)?;
        require_positive(&f("d"), self.d)?;
        require_positive(&f("n"), self.n)?;
        require_finite(&f("theta"), self.theta)?;
        require_finite(&f("cb_aft_of_nose"), self.cb_aft_of_nose)?;
        if !(self.a_offset >= 0.0 && self.a_offset < self.a) {
            return Err(FieldError::new(
                f("a_offset"),
                format!("must be in [0, a = {}), got {}", self.a, self.a_offset),
            ));
        }
        if !(self.c_offset >= 0.0 && self.c_offset < self.c) {
            return Err(FieldError::new(
                f("c_offset"),
                format!("must be in [0, c = {}), got {}", self.c, self.c_offset),
            ));
        }
        if self.theta.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(FieldError::new(f("theta"), "must be in (−π/2, π/2)"));
        }
        // The distance's pruning needs a tail with 0 < r ≤ d/2, non-increasing.
        let (lf, len) = (self.forward_length(), self.length());
        let mut prev = 0.5 * self.d;
        for k in 0..=256 {
            let r = self.radius_and_slope(lf + (len - lf) * k as f64 / 256.0).0;
            if r <= 0.0 || r > prev + 1e-12 * self.d {
                return Err(FieldError::new(
                    f("theta"),
                    format!(
                        "tail profile must decrease from d/2 and stay > 0 (r = {r} at sample {k}); \
                         check theta, c, c_offset"
                    ),
                ));
            }
            prev = r;
        }
        Ok(())
    }
}

/// The profile with its derived constants computed once (tan θ is not cheap).
struct Profile<'a> {
    h: &'a MyringHull,
    n: ProfileNumbers,
}

impl super::revolution::Profile for Profile<'_> {
    fn length(&self) -> f64 {
        self.n.l
    }

    fn scale(&self) -> f64 {
        self.h.d
    }

    fn pieces(&self) -> &[Piece] {
        &self.n.pieces
    }

    fn end_radii(&self) -> (f64, f64) {
        (self.n.r0, self.n.rl)
    }

    fn radius_and_slope(&self, xi: f64) -> (f64, f64) {
        let half_d = 0.5 * self.h.d;
        if xi <= self.n.xn {
            let z = (xi + self.h.a_offset - self.h.a) / self.h.a;
            // w → 0 only for a_offset = 0 at the tip, where the slope is infinite; keep finite.
            let w = (1.0 - z * z).max(1e-300);
            let dw = -2.0 * z / self.h.a;
            if self.h.n == 2.0 {
                let s = w.sqrt();
                (half_d * s, half_d * 0.5 * dw / s)
            } else {
                let r = half_d * w.powf(1.0 / self.h.n);
                (r, r / (self.h.n * w) * dw)
            }
        } else if xi <= self.n.lf {
            (half_d, 0.0)
        } else {
            let tau = xi - self.n.lf;
            let (ca, cb) = (self.n.ca, self.n.cb);
            (
                half_d - ca * tau * tau + cb * tau * tau * tau,
                -2.0 * ca * tau + 3.0 * cb * tau * tau,
            )
        }
    }

    fn radius_slope_curvature(&self, xi: f64) -> (f64, f64, f64) {
        let (r, dr) = self.radius_and_slope(xi);
        if xi <= self.n.xn {
            // r = R w^(1/n): r'' = r [ (1/n)(1/n − 1) (w'/w)² + (1/n) w''/w ].
            let z = (xi + self.h.a_offset - self.h.a) / self.h.a;
            let w = (1.0 - z * z).max(1e-300);
            let dw = -2.0 * z / self.h.a;
            let ddw = -2.0 / (self.h.a * self.h.a);
            let m = 1.0 / self.h.n;
            (r, dr, r * (m * (m - 1.0) * (dw / w).powi(2) + m * ddw / w))
        } else if xi <= self.n.lf {
            (r, dr, 0.0)
        } else {
            let tau = xi - self.n.lf;
            let (ca, cb) = (self.n.ca, self.n.cb);
            (r, dr, -2.0 * ca + 6.0 * cb * tau)
        }
    }
}
