//! Rows of the full tier for the steady tows (issue 9; docs/towing.md).
//!
//! - `SUBOFF resistance`: `hydrodb tow configs/tow/suboff.ron` (the shipped case: 96 cells per
//!   length, Spalart–Allmaras with the mixing-length wall model, Roddy's 6.5 kn) against an
//!   independent engineering estimate: the ITTC-1957 friction line on the overall length times
//!   Hoerner's form factor of a body of revolution, 1 + 1.5(D/L)^1.5 + 7(D/L)³ (Hoerner 1965,
//!   ch. 6). The tow-tank resistance of this hull is not in our references, so this is the
//!   check that exists; its tolerance is the 10 % for the resistance.
//!
//! - `SUBOFF side-force slope`: the same case at β = 3° (the linear range, where Roddy's
//!   static derivative is read), Y'/v' (v' = sin β) against his Y_v' = −5.948·10⁻³ (Roddy 1990,
//!   Table 4; 4–5 % stated uncertainty), within the 15 %. The yaw moment is not a row:
//!   on this grid N'/v' reads 13 % above his N_v' (aim 10 %; docs/towing.md "Where it stands"),
//!   and a row is a claim that holds.

use flow::body::suboff::SuboffHull;
use hydrodb::case::TowCase;
use hydrodb::coefficients::ittc_1957;
use hydrodb::run::{run_tow, TowRun};
use std::path::Path;

/// One tow row's result.
pub struct TowRow {
    pub name: String,
    pub value: f64,
    pub reference: f64,
    pub error: f64,
    pub tolerance: f64,
    pub cells: usize,
    pub wall_s: f64,
    pub note: String,
}

impl TowRow {
    pub fn passed(&self) -> bool {
        self.error.abs() <= self.tolerance
    }
}

/// A tow from scratch into `out_dir` (an earlier row's folder is replaced), quiet, no field.
fn fresh_run(out_dir: std::path::PathBuf) -> TowRun {
    TowRun {
        write_field: false,
        out_dir,
        resume: false,
        restart: true,
        progress: false,
        checkpoint_every_lengths: 0.5,
        interrupt: None,
        interrupt_after: None,
    }
}

/// Hoerner's form factor of a body of revolution of diameter/length ratio `d_over_l`.
pub fn hoerner_form_factor(d_over_l: f64) -> f64 {
    1.0 + 1.5 * d_over_l.powf(1.5) + 7.0 * d_over_l.powi(3)
}

/// ITTC-1957 × Hoerner's form factor: the resistance [N] of a body of revolution of length
/// `l`, diameter `d` and wetted area `s` at speed `v` in a fluid (ρ, ν).
pub fn form_factor_resistance(l: f64, d: f64, s: f64, v: f64, rho: f64, nu: f64) -> f64 {
    hoerner_form_factor(d / l) * ittc_1957(v * l / nu) * 0.5 * rho * v * v * s
}

/// The shipped SUBOFF case straight ahead against ITTC-1957 × Hoerner, within `tolerance`.
pub fn suboff_resistance(configs: &Path, out: &Path, tolerance: f64) -> anyhow::Result<TowRow> {
    let path = configs.join("tow/suboff.ron");
    let (case, setup): (TowCase, _) =
        TowCase::load(&path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let r = run_tow(&case, &setup, &fresh_run(out.join("tow-suboff")))?;
    let (l, d) = (SuboffHull::length(), 2.0 * SuboffHull::max_radius());
    let reference = form_factor_resistance(
        l,
        d,
        r.reference_area,
        setup.speed,
        case.fluid.rho,
        case.fluid.nu,
    );
    Ok(TowRow {
        name: "SUBOFF resistance [N], 6.5 kn, 96 cells/L".into(),
        value: r.resistance,
        reference,
        error: r.resistance / reference - 1.0,
        tolerance,
        cells: r.cells,
        wall_s: r.wall_time_s,
        note: format!(
            "C_T {:.4e} (friction part {:.4e}), ITTC-1957 × Hoerner (k = {:.3}) on the overall {:.3} m; the OpenFOAM peer reads 104.1 N (validation/openfoam/suboff)",
            r.c_t,
            -r.friction[0] * (setup.reference_length.powi(2)) / r.reference_area,
            hoerner_form_factor(d / l),
            l
        ),
    })
}

/// Roddy's (1990, Table 4) static side-force derivative of the bare hull.
pub const RODDY_Y_V: f64 = -5.948e-3;

/// The shipped SUBOFF case at drift `beta_deg` (the y mirror plane dropped, as `hydrodb tow
/// --beta`): Y'/v' against Roddy's Y_v', within `tolerance`; the row's value is × 10³.
pub fn suboff_side_force_slope(
    configs: &Path,
    out: &Path,
    beta_deg: f64,
    tolerance: f64,
) -> anyhow::Result<TowRow> {
    let path = configs.join("tow/suboff.ron");
    let (mut case, _): (TowCase, _) =
        TowCase::load(&path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    case.beta_deg = beta_deg;
    case.grid.symmetry[1] = false;
    case.name = Some(format!("{}-b{beta_deg}", case.name()));
    let setup = case
        .resolve()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let r = run_tow(
        &case,
        &setup,
        &fresh_run(out.join(format!("tow-suboff-b{beta_deg}"))),
    )?;
    let v = beta_deg.to_radians().sin();
    let slope = r.coefficients[1] / v;
    Ok(TowRow {
        name: format!("SUBOFF side-force slope Y'/v' × 10³ at β = {beta_deg}°, 96 cells/L"),
        value: 1e3 * slope,
        reference: 1e3 * RODDY_Y_V,
        error: slope / RODDY_Y_V - 1.0,
        tolerance,
        cells: r.cells,
        wall_s: r.wall_time_s,
        note: format!(
            "Roddy 1990 Table 4 (±4–5 %); N'/v' {:.4e} against his N_v' −1.2795e-2 ({:+.1} %: not a row, aim 10 %); the OpenFOAM peer's Y'/v' −5.984e-3",
            r.coefficients[5] / v,
            100.0 * (r.coefficients[5] / v / -1.2795e-2 - 1.0)
        ),
    })
}

pub fn table(rows: &[TowRow], failed: &[(String, String)]) -> String {
    let mut s = String::from(
        "\n| tow case | value | reference | error | tolerance | cells | wall [s] | notes |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let mark = if r.passed() { "✓" } else { "✗" };
        s.push_str(&format!(
            "| {} | {:.2} | {:.2} | {:+.2} % {mark} | {:.0} % | {} | {:.0} | {} |\n",
            r.name,
            r.value,
            r.reference,
            100.0 * r.error,
            100.0 * r.tolerance,
            r.cells,
            r.wall_s,
            r.note
        ));
    }
    for (n, e) in failed {
        s.push_str(&format!("| {n} | failed: {e} | | | | | | |\n"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The estimate as docs/towing.md quotes it: Re 1.45e7 on 4.356 m, C_F 2.815e-3, k 1.071,
    /// R 100.7 N on S = 5.98826 m².
    #[test]
    fn the_form_factor_estimate_is_the_documented_one() {
        let (l, d) = (SuboffHull::length(), 2.0 * SuboffHull::max_radius());
        let r = form_factor_resistance(l, d, 5.98826, 3.344, 998.2, 1.004e-6);
        assert!((r - 100.7).abs() < 0.05, "{r}");
    }
}
