//! The wall model on the immersed boundary (`Wall::Model`): the wall area its links stand
//! for, the wall shear of an oscillating sphere against the Stokes-layer analysis, refused
//! input, and bit-exact restart and thread independence.

mod common;
use flow::{FlowError, FreeBody, Simulation, Wall, WallLayer};
use std::f64::consts::PI;

const MODEL: Wall = Wall::Model(WallLayer::Laminar);

/// Σ S_l over the columns of each component is the wetted area: the quarter sphere's πR².
#[test]
fn the_links_stand_for_the_wetted_area() {
    let sim = Simulation::new(common::sphere(16.0, 1e-6, MODEL)).unwrap();
    let wm = sim.wall_model().unwrap();
    let r: f64 = 0.5;
    for comp in 0..3 {
        let area: f64 = wm
            .columns
            .iter()
            .filter(|c| c.comp == comp)
            .map(|c| c.unit_load[comp])
            .sum();
        let rel = area / (PI * r * r) - 1.0;
        eprintln!(
            "component {comp}: wall area {area:.5} m² ({:+.2} %)",
            100.0 * rel
        );
        // Each link's normal is a finite difference of the signed distance over one link
        // (error O((h/R)²) on a sphere, and the links are counted per grid line, which
        // samples the surface at h): measured +0.32 % at 16 cells/D; 1 % is allowed.
        assert!(rel.abs() < 0.01, "component {comp}: {rel}");
    }
}

/// Fourier parts (sin ωt, cos ωt) over the last period of the shear and of the pressure
/// force of a sphere oscillating at U₀ sin ωt (prescribed), and U₀, ω, δ.
fn oscillate(wall: Wall) -> ([f64; 2], [f64; 2], f64, f64, f64) {
    let (nu, period, u0) = (1.0e-6, 1.0, 0.05);
    let mut sim = Simulation::new(common::sphere(12.0, nu, wall)).unwrap();
    let omega = 2.0 * PI / period;
    let delta = (2.0 * nu / omega).sqrt();
    let steps = 40;
    let dt = period / steps as f64;
    let periods = 2;
    let (mut shear, mut pressure) = ([0.0; 2], [0.0; 2]);
    for n in 1..=periods * steps {
        let t = n as f64 * dt;
        let v = [u0 * (omega * t).sin(), 0.0, 0.0, 0.0, 0.0, 0.0];
        let info = sim.step_prescribed(dt, v).unwrap();
        let fp = sim.pressure_force()[0];
        if n > (periods - 1) * steps {
            // The pressure is implicit at t^{n+1}; the AB2 wall term acts at t^{n+1/2}.
            let w = 2.0 / steps as f64;
            let tm = t - 0.5 * dt;
            shear[0] += w * (info.force[0] - fp) * (omega * tm).sin();
            shear[1] += w * (info.force[0] - fp) * (omega * tm).cos();
            pressure[0] += w * fp * (omega * t).sin();
            pressure[1] += w * fp * (omega * t).cos();
        }
    }
    (shear, pressure, u0, omega, delta)
}

/// A sphere oscillating at U₀ sin ωt (prescribed) in a thin Stokes layer (δ = 0.56 mm on
/// 83 mm cells). Boundary-layer analysis (slip (3/2)U sin θ, τ = μ(1+i)U_slip/δ; Landau &
/// Lifshitz §24): the wall shear gives F_shear = −(4πμR²U₀/δ)(sin ωt + cos ωt), and the
/// layer's whole force (shear and the displacement effect on the pressure) is 3/2 of it:
/// damping 6πμR²/δ, added mass 3πR²ρδ (Stokes 1851, to O(δ/R)).
#[test]
fn oscillating_sphere_wall_shear_matches_the_stokes_layer() {
    let (shear, p_model, u0, omega, delta) = oscillate(MODEL);
    let (none, p_free, _, _, _) = oscillate(Wall::FreeSlip);
    assert_eq!(none, [0.0; 2], "free slip carries no shear");
    let r: f64 = 0.5;
    let mu = common::RHO * 1.0e-6;
    let f0 = 4.0 * PI * mu * r * r * u0 / delta;
    let (e_sin, e_cos) = (shear[0] / -f0 - 1.0, shear[1] / -f0 - 1.0);
    // The layer against free slip: damping from the sin part, added mass from the cos part
    // (the acceleration is U₀ω cos ωt).
    let damping = -(shear[0] + p_model[0] - p_free[0]) / u0;
    let added = -(shear[1] + p_model[1] - p_free[1]) / (u0 * omega);
    let damping_exact = 6.0 * PI * mu * r * r / delta;
    let added_exact = 3.0 * PI * r * r * common::RHO * delta;
    eprintln!(
        "shear force: sin part {:.5e} vs {:.5e} ({:+.2} %), cos part {:.5e} ({:+.2} %); layer (model − free slip): damping {damping:.4} vs {damping_exact:.4} N·s/m ({:+.1} %), added mass {added:.4} vs {added_exact:.4} kg ({:+.1} %)",
        shear[0],
        -f0,
        100.0 * e_sin,
        shear[1],
        100.0 * e_cos,
        100.0 * (damping / damping_exact - 1.0),
        100.0 * (added / added_exact - 1.0)
    );
    // At 12 cells/D the resolved slip velocity carries the grid's potential-flow error
    // (−1.2 % in added mass, docs/validation.md), the wall area +0.3 % and the column
    // +0.4 % (wallmodel.rs tests): 3 % is allowed on each part (measured −0.5 / +0.8 %).
    assert!(
        e_sin.abs() < 0.03 && e_cos.abs() < 0.03,
        "{shear:?} vs {}",
        -f0
    );
    // The momentum the wall term takes from the first cells is the layer's deficit, so the
    // pressure feels part of the displacement effect through the resolved flow (spread over
    // a cell, not modelled in the column): the layer's force must lie between the shear's
    // 2/3 and the analytic whole, with 3 % for the shear's own error (measured 0.87 / 0.85
    // of the whole at 12 cells/D; the free oscillation at 32 cells/D, docs/numerics.md, 0.98).
    for (what, ratio) in [
        ("damping", damping / damping_exact),
        ("added mass", added / added_exact),
    ] {
        assert!(
            ratio > 2.0 / 3.0 * 0.97 && ratio < 1.03,
            "{what}: {ratio} of the Stokes layer's"
        );
    }
}

/// Fourier parts (sin ωt, cos ωt) over the last period of the moment about y on a sphere
/// turning at Ω₀ sin ωt about y through its centre (prescribed; half domain, the mirror plane
/// y = 0 that the rotation keeps), and Ω₀, ω, δ.
fn rotate(wall: Wall) -> ([f64; 2], f64, f64, f64) {
    let (nu, period, w0) = (1.0e-6, 1.0, 0.1);
    let mut cfg = common::sphere(12.0, nu, wall);
    cfg.grid.symmetry = [false, true, false];
    let mut sim = Simulation::new(cfg).unwrap();
    let omega = 2.0 * PI / period;
    let delta = (2.0 * nu / omega).sqrt();
    let steps = 40;
    let dt = period / steps as f64;
    let periods = 2;
    let mut m = [0.0; 2];
    for n in 1..=periods * steps {
        let t = n as f64 * dt;
        let v = [0.0, 0.0, 0.0, 0.0, w0 * (omega * t).sin(), 0.0];
        let info = sim.step_prescribed(dt, v).unwrap();
        if n > (periods - 1) * steps {
            let (w, tm) = (2.0 / steps as f64, t - 0.5 * dt);
            m[0] += w * info.force[4] * (omega * tm).sin();
            m[1] += w * info.force[4] * (omega * tm).cos();
        }
    }
    (m, w0, omega, delta)
}

/// The wall stress's moment on the body is r × F (it once was −r × F under both viscous walls,
/// which made the REMUS roll mode gain energy). A sphere turning about its centre moves no
/// fluid outside its Stokes layer and the pressure has no moment about the centre, so the
/// moment is the layer's wall shear: slip ΩR sin θ', τ = μ(1+i)·slip/δ (Stokes' second
/// problem), M = −(8π/3)(μR⁴Ω₀/δ)(sin ωt + cos ωt) to O(δ/R).
#[test]
fn turning_sphere_wall_moment_opposes_the_rotation() {
    let (m, w0, _omega, delta) = rotate(MODEL);
    let r: f64 = 0.5;
    let mu = common::RHO * 1.0e-6;
    let m0 = 8.0 * PI / 3.0 * mu * r.powi(4) * w0 / delta;
    let (e_sin, e_cos) = (m[0] / -m0 - 1.0, m[1] / -m0 - 1.0);
    eprintln!(
        "wall model: moment sin part {:.5e}, cos part {:.5e} vs {:.5e} ({:+.2} %, {:+.2} %)",
        m[0],
        m[1],
        -m0,
        100.0 * e_sin,
        100.0 * e_cos
    );
    // The translating sphere's budget above (wall area +0.3 %, the column +0.4 %: 3 %), plus
    // a one-sided bias of rotation: the slip U_e = u_f − w is taken with the wall velocity w
    // at the face centre, φ_f ∈ (0, h) outside the wall, where Ω × r is larger than on the
    // wall by φ_f/R (up to h/(2R) = 8.3 % at 12 cells/D averaged over a face; measured
    // +5.6 % / +6.3 %). With the former sign error both parts read −200 %.
    let h = 2.0 * r / 12.0;
    let ok = |e: f64| e > -0.03 && e < 0.03 + h / (2.0 * r);
    assert!(ok(e_sin) && ok(e_cos), "{m:?} vs {}", -m0);
    // No-slip on 12 cells/D smears the layer over a cell, so only the sign is a claim: the
    // moment in phase with −Ω (the body loses energy to the fluid).
    let (m_ns, _, _, _) = rotate(Wall::NoSlip);
    eprintln!(
        "no-slip: moment sin part {:.5e}, cos part {:.5e}",
        m_ns[0], m_ns[1]
    );
    assert!(m_ns[0] < 0.0, "no-slip moment in phase with Ω: {m_ns:?}");
}

#[test]
fn the_model_needs_a_viscous_fluid() {
    match Simulation::new(common::sphere(8.0, 0.0, MODEL)) {
        Err(FlowError::Invalid(f)) => assert_eq!(f.field, "wall"),
        Err(e) => panic!("expected Invalid, got {e}"),
        Ok(_) => panic!("accepted ν = 0 under the wall model"),
    }
}

fn case() -> flow::FlowConfig {
    let mut c = common::sphere(8.0, 1e-4, Wall::Model(WallLayer::MixingLength));
    c.grid.far_field = 4.0;
    c
}

/// Prescribed then free on a spring, as in robustness.rs.
fn run(sim: &mut Simulation, steps: usize) -> Vec<[f64; 6]> {
    let dt = 0.01;
    let body = FreeBody::single_dof(0, 300.0, 1e4, 0.0);
    (0..steps)
        .map(|_| {
            if sim.step_count() < 4 {
                sim.step_prescribed(dt, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
                    .unwrap()
                    .force
            } else {
                sim.step_free(dt, &body).unwrap().force
            }
        })
        .collect()
}

#[test]
fn wall_model_restart_and_threads_are_bit_exact() {
    let dir = std::env::temp_dir().join(format!("flow-wm-ckpt-{}", std::process::id()));
    let path = dir.join("state.ckpt");
    let mut a = Simulation::new(case()).unwrap();
    run(&mut a, 3);
    a.save_checkpoint(&path).unwrap();
    let tail_a = run(&mut a, 4);
    assert!(
        tail_a
            .iter()
            .all(|f| f[0] != a.pressure_force()[0] || f[0] == 0.0),
        "the wall model adds a shear force"
    );
    let mut b = Simulation::load_checkpoint(case(), &path).unwrap();
    let tail_b = run(&mut b, 4);
    assert_eq!(tail_a, tail_b);
    assert_eq!(a.state(), b.state());
    let wa = a.wall_profiles().unwrap();
    let wb = b.wall_profiles().unwrap();
    assert!(wa
        .v
        .iter()
        .zip(&wb.v)
        .all(|(x, y)| x.to_bits() == y.to_bits()));
    let _ = std::fs::remove_dir_all(&dir);

    let go = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = Simulation::new(case()).unwrap();
            let forces = run(&mut sim, 6);
            (forces, sim.velocity()[0].clone(), *sim.state())
        })
    };
    let (f1, u1, s1) = go(1);
    let (f2, u2, s2) = go(2);
    assert_eq!(f1, f2);
    assert_eq!(s1, s2);
    assert!(u1.iter().zip(&u2).all(|(x, y)| x.to_bits() == y.to_bits()));
}

/// Friction force of the sphere under the mixing-length wall model after a steady tow at
/// U = 1 m/s in the direction (cos ψ, sin ψ, 0) for 1.25 s (half domain, mirror z = 0).
fn tow_friction(psi: f64) -> [f64; 3] {
    let mut cfg = common::sphere(12.0, 1.0e-6, Wall::Model(WallLayer::MixingLength));
    cfg.grid.symmetry = [false, false, true];
    let h = cfg.grid.h;
    let mut sim = Simulation::new(cfg).unwrap();
    let dt = 0.25 * h;
    let v = [psi.cos(), psi.sin(), 0.0, 0.0, 0.0, 0.0];
    let mut friction = [0.0; 3];
    for _ in 0..60 {
        let info = sim.step_prescribed(dt, v).unwrap();
        let fp = sim.pressure_force();
        friction = [0, 1, 2].map(|d| info.force[d] - fp[d]);
    }
    friction
}

/// A sphere has no preferred direction, so the wall friction of a tow along x and along the
/// grid's diagonal must agree: the columns are Cartesian components of one layer, and the
/// eddy viscosity of each takes the friction velocity of the whole stress vector. Formed from
/// each component's own stress (as it once was), the layer is nonlinear in the slip's
/// direction: along the diagonal each component carries 1/√2 of the slip and, at y⁺ ~ 10³,
/// about (1/√2)^1.8 of the stress instead of 1/√2 of it, and the diagonal tow read 17.5 %
/// less friction than the axial one (this test at 12 cells/D; −1.26 % now).
#[test]
fn the_wall_friction_does_not_depend_on_the_direction_of_the_slip() {
    let along_x = tow_friction(0.0);
    let diagonal = tow_friction(PI / 4.0);
    let mag = |f: [f64; 3]| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
    let rel = mag(diagonal) / mag(along_x) - 1.0;
    // Direction: anti-parallel to the motion, by the grid's mirror symmetry x ↔ y, up to the
    // passes' summation orders, which are not symmetric in x and y (measured 1.3e-8; 2.9e-9
    // with the per-component eddy viscosity).
    let skew = (diagonal[0] - diagonal[1]).abs() / mag(diagonal);
    eprintln!(
        "friction along x {along_x:?}, along the diagonal {diagonal:?}: magnitude {:+.2} %, skew {skew:.1e}",
        100.0 * rel
    );
    assert!(along_x[0] < 0.0 && diagonal[0] < 0.0 && diagonal[1] < 0.0);
    assert!(
        skew < 1e-6,
        "the diagonal tow's friction is not along the diagonal"
    );
    // What remains is the grid's anisotropy at 12 cells/D: the links sample the surface
    // along grid lines, and a column's partners are read h/2 away from it (the wall area
    // alone is exact to 0.3 % at 16 cells/D, above). 3 % is allowed.
    assert!(
        rel.abs() < 0.03,
        "diagonal against axial friction: {rel:+.4}"
    );
}

/// C_F of a plate towed edge-on with Spalart–Allmaras and the mixing-length wall model, 20
/// cells per length, over the last third of 3 L of travel (as `examples/flat_plate_sa.rs`):
/// the friction part of the drag over the two long faces.
fn plate_friction(re: f64) -> f64 {
    use flow::plate::{flat_plate, LENGTH as l, RHO as rho, SPEED as u};
    let cfg = flat_plate(re, 20.0, 1.5, flow::Turbulence::SpalartAllmaras);
    let mut sim = Simulation::new(cfg).unwrap();
    let v = [u, 0.0, 0.0, 0.0, 0.0, 0.0];
    sim.set_body_state([0.0; 6], v);
    let (mut sum, mut count) = (0.0, 0.0);
    while sim.time() < 3.0 * l / u {
        let dt = sim.cfl_dt(0.2);
        let info = sim.step_prescribed(dt, v).unwrap();
        if sim.time() > 2.0 * l / u {
            sum += -(info.force[0] - sim.pressure_force()[0]);
            count += 1.0;
        }
    }
    sum / count / (0.5 * rho * u * u * 2.0 * l * l)
}

/// The wall model's friction at Re_L = 10⁷ and 10⁸ against the ITTC-1957 line, on 50 mm
/// cells where the column's first node lies at y⁺ ≈ 10 and 60 (above the viscous sublayer).
/// Measured +9.0 % and +13 %. What is above ITTC is the equilibrium log law applied at a
/// matching height beyond the layer (y_m = 38 mm against δ ≈ 15 and 9 mm): without Coles'
/// wake (2Π/κ ≈ 2.7 in u⁺ at the edge, u⁺ ≈ 26–31 there) it over-predicts C_f by up to 20–25 %,
/// so −10 % … +25 % is the method's band here. The former wall stress (ν ∂v/∂y from the
/// nodes) read +39 % and −71 %.
#[test]
fn plate_friction_follows_the_ittc_line_above_the_sublayer() {
    for re in [1e7, 1e8] {
        let c_f = plate_friction(re);
        let ittc = 0.075 / (f64::log10(re) - 2.0).powi(2);
        let err = c_f / ittc - 1.0;
        eprintln!(
            "Re {re:.0e}: C_F = {c_f:.5}, ITTC {ittc:.5}, {:+.1} %",
            100.0 * err
        );
        assert!(
            (-0.10..0.25).contains(&err),
            "Re {re:e}: C_F {c_f} vs ITTC {ittc}"
        );
    }
}
