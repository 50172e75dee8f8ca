//! Free sphere on a spring, strongly coupled (exact solve with the unit-velocity pressure),
//! for added-mass ratios m_a/m = 10, 1 and 0.01: stable, and ringing at the period of the
//! trapezoidal oscillator with the grid's own added mass m_a,h (which
//! tests/added_mass.rs checks against potential flow separately).

mod common;
use flow::{FreeBody, Simulation, Wall};
use std::f64::consts::PI;

struct Ring {
    period: f64,
    predicted: f64,
    amplitude_ratio: f64,
}

fn ring(ratio: f64) -> Ring {
    // The reference is this grid's own m_a,h, so a nearer far field (10 R) does not bias it.
    let mut cfg = common::sphere(8.0, 0.0, Wall::FreeSlip);
    cfg.grid.far_field = 5.0;
    let mut sim = Simulation::new(cfg).unwrap();
    let ma = sim.added_mass().unwrap()[0][0];
    let m = ma / ratio;
    let period_target = 1.0;
    let w = 2.0 * PI / period_target;
    let k = w * w * (m + ma);
    let dt = period_target / 50.0;
    let body = FreeBody::single_dof(0, m, k, 0.0);
    // Small amplitude (A/R = 2e-3, KC = 2πA/D ≈ 0.006): potential-flow regime.
    let amp = 1e-3;
    sim.set_body_state([amp, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0; 6]);
    let mut crossings = Vec::new();
    let mut peak_late: f64 = 0.0;
    let mut q_prev = amp;
    let steps = 110;
    for n in 0..steps {
        sim.step_free(dt, &body).unwrap();
        let q = sim.state().q[0];
        if q_prev.signum() != q.signum() {
            let t = sim.time() - dt + dt * q_prev / (q_prev - q);
            crossings.push(t);
        }
        if n > steps - 50 {
            peak_late = peak_late.max(q.abs());
        }
        q_prev = q;
    }
    let half_periods = (crossings.len() - 1) as f64;
    let period = 2.0 * (crossings[crossings.len() - 1] - crossings[0]) / half_periods;
    // Trapezoidal dispersion: ω_num Δt = 2 atan(ωΔt/2).
    let w_num = 2.0 / dt * (w * dt / 2.0).atan();
    Ring {
        period,
        predicted: 2.0 * PI / w_num,
        amplitude_ratio: peak_late / amp,
    }
}

#[test]
fn free_sphere_on_spring_rings_at_the_coupled_period() {
    for ratio in [10.0, 1.0, 0.01] {
        let r = ring(ratio);
        eprintln!(
            "m_a/m = {ratio}: T = {:.6} s, predicted {:.6} s, amplitude ratio {:.5}",
            r.period, r.predicted, r.amplitude_ratio
        );
        // The scheme is the trapezoidal oscillator with mass m + m_a,h exactly, up to the
        // convective (O(A/R) = 2e-3 relative, zero-mean for potential flow) and upwind-
        // dissipation terms: 2e-4 on the period.
        assert!(
            (r.period / r.predicted - 1.0).abs() < 2e-4,
            "m_a/m = {ratio}: {} vs {}",
            r.period,
            r.predicted
        );
        // Energy-conserving integrator, inviscid fluid: no growth, < 1 % decay in 2.2 periods.
        assert!(
            r.amplitude_ratio < 1.0 + 1e-3 && r.amplitude_ratio > 0.99,
            "m_a/m = {ratio}: amplitude ratio {}",
            r.amplitude_ratio
        );
    }
}
