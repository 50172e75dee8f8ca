//! profile_step's sphere (U = 1, quarter domain, far field 20 R, r = 1.1) under the closure
//! of the SUBOFF tow (configs/tow/suboff.ron): Spalart–Allmaras with the mixing-length wall
//! model, at Re = U D/ν = 10⁵, for profilers of the SA transport and the eddy-viscosity
//! diffusion. Builds the case, takes 5 warm-up steps, then `steps` timed steps at the
//! Courant-limited Δt (`cfl_dt(0.25)`, as the tow), and prints the force's bits ({:?}).
//! Instructions per cell and step under callgrind, as for profile_step: the difference of two
//! whole runs, so that the set-up cancels:
//!
//! RAYON_NUM_THREADS=1 valgrind --tool=callgrind target/release/examples/profile_sa 24 1
//! RAYON_NUM_THREADS=1 valgrind --tool=callgrind target/release/examples/profile_sa 24 5
//! (I_5 − I_1) / (4 · cells)
//!
//! cargo run --release -p flow --example profile_sa -- [cells_per_d=24] [steps=10] [smagorinsky]
//!
//! `smagorinsky` swaps the closure for Smagorinsky (C_s = 0.17), same wall model: the
//! whole-run check of its row loops.

use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall, WallLayer};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let cells_per_d: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(24.0);
    let steps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
    let turbulence = match args.next().as_deref() {
        Some("smagorinsky") => Turbulence::Smagorinsky { cs: 0.17 },
        _ => Turbulence::SpalartAllmaras,
    };
    let r = 0.5;
    let h = 2.0 * r / cells_per_d;
    let cfg = FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [r + 2.0 * h; 3],
            far_field: 20.0 * r,
            stretch: 1.1,
            symmetry: [false, true, true],
            refine: Vec::new(),
        },
        // Re = U D/ν = 10⁵ (U = 1, D = 1).
        fluid: Fluid {
            rho: 1000.0,
            nu: 1e-5,
        },
        body: Shape::Sphere { radius: r },
        pivot: [0.0; 3],
        turbulence,
        wall: Wall::Model(WallLayer::MixingLength),
    };
    let t0 = Instant::now();
    let mut sim = Simulation::new(cfg).expect("case");
    let setup = t0.elapsed().as_secs_f64();
    let cells = sim.cells();
    println!("{cells} cells ({:?}), set-up {setup:.2} s", sim.grid().n);
    let v = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    sim.set_body_state([0.0; 6], v);
    // The first Δt from the body speed (the fluid is at rest), then the Courant limit.
    let mut dt = 0.25 * h;
    for _ in 0..5 {
        sim.step_prescribed(dt, v).expect("warm-up step");
        dt = sim.cfl_dt(0.25);
    }
    let t0 = Instant::now();
    let mut iters = 0;
    for _ in 0..steps {
        iters += sim.step_prescribed(dt, v).expect("step").poisson_iterations;
        dt = sim.cfl_dt(0.25);
    }
    let t = t0.elapsed().as_secs_f64() / steps as f64;
    println!(
        "{steps} steps: {:.1} ms/step = {:.0} ns/cell/step, {:.1} MG-PCG iterations per step, force {:?}",
        t * 1e3,
        t * 1e9 / cells as f64,
        iters as f64 / steps as f64,
        sim.force()
    );
}
