//! The state vector and the kinematics that turn body velocities into NED pose rates.
//!
//! Conventions (SNAME, Fossen): ν = [u v w p q r] in body axes (x forward, y starboard,
//! z down); η = [x y z φ θ ψ] with the position in the NED earth frame and ZYX Euler
//! angles (yaw ψ, then pitch θ, then roll φ). The integrated state is a fixed-size
//! 13-vector: `[ν (6), position_ned (3), attitude (4)]`, where the attitude slot holds
//! (φ, θ, ψ, 0) in [`Attitude::Euler`] mode and the unit quaternion (η, ε1, ε2, ε3) in
//! [`Attitude::Quaternion`] mode (no gimbal lock at θ = ±90°).

use nalgebra::{Matrix3, SVector, Vector3, Vector4, Vector6};
use serde::{Deserialize, Serialize};

/// Length of the integrated state vector.
pub const STATE_LEN: usize = 13;
/// The integrated state: `[u v w p q r | x y z | attitude(4)]`.
pub type StateVec = SVector<f64, STATE_LEN>;

/// Index of the first position component in [`StateVec`].
pub const POS: usize = 6;
/// Index of the first attitude component in [`StateVec`].
pub const ATT: usize = 9;

/// How the attitude is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Attitude {
    /// ZYX Euler angles (φ, θ, ψ); singular at θ = ±90°.
    #[default]
    Euler,
    /// Unit quaternion (η, ε1, ε2, ε3), renormalised after every step.
    Quaternion,
}

/// Skew-symmetric matrix S(a) with S(a) b = a × b.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation body → NED for ZYX Euler angles, R = Rz(ψ) Ry(θ) Rx(φ) (Fossen eq. 2.18).
pub fn rotation_zyx(phi: f64, theta: f64, psi: f64) -> Matrix3<f64> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    Matrix3::new(
        cp * ct,
        -sp * cf + cp * st * sf,
        sp * sf + cp * cf * st,
        sp * ct,
        cp * cf + sf * st * sp,
        -cp * sf + st * sp * cf,
        -st,
        ct * sf,
        ct * cf,
    )
}

/// Rotation body → NED of the unit quaternion q = (η, ε): R = I + 2η S(ε) + 2 S(ε)² (Fossen eq. 2.65).
pub fn rotation_quat(q: &Vector4<f64>) -> Matrix3<f64> {
    let eps = Vector3::new(q[1], q[2], q[3]);
    let s = skew(&eps);
    Matrix3::identity() + s * (2.0 * q[0]) + s * s * 2.0
}

/// Unit quaternion of ZYX Euler angles.
pub fn quat_from_euler(phi: f64, theta: f64, psi: f64) -> Vector4<f64> {
    let (sf, cf) = (0.5 * phi).sin_cos();
    let (st, ct) = (0.5 * theta).sin_cos();
    let (sp, cp) = (0.5 * psi).sin_cos();
    Vector4::new(
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    )
}

/// ZYX Euler angles (φ, θ, ψ) of a rotation matrix body → NED.
pub fn euler_from_rotation(r: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        r[(2, 1)].atan2(r[(2, 2)]),
        -(r[(2, 0)].clamp(-1.0, 1.0)).asin(),
        r[(1, 0)].atan2(r[(0, 0)]),
    )
}

/// Body velocities ν from the state.
#[inline]
pub fn nu(x: &StateVec) -> Vector6<f64> {
    x.fixed_rows::<6>(0).into_owned()
}

/// Rotation body → NED of the state's attitude.
#[inline]
pub fn rotation(att: Attitude, x: &StateVec) -> Matrix3<f64> {
    match att {
        Attitude::Euler => rotation_zyx(x[ATT], x[ATT + 1], x[ATT + 2]),
        Attitude::Quaternion => rotation_quat(&x.fixed_rows::<4>(ATT).into_owned()),
    }
}

/// ZYX Euler angles (φ, θ, ψ) of the state, whatever the attitude mode.
pub fn euler(att: Attitude, x: &StateVec) -> Vector3<f64> {
    match att {
        Attitude::Euler => Vector3::new(x[ATT], x[ATT + 1], x[ATT + 2]),
        Attitude::Quaternion => euler_from_rotation(&rotation(att, x)),
    }
}

/// Build a state from ν, NED position and ZYX Euler angles.
pub fn make_state(
    att: Attitude,
    nu: &Vector6<f64>,
    pos_ned: &Vector3<f64>,
    euler: &Vector3<f64>,
) -> StateVec {
    let mut x = StateVec::zeros();
    x.fixed_rows_mut::<6>(0).copy_from(nu);
    x.fixed_rows_mut::<3>(POS).copy_from(pos_ned);
    match att {
        Attitude::Euler => x.fixed_rows_mut::<3>(ATT).copy_from(euler),
        Attitude::Quaternion => x
            .fixed_rows_mut::<4>(ATT)
            .copy_from(&quat_from_euler(euler.x, euler.y, euler.z)),
    }
    x
}

/// Pose rates η̇ = J(η) ν, written into `dx[POS..]` (thesis Fig. 2.2.1 "6DOF core";
/// Fossen eq. 2.40 for Euler angles, eq. 2.66 for the quaternion). `r_nb` is the
/// rotation of the same state (computed once by the caller).
#[inline]
pub fn kinematics(att: Attitude, x: &StateVec, r_nb: &Matrix3<f64>, dx: &mut StateVec) {
    let v = Vector3::new(x[0], x[1], x[2]);
    let w = Vector3::new(x[3], x[4], x[5]);
    dx.fixed_rows_mut::<3>(POS).copy_from(&(r_nb * v));
    match att {
        Attitude::Euler => {
            // sin/cos of φ and θ from R's last row (−sθ, cθ sφ, cθ cφ): no second round of
            // trigonometry; cθ > 0 away from the θ = ±90° singularity of Euler angles
            let ct = (r_nb[(2, 1)] * r_nb[(2, 1)] + r_nb[(2, 2)] * r_nb[(2, 2)]).sqrt();
            let st = -r_nb[(2, 0)];
            let (sf, cf) = (r_nb[(2, 1)] / ct, r_nb[(2, 2)] / ct);
            let tt = st / ct;
            // T(Θ): φ̇ = p + (q sφ + r cφ) tθ, θ̇ = q cφ − r sφ, ψ̇ = (q sφ + r cφ)/cθ
            let qs_rc = w.y * sf + w.z * cf;
            dx[ATT] = w.x + qs_rc * tt;
            dx[ATT + 1] = w.y * cf - w.z * sf;
            dx[ATT + 2] = qs_rc / ct;
            dx[ATT + 3] = 0.0;
        }
        Attitude::Quaternion => {
            let eta = x[ATT];
            let eps = Vector3::new(x[ATT + 1], x[ATT + 2], x[ATT + 3]);
            // q̇ = ½ [−εᵀω ; η ω + ε × ω]
            dx[ATT] = -0.5 * eps.dot(&w);
            let de = (w * eta + eps.cross(&w)) * 0.5;
            dx[ATT + 1] = de.x;
            dx[ATT + 2] = de.y;
            dx[ATT + 3] = de.z;
        }
    }
}

/// Renormalise the quaternion after a step (no-op for Euler angles).
#[inline]
pub fn normalize(att: Attitude, x: &mut StateVec) {
    if att == Attitude::Quaternion {
        let n = x.fixed_rows::<4>(ATT).norm();
        if n > 0.0 && n.is_finite() {
            x.fixed_rows_mut::<4>(ATT).unscale_mut(n);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_and_euler_give_the_same_rotation() {
        let (f, t, p) = (0.3, -0.7, 2.1);
        let r1 = rotation_zyx(f, t, p);
        let r2 = rotation_quat(&quat_from_euler(f, t, p));
        assert!((r1 - r2).norm() < 1e-14);
        let e = euler_from_rotation(&r1);
        assert!((e - Vector3::new(f, t, p)).norm() < 1e-13);
        // orthonormal
        assert!((r1.transpose() * r1 - Matrix3::identity()).norm() < 1e-14);
    }
}
