//! Hydrodynamic force models, chosen in the vehicle file.

pub mod prestero;
pub mod table;

use nalgebra::{Matrix6, Vector6};
pub use prestero::PresteroCoefficients;
pub use table::{Outside, Table, TableModel};

/// The hydrodynamic force model of a vehicle.
#[derive(Clone, Debug)]
pub enum ForceModel {
    /// Prestero's maneuvering coefficients.
    Prestero(PresteroCoefficients),
    /// The thesis's coefficient database (eq. 2.2.1).
    Table(TableModel),
}

impl ForceModel {
    /// Hydrodynamic force and moment in body axes; the flag says a table look-up left the grid.
    #[inline]
    pub fn forces(
        &self,
        nu: &Vector6<f64>,
        elevator_rad: f64,
        rudder_rad: f64,
        rho: f64,
    ) -> (Vector6<f64>, bool) {
        match self {
            ForceModel::Prestero(c) => (c.forces(nu, elevator_rad, rudder_rad), false),
            ForceModel::Table(t) => t.forces(nu, elevator_rad, rudder_rad, rho),
        }
    }

    /// The added mass whose Coriolis terms the model's own cross terms already contain
    /// (Prestero: the M_A of his derivatives; a table: none, as in thesis eq. 2.2.1).
    pub fn embedded_added_mass(&self) -> Matrix6<f64> {
        match self {
            ForceModel::Prestero(c) => c.added_mass(),
            ForceModel::Table(_) => Matrix6::zeros(),
        }
    }

    /// Dynamic derivatives for a table made from this model (rows X…N, columns p q r).
    pub fn rate_derivatives(&self, rho: f64, s_ref: f64, l_ref: f64) -> [[f64; 3]; 6] {
        match self {
            ForceModel::Prestero(c) => c.rate_derivatives(rho, s_ref, l_ref),
            ForceModel::Table(t) => t.rate_derivatives,
        }
    }

    /// Quadratic rate terms for a table made from this model (see [`table`]).
    pub fn rate_quadratic_derivatives(&self, rho: f64, s_ref: f64, l_ref: f64) -> [[f64; 3]; 6] {
        match self {
            ForceModel::Prestero(c) => c.rate_quadratic_derivatives(rho, s_ref, l_ref),
            ForceModel::Table(t) => t.rate_quadratic_derivatives,
        }
    }
}

/// Sample `model`'s static hydrodynamic force (rates zero) onto a table grid (axes in the
/// order of [`table::AXES`]): C = F/(Q S_ref) for forces, M/(Q S_ref L_ref) for moments,
/// at ν = V (cos α cos β, sin β, sin α cos β, 0, 0, 0).
pub fn tabulate(
    model: &ForceModel,
    rho: f64,
    s_ref: f64,
    l_ref: f64,
    axes: [Vec<f64>; 5],
) -> Result<Table, String> {
    if axes[0].iter().any(|v| *v <= 0.0) {
        return Err("speeds must be > 0".into());
    }
    let n: usize = axes.iter().map(Vec::len).product();
    let mut values = Vec::with_capacity(n);
    for &speed in &axes[0] {
        for &a in &axes[1] {
            for &b in &axes[2] {
                for &de in &axes[3] {
                    for &dr in &axes[4] {
                        let (a, b) = (a.to_radians(), b.to_radians());
                        let nu = Vector6::new(
                            speed * a.cos() * b.cos(),
                            speed * b.sin(),
                            speed * a.sin() * b.cos(),
                            0.0,
                            0.0,
                            0.0,
                        );
                        let (f, _) = model.forces(&nu, de.to_radians(), dr.to_radians(), rho);
                        let qs = 0.5 * rho * speed * speed * s_ref;
                        values.push([
                            f[0] / qs,
                            f[1] / qs,
                            f[2] / qs,
                            f[3] / (qs * l_ref),
                            f[4] / (qs * l_ref),
                            f[5] / (qs * l_ref),
                        ]);
                    }
                }
            }
        }
    }
    Table::new(axes, values)
}
