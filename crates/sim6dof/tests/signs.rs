//! The thesis's unit tests of the simulation tool (§2.2.1, Appendix A): each asserts
//! the sign of the response. The base vehicle is REMUS 100 trimmed to fly straight
//! (W = B, CG at the CB, no propeller torque, fins neutral), so that each test changes
//! one thing and a straight, level run is the reference (checked first).

mod common;
use common::*;
use sim6dof::config::{Scenario, VehicleChanges};
use sim6dof::{Flight, Vehicle};

fn trimmed() -> (Scenario, Vehicle) {
    let (mut sc, mut v) = load("case1");
    VehicleChanges {
        buoyancy_n: Some(v.weight_n),
        cg_m: Some([0.0; 3]),
        torque_nm: Some(0.0),
        ..Default::default()
    }
    .apply(&mut v)
    .unwrap();
    sc.schedule.clear();
    sc.initial_controls.elevator_deg = 0.0;
    sc.initial.euler_deg = [0.0; 3];
    sc.initial.velocity_m_s = [1.5436, 0.0, 0.0];
    sc.output.plots = false;
    (sc, v)
}

fn at(f: &Flight, t: f64) -> &sim6dof::Sample {
    f.samples
        .iter()
        .find(|s| (s.t - t).abs() < 1e-9)
        .expect("sample at t")
}

#[test]
fn trimmed_vehicle_flies_straight_and_level() {
    let (sc, v) = trimmed();
    let f = fly(&v, &sc);
    let s = f.samples.last().unwrap();
    assert!(
        s.euler_rad.norm() < 1e-12 && s.pos_ned_m.z.abs() < 1e-12 && s.pos_ned_m.y.abs() < 1e-12
    );
}

#[test]
fn cg_forward_of_cb_pitches_nose_down() {
    let (sc, mut v) = trimmed();
    v.r_g_m.x = 0.02;
    let f = fly(&v, &sc);
    let s = at(&f, 2.0);
    assert!(
        s.euler_rad.y < -1f64.to_radians(),
        "θ = {}",
        s.euler_rad.y.to_degrees()
    );
    assert!(s.pos_ned_m.z > 0.0, "nose down, so it dives");
}

#[test]
fn cg_to_starboard_rolls_to_starboard() {
    let (sc, mut v) = trimmed();
    v.r_g_m.y = 0.02;
    let f = fly(&v, &sc);
    let s = at(&f, 1.0);
    assert!(
        s.euler_rad.x > 1f64.to_radians(),
        "φ = {}",
        s.euler_rad.x.to_degrees()
    );
}

/// CG below CB: released at rest with roll and pitch, the angles head back towards zero
/// (and with the CG above the CB they run away).
#[test]
fn cg_below_cb_restores_roll_and_pitch() {
    let (mut sc, mut v) = trimmed();
    sc.initial.velocity_m_s = [0.0; 3];
    sc.initial.euler_deg = [10.0, 10.0, 0.0];
    // look within the first quarter period of the fastest (roll) oscillation, ≈ 0.32 s
    sc.end_s = 0.2;
    v.propeller.thrust_n = 0.0;
    for (z_g, restoring) in [(0.0196, true), (-0.0196, false)] {
        v.r_g_m.z = z_g;
        let f = fly(&v, &sc);
        let s = at(&f, 0.2);
        let (phi, theta) = (s.euler_rad.x.to_degrees(), s.euler_rad.y.to_degrees());
        if restoring {
            assert!(
                phi < 10.0 && theta < 10.0 && s.nu[3] < 0.0 && s.nu[4] < 0.0,
                "φ {phi} θ {theta}"
            );
        } else {
            assert!(phi > 10.0 && theta > 10.0, "φ {phi} θ {theta}");
        }
    }
}

/// Positive elevator (stern plane) deflection: nose down, dives (docs/sim6dof.md).
#[test]
fn positive_elevator_pitches_nose_down() {
    let (mut sc, v) = trimmed();
    sc.initial_controls.elevator_deg = 4.0;
    sc.end_s = 2.0;
    let f = fly(&v, &sc);
    let s = f.samples.last().unwrap();
    assert!(
        s.euler_rad.y < -2f64.to_radians() && s.nu[4] < 0.0,
        "θ = {}",
        s.euler_rad.y.to_degrees()
    );
    assert!(s.pos_ned_m.z > 0.0);
    sc.initial_controls.elevator_deg = -4.0;
    let f = fly(&v, &sc);
    assert!(f.samples.last().unwrap().euler_rad.y > 2f64.to_radians());
}

/// Positive rudder: nose to port (r < 0), as documented.
#[test]
fn positive_rudder_yaws_to_port() {
    let (mut sc, v) = trimmed();
    sc.initial_controls.rudder_deg = 4.0;
    sc.end_s = 2.0;
    let f = fly(&v, &sc);
    let s = f.samples.last().unwrap();
    assert!(s.euler_rad.z < -2f64.to_radians() && s.nu[5] < 0.0);
}

/// An initial pitch decays (at rest, CG below CB: the pitch oscillation is damped by M_q|q|).
#[test]
fn initial_pitch_decays() {
    let (mut sc, mut v) = trimmed();
    v.r_g_m.z = 0.0196;
    v.propeller.thrust_n = 0.0;
    sc.initial.velocity_m_s = [0.0; 3];
    sc.initial.euler_deg = [0.0, 10.0, 0.0];
    sc.end_s = 30.0;
    sc.output.dt_s = 0.05;
    let f = fly(&v, &sc);
    let late = f
        .samples
        .iter()
        .filter(|s| s.t >= 20.0)
        .map(|s| s.euler_rad.y.to_degrees().abs())
        .fold(0.0, f64::max);
    assert!(late < 5.0, "max |θ| after 20 s = {late}°");
}

/// Thrust alone accelerates the trimmed vehicle from rest, monotonically, to the steady speed.
#[test]
fn thrust_alone_accelerates_to_steady_speed() {
    let (mut sc, v) = trimmed();
    sc.initial.velocity_m_s = [0.0; 3];
    sc.end_s = 60.0;
    sc.output.dt_s = 0.1;
    let f = fly(&v, &sc);
    assert!(f.samples.windows(2).all(|w| w[1].nu[0] > w[0].nu[0]));
    let u = f.samples.last().unwrap().nu[0];
    assert!((u - 1.5436).abs() / 1.5436 < 1e-3, "{u}");
}

/// Propeller torque rolls the vehicle: K_prop < 0 rolls to port, to about the static
/// balance sin φ = K_prop/(z_g W) (at rest, so no other coupling).
#[test]
fn propeller_torque_rolls() {
    let (mut sc, mut v) = trimmed();
    v.r_g_m.z = 0.0196;
    v.propeller.thrust_n = 0.0;
    v.propeller.torque_nm = -0.543;
    sc.initial.velocity_m_s = [0.0; 3];
    sc.end_s = 20.0;
    let f = fly(&v, &sc);
    assert!(f.samples.iter().skip(1).all(|s| s.euler_rad.x < 0.0));
    let balance = (-0.543 / (0.0196 * v.weight_n)).asin();
    let late: Vec<f64> = f
        .samples
        .iter()
        .filter(|s| s.t >= 10.0)
        .map(|s| s.euler_rad.x)
        .collect();
    let mean = late.iter().sum::<f64>() / late.len() as f64;
    // the roll oscillates (weak K_p|p| damping) about the balance; its mean sits within 10 %
    assert!(
        (mean - balance).abs() < 0.1 * balance.abs(),
        "mean φ {} vs {}",
        mean.to_degrees(),
        balance.to_degrees()
    );
}
