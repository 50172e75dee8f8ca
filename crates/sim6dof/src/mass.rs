//! Mass matrices and Coriolis–centripetal forces.
//!
//! M = M_RB + M_A (thesis eq. 2.2.2), with M_RB about the body origin O (the CB for
//! REMUS) including the CG offset r_g (Fossen eq. 3.44), and M_A any 6×6 matrix (entries
//! are minus the SNAME derivatives: M_A[0][0] = −X_u̇). The Coriolis–centripetal vector
//! of a mass matrix M is taken in Kirchhoff's form: with p = M ν split into (p₁, p₂),
//!
//! ```text
//!     C(ν) ν = [ ω × p₁ ;  ω × p₂ + v × p₁ ]
//! ```
//!
//! For M_RB this equals Fossen's C_RB(ν)ν (eq. 3.60, checked in a test); for M_A it is
//! Fossen's C_A(ν)ν (eq. 6.43), i.e. C_A(ν) = [[0, −S(A₁₁ν₁+A₁₂ν₂)], [−S(A₁₁ν₁+A₁₂ν₂),
//! −S(A₂₁ν₁+A₂₂ν₂)]]. It is linear in M, so the rigid and added parts are summed into one
//! matrix once and one product is taken per step.

use crate::state::skew;
use casefile::FieldError;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Rigid-body mass properties about the body origin O.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    pub mass_kg: f64,
    /// CG relative to O, body axes [m].
    pub r_g_m: Vector3<f64>,
    /// Inertia tensor about O [kg·m²].
    pub inertia_o: Matrix3<f64>,
}

impl RigidBody {
    /// M_RB = [[m I, −m S(r_g)], [m S(r_g), I_o]] (Fossen eq. 3.44; thesis eq. 2.2.2).
    pub fn matrix(&self) -> Matrix6<f64> {
        let m = self.mass_kg;
        let s = skew(&self.r_g_m) * m;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&s);
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.inertia_o);
        out
    }
}

/// C(ν)ν of the mass matrix `m` in Kirchhoff's form (see the module docs).
#[inline]
pub fn coriolis(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    let p = m * nu;
    let v = Vector3::new(nu[0], nu[1], nu[2]);
    let w = Vector3::new(nu[3], nu[4], nu[5]);
    let p1 = Vector3::new(p[0], p[1], p[2]);
    let p2 = Vector3::new(p[3], p[4], p[5]);
    let f = w.cross(&p1);
    let t = w.cross(&p2) + v.cross(&p1);
    Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
}

/// Move an added-mass matrix taken about point P (at `r_p` from O, body axes) to O:
/// M_O = Hᵀ(r_p) M_P H(r_p), H(r) = [[I, Sᵀ(r)], [0, I]] (Fossen eq. 7.20).
pub fn translate_to_origin(m_p: &Matrix6<f64>, r_p: &Vector3<f64>) -> Matrix6<f64> {
    let mut h = Matrix6::identity();
    h.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&skew(r_p).transpose());
    h.transpose() * m_p * h
}

/// The total mass matrix, checked and factorised once (it is constant during a run).
/// The solve of eq. 2.2.2 is then a 6×6 product with M⁻¹ (from the LU factors, computed
/// once): ~36 multiply-adds per step instead of a permuted forward/back substitution.
#[derive(Clone, Debug)]
pub struct MassMatrix {
    pub total: Matrix6<f64>,
    inverse: Matrix6<f64>,
}

impl MassMatrix {
    /// Check that M is finite and its symmetric part positive definite, then factorise.
    /// `field` names the input the matrix came from, for the error message.
    pub fn new(total: Matrix6<f64>, field: &str) -> Result<Self, FieldError> {
        if total.iter().any(|v| !v.is_finite()) {
            return Err(FieldError::new(
                field,
                "total mass matrix M = M_RB + M_A has a non-finite entry",
            ));
        }
        let sym = (total + total.transpose()) * 0.5;
        if sym.cholesky().is_none() {
            let eig = sym.symmetric_eigenvalues();
            return Err(FieldError::new(
                field,
                format!(
                    "total mass matrix M = M_RB + M_A is not positive definite (smallest eigenvalue of its symmetric part {:.4e}); check the signs (M_A entries are minus the SNAME derivatives) and the inertias",
                    eig.min()
                ),
            ));
        }
        let inverse = total.lu().try_inverse().ok_or_else(|| {
            FieldError::new(field, "total mass matrix M = M_RB + M_A is singular")
        })?;
        Ok(Self { total, inverse })
    }

    /// ν̇ = M⁻¹ τ (thesis eq. 2.2.2); no allocation.
    #[inline]
    pub fn solve(&self, tau: &Vector6<f64>) -> Vector6<f64> {
        self.inverse * tau
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kirchhoff_form_equals_fossen_c_rb() {
        let rb = RigidBody {
            mass_kg: 30.0,
            r_g_m: Vector3::new(0.02, -0.01, 0.05),
            inertia_o: Matrix3::new(0.2, 0.01, 0.0, 0.01, 3.0, 0.02, 0.0, 0.02, 3.1),
        };
        let nu = Vector6::new(1.5, 0.1, -0.2, 0.3, -0.1, 0.2);
        let m = rb.mass_kg;
        let (v, w) = (
            Vector3::new(nu[0], nu[1], nu[2]),
            Vector3::new(nu[3], nu[4], nu[5]),
        );
        // Fossen eq. 3.60: C_RB = [[m S(ω), −m S(ω) S(r_g)], [m S(r_g) S(ω), −S(I_o ω)]]
        let sw = skew(&w);
        let sr = skew(&rb.r_g_m);
        let f = sw * v * m - sw * sr * w * m;
        let t = sr * sw * v * m - skew(&(rb.inertia_o * w)) * w;
        let c = coriolis(&rb.matrix(), &nu);
        let expect = Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z);
        assert!(
            (c - expect).norm() < 1e-12 * expect.norm(),
            "{c} vs {expect}"
        );
    }

    #[test]
    fn coriolis_does_no_work() {
        let mut m = Matrix6::from_fn(|i, j| 1.0 / (1.0 + i as f64 + j as f64));
        m += Matrix6::identity() * 3.0;
        let nu = Vector6::new(1.0, -0.5, 0.3, 0.2, 0.7, -0.4);
        assert!(coriolis(&m, &nu).dot(&nu).abs() < 1e-14);
    }
}
