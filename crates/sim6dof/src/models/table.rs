//! The thesis's coefficient database (thesis eq. 2.2.1): static coefficients from an n-D
//! table over (speed, α, β, δe, δr) with multilinear interpolation, plus dynamic
//! derivatives scaled by L_ref/2V.
//!
//! ```text
//!   C_i = C_i,table(V, α, β, δe, δr) + Σ_j C_ij ω_j L_ref/(2V) + Σ_j C_ijj ω_j|ω_j| (L_ref/(2V))²
//!   X, Y, Z = Q S_ref C_X,Y,Z      K, M, N = Q S_ref L_ref C_l,m,n      Q = ½ρV²
//!   V = |v|,  α = atan2(w, u),  β = asin(v/V)
//! ```
//!
//! The first rate sum is the thesis's (linear dynamic derivatives C_mq, C_nr, C_lp …).
//! The second is an extension for models whose rate damping is quadratic (Prestero's
//! M_q|q| q|q|, N_r|r| r|r|, K_p|p| p|p| dominate his pitch, yaw and roll damping); it is
//! zero unless the vehicle file gives `rate_quadratic_derivatives`.
//!
//! CSV layout: header `speed_m_s,alpha_deg,beta_deg,elevator_deg,rudder_deg,cx,cy,cz,cl,cm,cn`,
//! one row per grid point, any order; the grid is the product of the distinct values of
//! each axis and every point must be present once. An axis with one value is constant.

use nalgebra::Vector6;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Names of the five table axes, in order (CSV header).
pub const AXES: [&str; 5] = [
    "speed_m_s",
    "alpha_deg",
    "beta_deg",
    "elevator_deg",
    "rudder_deg",
];
/// Names of the six coefficients, in order (CSV header).
pub const COEFFS: [&str; 6] = ["cx", "cy", "cz", "cl", "cm", "cn"];

/// What to do when a look-up leaves the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Outside {
    /// Use the nearest grid edge and count it in the summary.
    Clamp,
    /// Stop the run with an error.
    Refuse,
}

/// A 5-D table of six coefficients on a rectilinear grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Grid values per axis, strictly increasing.
    pub axes: [Vec<f64>; 5],
    /// Row-major values, last axis fastest.
    pub values: Vec<[f64; 6]>,
    strides: [usize; 5],
}

impl Table {
    /// Build from axes and values (row-major, last axis fastest).
    pub fn new(axes: [Vec<f64>; 5], values: Vec<[f64; 6]>) -> Result<Self, String> {
        for (d, ax) in axes.iter().enumerate() {
            if ax.is_empty() {
                return Err(format!("axis {} has no values", AXES[d]));
            }
            if ax.iter().any(|v| !v.is_finite()) || ax.windows(2).any(|w| w[1] <= w[0]) {
                return Err(format!(
                    "axis {} must be finite and strictly increasing",
                    AXES[d]
                ));
            }
        }
        let mut strides = [1usize; 5];
        for d in (0..4).rev() {
            strides[d] = strides[d + 1] * axes[d + 1].len();
        }
        let n = strides[0] * axes[0].len();
        if values.len() != n {
            return Err(format!("{} values for a grid of {n} points", values.len()));
        }
        Ok(Self {
            axes,
            values,
            strides,
        })
    }

    /// Read a CSV table; errors name the file and line.
    pub fn load(path: &Path) -> Result<Self, String> {
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_path(path)
            .map_err(|e| format!("{}: cannot read table: {e}", path.display()))?;
        let header: Vec<String> = rdr
            .headers()
            .map_err(|e| format!("{}:1: {e}", path.display()))?
            .iter()
            .map(str::to_string)
            .collect();
        let expect: Vec<&str> = AXES.iter().chain(COEFFS.iter()).copied().collect();
        if header != expect {
            return Err(format!(
                "{}:1: header must be `{}`, found `{}`",
                path.display(),
                expect.join(","),
                header.join(",")
            ));
        }
        let mut rows: Vec<([f64; 5], [f64; 6], u64)> = Vec::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| format!("{}: {e}", path.display()))?;
            let line = rec.position().map_or(0, |p| p.line());
            let mut vals = [0.0; 11];
            for (k, v) in vals.iter_mut().enumerate() {
                let s = rec.get(k).unwrap_or("");
                *v = s
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        format!(
                            "{}:{line}: column `{}`: `{s}` is not a finite number",
                            path.display(),
                            expect[k]
                        )
                    })?;
            }
            let mut x = [0.0; 5];
            x.copy_from_slice(&vals[..5]);
            let mut c = [0.0; 6];
            c.copy_from_slice(&vals[5..]);
            rows.push((x, c, line));
        }
        let mut axes: [Vec<f64>; 5] = Default::default();
        for (d, ax) in axes.iter_mut().enumerate() {
            *ax = rows.iter().map(|r| r.0[d]).collect();
            ax.sort_by(f64::total_cmp);
            ax.dedup();
        }
        let n: usize = axes.iter().map(Vec::len).product();
        if rows.len() != n {
            return Err(format!(
                "{}: {} rows, but the distinct axis values span a grid of {n} points ({}); every grid point must appear once",
                path.display(),
                rows.len(),
                axes.iter().map(|a| a.len().to_string()).collect::<Vec<_>>().join(" × ")
            ));
        }
        let mut values = vec![[f64::NAN; 6]; n];
        let mut seen = vec![false; n];
        let mut strides = [1usize; 5];
        for d in (0..4).rev() {
            strides[d] = strides[d + 1] * axes[d + 1].len();
        }
        for (x, c, line) in &rows {
            let mut idx = 0;
            for d in 0..5 {
                // x[d] is one of the axis values by construction.
                idx += strides[d] * axes[d].partition_point(|a| *a < x[d]);
            }
            if seen[idx] {
                return Err(format!(
                    "{}:{line}: grid point {x:?} appears twice",
                    path.display()
                ));
            }
            seen[idx] = true;
            values[idx] = *c;
        }
        Self::new(axes, values)
    }

    /// Write the table as CSV (same layout as [`Table::load`] reads).
    pub fn to_csv(&self) -> Result<Vec<u8>, csv::Error> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(AXES.iter().chain(COEFFS.iter()))?;
        for (idx, c) in self.values.iter().enumerate() {
            let mut rec = Vec::with_capacity(11);
            for d in 0..5 {
                let i = (idx / self.strides[d]) % self.axes[d].len();
                rec.push(format!("{}", self.axes[d][i]));
            }
            rec.extend(c.iter().map(|v| format!("{v:.10e}")));
            w.write_record(&rec)?;
        }
        w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
    }

    /// Multilinear interpolation at `x` (axis order of [`AXES`]). Outside the grid the
    /// point is clamped to the edge and the flag is set; a one-value axis is constant and
    /// counts as outside when `x` differs from its value.
    #[inline]
    pub fn interpolate(&self, x: &[f64; 5]) -> ([f64; 6], bool) {
        let mut outside = false;
        let mut base = 0usize;
        let mut frac = [0.0f64; 5];
        let mut active = [false; 5];
        for d in 0..5 {
            let ax = &self.axes[d];
            let n = ax.len();
            let xd = if x[d].is_finite() {
                x[d]
            } else {
                outside = true;
                ax[0]
            };
            if n == 1 {
                outside |= (xd - ax[0]).abs() > 1e-12 * (1.0 + ax[0].abs());
                continue;
            }
            let xc = xd.clamp(ax[0], ax[n - 1]);
            // a value a hair outside (degree ↔ radian round-off at a grid edge) is not "outside"
            outside |= (xc - xd).abs() > 1e-9 * (ax[n - 1] - ax[0]);
            let i = (ax.partition_point(|a| *a <= xc).max(1) - 1).min(n - 2);
            frac[d] = (xc - ax[i]) / (ax[i + 1] - ax[i]);
            active[d] = true;
            base += i * self.strides[d];
        }
        let mut out = [0.0; 6];
        // Sum over the 2^k corners of the cell (k = number of axes with more than one value).
        'corner: for mask in 0u32..32 {
            let mut weight = 1.0;
            let mut idx = base;
            for d in 0..5 {
                let bit = mask >> d & 1 == 1;
                if !active[d] {
                    if bit {
                        continue 'corner;
                    }
                    continue;
                }
                if bit {
                    weight *= frac[d];
                    idx += self.strides[d];
                } else {
                    weight *= 1.0 - frac[d];
                }
            }
            let v = &self.values[idx];
            for k in 0..6 {
                out[k] += weight * v[k];
            }
        }
        (out, outside)
    }
}

/// The table force model of a vehicle.
#[derive(Clone, Debug)]
pub struct TableModel {
    pub table: Table,
    /// Reference area S_ref [m²].
    pub s_ref_m2: f64,
    /// Reference length L_ref [m].
    pub l_ref_m: f64,
    /// Dynamic derivatives C_ij, rows X Y Z K M N (i.e. C_X … C_n), columns p q r.
    pub rate_derivatives: [[f64; 3]; 6],
    /// Quadratic rate terms C_ijj (of ω_j|ω_j| (L/2V)²), same layout; zero by default.
    pub rate_quadratic_derivatives: [[f64; 3]; 6],
    pub outside: Outside,
}

/// Speed, α and β [rad] of body velocities ν (α = atan2(w, u), β = asin(v/V)).
#[inline]
pub fn flow_angles(nu: &Vector6<f64>) -> (f64, f64, f64) {
    let speed = (nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2]).sqrt();
    if speed == 0.0 {
        return (0.0, 0.0, 0.0);
    }
    (
        speed,
        nu[2].atan2(nu[0]),
        (nu[1] / speed).clamp(-1.0, 1.0).asin(),
    )
}

impl TableModel {
    /// Force and moment (body axes) and whether the look-up left the grid.
    #[inline]
    pub fn forces(
        &self,
        nu: &Vector6<f64>,
        elevator_rad: f64,
        rudder_rad: f64,
        rho: f64,
    ) -> (Vector6<f64>, bool) {
        let (speed, alpha, beta) = flow_angles(nu);
        if speed == 0.0 {
            return (Vector6::zeros(), false);
        }
        let (mut c, outside) = self.table.interpolate(&[
            speed,
            alpha.to_degrees(),
            beta.to_degrees(),
            elevator_rad.to_degrees(),
            rudder_rad.to_degrees(),
        ]);
        // thesis eq. 2.2.1: rate terms scaled by L_ref / 2V
        let k = self.l_ref_m / (2.0 * speed);
        let (p, q, r) = (nu[3], nu[4], nu[5]);
        for (i, ci) in c.iter_mut().enumerate() {
            let lin = &self.rate_derivatives[i];
            let quad = &self.rate_quadratic_derivatives[i];
            *ci += (lin[0] * p + lin[1] * q + lin[2] * r) * k
                + (quad[0] * p * p.abs() + quad[1] * q * q.abs() + quad[2] * r * r.abs()) * (k * k);
        }
        let qs = 0.5 * rho * speed * speed * self.s_ref_m2;
        let qsl = qs * self.l_ref_m;
        (
            Vector6::new(
                c[0] * qs,
                c[1] * qs,
                c[2] * qs,
                c[3] * qsl,
                c[4] * qsl,
                c[5] * qsl,
            ),
            outside,
        )
    }
}
