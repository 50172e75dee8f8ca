//! Steady sphere at Re = UD/ν = 100 (body moving at U through still fluid, body frame,
//! no-slip): drag coefficient C_d = F/(½ρU²πR²), pressure and viscous parts.
//!
//! cargo run --release -p flow --example sphere_re100 -- <cells per D> <t_end in D/U> [UΔt/h] [free-slip]
use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(16.0);
    let t_end: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(30.0);
    let courant: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(0.25);
    let free_slip = args.next().is_some_and(|a| a == "free-slip");
    let (d, u, rho) = (1.0, 1.0, 1.0);
    let h = d / n;
    let cfg = FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [1.5 * d, 0.75 * d, 0.75 * d],
            far_field: 10.0 * d,
            stretch: 1.1,
            symmetry: [false, true, true],
            refine: Vec::new(),
        },
        fluid: Fluid {
            rho,
            nu: u * d / 100.0,
        },
        body: Shape::Sphere { radius: 0.5 * d },
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall: if free_slip {
            Wall::FreeSlip
        } else {
            Wall::NoSlip
        },
    };
    let mut sim = Simulation::new(cfg)?;
    let v = [u, 0.0, 0.0, 0.0, 0.0, 0.0];
    sim.set_body_state([0.0; 6], v);
    let dt = courant * h / u;
    let q = 0.5 * rho * u * u * std::f64::consts::PI * 0.25 * d * d;
    let steps = (t_end / dt).round() as usize;
    let t0 = std::time::Instant::now();
    let mut pressure_part = 0.0;
    for s in 1..=steps {
        let info = sim.step_prescribed(dt, v)?;
        if s % (steps / 30).max(1) == 0 || s == steps {
            pressure_part = sim.pressure_force()[0];
            println!(
                "t = {:6.2}  C_d = {:.4} (pressure {:.4}, viscous {:.4})  it {}  |u|max {:.3}  {:.0} s",
                sim.time(),
                -info.force[0] / q,
                -pressure_part / q,
                -(info.force[0] - pressure_part) / q,
                info.poisson_iterations,
                info.max_velocity,
                t0.elapsed().as_secs_f64()
            );
        }
    }
    let _ = pressure_part;
    println!("{} cells, {n} cells/D", sim.cells());
    Ok(())
}
