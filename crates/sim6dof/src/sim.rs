//! Flying a scenario: the time loop (thesis Fig. 2.2.1: control block → forces → 6DOF
//! core → motion log).
//!
//! The run is cut into intervals at every actuator corner (schedule switch, end of a
//! rate-limited ramp), so no step straddles a discontinuity; with RK4 the output times
//! are interval ends as well (steps land on them exactly), with Dormand–Prince they are
//! filled in from the dense output.

use crate::actuators::{Inputs, Laws, Profile};
use crate::config::{IntegratorSpec, Scenario};
use crate::dynamics::{Dynamics, Forces};
use crate::integrate::{rk4_step, DormandPrince, Tolerances};
use crate::models::{table::flow_angles, ForceModel, Outside};
use crate::schedule::channel;
use crate::state::{self, StateVec};
use crate::vehicle::Vehicle;
use crate::SimError;
use nalgebra::{Vector3, Vector6};
use std::cell::Cell;
use std::time::Instant;

/// One recorded instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub pos_ned_m: Vector3<f64>,
    /// (φ, θ, ψ) [rad]
    pub euler_rad: Vector3<f64>,
    /// ν = (u v w p q r) [m/s, rad/s]
    pub nu: Vector6<f64>,
    pub speed_m_s: f64,
    pub alpha_rad: f64,
    pub beta_rad: f64,
    pub inputs: Inputs,
    pub forces: Forces,
}

/// Receives the samples as they are made (CSV streaming, progress).
pub trait Observer {
    fn sample(&mut self, _s: &Sample) -> Result<(), SimError> {
        Ok(())
    }
    fn progress(&mut self, _t: f64) {}
}

/// An observer that does nothing.
pub struct Quiet;
impl Observer for Quiet {}

/// Counters of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    pub steps: u64,
    pub rejected_steps: u64,
    pub rhs_evaluations: u64,
    /// Steps in which a table look-up left the grid (and was clamped).
    pub clamped_steps: u64,
}

/// The result of a run. `failure` is set when the run stopped early; `samples` then
/// holds the history up to the last finite state.
#[derive(Debug)]
pub struct Flight {
    pub samples: Vec<Sample>,
    pub stats: Stats,
    pub failure: Option<SimError>,
    pub wall_time_s: f64,
}

fn sample(dynamics: &Dynamics, t: f64, x: &StateVec, inputs: Inputs) -> Sample {
    let r = state::rotation(dynamics.attitude, x);
    let nu = state::nu(x);
    let (speed, alpha, beta) = flow_angles(&nu);
    Sample {
        t,
        pos_ned_m: Vector3::new(x[state::POS], x[state::POS + 1], x[state::POS + 2]),
        euler_rad: state::euler(dynamics.attitude, x),
        nu,
        speed_m_s: speed,
        alpha_rad: alpha,
        beta_rad: beta,
        inputs,
        forces: dynamics.forces(x, &inputs, &r),
    }
}

/// The initial state of a scenario.
pub fn initial_state(sc: &Scenario) -> StateVec {
    let i = &sc.initial;
    let nu = Vector6::new(
        i.velocity_m_s[0],
        i.velocity_m_s[1],
        i.velocity_m_s[2],
        i.rates_deg_s[0].to_radians(),
        i.rates_deg_s[1].to_radians(),
        i.rates_deg_s[2].to_radians(),
    );
    let e = Vector3::new(
        i.euler_deg[0].to_radians(),
        i.euler_deg[1].to_radians(),
        i.euler_deg[2].to_radians(),
    );
    state::make_state(sc.attitude, &nu, &Vector3::from(i.position_m), &e)
}

/// The actuator responses of a scenario: elevator, rudder, thrust, torque.
pub fn profiles(vehicle: &Vehicle, sc: &Scenario) -> [Profile; 4] {
    let d = 1f64.to_radians();
    let t0 = sc.start_s;
    let rate = vehicle.fins.rate_rad_s;
    [
        Profile::respond(
            t0,
            sc.initial_controls.elevator_deg * d,
            &channel(&sc.schedule, |s| s.elevator_deg, d),
            rate,
        ),
        Profile::respond(
            t0,
            sc.initial_controls.rudder_deg * d,
            &channel(&sc.schedule, |s| s.rudder_deg, d),
            rate,
        ),
        Profile::respond(
            t0,
            vehicle.propeller.thrust_n,
            &channel(&sc.schedule, |s| s.thrust_n, 1.0),
            None,
        ),
        Profile::respond(
            t0,
            vehicle.propeller.torque_nm,
            &channel(&sc.schedule, |s| s.torque_nm, 1.0),
            None,
        ),
    ]
}

fn laws(p: &[Profile; 4], t_mid: f64) -> Laws {
    Laws {
        elevator: p[0].piece(t_mid),
        rudder: p[1].piece(t_mid),
        thrust: p[2].piece(t_mid),
        torque: p[3].piece(t_mid),
    }
}

/// Merge times closer than a tolerance; a time flagged `exact` (a switch) wins.
fn merge_times(mut times: Vec<(f64, bool)>, tol: f64) -> Vec<f64> {
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, bool)> = Vec::new();
    for (t, exact) in times {
        match out.last_mut() {
            Some(last) if (t - last.0).abs() <= tol => {
                if exact && !last.1 {
                    *last = (t, true);
                }
            }
            _ => out.push((t, exact)),
        }
    }
    out.into_iter().map(|p| p.0).collect()
}

fn non_finite_detail(x: &StateVec) -> String {
    let names = [
        "u", "v", "w", "p", "q", "r", "x", "y", "z", "att0", "att1", "att2", "att3",
    ];
    let bad: Vec<&str> = (0..state::STATE_LEN)
        .filter(|&i| !x[i].is_finite())
        .map(|i| names[i])
        .collect();
    format!("non-finite components: {}", bad.join(", "))
}

/// Fly `sc` with `vehicle`. Setup errors return `Err`; a run that stops early returns
/// `Ok` with `failure` set and the history so far.
pub fn fly(
    vehicle: &Vehicle,
    sc: &Scenario,
    observer: &mut dyn Observer,
) -> Result<Flight, SimError> {
    let started = Instant::now();
    let dynamics = vehicle
        .dynamics(sc.attitude)
        .map_err(|e| SimError::Invalid(e.to_string()))?;
    let prof = profiles(vehicle, sc);
    let (t_start, t_end) = (sc.start_s, sc.end_s);
    let tol = 1e-9 * t_end.abs().max(t_start.abs()).max(1.0);

    // output times
    let n_out = ((t_end - t_start) / sc.output.dt_s + 1e-9).floor() as u64;
    let mut outs: Vec<(f64, bool)> = (0..=n_out)
        .map(|k| (t_start + k as f64 * sc.output.dt_s, false))
        .filter(|p| p.0 <= t_end + tol)
        .collect();
    outs.push((t_end, true));
    let corners: Vec<(f64, bool)> = prof
        .iter()
        .flat_map(|p| p.corners())
        .filter(|&t| t > t_start + tol && t < t_end - tol)
        .map(|t| (t, true))
        .collect();
    // snap output times onto nearby switch times
    let mut with_corners = outs.clone();
    with_corners.extend(corners.iter().copied());
    let snapped = merge_times(with_corners, tol);
    let outputs: Vec<f64> = snapped
        .into_iter()
        .filter(|t| outs.iter().any(|o| (o.0 - t).abs() <= tol))
        .collect();
    let is_rk4 = matches!(sc.integrator, IntegratorSpec::Rk4 { .. });
    let mut ev: Vec<(f64, bool)> = corners.clone();
    ev.push((t_end, true));
    if is_rk4 {
        ev.extend(outputs.iter().map(|&t| (t, true)));
    }
    let events: Vec<f64> = merge_times(ev, tol)
        .into_iter()
        .filter(|&t| t > t_start + tol)
        .collect();

    let refuse = matches!(&dynamics.model, ForceModel::Table(t) if t.outside == Outside::Refuse);
    let mut stats = Stats::default();
    let mut samples = Vec::with_capacity(outputs.len() + 1);
    let mut x = initial_state(sc);
    let mut t = t_start;
    let mut out_idx = 0usize;
    let mut failure: Option<SimError> = None;
    let evals = Cell::new(0u64);
    let outside = Cell::new(false);

    let emit = |s: Sample,
                samples: &mut Vec<Sample>,
                observer: &mut dyn Observer|
     -> Result<(), SimError> {
        observer.sample(&s)?;
        observer.progress(s.t);
        samples.push(s);
        Ok(())
    };
    // first sample, with the laws of the first interval
    {
        let first_end = events.first().copied().unwrap_or(t_end);
        let l = laws(&prof, 0.5 * (t_start + first_end));
        if outputs.first().is_some_and(|&o| (o - t_start).abs() <= tol) {
            emit(sample(&dynamics, t, &x, l.at(t)), &mut samples, observer)?;
            out_idx = 1;
        }
    }
    let mut dp = match &sc.integrator {
        IntegratorSpec::DormandPrince {
            rtol,
            atol,
            max_step_s,
            initial_step_s,
        } => Some(DormandPrince::<{ state::STATE_LEN }>::new(Tolerances {
            rtol: *rtol,
            atol: *atol,
            max_step: *max_step_s,
            initial_step: initial_step_s.unwrap_or(1e-3 * max_step_s.min(t_end - t_start)),
        })),
        IntegratorSpec::Rk4 { .. } => None,
    };

    'run: for &te in &events {
        let l = laws(&prof, 0.5 * (t + te));
        let mut f = |tt: f64, xx: &StateVec| {
            evals.set(evals.get() + 1);
            let mut o = false;
            let d = dynamics.derivative(xx, &l.at(tt), &mut o);
            if o {
                outside.set(true);
            }
            d
        };
        let check = |t1: f64, x1: &StateVec, t0: f64, x0: &StateVec| -> Option<SimError> {
            if x1.iter().all(|v| v.is_finite()) {
                return None;
            }
            Some(SimError::NonFinite {
                t: t1,
                last_t: t0,
                detail: format!(
                    "{}; last finite state: u = {:.4e} m/s, q = {:.4e} rad/s, z = {:.4e} m",
                    non_finite_detail(x1),
                    x0[0],
                    x0[4],
                    x0[8]
                ),
            })
        };
        let check_table = |t1: f64, x1: &StateVec, stats: &mut Stats| -> Option<SimError> {
            if !outside.replace(false) {
                return None;
            }
            stats.clamped_steps += 1;
            if !refuse {
                return None;
            }
            let (v, a, b) = flow_angles(&state::nu(x1));
            let i = l.at(t1);
            Some(SimError::TableOutside {
                t: t1,
                detail: format!(
                    "V = {v:.4} m/s, α = {:.3}°, β = {:.3}°, δe = {:.3}°, δr = {:.3}°",
                    a.to_degrees(),
                    b.to_degrees(),
                    i.elevator_rad.to_degrees(),
                    i.rudder_rad.to_degrees()
                ),
            })
        };
        match (&sc.integrator, dp.as_mut()) {
            (IntegratorSpec::Rk4 { dt_s }, _) => {
                let n = (((te - t) / dt_s) - 1e-9).ceil().max(1.0) as u64;
                let ta = t;
                for k in 1..=n {
                    let tk = if k == n { te } else { ta + k as f64 * dt_s };
                    let mut x1 = rk4_step(&mut f, t, &x, tk - t);
                    stats.steps += 1;
                    if let Some(e) =
                        check(tk, &x1, t, &x).or_else(|| check_table(tk, &x1, &mut stats))
                    {
                        failure = Some(e);
                        break 'run;
                    }
                    state::normalize(sc.attitude, &mut x1);
                    t = tk;
                    x = x1;
                }
                if out_idx < outputs.len() && (outputs[out_idx] - te).abs() <= tol {
                    emit(sample(&dynamics, te, &x, l.at(te)), &mut samples, observer)?;
                    out_idx += 1;
                }
            }
            (_, Some(dp)) => {
                dp.reset();
                while t < te {
                    let acc = match dp.step(&mut f, t, &x, te) {
                        Ok(a) => a,
                        Err(crate::integrate::StepFailure::StepTooSmall { t: tf, h }) => {
                            failure = Some(SimError::NonFinite {
                                t: tf,
                                last_t: tf,
                                detail: format!("adaptive step size fell to {h:.3e} s (right-hand side non-finite or too stiff)"),
                            });
                            break 'run;
                        }
                    };
                    stats.steps += 1;
                    if let Some(e) = check(acc.t, &acc.x, t, &x)
                        .or_else(|| check_table(acc.t, &acc.x, &mut stats))
                    {
                        failure = Some(e);
                        break 'run;
                    }
                    let mut x1 = acc.x;
                    state::normalize(sc.attitude, &mut x1);
                    while out_idx < outputs.len() && outputs[out_idx] <= acc.t + tol {
                        let to = outputs[out_idx];
                        let mut xo = if (to - acc.t).abs() <= tol {
                            x1
                        } else {
                            acc.dense.at(to)
                        };
                        state::normalize(sc.attitude, &mut xo);
                        emit(sample(&dynamics, to, &xo, l.at(to)), &mut samples, observer)?;
                        out_idx += 1;
                    }
                    t = acc.t;
                    x = x1;
                }
                stats.rejected_steps = dp.rejected;
            }
            (IntegratorSpec::DormandPrince { .. }, None) => unreachable!("integrator built above"),
        }
    }
    if failure.is_some() && samples.last().is_none_or(|s| s.t < t) {
        // keep the last finite state in the history
        let l = laws(&prof, t);
        emit(sample(&dynamics, t, &x, l.at(t)), &mut samples, observer)?;
    }
    stats.rhs_evaluations = evals.get();
    Ok(Flight {
        samples,
        stats,
        failure,
        wall_time_s: started.elapsed().as_secs_f64(),
    })
}
