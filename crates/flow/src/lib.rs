//! Cartesian-grid incompressible Navier–Stokes with an immersed moving body.
//!
//! Body-fixed frame, absolute velocity (team brief; docs/numerics.md): the grid moves with the
//! body, so the cut-cell apertures and the Poisson operator are constant for a whole run; the
//! unknown is the inertial fluid velocity in body axes. The pressure force is taken
//! consistently with the discrete operator, F_j = Σ_c p_c g_{c,j}, and a free body is coupled
//! exactly (one Poisson solve per step) through precomputed unit-velocity pressure fields.
//!
//! Entry point: [`Simulation`].

// Stencil code indexes several arrays (components, directions, DOFs) by the same loop index;
// index loops say that more plainly than zipped iterators.
#![allow(clippy::needless_range_loop)]

pub mod body;
mod checkpoint;
pub mod convection;
mod coupling;
pub mod diffusion;
pub mod flow;
pub mod ghost;
pub mod grid;
pub mod mask;
pub mod par;
pub mod plate;
pub mod poisson;
pub mod projection;
mod simd;
mod simulation;
pub mod spalart_allmaras;
#[cfg(test)]
mod test_support;
#[cfg(test)]
mod tgv;
mod vtk;
pub mod wallmodel;

pub use body::Shape;
pub use simulation::Simulation;
pub use wallmodel::WallModel;

use serde::{Deserialize, Serialize};

/// The grid: uniform cells h in a box around the pivot, stretched beyond.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Uniform cell size near the body [m].
    pub h: f64,
    /// Half-extent of the uniform-cell box, centred on the pivot [m].
    pub uniform_half_size: [f64; 3],
    /// Distance from the pivot to each far boundary [m].
    pub far_field: f64,
    /// Geometric growth ratio per cell beyond the uniform box (1 < r ≤ 1.1).
    pub stretch: f64,
    /// Mirror plane x=0 / y=0 / z=0 through the pivot: keep the + half.
    pub symmetry: [bool; 3],
    /// Boxes of finer cells (empty: none). The grid stays a tensor product of three 1-D
    /// spacings: along each axis the cells are at most a box's `h` wide over the box's
    /// interval on that axis, so a box refines the slabs through it across the whole grid
    /// (the cells are finer than the box along an axis only where another box's slab crosses).
    /// Away from an interval the width grows back by about `stretch` per cell at most.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub refine: Vec<Refinement>,
}

/// A box of finer cells of a [`GridSpec`] (body-frame coordinates, like the pivot) [m].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Refinement {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
    /// Largest cell width over the box's intervals [m] (0 < h < the grid's h).
    pub h: f64,
}

/// The fluid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Density [kg/m³].
    pub rho: f64,
    /// Kinematic viscosity [m²/s]; 0 is the inviscid mode.
    pub nu: f64,
}

/// Eddy-viscosity closure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Turbulence {
    Laminar,
    /// ν_t = (C_s Δ)² |S|.
    Smagorinsky {
        cs: f64,
    },
    /// Spalart–Allmaras one-equation RANS (SA-noft2; spalart_allmaras.rs, docs/numerics.md
    /// "Spalart–Allmaras"). Needs ν > 0.
    SpalartAllmaras,
}

/// Wall condition on the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Wall {
    /// No-slip on the cut cells (faces whose centre lies inside the body are rigid, the wall
    /// links carry ν(u − u_wall)/(θ·dist)): right when the first cell lies inside the
    /// viscous sublayer; on coarser cells it smears the wall over a cell and thickens the body.
    NoSlip,
    /// Free slip: the inviscid cut-cell treatment (exact in potential flow).
    FreeSlip,
    /// Free-slip resolved flow plus a modelled wall shear stress from a thin-boundary-layer
    /// column at every wall face (wallmodel.rs, docs/numerics.md "Wall model"). Needs ν > 0.
    Model(WallLayer),
}

/// The eddy viscosity inside the wall model's columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum WallLayer {
    /// ν_t = 0: the laminar (e.g. oscillatory Stokes) layer.
    Laminar,
    /// ν_t = κ y u_τ [1 − exp(−y⁺/A⁺)]², κ = 0.41, A⁺ = 17: the turbulent log layer.
    MixingLength,
}

impl GridSpec {
    /// The rules every grid obeys (the error names the field as a case file does).
    pub fn validate(&self) -> Result<(), casefile::FieldError> {
        casefile::require_positive("grid.h", self.h)?;
        casefile::require_finite("grid.stretch", self.stretch)?;
        if !(self.stretch > 1.0 && self.stretch <= 1.1) {
            return Err(casefile::FieldError::new(
                "grid.stretch",
                format!("must lie in (1, 1.1], got {}", self.stretch),
            ));
        }
        for (d, l) in self.uniform_half_size.iter().enumerate() {
            casefile::require_positive(&format!("grid.uniform_half_size[{d}]"), *l)?;
        }
        casefile::require_positive("grid.far_field", self.far_field)?;
        for (i, r) in self.refine.iter().enumerate() {
            let field = |f: &str| format!("grid.refine[{i}].{f}");
            casefile::require_positive(&field("h"), r.h)?;
            if r.h >= self.h {
                return Err(casefile::FieldError::new(
                    field("h"),
                    format!("must be finer than grid.h = {}, got {}", self.h, r.h),
                ));
            }
            for d in 0..3 {
                casefile::require_finite(&field(&format!("lo[{d}]")), r.lo[d])?;
                casefile::require_finite(&field(&format!("hi[{d}]")), r.hi[d])?;
                if r.hi[d] <= r.lo[d] {
                    return Err(casefile::FieldError::new(
                        field(&format!("hi[{d}]")),
                        format!("must exceed lo[{d}] = {}, got {}", r.lo[d], r.hi[d]),
                    ));
                }
            }
        }
        Ok(())
    }
}

impl Fluid {
    /// ρ > 0, ν finite and ≥ 0 (0: inviscid).
    pub fn validate(&self) -> Result<(), casefile::FieldError> {
        casefile::require_positive("fluid.rho", self.rho)?;
        if !(self.nu >= 0.0 && self.nu.is_finite()) {
            return Err(casefile::FieldError::new(
                "fluid.nu",
                format!("must be finite and ≥ 0, got {}", self.nu),
            ));
        }
        Ok(())
    }
}

impl Turbulence {
    /// Every rule of the closure against the fluid: the Smagorinsky constant, and ν > 0 for
    /// Spalart–Allmaras (its equation is written in χ = ν̃/ν and has no inviscid form).
    pub fn check(&self, fluid: &Fluid) -> Result<(), casefile::FieldError> {
        self.smagorinsky_cs()?;
        if *self == Turbulence::SpalartAllmaras && (fluid.nu.is_nan() || fluid.nu <= 0.0) {
            return Err(casefile::FieldError::new(
                "fluid.nu",
                format!(
                    "turbulence SpalartAllmaras needs a viscous fluid (fluid.nu > 0), got {}",
                    fluid.nu
                ),
            ));
        }
        Ok(())
    }

    /// The Smagorinsky constant, checked (None: laminar or Spalart–Allmaras).
    pub fn smagorinsky_cs(&self) -> Result<Option<f64>, casefile::FieldError> {
        match *self {
            Turbulence::Laminar | Turbulence::SpalartAllmaras => Ok(None),
            Turbulence::Smagorinsky { cs } => {
                if !(cs >= 0.0 && cs.is_finite()) {
                    return Err(casefile::FieldError::new(
                        "turbulence.cs",
                        format!("must be finite and ≥ 0, got {cs}"),
                    ));
                }
                Ok(Some(cs))
            }
        }
    }
}

/// Everything that defines a flow case.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowConfig {
    pub grid: GridSpec,
    pub fluid: Fluid,
    /// Body shape in body-frame coordinates [m].
    pub body: Shape,
    /// Pivot (body-frame point the grid is centred on and moments are taken about) [m].
    pub pivot: [f64; 3],
    pub turbulence: Turbulence,
    pub wall: Wall,
}

/// Rigid-body state. Index order = amfile::Dof order (surge, sway, heave, roll, pitch, yaw).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BodyState {
    /// Displacement [m] and rotation angles [rad] from the start (∫ v dt, trapezoidal).
    pub q: [f64; 6],
    /// Body velocity (u v w p q r) [m/s, rad/s], body axes.
    pub v: [f64; 6],
    /// Its rate over the last step.
    pub a: [f64; 6],
}

/// A body with some degrees of freedom free, on springs.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeBody {
    pub free: [bool; 6],
    /// Rigid/virtual mass matrix about the pivot (whole body, also under symmetry planes).
    pub mass: [[f64; 6]; 6],
    /// Spring force −stiffness_i (q_i − equilibrium_i).
    pub stiffness: [f64; 6],
    pub equilibrium: [f64; 6],
    /// Constant external force/moment (body axes, about the pivot).
    pub external: [f64; 6],
}

impl FreeBody {
    /// One DOF (index in `amfile::Dof` order) free on a spring of stiffness `stiffness` with
    /// rest position `equilibrium`, no external force (the free-oscillation set-up, thesis
    /// §3.2.3). The mass matrix is `mass` on the whole diagonal: the fixed DOFs keep their
    /// prescribed velocity, and their entries only keep the matrix regular.
    pub fn single_dof(dof: usize, mass: f64, stiffness: f64, equilibrium: f64) -> Self {
        let mut body = FreeBody {
            free: [false; 6],
            mass: [[0.0; 6]; 6],
            stiffness: [0.0; 6],
            equilibrium: [0.0; 6],
            external: [0.0; 6],
        };
        for (i, row) in body.mass.iter_mut().enumerate() {
            row[i] = mass;
        }
        body.free[dof] = true;
        body.stiffness[dof] = stiffness;
        body.equilibrium[dof] = equilibrium;
        body
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    pub dt: f64,
    pub poisson_iterations: usize,
    /// Largest absolute fluid velocity on the grid [m/s].
    pub max_velocity: f64,
    /// Fluid force and moment on the body (whole body), body axes, about the pivot.
    pub force: [f64; 6],
}

/// Why a run could not go on.
#[derive(Debug, thiserror::Error)]
pub enum FlowError {
    #[error("invalid input: {0}")]
    Invalid(casefile::FieldError),
    #[error("flow diverged at step {step}, t = {time:.6e} s: |u| = {max_velocity:.3e} m/s at {location:?}")]
    Diverged {
        step: u64,
        time: f64,
        location: [f64; 3],
        max_velocity: f64,
    },
    #[error(transparent)]
    Poisson(#[from] poisson::PoissonError),
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

impl From<casefile::FieldError> for FlowError {
    fn from(e: casefile::FieldError) -> Self {
        FlowError::Invalid(e)
    }
}
