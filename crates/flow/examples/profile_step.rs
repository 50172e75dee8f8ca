//! The solver bench's case (no-slip sphere at U = 1, quarter domain, far field 20 R, r = 1.1)
//! at a chosen resolution, for profilers: builds it (set-up time printed), takes 5 warm-up
//! steps, then `steps` timed steps. Instructions per cell and step under callgrind: the
//! difference of two whole runs, so that the set-up cancels (`--toggle-collect` on
//! `step_prescribed` misses the work, which runs on rayon's worker thread):
//!
//! RAYON_NUM_THREADS=1 valgrind --tool=callgrind target/release/examples/profile_step 24 1
//! RAYON_NUM_THREADS=1 valgrind --tool=callgrind target/release/examples/profile_step 24 5
//! (I_5 − I_1) / (4 · 207 646)
//!
//! cargo run --release -p flow --example profile_step -- [cells_per_d=64] [steps=10]

use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let cells_per_d: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(64.0);
    let steps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10);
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
        fluid: Fluid {
            rho: 1000.0,
            nu: 1e-3,
        },
        body: Shape::Sphere { radius: r },
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall: Wall::NoSlip,
    };
    // Grid shape for the roofline (docs/performance.md): padding and multigrid levels.
    let grid = flow::grid::Grid::from_spec(&cfg.grid, cfg.pivot).expect("grid");
    let pg = grid.poisson_grid();
    let ones: Vec<Vec<f64>> = (0..3).map(|d| vec![1.0; pg.faces(d)]).collect();
    let levels = flow::poisson::Poisson::new(pg, [&ones[0], &ones[1], &ones[2]]).level_sizes();
    let fine = grid.cells() as f64;
    let complexity: f64 = levels
        .iter()
        .map(|n| (n[0] * n[1] * n[2]) as f64)
        .sum::<f64>()
        / fine;
    println!(
        "padded/physical cells {:.3}; multigrid levels {levels:?}, operator complexity {complexity:.3}",
        grid.len as f64 / fine
    );
    let t0 = Instant::now();
    let mut sim = Simulation::new(cfg).expect("case");
    let setup = t0.elapsed().as_secs_f64();
    let cells = sim.cells();
    println!("{cells} cells ({:?}), set-up {setup:.2} s", sim.grid().n);
    let v = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    sim.set_body_state([0.0; 6], v);
    let dt = 0.25 * h;
    for _ in 0..5 {
        sim.step_prescribed(dt, v).expect("warm-up step");
    }
    let t0 = Instant::now();
    let mut iters = 0;
    for _ in 0..steps {
        iters += sim.step_prescribed(dt, v).expect("step").poisson_iterations;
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
