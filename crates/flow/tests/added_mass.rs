//! Accelerating bodies in still fluid (inviscid, body frame): the operator-consistent pressure
//! force F = Σ p_c g_c against potential-flow added masses (shared/reference/added-mass.md).
//! Finer resolutions: `cargo run --release -p flow --example accelerating` (just verify-flow).

mod common;
use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};

/// C_m from a constant acceleration from rest with step_prescribed (4 steps, |U| ≤ 0.04 m/s so
/// that the convective force, zero in potential flow anyway, stays below 1e-4 of the inertial one).
fn accelerate(cfg: FlowConfig, axis: usize, dt: f64) -> f64 {
    let mut sim = Simulation::new(cfg).unwrap();
    let a = 1.0;
    let mut v = [0.0; 6];
    let mut f = [0.0; 6];
    for _ in 0..4 {
        v[axis] += a * dt;
        f = sim.step_prescribed(dt, v).unwrap().force;
    }
    -f[axis] / a
}

#[test]
fn accelerating_sphere_added_mass_converges() {
    let m_ref = common::sphere_added_mass();
    let err8 = accelerate(common::sphere(8.0, 0.0, Wall::FreeSlip), 0, 0.01) / m_ref - 1.0;
    let err16 = accelerate(common::sphere(16.0, 0.0, Wall::FreeSlip), 0, 0.01) / m_ref - 1.0;
    // Measured −2.1 % and −0.69 % (docs/numerics.md; −0.23 % at 32 cells/D): the cut-cell
    // method converges at order ≈ 1.3–1.6 here, so at 16 cells/D (half the resolution the
    // issue allows) the error must already be below 1 %, and halving h must at least halve it.
    assert!(
        err16.abs() < 0.01,
        "C_m error at 16 cells/D: {:.3} %",
        100.0 * err16
    );
    assert!(
        err16.abs() < 0.5 * err8.abs(),
        "no convergence: {err8:.4} → {err16:.4}"
    );
}

/// A refinement box (`GridSpec::refine`) over the rear half of the 8-cells/D sphere at
/// 16 cells/D: the cut cells and the Poisson operator on the graded, anisotropic cells (the
/// box's y and z intervals span the quarter sphere, so its front half has cells of 1/8 D along
/// x and 1/16 D across) keep the added mass consistent, and the finer half takes the error
/// below the base grid's (−2.1 % at 8 cells/D, −0.69 % at 16; measured here −1.13 %).
#[test]
fn refined_half_sphere_improves_on_its_base_grid() {
    let m_ref = common::sphere_added_mass();
    let base = common::sphere(8.0, 0.0, Wall::FreeSlip);
    let mut refined = base.clone();
    refined.grid.refine = vec![flow::Refinement {
        lo: [-0.6, 0.0, 0.0],
        hi: [0.0, 0.6, 0.6],
        h: base.grid.h / 2.0,
    }];
    let err8 = accelerate(base, 0, 0.01) / m_ref - 1.0;
    let err = accelerate(refined, 0, 0.01) / m_ref - 1.0;
    assert!(
        err.abs() < err8.abs() && err.abs() < 0.015,
        "C_m error {:.3} % refined, {:.3} % on the base grid",
        100.0 * err,
        100.0 * err8
    );
}

/// The diagnostic of cut cells long across the wall (`Mask::elongated_cut_cells`): none on a
/// uniform grid (cubic cells are at most √3 times as wide along any normal as their side);
/// with a box of cells a third as wide (1/24 D) over the rear half, the front half's cut cells
/// are 1/24 D across and, graded back from the box's face at x = 0 by the stretch ratio, up to
/// 1/8 D along x: those near the front pole, where the normal is nearly x, are counted (the
/// worst measured 2.46 times as wide along its normal as across), the rear half's (inside the
/// box, cubic) are not.
#[test]
fn cut_cells_long_across_the_wall_are_found_where_a_box_slab_meets_the_body() {
    let base = common::sphere(8.0, 0.0, Wall::FreeSlip);
    let uniform = Simulation::new(base.clone()).unwrap();
    let none = uniform.mask().elongated_cut_cells(uniform.grid(), 2.0);
    assert_eq!(none.count, 0, "{none:?}");
    assert!(
        uniform
            .mask()
            .elongated_cut_cells(uniform.grid(), 1.0)
            .count
            > 0
    );
    let mut refined = base.clone();
    refined.grid.refine = vec![flow::Refinement {
        lo: [-0.6, 0.0, 0.0],
        hi: [0.0, 0.6, 0.6],
        h: base.grid.h / 3.0,
    }];
    let sim = Simulation::new(refined).unwrap();
    let e = sim.mask().elongated_cut_cells(sim.grid(), 2.0);
    assert!(e.count > 0, "{e:?}");
    assert!(e.worst_aspect <= 3.0 * 3f64.sqrt(), "{e:?}");
    assert!(
        e.worst_centre[0] > 0.3,
        "the worst cell lies at the front pole: {e:?}"
    );
}

#[test]
fn discrete_added_mass_matches_the_force_of_an_accelerating_step() {
    // The unit-velocity pressure field (used by the free-body coupling) and a prescribed
    // acceleration must give the same added mass up to the convective part (< 1e-3 here).
    let cfg = common::sphere(8.0, 0.0, Wall::FreeSlip);
    let mut sim = Simulation::new(cfg.clone()).unwrap();
    let ma = sim.added_mass().unwrap()[0][0];
    let from_step = accelerate(cfg, 0, 0.01);
    assert!((from_step / ma - 1.0).abs() < 1e-3, "{from_step} vs {ma}");
    // Symmetry: a quarter domain only allows surge (and no cross-coupling appears).
    assert_eq!(sim.symmetry_factor(), [4.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
}

fn ellipsoid(cells_per_d: f64, lateral: bool) -> FlowConfig {
    let a = [0.665, 0.0955, 0.0955];
    let h = 2.0 * a[1] / cells_per_d;
    FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [a[0] + 2.0 * h, a[1] + 2.0 * h, a[2] + 2.0 * h],
            far_field: 20.0 * a[0],
            stretch: 1.1,
            symmetry: if lateral {
                [true, false, true]
            } else {
                [false, true, true]
            },
            refine: Vec::new(),
        },
        fluid: Fluid {
            rho: common::RHO,
            nu: 0.0,
        },
        body: Shape::Ellipsoid { semi_axes: a },
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall: Wall::FreeSlip,
    }
}

#[test]
fn thesis_ellipsoid_axial_and_lateral() {
    let a = [0.665, 0.0955, 0.0955];
    let rho_v = common::RHO * 4.0 / 3.0 * std::f64::consts::PI * a[0] * a[1] * a[2];
    let (k1, k2) = (0.03614, 0.9326); // Lamb's coefficients, added-mass.md
    let mut axial = Simulation::new(ellipsoid(8.0, false)).unwrap();
    let m1 = axial.added_mass().unwrap()[0][0];
    let mut lateral = Simulation::new(ellipsoid(8.0, true)).unwrap();
    let m2 = lateral.added_mass().unwrap()[1][1];
    // 8 cells per diameter (0.191 m): measured −1.10 % axial, −1.38 % lateral, falling to
    // −0.24 % / −0.26 % at 24 (docs/numerics.md); 2 % bounds the coarse grid's error.
    assert!(
        (m1 / (k1 * rho_v) - 1.0).abs() < 0.02,
        "axial {m1} vs {}",
        k1 * rho_v
    );
    assert!(
        (m2 / (k2 * rho_v) - 1.0).abs() < 0.02,
        "lateral {m2} vs {}",
        k2 * rho_v
    );
}

#[test]
fn cube_added_mass() {
    let side = 0.1;
    let h = side / 16.0;
    let cfg = FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [0.5 * side + 2.0 * h; 3],
            far_field: 20.0 * side,
            stretch: 1.1,
            symmetry: [false, true, true],
            refine: Vec::new(),
        },
        fluid: Fluid {
            rho: common::RHO,
            nu: 0.0,
        },
        body: Shape::Cuboid { size: [side; 3] },
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall: Wall::FreeSlip,
    };
    let m = Simulation::new(cfg).unwrap().added_mass().unwrap()[0][0];
    // Potential-flow BEM 0.638 ρa³ (±0.001). Measured −0.37 % at 16 cells per side, +0.26 %
    // at 32; the faces lie in grid planes here, the case the fluid-volume dual distance was
    // made for (without it: −5.5 %). 1 % is the target.
    let m_ref = 0.638 * common::RHO * side.powi(3);
    assert!((m / m_ref - 1.0).abs() < 0.01, "{m} vs {m_ref}");
}
