//! Cases shared by the integration tests.
#![allow(dead_code)]
use flow::{FlowConfig, Fluid, GridSpec, Shape, Turbulence, Wall};

pub const RHO: f64 = 1000.0;

/// Sphere of radius 0.5 m, `cells_per_d` cells per diameter, quarter domain (mirror planes
/// y = 0, z = 0; motion along x), far field 20 R with stretching 1.1 (blockage ≈ 3(1/20)³ =
/// 0.04 %).
pub fn sphere(cells_per_d: f64, nu: f64, wall: Wall) -> FlowConfig {
    let r = 0.5;
    let h = 2.0 * r / cells_per_d;
    FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [r + 2.0 * h; 3],
            far_field: 20.0 * r,
            stretch: 1.1,
            symmetry: [false, true, true],
            refine: Vec::new(),
        },
        fluid: Fluid { rho: RHO, nu },
        body: Shape::Sphere { radius: r },
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall,
    }
}

/// Potential-flow added mass of that sphere, ½ρV [kg].
pub fn sphere_added_mass() -> f64 {
    0.5 * RHO * 4.0 / 3.0 * std::f64::consts::PI * 0.5f64.powi(3)
}
