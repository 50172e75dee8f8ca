//! Verification: 2-D Taylor–Green vortex in [0, π]² with free-slip (symmetry) walls, which
//! are exact for it (u = 0 and ∂v/∂x = 0 on x = 0, π), one cell thick in z:
//!
//! ```text
//! u = sin x cos y e^{−2νt},  v = −cos x sin y e^{−2νt},  E(t) = E₀ e^{−4νt}.
//! ```

use crate::grid::{Grid, Side, PAD};
use crate::mask::{Mask, NoBody};
use crate::simulation::Simulation;
use crate::{FlowConfig, Fluid, GridSpec, Shape, Turbulence, Wall};
use std::f64::consts::PI;

/// A TGV box with n×n cells; returns the simulation.
pub fn tgv(n: usize, nu: f64, turbulence: Turbulence) -> Simulation {
    let e = |m: usize, len: f64| {
        (0..=m)
            .map(|i| len * i as f64 / m as f64)
            .collect::<Vec<_>>()
    };
    let edges = [e(n, PI), e(n, PI), e(1, PI / n as f64)];
    let grid = Grid::from_edges(edges, [[Side::Symmetry; 2]; 3]);
    let mask = Mask::new(&grid, &NoBody, [0.0; 3], false).unwrap();
    let cs = match turbulence {
        Turbulence::Laminar | Turbulence::SpalartAllmaras => None,
        Turbulence::Smagorinsky { cs } => Some(cs),
    };
    let cfg = FlowConfig {
        // Unused by a box built from edges, kept for completeness.
        grid: GridSpec {
            h: PI / n as f64,
            uniform_half_size: [PI; 3],
            far_field: 2.0 * PI,
            stretch: 1.1,
            symmetry: [true; 3],
            refine: Vec::new(),
        },
        fluid: Fluid { rho: 1.0, nu },
        body: Shape::Sphere { radius: 0.0 },
        pivot: [0.0; 3],
        turbulence,
        wall: Wall::FreeSlip,
    };
    let mut sim = Simulation::from_parts(cfg, grid, mask, cs);
    let decay = 1.0;
    set_exact(&mut sim, decay);
    sim
}

fn set_exact(sim: &mut Simulation, amp: f64) {
    let g = sim.grid().clone();
    let u = sim.velocity_mut();
    for ([ip, jp, _], idx) in g.face_points_in_plane(0, PAD) {
        u[0][idx] = amp * g.edge[0][ip].sin() * g.centre[1][jp].cos();
    }
    for ([ip, jp, _], idx) in g.face_points_in_plane(1, PAD) {
        u[1][idx] = -amp * g.centre[0][ip].cos() * g.edge[1][jp].sin();
    }
}

/// Kinetic energy per unit density, Σ ½ u² · dual volume (x and y faces).
pub fn energy(sim: &Simulation) -> f64 {
    let g = sim.grid();
    let u = sim.velocity();
    let mut e = 0.0;
    for ([ip, jp, _], idx) in g.cell_points_in_plane(PAD) {
        let vol = g.width[0][ip] * g.width[1][jp] * g.width[2][PAD];
        // Mean of the two faces' squares per direction: the cell's share.
        let ux = 0.5 * (u[0][idx] * u[0][idx] + u[0][idx + 1] * u[0][idx + 1]);
        let uy = 0.5 * (u[1][idx] * u[1][idx] + u[1][idx + g.stride[1]] * u[1][idx + g.stride[1]]);
        e += 0.5 * (ux + uy) * vol;
    }
    e
}

/// RMS error of u_x against the exact solution at the current time.
pub fn error(sim: &Simulation, nu: f64) -> f64 {
    let g = sim.grid();
    let u = sim.velocity();
    let amp = (-2.0 * nu * sim.time()).exp();
    let (mut s, mut cnt) = (0.0, 0.0);
    for ([ip, jp, _], idx) in g.face_points_in_plane(0, PAD) {
        let ex = amp * g.edge[0][ip].sin() * g.centre[1][jp].cos();
        s += (u[0][idx] - ex).powi(2);
        cnt += 1.0;
    }
    (s / cnt).sqrt()
}

/// u_x on the physical faces (the ghosts hold the previous step's mirror images).
pub fn interior_ux(sim: &Simulation) -> Vec<f64> {
    let g = sim.grid();
    let u = sim.velocity();
    g.face_points_in_plane(0, PAD)
        .map(|(_, idx)| u[0][idx])
        .collect()
}

/// Run to t_end with steps of about dt (an integer number of them).
pub fn run(sim: &mut Simulation, t_end: f64, dt: f64) {
    let steps = (t_end / dt).round() as usize;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        sim.step_prescribed(dt, [0.0; 6]).expect("TGV step");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // ν h⁻² Δt ≤ 0.04 on every grid below: far inside AB2's viscous limit (|λΔt| < 1).
    const NU: f64 = 0.01;
    const T_END: f64 = 1.0;

    #[test]
    fn taylor_green_second_order_in_space() {
        // Δt ∝ h (Courant 0.2): the AB2 error (∝ Δt²) then falls like the spatial one.
        let errs: Vec<f64> = [16, 32, 64]
            .iter()
            .map(|&n| {
                let mut sim = tgv(n, NU, Turbulence::Laminar);
                run(&mut sim, T_END, 0.2 * PI / n as f64);
                error(&sim, NU)
            })
            .collect();
        let p1 = (errs[0] / errs[1]).log2();
        let p2 = (errs[1] / errs[2]).log2();
        eprintln!("TGV space: errors {errs:?}, orders {p1:.2} {p2:.2}");
        // Second order: the limiter of the QUICK faces clips at the extrema, which may cost a
        // little; 1.8 is the claim.
        assert!(p2 > 1.8, "orders {p1} {p2}");
    }

    #[test]
    fn taylor_green_second_order_in_time() {
        // Fixed grid, Δt halved: successive differences isolate the time error.
        let n = 32;
        let sols: Vec<Vec<f64>> = [0.03, 0.015, 0.0075]
            .iter()
            .map(|&dt| {
                let mut sim = tgv(n, NU, Turbulence::Laminar);
                run(&mut sim, T_END, dt);
                interior_ux(&sim)
            })
            .collect();
        let diff = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let d1 = diff(&sols[0], &sols[1]);
        let d2 = diff(&sols[1], &sols[2]);
        let p = (d1 / d2).log2();
        eprintln!("TGV time: differences {d1:.3e} {d2:.3e}, order {p:.2}");
        assert!(p > 1.8 && p < 2.3, "time order {p}");
    }

    #[test]
    fn taylor_green_energy_decay() {
        let n = 64;
        let mut sim = tgv(n, NU, Turbulence::Laminar);
        let e0 = energy(&sim);
        run(&mut sim, T_END, 0.2 * PI / n as f64);
        let ratio = energy(&sim) / e0;
        let exact = (-4.0 * NU * T_END).exp();
        eprintln!("TGV energy: {ratio:.6} vs exact {exact:.6}");
        // Spatial error at 64 cells ≈ 1e-3 of u (test above): energy within 2e-3.
        assert!((ratio / exact - 1.0).abs() < 2e-3, "{ratio} vs {exact}");
    }
}
