//! Exact strong coupling of a free rigid body (team brief): implicit trapezoidal rule in
//! momentum form,
//!
//! ```text
//! M (V^{n+1} − V^n) = Δt F_fluid^{n+1} + (Δt/2)(F_s^n + F_s^{n+1}) + Δt F_ext,
//! q^{n+1} = q^n + (Δt/2)(V^n + V^{n+1}),   F_s = −k (q − q_eq),
//! F_fluid^{n+1} = F_0 + K V^{n+1}   (pressure linear in V^{n+1}: p = p_0 + Σ_j V_j (ρ/Δt) L⁻¹q(e_j)),
//! ```
//!
//! which is linear in V^{n+1}: over the free DOFs
//! [M − Δt K + (Δt²/4) diag k] V^{n+1} = M V^n + Δt F_0 + Δt F_s^n − (Δt²/4) k V^n·… (see code)
//! and is solved exactly. K ≈ −M_A/Δt is negative definite, so the system matrix is positive
//! definite for any m_a/m: no added-mass instability. For a linear oscillator the scheme
//! conserves energy and has the dispersion ω_num Δt = 2 atan(ωΔt/2).

use crate::FreeBody;
use casefile::FieldError;

/// Check the free-body description (mass PD on the free DOFs, finite springs).
pub fn validate(body: &FreeBody) -> Result<(), FieldError> {
    for i in 0..6 {
        for (name, v) in [
            ("stiffness", body.stiffness[i]),
            ("equilibrium", body.equilibrium[i]),
            ("external", body.external[i]),
        ] {
            if !v.is_finite() {
                return Err(FieldError::new(
                    format!("free_body.{name}[{i}]"),
                    format!("must be finite, got {v}"),
                ));
            }
        }
        if body.stiffness[i] < 0.0 {
            return Err(FieldError::new(
                format!("free_body.stiffness[{i}]"),
                "must be ≥ 0",
            ));
        }
    }
    // Fixed-size storage: this runs every free step and must not allocate.
    let (idx_buf, m) = free_dofs(body);
    let idx = &idx_buf[..m];
    let mut a = [[0.0; 6]; 6];
    for (r, &i) in idx.iter().enumerate() {
        for (c, &j) in idx.iter().enumerate() {
            a[r][c] = body.mass[i][j];
        }
    }
    for (r, &i) in idx.iter().enumerate() {
        for (c, &j) in idx.iter().enumerate() {
            if !a[r][c].is_finite()
                || (body.mass[i][j] - body.mass[j][i]).abs()
                    > 1e-9 * (body.mass[i][i].abs() + body.mass[j][j].abs())
            {
                return Err(FieldError::new(
                    "free_body.mass",
                    format!("must be finite and symmetric on the free DOFs (entry [{i}][{j}])"),
                ));
            }
        }
    }
    // Cholesky: positive definite on the free DOFs.
    for k in 0..m {
        let mut d = a[k][k];
        for l in 0..k {
            d -= a[k][l] * a[k][l];
        }
        if d.is_nan() || d <= 0.0 {
            return Err(FieldError::new(
                "free_body.mass",
                "not positive definite on the free DOFs",
            ));
        }
        let d = d.sqrt();
        a[k][k] = d;
        for r in k + 1..m {
            let mut s = a[r][k];
            for l in 0..k {
                s -= a[r][l] * a[k][l];
            }
            a[r][k] = s / d;
        }
    }
    Ok(())
}

/// Indices of the free DOFs (first `count` entries).
fn free_dofs(body: &FreeBody) -> ([usize; 6], usize) {
    let mut idx = [0; 6];
    let mut m = 0;
    for i in 0..6 {
        if body.free[i] {
            idx[m] = i;
            m += 1;
        }
    }
    (idx, m)
}

/// Solve for V^{n+1}. `v_n`, `q_n`: state at t^n; `f0`: fluid force with the free velocities
/// set to zero; `k_fluid[i][j]`: dF_i/dV_j for free j (zero columns for fixed DOFs).
/// Fixed DOFs keep `v_fixed`.
pub fn solve(
    body: &FreeBody,
    dt: f64,
    v_n: &[f64; 6],
    q_n: &[f64; 6],
    v_fixed: &[f64; 6],
    f0: &[f64; 6],
    k_fluid: &[[f64; 6]; 6],
) -> [f64; 6] {
    let (free_buf, m) = free_dofs(body);
    let free = &free_buf[..m];
    let mut v = *v_fixed;
    for &i in free {
        v[i] = 0.0;
    }
    // Rows of the free DOFs: Σ_j A_ij V_j = b_i.
    let mut a = [[0.0; 7]; 6];
    for (r, &i) in free.iter().enumerate() {
        let fs_n = -body.stiffness[i] * (q_n[i] - body.equilibrium[i]);
        // F_s^{n+1} = −k (q^n + Δt/2 V^n − q_eq) − (Δt/2) k V^{n+1}
        let fs_known = -body.stiffness[i] * (q_n[i] + 0.5 * dt * v_n[i] - body.equilibrium[i]);
        let mut b = dt * f0[i] + 0.5 * dt * (fs_n + fs_known) + dt * body.external[i];
        for j in 0..6 {
            b += body.mass[i][j] * v_n[j];
            if !body.free[j] {
                b -= body.mass[i][j] * v_fixed[j];
            }
        }
        for (c, &j) in free.iter().enumerate() {
            a[r][c] = body.mass[i][j] - dt * k_fluid[i][j];
            if i == j {
                a[r][c] += 0.25 * dt * dt * body.stiffness[i];
            }
        }
        a[r][m] = b;
    }
    // Gaussian elimination with partial pivoting (m ≤ 6).
    for col in 0..m {
        let piv = (col..m)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap_or(col);
        a.swap(col, piv);
        for r in col + 1..m {
            let f = a[r][col] / a[col][col];
            for c in col..=m {
                a[r][c] -= f * a[col][c];
            }
        }
    }
    let mut x = [0.0; 6];
    for r in (0..m).rev() {
        let mut s = a[r][m];
        for c in r + 1..m {
            s -= a[r][c] * x[c];
        }
        x[r] = s / a[r][r];
    }
    for (r, &i) in free.iter().enumerate() {
        v[i] = x[r];
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(m: f64, k: f64) -> FreeBody {
        FreeBody::single_dof(0, m, k, 0.0)
    }

    /// Trapezoidal oscillator in vacuo: energy conserved and ω_num Δt = 2 atan(ωΔt/2).
    #[test]
    fn oscillator_dispersion_is_trapezoidal() {
        let (m, k) = (2.0, 50.0);
        let b = body(m, k);
        let w = (k / m).sqrt();
        let dt = 0.05;
        let (mut q, mut v) = ([0.0; 6], [0.0; 6]);
        q[0] = 1.0;
        let steps = 2000;
        let mut crossings = Vec::new();
        for n in 0..steps {
            let vn = solve(&b, dt, &v, &q, &[0.0; 6], &[0.0; 6], &[[0.0; 6]; 6]);
            let q_new = q[0] + 0.5 * dt * (v[0] + vn[0]);
            if q[0] > 0.0 && q_new <= 0.0 {
                crossings.push(n as f64 * dt + dt * q[0] / (q[0] - q_new));
            }
            q[0] = q_new;
            v = vn;
        }
        let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
        let w_num = 2.0 * (w * dt / 2.0).atan() / dt;
        // Linear interpolation of the crossing times: error O((ωΔt)²) per crossing, but it is
        // the same phase each period up to drift; 1e-4 covers it at ωΔt = 0.25.
        assert!(
            (period / (2.0 * std::f64::consts::PI / w_num) - 1.0).abs() < 1e-4,
            "{period}"
        );
        let energy = 0.5 * m * v[0] * v[0] + 0.5 * k * q[0] * q[0];
        assert!((energy / (0.5 * k) - 1.0).abs() < 1e-10);
    }

    #[test]
    fn mass_must_be_positive_definite() {
        let mut b = body(1.0, 1.0);
        b.mass[0][0] = -1.0;
        assert_eq!(validate(&b).unwrap_err().field, "free_body.mass");
    }
}
