//! Non-dimensional coefficients, the steady values of a tow, and the wall-cell report.

use crate::case::{TowCase, TowSetup};
use crate::run::{Sample, TowResult};
use flow::{Simulation, Turbulence, Wall, WallLayer};
use serde::{Deserialize, Serialize};

/// Forces / (½ρV²L²), moments / (½ρV²L³) (Roddy 1990, Feldman 1979), `q` = ½ρV².
pub fn nondimensional(force: &[f64; 6], q: f64, l: f64) -> [f64; 6] {
    std::array::from_fn(|j| force[j] / (q * l * l * if j < 3 { 1.0 } else { l }))
}

/// The ITTC-1957 model–ship correlation line, C_F = 0.075/(log₁₀Re − 2)².
pub fn ittc_1957(reynolds: f64) -> f64 {
    0.075 / (reynolds.log10() - 2.0).powi(2)
}

/// The Schoenherr line, 0.242/√C_F = log₁₀(Re C_F), solved by Newton's method.
pub fn schoenherr(reynolds: f64) -> f64 {
    let mut cf: f64 = 0.003;
    for _ in 0..50 {
        let f = 0.242 / cf.sqrt() - (reynolds * cf).log10();
        let df = -0.121 * cf.powf(-1.5) - 1.0 / (cf * std::f64::consts::LN_10);
        let next = cf - f / df;
        if (next - cf).abs() < 1e-15 {
            return next;
        }
        cf = next.max(1e-6);
    }
    cf
}

/// y⁺ of the wall-model columns at the end of a tow (`Wall::Model`), over the columns of the
/// velocity component along the stream (each column carries one component's stress; the
/// streamwise one holds nearly all of it on a slender hull at small angles).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct WallReport {
    pub component: usize,
    pub columns: usize,
    /// y⁺ of the matching height y_m (the resolved node the column is matched to).
    pub y_plus_min: f64,
    pub y_plus_median: f64,
    pub y_plus_max: f64,
    /// Largest y⁺ of the column's first node off the wall (≤ 1: the sublayer is resolved; the
    /// steady stress holds either way: the first interval carries it with its exact effective
    /// viscosity, `flow::wallmodel`).
    pub first_node_y_plus_max: f64,
    /// Share of the columns whose first node lies above y⁺ = 1.
    pub first_node_above_1: f64,
    /// Median matching height y_m [m] (0 in results written before it was recorded).
    #[serde(default)]
    pub height_median: f64,
}

/// The wall report of a finished tow.
pub fn wall_report(sim: &Simulation, nu: f64, component: usize) -> Option<WallReport> {
    let (wm, profiles) = (sim.wall_model()?, sim.wall_profiles()?);
    let r = flow::wallmodel::GROWTH;
    let n = flow::wallmodel::INTERVALS as i32;
    let first = (r - 1.0) / (r.powi(n) - 1.0);
    let mut yp: Vec<f64> = Vec::new();
    let mut heights: Vec<f64> = Vec::new();
    let mut first_max: f64 = 0.0;
    let mut above = 0usize;
    for (c, col) in wm.columns.iter().enumerate() {
        if col.comp != component {
            continue;
        }
        let u_tau = wm.stress(profiles, c).abs().sqrt();
        let y = u_tau * col.height / nu;
        yp.push(y);
        heights.push(col.height);
        first_max = first_max.max(first * y);
        if first * y > 1.0 {
            above += 1;
        }
    }
    if yp.is_empty() {
        return None;
    }
    yp.sort_by(f64::total_cmp);
    heights.sort_by(f64::total_cmp);
    Some(WallReport {
        component,
        columns: yp.len(),
        y_plus_min: yp[0],
        y_plus_median: yp[yp.len() / 2],
        y_plus_max: yp[yp.len() - 1],
        first_node_y_plus_max: first_max,
        first_node_above_1: above as f64 / yp.len() as f64,
        height_median: heights[heights.len() / 2],
    })
}

/// The steady values of a finished tow: means over the last window of travel.
#[allow(clippy::too_many_arguments)]
pub fn summarise(
    case: &TowCase,
    setup: &TowSetup,
    sim: &Simulation,
    samples: &[Sample],
    converged: bool,
    residual: f64,
    wall_time_s: f64,
) -> TowResult {
    let l = setup.reference_length;
    let q = 0.5 * case.fluid.rho * setup.speed * setup.speed;
    let end = samples.last().map_or(0.0, |s| s.travel);
    let start = (end - setup.window).max(0.0);
    // The window as `Averages::mean` takes it: each sample holds its value over the travel
    // since the previous sample; the samples after the last one at or before `start`.
    let first = samples.partition_point(|s| s.travel <= start);
    let window = &samples[first.min(samples.len())..];
    let mut coefficients = [0.0; 6];
    let mut pressure = [0.0; 6];
    let mut weight = 0.0;
    let mut prev = if first > 0 {
        samples[first - 1].travel
    } else {
        0.0
    };
    for s in window {
        let ds = s.travel - prev;
        prev = s.travel;
        weight += ds;
        let c = nondimensional(&s.pressure, q, l);
        for j in 0..6 {
            coefficients[j] += ds * s.coef[j];
            pressure[j] += ds * c[j];
        }
    }
    if weight > 0.0 {
        for j in 0..6 {
            coefficients[j] /= weight;
            pressure[j] /= weight;
        }
    }
    let friction = std::array::from_fn(|j| coefficients[j] - pressure[j]);
    let spread = std::array::from_fn(|j| {
        let (lo, hi) = window
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
                (a.min(s.coef[j]), b.max(s.coef[j]))
            });
        if hi >= lo {
            hi - lo
        } else {
            0.0
        }
    });
    let force: [f64; 6] =
        std::array::from_fn(|j| coefficients[j] * q * l * l * if j < 3 { 1.0 } else { l });
    let resistance = -force[0];
    let c_t = resistance / (q * setup.reference_area);
    let v_prime = setup.v_body[1] / setup.speed;
    let w_prime = setup.v_body[2] / setup.speed;
    let mut derivatives = Vec::new();
    if v_prime != 0.0 {
        derivatives.push(("Y'/v'".to_string(), coefficients[1] / v_prime));
        derivatives.push(("N'/v'".to_string(), coefficients[5] / v_prime));
    }
    if w_prime != 0.0 {
        derivatives.push(("Z'/w'".to_string(), coefficients[2] / w_prime));
        derivatives.push(("M'/w'".to_string(), coefficients[4] / w_prime));
    }
    let nu = case.fluid.nu;
    let wall = if nu > 0.0 {
        wall_report(sim, nu, 0)
    } else {
        None
    };
    let h = setup.flow.grid.h;
    let mut warnings = validity_warnings(case, setup, h);
    warnings.extend(grid_warnings(sim));
    if let Some(w) = &wall {
        // The column is the equilibrium layer from the wall to y_m; beyond the layer's edge
        // the real profile leaves the log law (the wake), so a y_m above δ over-predicts u_τ
        // (flat plate at Re 10⁸, y_m ≈ 4δ: +13 % on 50 mm cells, +8 % on 25 mm). δ from the
        // turbulent flat plate at the end of the reference length, 0.37 L Re^(−1/5).
        let delta = 0.37 * l * setup.reynolds.powf(-0.2);
        if w.height_median > delta {
            warnings.push(format!(
                "wall model: the median matching height {:.4} m lies beyond the boundary layer's thickness at the end of the hull (flat plate: δ ≈ {delta:.4} m): the log law is applied outside the layer and over-predicts the friction (finer cells lower y_m)",
                w.height_median
            ));
        }
    }
    if !converged {
        warnings.push(format!(
            "not converged: the stopping rule's residual is {residual:.3e} (tolerance {:.1e}) at stop.max_lengths = {:.2} L; the values are the mean of the last window",
            setup.tolerance,
            setup.max_travel / l
        ));
    }
    TowResult {
        name: case.name().to_string(),
        case_hash: String::new(),
        speed: setup.speed,
        alpha_deg: case.alpha_deg,
        beta_deg: case.beta_deg,
        reynolds: setup.reynolds,
        cells: sim.cells(),
        h,
        steps: sim.step_count(),
        travel_lengths: end / l,
        converged,
        residual,
        coefficients,
        pressure,
        friction,
        spread,
        force,
        resistance,
        c_t,
        reference_area: setup.reference_area,
        c_f_ittc: if setup.reynolds.is_finite() {
            ittc_1957(setup.reynolds)
        } else {
            0.0
        },
        v_prime,
        w_prime,
        derivatives,
        wall,
        warnings,
        wall_time_s,
    }
}

/// Ratio of a cut cell's width along the wall normal to its shortest side above which it is
/// reported as long across the wall ([`flow::mask::Mask::elongated_cut_cells`]). Measured on SUBOFF at 6°
/// (docs/towing.md, "A refined stern"): with a 1.5 cm stern box alone, the nose's cut cells
/// are 3:1 (4.5 cm along the axis) and the side force alternates step to step by ±24 %; with
/// a second box making them cubic it alternates by ±0.3 %, as on the uniform grids.
pub const MAX_CUT_CELL_ASPECT: f64 = 2.0;

/// Where the grid is outside what the cut-cell method handles well (checked once the mask is
/// built: at the start of a run and in its results).
pub fn grid_warnings(sim: &Simulation) -> Vec<String> {
    let e = sim
        .mask()
        .elongated_cut_cells(sim.grid(), MAX_CUT_CELL_ASPECT);
    if e.count == 0 {
        return Vec::new();
    }
    let x = e.worst_centre;
    vec![format!(
        "grid: {} cut cells are more than {MAX_CUT_CELL_ASPECT} times as long across the wall as their shortest side (the worst {:.1} at ({:.3}, {:.3}, {:.3}) m): a refinement box's slab crosses the body outside the box there, and the pressure of such cells can alternate from step to step; extend grid.refine over that part of the body",
        e.count, e.worst_aspect, x[0], x[1], x[2]
    )]
}

/// Where the case's wall treatment is outside its validity (checked before and after a run).
pub fn validity_warnings(case: &TowCase, setup: &TowSetup, h: f64) -> Vec<String> {
    let mut w = Vec::new();
    let re = setup.reynolds;
    match case.wall {
        Wall::FreeSlip => w.push(
            "wall: FreeSlip carries no wall shear: the friction part is zero and the drag is the grid's pressure drag of an inviscid flow".into(),
        ),
        Wall::NoSlip if re.is_finite() => {
            // Flat-plate friction velocity at this Re (ITTC line): the first cell's y⁺.
            let u_tau = setup.speed * (ittc_1957(re) / 2.0).sqrt();
            let y_plus = 0.5 * h * u_tau / case.fluid.nu;
            if y_plus > 5.0 {
                w.push(format!(
                    "wall: NoSlip with the first cell centre at y+ ≈ {y_plus:.0} (flat-plate estimate at Re = {re:.3e}): the viscous sublayer is smeared over a cell and the friction is wrong; use Model(MixingLength)"
                ));
            }
        }
        Wall::Model(WallLayer::Laminar) if re > 5e5 => w.push(format!(
            "wall: Model(Laminar) at Re = {re:.3e}: the boundary layer is turbulent beyond Re_x ≈ 5e5; use Model(MixingLength)"
        )),
        _ => {}
    }
    if matches!(case.turbulence, Turbulence::Laminar) && re > 1e5 && re.is_finite() {
        w.push(format!(
            "turbulence: Laminar at Re = {re:.3e}: the resolved flow has no eddy viscosity (the wall model alone carries the turbulent wall layer; the wake's mixing is numerical)"
        ));
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The friction lines at textbook points: ITTC-1957 at Re = 10⁷ is 0.075/25 = 0.003;
    /// Schoenherr's root satisfies its own equation and lies within 3 % of ITTC at 10⁷–10⁸
    /// (the two lines differ by that much there; ITTC is 7 % higher at 10⁶ by design, its
    /// built-in allowance at low Re).
    #[test]
    fn friction_lines() {
        assert!((ittc_1957(1e7) - 0.003).abs() < 1e-15);
        for re in [1e6, 1e7, 1e8] {
            let cf = schoenherr(re);
            let resid = 0.242 / cf.sqrt() - (re * cf).log10();
            assert!(resid.abs() < 1e-10, "Re {re}: {resid}");
        }
        for re in [1e7, 1e8] {
            let ratio = ittc_1957(re) / schoenherr(re);
            assert!(
                (ratio - 1.0).abs() < 0.03,
                "Re {re}: ITTC/Schoenherr {ratio}"
            );
        }
    }

    #[test]
    fn moments_take_one_more_length() {
        let c = nondimensional(&[2.0, 0.0, 0.0, 0.0, 0.0, 8.0], 0.5, 2.0);
        assert_eq!(c[0], 1.0);
        assert_eq!(c[5], 2.0);
    }
}
