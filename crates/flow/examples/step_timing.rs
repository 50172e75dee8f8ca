//! Rough wall-clock split of a step (the real figures come from `cargo bench`).
use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};
fn main() {
    let n: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(16.0);
    let r = 0.5;
    let h = 2.0 * r / n;
    let cfg = FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [r + 2.0 * h; 3],
            far_field: 20.0 * r,
            stretch: 1.1,
            symmetry: [false, true, true],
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
    let t0 = std::time::Instant::now();
    let mut sim = Simulation::new(cfg).unwrap();
    println!(
        "setup {:.2} s, {} cells",
        t0.elapsed().as_secs_f64(),
        sim.cells()
    );
    let v = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    sim.set_body_state([0.0; 6], v);
    let dt: f64 = std::env::args()
        .nth(2)
        .and_then(|a| a.parse().ok())
        .unwrap_or(0.25)
        * h;
    let t0 = std::time::Instant::now();
    let steps = 20;
    let mut it = 0;
    for _ in 0..steps {
        it += sim.step_prescribed(dt, v).unwrap().poisson_iterations;
    }
    let per = t0.elapsed().as_secs_f64() / steps as f64;
    println!(
        "{:.1} ms/step, {:.0} ns/cell/step, {:.1} PCG it/step",
        per * 1e3,
        per * 1e9 / sim.cells() as f64,
        it as f64 / steps as f64
    );
}
