//! The right-hand side: forces, M ν̇ = τ, and the kinematics.
//!
//! ```text
//!   M ν̇ = τ_hydro(ν, δ) + τ_prop − g(η) − C(ν) ν          (thesis eq. 2.2.2)
//!   η̇ = J(η) ν
//! ```
//!
//! with C(ν)ν the Kirchhoff-form Coriolis–centripetal vector of `m_coriolis` =
//! M_RB + M_A,Coriolis (see [`crate::mass`]), where M_A,Coriolis is
//! - `ModelTerms`: zero (the force model's own cross terms carry the added-mass Coriolis
//!   forces: Prestero's X_wq, M_uw …; for a table, thesis eq. 2.2.1 has none);
//! - `Matrix`: M_A − M_A,model, i.e. C_A(ν) of the vehicle's full M_A, with the part
//!   the model's cross terms already contain (Prestero: the M_A of his derivatives)
//!   taken out, so nothing is counted twice.

use crate::actuators::Inputs;
use crate::hydrostatics::Hydrostatics;
use crate::mass::{coriolis, MassMatrix};
use crate::models::ForceModel;
use crate::state::{self, Attitude, StateVec};
use nalgebra::{Matrix3, Matrix6, Vector6};

/// Everything the right-hand side needs, constant during a run.
#[derive(Clone, Debug)]
pub struct Dynamics {
    pub attitude: Attitude,
    pub mass: MassMatrix,
    /// M_RB + M_A,Coriolis: the matrix whose C(ν)ν is subtracted.
    pub m_coriolis: Matrix6<f64>,
    pub hydrostatics: Hydrostatics,
    pub model: ForceModel,
    pub rho: f64,
}

/// The generalised forces at one state, body axes (each a 6-vector X Y Z K M N).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Forces {
    pub hydrodynamic: Vector6<f64>,
    /// −g(η)
    pub hydrostatic: Vector6<f64>,
    pub propulsion: Vector6<f64>,
    /// −C(ν)ν (rigid body and added mass as configured)
    pub coriolis: Vector6<f64>,
    /// A table look-up left the grid.
    pub outside_table: bool,
}

impl Forces {
    #[inline]
    pub fn total(&self) -> Vector6<f64> {
        self.hydrodynamic + self.hydrostatic + self.propulsion + self.coriolis
    }
}

impl Dynamics {
    /// The forces at state x with actuator values `inp`; `r_nb` is the state's rotation.
    #[inline]
    pub fn forces(&self, x: &StateVec, inp: &Inputs, r_nb: &Matrix3<f64>) -> Forces {
        let nu = state::nu(x);
        let (hydrodynamic, outside_table) =
            self.model
                .forces(&nu, inp.elevator_rad, inp.rudder_rad, self.rho);
        Forces {
            hydrodynamic,
            hydrostatic: self.hydrostatics.restoring(r_nb),
            propulsion: inp.propulsion(),
            coriolis: -coriolis(&self.m_coriolis, &nu),
            outside_table,
        }
    }

    /// dx/dt; sets `*outside` when a table look-up left the grid.
    #[inline]
    pub fn derivative(&self, x: &StateVec, inp: &Inputs, outside: &mut bool) -> StateVec {
        let r_nb = state::rotation(self.attitude, x);
        let f = self.forces(x, inp, &r_nb);
        *outside |= f.outside_table;
        let nu_dot = self.mass.solve(&f.total());
        let mut dx = StateVec::zeros();
        dx.fixed_rows_mut::<6>(0).copy_from(&nu_dot);
        state::kinematics(self.attitude, x, &r_nb, &mut dx);
        dx
    }
}
