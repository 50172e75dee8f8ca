//! The oscillation case file (RON), its validation and the quantities derived from it.
//!
//! ```ron
//! Case(
//!     body: Sphere(radius: 0.31),
//!     fluid: (rho: 1000.0, nu: 1.0e-6),
//!     mode: Surge,
//!     mass: Value(120.0),          // or Auto
//!     spring: Value(17280.0),      // or Auto (needs target_period)
//!     excitation: 0.05,            // e_i [m] or [rad], thesis eq. 3.2.5
//!     grid: (resolution: CellsPerLength(32.0), far_field: 3.1, stretch: 1.06,
//!            symmetry: (false, true, true)),
//!     time_step: (steps_per_period: 52.0),
//!     periods: 3.0,
//! )
//! ```

use crate::reference;
use amfile::Dof;
use casefile::{require_finite, require_positive, FieldError};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

pub use flow::{Fluid, GridSpec, Shape, Turbulence, Wall};

/// Fewest time steps per vacuum period a case may ask for (the trapezoidal rule's period
/// error at 20 steps is 0.8 %; below that the phase-error correction dominates the answer).
pub const MIN_STEPS_PER_PERIOD: f64 = 20.0;

/// Largest convective CFL number (peak body speed × Δt / h) a case may ask for.
pub const MAX_CFL: f64 = 0.25;

/// Fewest expected water periods a run may last. The period fit skips the first half period
/// and needs three zero crossings after it; the body starts at rest at its largest
/// displacement, so the crossings fall at T/4, 3T/4, 5T/4, 7T/4, … and the third usable one at
/// 7T/4 (plus the two samples the cubic interpolation reads beyond it). Two expected periods
/// leave a quarter period for the actual period being longer than the expected one (14 %:
/// the no-slip excess of a coarse viscous run is 6 %, docs/validation.md).
pub const MIN_PERIODS: f64 = 2.0;

/// Largest sensitivity 2(m + m_a)/m_a of the added mass to the period a case may have: the
/// period fit's relative uncertainty in a clean run is 1e-6–1e-5, so at 1000 the added mass
/// is still good to 0.1–1 %; beyond it the virtual mass swamps the added mass (at
/// m = 1e300 kg the period would change by 1e-298, far below a double's 1e-16).
pub const MAX_SENSITIVITY: f64 = 1000.0;

/// A free-oscillation case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Name used for out/<name>/ (default: the file's stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Body shape, body-frame coordinates [m].
    pub body: Shape,
    /// Pivot of rotation and centre of the grid's uniform region, body frame [m].
    #[serde(default)]
    pub pivot: [f64; 3],
    /// `(rho: kg/m³, nu: m²/s)`; ν = 0 is the inviscid mode (flow's own type and rules).
    pub fluid: Fluid,
    /// Oscillation mode: Surge/Sway/Heave on a linear spring, Roll/Pitch/Yaw on a torsional
    /// spring about the pivot.
    pub mode: Dof,
    /// Virtual mass [kg] (or inertia [kg·m²] for a rotation).
    pub mass: Amount,
    /// Spring constant [N/m] (or [N·m/rad]).
    pub spring: Amount,
    /// Water period aimed at by `spring: Auto` [s].
    #[serde(default)]
    pub target_period: Option<f64>,
    /// Initial excitation e_i [m] or [rad]: the body starts e_i from the spring's equilibrium
    /// (thesis eq. 3.2.5, F = −k (P + e_i)).
    pub excitation: f64,
    pub grid: GridCase,
    #[serde(default)]
    pub time_step: TimeStep,
    /// Duration in expected water periods (from the reference or estimated added mass).
    pub periods: f64,
    #[serde(default = "laminar")]
    pub turbulence: Turbulence,
    #[serde(default = "no_slip")]
    pub wall: Wall,
}

/// Default closure: laminar.
pub fn laminar() -> Turbulence {
    Turbulence::Laminar
}

/// Default wall: no-slip.
pub fn no_slip() -> Wall {
    Wall::NoSlip
}

/// A value given in the file, or chosen by the program.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Amount {
    Value(f64),
    /// Mass: the expected added mass (sensitivity factor 2(m + m_a)/m_a = 4).
    /// Spring: the one that gives `target_period` in water.
    Auto,
}

/// Grid: resolution near the body, uniform region, stretching to the far field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridCase {
    pub resolution: Resolution,
    /// Half-extent of the uniform-cell box about the pivot [m] (default: the body's
    /// half-extent plus a margin of max(1.5 × amplitude, 4 cells, 10 % of the body length)).
    #[serde(default)]
    pub uniform_half_size: Option<[f64; 3]>,
    /// Distance from the pivot to each far boundary [m].
    pub far_field: f64,
    /// Geometric growth ratio per cell beyond the uniform box (1 < r ≤ 1.1).
    #[serde(default = "default_stretch")]
    pub stretch: f64,
    /// Mirror planes x=0 / y=0 / z=0 through the pivot (keep the + half).
    #[serde(default)]
    pub symmetry: [bool; 3],
    /// Boxes of finer cells, e.g. `[(lo: (-2.45, -0.3, -0.3), hi: (-1.5, 0.3, 0.3), h: 0.01)]`
    /// (`flow::GridSpec::refine`: each refines its slabs through the whole grid).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub refine: Vec<flow::Refinement>,
}

fn default_stretch() -> f64 {
    1.05
}

/// Cell size near the body.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Resolution {
    /// Cells across the body's largest dimension.
    CellsPerLength(f64),
    /// Cell size [m].
    H(f64),
}

/// Time-step rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeStep {
    /// Δt = T_vacuum / steps_per_period. Default 52 (the team's T/52 rule). Note the thesis's
    /// Table 3.1 case 3 is ωΔt = π/52, i.e. Δt = T/104.8; the trapezoidal phase error is
    /// corrected exactly in the results either way.
    pub steps_per_period: f64,
}

impl Default for TimeStep {
    fn default() -> Self {
        Self {
            steps_per_period: 52.0,
        }
    }
}

/// Everything a run needs, derived from a valid case.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    pub mode: Dof,
    /// Virtual mass or inertia actually used.
    pub mass: f64,
    pub spring: f64,
    pub excitation: f64,
    /// The spring's equilibrium: the body starts at q = 0, equilibrium at −e_i.
    pub equilibrium: f64,
    /// Added mass expected (reference or estimate), and where it came from.
    pub expected_added_mass: f64,
    pub expected_source: String,
    pub t_vacuum: f64,
    /// Expected water period 2π√((m + m_a,expected)/k).
    pub t_expected: f64,
    pub dt: f64,
    pub steps: u64,
    /// Largest body dimension [m] (the Reynolds number's length).
    pub body_length: f64,
    pub half_extent: [f64; 3],
    /// The flow solver's grid, resolved from the case's rules.
    pub grid: GridSpec,
    /// The grid's centre (the case's pivot) [m].
    pub pivot: [f64; 3],
}

/// Half-extents of the body's bounding box about the body origin [m].
pub fn half_extent(shape: &Shape) -> [f64; 3] {
    let (lo, hi) = shape.bounding_box();
    std::array::from_fn(|d| lo[d].abs().max(hi[d].abs()))
}

impl Case {
    /// Load and validate a case file; errors name file, line, column or field. Mesh files in
    /// the body are read relative to the case file's folder.
    pub fn load(path: &std::path::Path) -> Result<(Case, Setup), casefile::CaseError> {
        let case = Self::parse(path)?;
        let setup = case.resolve().map_err(|e| e.in_file(path))?;
        Ok((case, setup))
    }

    /// Parse a case file and prepare its body (meshes read, placements resolved), without the
    /// run checks (a caller that changes the case first checks it with [`Case::resolve`]).
    pub fn parse(path: &std::path::Path) -> Result<Case, casefile::CaseError> {
        let mut case: Case = casefile::load(path)?;
        if case.name.is_none() {
            case.name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
        }
        let base = path.parent().unwrap_or(std::path::Path::new("."));
        case.body
            .prepare(base)
            .map_err(|e| FieldError::new(format!("body.{}", e.field), e.message).in_file(path))?;
        Ok(case)
    }

    /// The case name (for out/<name>/).
    pub fn name(&self) -> &str {
        self.name.as_deref().unwrap_or("case")
    }

    /// Check the case and derive the run's parameters; the error names the field.
    pub fn resolve(&self) -> Result<Setup, FieldError> {
        self.resolve_with(MIN_STEPS_PER_PERIOD)
    }

    /// As [`Case::resolve`] with a different lower bound on steps per period (the time-step
    /// study goes down to T/10 on purpose).
    pub fn resolve_with(&self, min_steps_per_period: f64) -> Result<Setup, FieldError> {
        self.fluid.validate()?;
        for (i, p) in self.pivot.iter().enumerate() {
            require_finite(&format!("pivot[{i}]"), *p)?;
        }
        self.body
            .validate()
            .map_err(|e| FieldError::new(format!("body.{}", e.field), e.message))?;
        let half = half_extent(&self.body);
        for (i, s) in half.iter().enumerate() {
            require_positive(&format!("body (half-extent {i})"), *s)?;
        }
        // Half-extent about the pivot (the grid is centred there).
        let half_p: [f64; 3] = std::array::from_fn(|d| half[d] + self.pivot[d].abs());
        let body_length = 2.0 * half.iter().copied().fold(0.0, f64::max);

        let reference = reference::reference(&self.body, self.mode, self.fluid.rho);
        let (ma_exp, source) = match &reference {
            Some(r) => (r.value, r.source.clone()),
            None => (
                reference::estimate(half, self.mode, self.fluid.rho),
                "estimate: bounding-box spheroid".to_string(),
            ),
        };
        let mass = match self.mass {
            Amount::Value(m) => {
                require_positive("mass", m)?;
                m
            }
            Amount::Auto => {
                // (NaN too: an expected value the reference could not compute.)
                if !ma_exp.is_finite() || ma_exp <= 0.0 {
                    return Err(FieldError::new(
                        "mass",
                        format!(
                            "Auto needs a positive expected added mass; {source} gives {ma_exp}"
                        ),
                    ));
                }
                ma_exp
            }
        };
        let spring = match self.spring {
            Amount::Value(k) => {
                require_positive("spring", k)?;
                k
            }
            Amount::Auto => {
                let tp = self.target_period.ok_or_else(|| {
                    FieldError::new("target_period", "spring: Auto needs target_period [s]")
                })?;
                require_positive("target_period", tp)?;
                (mass + ma_exp.max(0.0)) * (2.0 * PI / tp).powi(2)
            }
        };
        require_finite("excitation", self.excitation)?;
        if self.excitation == 0.0 {
            return Err(FieldError::new(
                "excitation",
                "must be non-zero (nothing would move)",
            ));
        }
        if self.mode.is_angular() && self.excitation.abs() > PI / 4.0 {
            return Err(FieldError::new(
                "excitation",
                format!(
                    "{} rad is not a small rotation (limit π/4)",
                    self.excitation
                ),
            ));
        }
        require_positive("periods", self.periods)?;
        if self.periods < MIN_PERIODS {
            return Err(FieldError::new(
                "periods",
                format!(
                    "{} periods: the fit skips the first half period and needs three zero crossings after it, the third at 7/4 of a period (at least {MIN_PERIODS})",
                    self.periods
                ),
            ));
        }
        if ma_exp > 0.0 {
            let sensitivity = 2.0 * (mass + ma_exp) / ma_exp;
            if sensitivity > MAX_SENSITIVITY {
                return Err(FieldError::new(
                    "mass",
                    format!(
                        "{mass} is {:.3e} × the expected added mass {ma_exp:.6} ({source}): the sensitivity 2(m + m_a)/m_a = {sensitivity:.3e} of the added mass to the period exceeds {MAX_SENSITIVITY}; use a smaller mass or `mass: Auto`",
                        mass / ma_exp
                    ),
                ));
            }
        }
        require_positive(
            "time_step.steps_per_period",
            self.time_step.steps_per_period,
        )?;
        if self.time_step.steps_per_period < min_steps_per_period {
            return Err(FieldError::new(
                "time_step.steps_per_period",
                format!(
                    "{} steps per period is too coarse (at least {min_steps_per_period})",
                    self.time_step.steps_per_period
                ),
            ));
        }
        self.turbulence.check(&self.fluid)?;

        // Grid.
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
        let thinnest = 2.0 * half.iter().copied().fold(f64::INFINITY, f64::min);
        if thinnest / h < 4.0 {
            return Err(FieldError::new(
                "grid.resolution",
                format!(
                    "cell size {h:.4} m leaves {:.1} cells across the body's thinnest dimension ({thinnest:.4} m); at least 4",
                    thinnest / h
                ),
            ));
        }
        let grid_rules = GridSpec {
            h,
            uniform_half_size: [1.0; 3],
            far_field: g.far_field,
            stretch: g.stretch,
            symmetry: g.symmetry,
            refine: g.refine.clone(),
        };
        grid_rules.validate()?;
        // Amplitude of the body surface's motion relative to the fluid far away: the vorticity
        // it sheds sweeps that far relative to the (body-fixed) grid.
        let amplitude = if self.mode.is_angular() {
            self.excitation.abs() * (0..3).map(|d| half_p[d]).fold(0.0, f64::max)
        } else {
            self.excitation.abs()
        };
        let uniform = match g.uniform_half_size {
            Some(u) => {
                for (i, x) in u.iter().enumerate() {
                    require_positive(&format!("grid.uniform_half_size[{i}]"), *x)?;
                }
                u
            }
            None => {
                let margin = (1.5 * amplitude).max(4.0 * h).max(0.1 * body_length);
                std::array::from_fn(|d| half_p[d] + margin)
            }
        };
        for d in 0..3 {
            if half_p[d] >= g.far_field {
                return Err(FieldError::new(
                    "grid.far_field",
                    format!(
                        "the body (half-extent {:.4} m about the pivot along axis {d}) is larger than the domain (far field {:.4} m)",
                        half_p[d], g.far_field
                    ),
                ));
            }
            if half_p[d] + 2.0 * h > uniform[d] {
                return Err(FieldError::new(
                    format!("grid.uniform_half_size[{d}]"),
                    format!(
                        "{:.4} m does not contain the body (half-extent {:.4} m about the pivot) plus two cells",
                        uniform[d], half_p[d]
                    ),
                ));
            }
            if uniform[d] > g.far_field {
                return Err(FieldError::new(
                    "grid.far_field",
                    format!(
                        "{:.4} m is inside the uniform region (half-size {:.4} m along axis {d})",
                        g.far_field, uniform[d]
                    ),
                ));
            }
        }
        // The excitation must fit in the uniform-grid region around the body.
        let room = (0..3)
            .map(|d| uniform[d] - half_p[d])
            .fold(f64::INFINITY, f64::min);
        if amplitude > room {
            return Err(FieldError::new(
                "excitation",
                format!(
                    "amplitude {amplitude:.4} m is larger than the uniform-grid region around the body ({room:.4} m of uniform cells beyond it)"
                ),
            ));
        }
        // Mirror planes must be symmetry planes of the motion: translation along axis a keeps
        // the planes normal to the other axes; rotation about axis a keeps only the plane
        // normal to a.
        let axis = self.mode.index() % 3;
        for d in 0..3 {
            if g.symmetry[d] {
                let ok = if self.mode.is_angular() {
                    d == axis
                } else {
                    d != axis
                };
                if !ok {
                    return Err(FieldError::new(
                        "grid.symmetry",
                        format!(
                            "a mirror plane normal to axis {d} is not a symmetry plane of {:?} motion",
                            self.mode
                        ),
                    ));
                }
                if self.pivot[d] != 0.0 {
                    return Err(FieldError::new(
                        "grid.symmetry",
                        format!("mirror plane {d} needs pivot[{d}] = 0 (the body is centred on the origin)"),
                    ));
                }
            }
        }

        let t_vacuum = 2.0 * PI * (mass / spring).sqrt();
        let t_expected = 2.0 * PI * ((mass + ma_exp.max(0.0)) / spring).sqrt();
        let dt = t_vacuum / self.time_step.steps_per_period;
        // Convective CFL of the peak body speed, ω_expected × amplitude (the first swing is
        // the fastest): the flow solver's convection (AB2 + limited QUICK) is explicit; its
        // `cfl_dt` asks for a local Courant number ≤ 0.25 (it diverged at 0.375). Measured here:
        // the thesis cube at T/52 (CFL 3.4) diverged at step 6, at T/300 (0.6) at step 230.
        let v_max = 2.0 * PI / t_expected * amplitude;
        let cfl = v_max * dt / h;
        if cfl > MAX_CFL {
            let needed = (self.time_step.steps_per_period * cfl / MAX_CFL).ceil();
            return Err(FieldError::new(
                "time_step.steps_per_period",
                format!(
                    "{} steps per period give a convective CFL number of {cfl:.2} at the peak body speed {v_max:.3} (limit {MAX_CFL}); use at least {needed}",
                    self.time_step.steps_per_period
                ),
            ));
        }
        let steps = (self.periods * t_expected / dt).ceil() as u64;
        Ok(Setup {
            mode: self.mode,
            mass,
            spring,
            excitation: self.excitation,
            equilibrium: -self.excitation,
            expected_added_mass: ma_exp,
            expected_source: source,
            t_vacuum,
            t_expected,
            dt,
            steps,
            body_length,
            half_extent: half,
            grid: GridSpec {
                uniform_half_size: uniform,
                ..grid_rules
            },
            pivot: self.pivot,
        })
    }
}
