//! The tow case file (RON) and what a run derives from it.
//!
//! A captive-model tow: the body moves at constant velocity through still water, the body
//! velocity in body axes (SNAME) being
//!
//! ```text
//! u = V cos α cos β,   v = V sin β,   w = V sin α cos β        (α = atan(w/u), β = asin(v/V))
//! ```
//!
//! In the solver's body frame (absolute velocity, still fluid far away: crate `flow`) this is
//! exactly the steady stream −(u, v, w) past a fixed hull, with the wake leaving through the
//! far boundary behind it.

use addmass::case::{GridCase, Resolution};
use casefile::{require_finite, require_positive, FieldError};
use flow::{FlowConfig, Fluid, GridSpec, Shape, Turbulence, Wall, WallLayer};
use serde::{Deserialize, Serialize};

/// Largest |α| and |β| accepted [deg]: the range of captive-model drift and incidence tests
/// (Roddy's drift runs reach 18°, the thesis's database ±30°); beyond 45° the "tow" is a
/// cross-flow problem whose wake leaves sideways through the coarse far field.
pub const MAX_ANGLE_DEG: f64 = 45.0;
/// Largest Courant number: the solver's explicit AB2 with limited QUICK ran at 0.27 and
/// diverged at 0.375 (flow::Simulation::cfl_dt).
pub const MAX_CFL: f64 = 0.27;

/// One tow.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TowCase {
    /// Name of the run (default: the file's stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Hull in body axes (x forward, y starboard, z down) [m].
    pub body: Shape,
    pub fluid: Fluid,
    /// Tow speed V [m/s].
    pub speed: f64,
    /// Angle of attack α [deg] (w = V sin α cos β).
    #[serde(default)]
    pub alpha_deg: f64,
    /// Drift (sideslip) angle β [deg] (v = V sin β).
    #[serde(default)]
    pub beta_deg: f64,
    pub reference: Reference,
    pub grid: GridCase,
    #[serde(default = "default_turbulence")]
    pub turbulence: Turbulence,
    #[serde(default = "default_wall")]
    pub wall: Wall,
    /// Courant number of the time step (|u − w| Δt/Δx ≤ cfl on every face).
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    #[serde(default)]
    pub stop: StopRule,
}

fn default_turbulence() -> Turbulence {
    Turbulence::Laminar
}
fn default_wall() -> Wall {
    Wall::Model(WallLayer::MixingLength)
}
fn default_cfl() -> f64 {
    0.25
}

/// What the coefficients are made non-dimensional with.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Length L [m]: forces / (½ρV²L²), moments / (½ρV²L³) (Roddy 1990; Feldman 1979), and
    /// the Reynolds number V L/ν.
    pub length: f64,
    /// Area S for the resistance coefficient C_T = −X/(½ρV²S) [m²] (default: the hull's wetted
    /// area).
    #[serde(default)]
    pub area: Option<f64>,
    /// Moment reference point in body axes [m]; the grid is centred on it.
    #[serde(default)]
    pub moment_point: [f64; 3],
}

/// When a tow has reached its steady state: the means of the coefficients over the last two
/// windows of travel differ by less than `tolerance` (relative to the larger of the
/// component's own mean and the resistance coefficient |X'|, so that a component that is
/// zero in the mean does not hold the run forever). The reported value is the mean over the
/// last window: a time average where the flow is unsteady.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopRule {
    /// No stop before this travel [body lengths L].
    pub min_lengths: f64,
    /// Stop, not converged, at this travel [L].
    pub max_lengths: f64,
    /// Averaging window [L].
    pub window_lengths: f64,
    pub tolerance: f64,
}

impl Default for StopRule {
    /// 2 L at least (the starting vortex is a body length behind the stern), 10 L at most,
    /// windows of 0.5 L, 1 %.
    fn default() -> Self {
        Self {
            min_lengths: 2.0,
            max_lengths: 10.0,
            window_lengths: 0.5,
            tolerance: 0.01,
        }
    }
}

/// A checked case and what a run derives from it.
#[derive(Clone, Debug)]
pub struct TowSetup {
    pub flow: FlowConfig,
    /// Body velocity (u v w p q r) in body axes [m/s].
    pub v_body: [f64; 6],
    pub speed: f64,
    pub reference_length: f64,
    pub reference_area: f64,
    /// Where the reference area came from.
    pub area_source: String,
    /// Re = V L/ν.
    pub reynolds: f64,
    /// Travel limits [m].
    pub min_travel: f64,
    pub max_travel: f64,
    pub window: f64,
    pub tolerance: f64,
    pub cfl: f64,
    /// Largest time step: cfl·h/V (the first step's, fluid at rest).
    pub dt_max: f64,
}

impl TowCase {
    /// Parse a case file (errors name file, line, column or field) and prepare its body (mesh
    /// files read relative to the case's folder).
    pub fn load(path: &std::path::Path) -> Result<(TowCase, TowSetup), casefile::CaseError> {
        let mut case: TowCase = casefile::load(path)?;
        if case.name.is_none() {
            case.name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        }
        let base = path.parent().unwrap_or(std::path::Path::new("."));
        case.body
            .prepare(base)
            .map_err(|e| FieldError::new(format!("body.{}", e.field), e.message).in_file(path))?;
        let setup = case.resolve().map_err(|e| e.in_file(path))?;
        Ok((case, setup))
    }

    pub fn name(&self) -> &str {
        self.name.as_deref().unwrap_or("tow")
    }

    /// Check every field and derive the run; the error names the field.
    pub fn resolve(&self) -> Result<TowSetup, FieldError> {
        self.fluid.validate()?;
        self.body
            .validate()
            .map_err(|e| FieldError::new(format!("body.{}", e.field), e.message))?;
        require_positive("speed", self.speed)?;
        for (field, a) in [("alpha_deg", self.alpha_deg), ("beta_deg", self.beta_deg)] {
            require_finite(field, a)?;
            if a.abs() > MAX_ANGLE_DEG {
                return Err(FieldError::new(
                    field,
                    format!("{a}° is outside [−{MAX_ANGLE_DEG}°, {MAX_ANGLE_DEG}°]"),
                ));
            }
        }
        require_positive("reference.length", self.reference.length)?;
        if let Some(a) = self.reference.area {
            require_positive("reference.area", a)?;
        }
        for (d, x) in self.reference.moment_point.iter().enumerate() {
            require_finite(&format!("reference.moment_point[{d}]"), *x)?;
        }
        require_positive("cfl", self.cfl)?;
        if self.cfl > MAX_CFL {
            return Err(FieldError::new(
                "cfl",
                format!(
                    "{} is above {MAX_CFL}, where the explicit step diverges",
                    self.cfl
                ),
            ));
        }
        let s = &self.stop;
        require_positive("stop.min_lengths", s.min_lengths)?;
        require_positive("stop.window_lengths", s.window_lengths)?;
        require_positive("stop.tolerance", s.tolerance)?;
        require_positive("stop.max_lengths", s.max_lengths)?;
        if s.max_lengths < s.min_lengths.max(2.0 * s.window_lengths) {
            return Err(FieldError::new(
                "stop.max_lengths",
                format!(
                    "{} must be at least min_lengths ({}) and two windows ({})",
                    s.max_lengths,
                    s.min_lengths,
                    2.0 * s.window_lengths
                ),
            ));
        }
        self.turbulence.smagorinsky_cs()?;
        if let Wall::Model(_) = self.wall {
            if self.fluid.nu <= 0.0 {
                return Err(FieldError::new(
                    "wall",
                    "Model needs a viscous fluid (fluid.nu > 0)",
                ));
            }
        }

        let (alpha, beta) = (self.alpha_deg.to_radians(), self.beta_deg.to_radians());
        let v = self.speed;
        let v_body = [
            v * alpha.cos() * beta.cos(),
            v * beta.sin(),
            v * alpha.sin() * beta.cos(),
            0.0,
            0.0,
            0.0,
        ];
        // A mirror plane needs the stream symmetric about it.
        let sym = self.grid.symmetry;
        if sym[0] {
            return Err(FieldError::new(
                "grid.symmetry[0]",
                "a tow has no fore-and-aft symmetry (the stream runs along x)",
            ));
        }
        if sym[1] && self.beta_deg != 0.0 {
            return Err(FieldError::new(
                "grid.symmetry[1]",
                format!("β = {}° breaks the y = 0 mirror plane", self.beta_deg),
            ));
        }
        if sym[2] && self.alpha_deg != 0.0 {
            return Err(FieldError::new(
                "grid.symmetry[2]",
                format!("α = {}° breaks the z = 0 mirror plane", self.alpha_deg),
            ));
        }

        let pivot = self.reference.moment_point;
        let (lo, hi) = self.body.bounding_box();
        let half_p: [f64; 3] =
            std::array::from_fn(|d| (hi[d] - pivot[d]).abs().max((lo[d] - pivot[d]).abs()));
        let extent: [f64; 3] = std::array::from_fn(|d| hi[d] - lo[d]);
        let body_length = extent.iter().copied().fold(0.0, f64::max);
        let thinnest = extent.iter().copied().fold(f64::INFINITY, f64::min);
        let g = &self.grid;
        let h = match g.resolution {
            Resolution::CellsPerLength(n) => {
                require_positive("grid.resolution", n)?;
                body_length / n
            }
            Resolution::H(h) => {
                require_positive("grid.resolution", h)?;
                h
            }
        };
        if thinnest / h < 4.0 {
            return Err(FieldError::new(
                "grid.resolution",
                format!(
                    "cell size {h:.4} m leaves {:.1} cells across the body's thinnest dimension ({thinnest:.4} m); at least 4",
                    thinnest / h
                ),
            ));
        }
        let uniform = match g.uniform_half_size {
            Some(u) => {
                for (i, x) in u.iter().enumerate() {
                    require_positive(&format!("grid.uniform_half_size[{i}]"), *x)?;
                }
                u
            }
            // The body plus 4 cells or 10 % of its length: the near wake stays on uniform
            // cells for that distance, then coarsens with the stretching.
            None => std::array::from_fn(|d| half_p[d] + (4.0 * h).max(0.1 * body_length)),
        };
        let spec = GridSpec {
            h,
            uniform_half_size: uniform,
            far_field: g.far_field,
            stretch: g.stretch,
            symmetry: sym,
            refine: g.refine.clone(),
        };
        spec.validate()?;
        for d in 0..3 {
            if uniform[d] >= g.far_field {
                return Err(FieldError::new(
                    "grid.far_field",
                    format!(
                        "{} m does not reach beyond the uniform box ({} m in direction {d})",
                        g.far_field, uniform[d]
                    ),
                ));
            }
        }
        let (area, area_source) = match self.reference.area {
            Some(a) => (a, "given".to_string()),
            None => addmass::geometry::wetted_area(&self.body),
        };
        let reynolds = if self.fluid.nu > 0.0 {
            v * self.reference.length / self.fluid.nu
        } else {
            f64::INFINITY
        };
        let l = self.reference.length;
        Ok(TowSetup {
            flow: FlowConfig {
                grid: spec,
                fluid: self.fluid,
                body: self.body.clone(),
                pivot,
                turbulence: self.turbulence.clone(),
                wall: self.wall,
            },
            v_body,
            speed: v,
            reference_length: l,
            reference_area: area,
            area_source,
            reynolds,
            min_travel: s.min_lengths * l,
            max_travel: s.max_lengths * l,
            window: s.window_lengths * l,
            tolerance: s.tolerance,
            cfl: self.cfl,
            dt_max: self.cfl * h / v,
        })
    }
}

impl TowSetup {
    /// Steps the run may take at most: the travel limit at the largest time step, with the
    /// time step allowed to fall to a quarter of it (local speeds up to 4 V).
    pub fn max_steps(&self) -> u64 {
        (4.0 * self.max_travel / (self.speed * self.dt_max)).ceil() as u64
    }
}
