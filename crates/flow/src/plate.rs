//! The flat-plate friction case (issue 9; docs/numerics.md, "Flat plate"): a thin cuboid of
//! length and span 1 m, `thickness_cells` cells thick, towed edge-on at 1 m/s through still
//! water of density 1000 kg/m³ and ν = 1/Re_L, with the mixing-length wall model; mirror
//! planes y = 0 and z = 0 (a quarter of the plate), far field two lengths away. Used by
//! `examples/flat_plate_sa.rs` and the wall-model tests.

use crate::{FlowConfig, Fluid, GridSpec, Shape, Turbulence, Wall, WallLayer};

/// Plate length = span [m], tow speed [m/s] and density [kg/m³] of [`flat_plate`].
pub const LENGTH: f64 = 1.0;
pub const SPEED: f64 = 1.0;
pub const RHO: f64 = 1000.0;

/// The plate at Reynolds number `re` on `cells_per_length` cells per length, its faces
/// inside cells for a thickness of 1.5 cells (a face on a grid line, 2 cells, is the cut-cell
/// method's degenerate case).
pub fn flat_plate(
    re: f64,
    cells_per_length: f64,
    thickness_cells: f64,
    turbulence: Turbulence,
) -> FlowConfig {
    let (l, b) = (LENGTH, LENGTH);
    let h = l / cells_per_length;
    let t = thickness_cells * h;
    FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [0.5 * l + 2.0 * h, 0.5 * b + 2.0 * h, 0.5 * t + 2.0 * h],
            far_field: 2.0 * l,
            stretch: 1.1,
            symmetry: [false, true, true],
            refine: Vec::new(),
        },
        fluid: Fluid {
            rho: RHO,
            nu: SPEED * l / re,
        },
        body: Shape::Cuboid { size: [l, b, t] },
        pivot: [0.0; 3],
        turbulence,
        wall: Wall::Model(WallLayer::MixingLength),
    }
}
