//! Accelerating body from rest in still fluid (inviscid, body frame): C_m = −F/(ρ V a) from the
//! pressure force of step_prescribed, and the grid's discrete added mass (one solve).
//!
//! cargo run --release -p flow --example accelerating -- sphere 16 24 32
use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};

fn case(shape: &str, cells_per_d: f64, lateral: bool) -> (FlowConfig, f64, f64, usize) {
    // (config, reference added mass [kg], scale length, motion axis)
    let rho = 1000.0;
    match shape {
        "sphere" => {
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
                fluid: Fluid { rho, nu: 0.0 },
                body: Shape::Sphere { radius: r },
                pivot: [0.0; 3],
                turbulence: Turbulence::Laminar,
                wall: Wall::FreeSlip,
            };
            (
                cfg,
                0.5 * rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
                r,
                0,
            )
        }
        "ellipsoid" => {
            let a = [0.665, 0.0955, 0.0955];
            let h = 2.0 * a[1] / cells_per_d;
            let vol = 4.0 / 3.0 * std::f64::consts::PI * a[0] * a[1] * a[2];
            let pitch = std::env::args().any(|a| a == "pitch");
            let (k, axis, sym) = if pitch {
                // k' I_a = k' ρV(a² + b²)/5 (added-mass.md), expressed as k·ρV below.
                (
                    0.80530 * (a[0] * a[0] + a[1] * a[1]) / 5.0,
                    4,
                    [false, true, false],
                )
            } else if lateral {
                (0.9326, 1, [true, false, true])
            } else {
                (0.03614, 0, [false, true, true])
            };
            let cfg = FlowConfig {
                grid: GridSpec {
                    h,
                    uniform_half_size: [a[0] + 2.0 * h, a[1] + 2.0 * h, a[2] + 2.0 * h],
                    far_field: 20.0 * a[0],
                    stretch: 1.1,
                    symmetry: sym,
                    refine: Vec::new(),
                },
                fluid: Fluid { rho, nu: 0.0 },
                body: Shape::Ellipsoid { semi_axes: a },
                pivot: [0.0; 3],
                turbulence: Turbulence::Laminar,
                wall: Wall::FreeSlip,
            };
            (cfg, k * rho * vol, a[1], axis)
        }
        _ => {
            let side = 0.1;
            let h = side / cells_per_d;
            let cfg = FlowConfig {
                grid: GridSpec {
                    h,
                    uniform_half_size: [0.5 * side + 2.0 * h; 3],
                    far_field: 20.0 * side,
                    stretch: 1.1,
                    symmetry: [false, true, true],
                    refine: Vec::new(),
                },
                fluid: Fluid { rho, nu: 0.0 },
                body: Shape::Cuboid { size: [side; 3] },
                pivot: [0.0; 3],
                turbulence: Turbulence::Laminar,
                wall: Wall::FreeSlip,
            };
            (cfg, 0.638 * rho * side.powi(3), side, 0)
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let shape = args.first().cloned().unwrap_or_else(|| "sphere".into());
    let lateral = args.iter().any(|a| a == "lateral");
    // `pitch` (ellipsoid only): rotation about y, moment about the centre.
    let res: Vec<f64> = args.iter().skip(1).filter_map(|a| a.parse().ok()).collect();
    let mut failed = false;
    for n in res {
        let (cfg, m_ref, scale, axis) = case(&shape, n, lateral);
        let t0 = std::time::Instant::now();
        let mut sim = Simulation::new(cfg)?;
        let cells = sim.cells();
        let ma = sim.added_mass()?;
        let t_setup = t0.elapsed().as_secs_f64();
        // Constant acceleration from rest, a few steps.
        let a = 1.0;
        let dt = 0.02 * scale;
        let mut v = [0.0; 6];
        let mut last = [0.0; 6];
        let mut iters = 0;
        for _ in 0..4 {
            v[axis] += a * dt;
            let info = sim.step_prescribed(dt, v)?;
            last = info.force;
            iters = info.poisson_iterations;
        }
        let ma_step = -last[axis] / a;
        println!(
            "{shape} {}: {n} cells/D, {cells} cells: m_a(step) = {ma_step:.5} kg ({:+.3} %), m_a(L⁻¹) = {:.5} kg ({:+.3} %), ref {m_ref:.5}; {iters} PCG it/step; setup {t_setup:.1} s",
            if args.iter().any(|a| a == "pitch") {
                "pitch"
            } else if lateral {
                "lateral"
            } else {
                "axial"
            },
            100.0 * (ma_step / m_ref - 1.0),
            ma[axis][axis],
            100.0 * (ma[axis][axis] / m_ref - 1.0),
        );
        // Issue 3: within 1 % at no more than 32 cells per diameter; checked from 16 up.
        if n >= 16.0 && (ma_step / m_ref - 1.0).abs() > 0.01 {
            eprintln!("FAIL: {shape} at {n} cells/D is off by more than 1 %");
            failed = true;
        }
    }
    if failed {
        std::process::exit(1);
    }
    Ok(())
}
