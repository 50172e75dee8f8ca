//! Weight and buoyancy: Fossen's restoring vector g(η).
//!
//! The generalised force on the right-hand side is −g(η). It is computed from the
//! rotation matrix (so it serves both attitude modes): the weight W acts down (NED +z)
//! at the CG, the buoyancy B up at the CB,
//!
//! ```text
//!     f_g = Rᵀ [0 0 W],  f_b = −Rᵀ [0 0 B],   −g(η) = [f_g + f_b ; r_g × f_g + r_b × f_b]
//! ```
//!
//! which for ZYX angles is exactly Fossen's eq. 4.6 ([`Hydrostatics::fossen_g`], tested
//! equal). Prestero's own code has sign slips in the x_g, y_g terms of K and N
//! (`remus100.md`); this form has none, and the CG-offset sign tests check it.

use nalgebra::{Matrix3, Vector3, Vector6};

/// Weight, buoyancy and where they act.
#[derive(Clone, Debug, PartialEq)]
pub struct Hydrostatics {
    pub weight_n: f64,
    pub buoyancy_n: f64,
    /// CG, body axes, from the body origin [m].
    pub r_g_m: Vector3<f64>,
    /// CB, body axes, from the body origin [m].
    pub r_b_m: Vector3<f64>,
}

impl Hydrostatics {
    /// −g(η): the restoring force and moment in body axes, given R (body → NED).
    #[inline]
    pub fn restoring(&self, r_nb: &Matrix3<f64>) -> Vector6<f64> {
        // Rᵀ e_z is the third row of R.
        let down = Vector3::new(r_nb[(2, 0)], r_nb[(2, 1)], r_nb[(2, 2)]);
        let f_g = down * self.weight_n;
        let f_b = down * (-self.buoyancy_n);
        let f = f_g + f_b;
        let m = self.r_g_m.cross(&f_g) + self.r_b_m.cross(&f_b);
        Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }

    /// Fossen's g(η) (eq. 4.6) for ZYX angles, written out; the restoring force is −g.
    pub fn fossen_g(&self, phi: f64, theta: f64) -> Vector6<f64> {
        let (w, b) = (self.weight_n, self.buoyancy_n);
        let (xg, yg, zg) = (self.r_g_m.x, self.r_g_m.y, self.r_g_m.z);
        let (xb, yb, zb) = (self.r_b_m.x, self.r_b_m.y, self.r_b_m.z);
        let (sf, cf) = phi.sin_cos();
        let (st, ct) = theta.sin_cos();
        Vector6::new(
            (w - b) * st,
            -(w - b) * ct * sf,
            -(w - b) * ct * cf,
            -(yg * w - yb * b) * ct * cf + (zg * w - zb * b) * ct * sf,
            (zg * w - zb * b) * st + (xg * w - xb * b) * ct * cf,
            -(xg * w - xb * b) * ct * sf - (yg * w - yb * b) * st,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::rotation_zyx;

    #[test]
    fn matches_fossen_eq_4_6() {
        let hs = Hydrostatics {
            weight_n: 299.0,
            buoyancy_n: 306.0,
            r_g_m: Vector3::new(0.03, -0.02, 0.0196),
            r_b_m: Vector3::new(-0.01, 0.005, -0.002),
        };
        for &(f, t, p) in &[(0.0, 0.0, 0.0), (-0.087, 0.3, 1.0), (1.2, -0.9, -2.0)] {
            let a = hs.restoring(&rotation_zyx(f, t, p));
            let b = -hs.fossen_g(f, t);
            assert!((a - b).norm() < 1e-12, "{a} vs {b}");
        }
    }
}
