//! The Smagorinsky closure must leave a laminar small-amplitude case alone (issue 3, item 6):
//! a no-slip sphere oscillating at KC = 2πA/D = 0.016 gives the same force history with and
//! without the closure, to far less than this grid's own error.

mod common;
use flow::{Simulation, Turbulence, Wall};
use std::f64::consts::PI;

fn forces(turbulence: Turbulence) -> Vec<f64> {
    let mut cfg = common::sphere(8.0, 1e-4, Wall::NoSlip);
    cfg.turbulence = turbulence;
    cfg.grid.far_field = 5.0;
    let mut sim = Simulation::new(cfg).unwrap();
    let (period, amp) = (1.0, 0.0025); // A/R = 0.005
    let w = 2.0 * PI / period;
    let dt = period / 40.0;
    (1..=50)
        .map(|n| {
            let v = amp * w * (w * n as f64 * dt).cos();
            sim.step_prescribed(dt, [v, 0.0, 0.0, 0.0, 0.0, 0.0])
                .unwrap()
                .force[0]
        })
        .collect()
}

#[test]
fn smagorinsky_leaves_small_amplitude_laminar_case_unchanged() {
    let lam = forces(Turbulence::Laminar);
    let les = forces(Turbulence::Smagorinsky { cs: 0.17 });
    let scale = lam.iter().fold(0.0f64, |a, f| a.max(f.abs()));
    let diff = lam
        .iter()
        .zip(&les)
        .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
    eprintln!("max |F_smag − F_lam| / max |F| = {:.3e}", diff / scale);
    // The grid error of the inertial force at 8 cells/D is ≈ 2 % (tests/added_mass.rs);
    // the closure must stay below a quarter of it (measured 8e-4: ν_t ≈ ν at the wall here,
    // but the force is inertial).
    assert!(diff / scale < 5e-3, "{}", diff / scale);
    assert!(les != lam, "closure had no effect at all: is it wired in?");
}
