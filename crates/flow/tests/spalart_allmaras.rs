//! Spalart–Allmaras on a towed sphere (issue 9, item 2): the closure runs and makes a
//! boundary layer, restarts and thread counts give the same bits, bad input and mismatched
//! checkpoints are refused by name. The model's own balances are unit tests in
//! src/spalart_allmaras.rs.

mod common;
use flow::spalart_allmaras::SpalartAllmaras;
use flow::{FlowError, Simulation, Turbulence, Wall, WallLayer};

/// Sphere D = 1 m towed at 1 m/s, Re = 10⁶, 8 cells/D, far field 4 D: 4 500 cells.
fn case() -> flow::FlowConfig {
    let mut c = common::sphere(8.0, 1e-6, Wall::Model(WallLayer::MixingLength));
    c.turbulence = Turbulence::SpalartAllmaras;
    c.grid.far_field = 4.0;
    c
}

const U: [f64; 6] = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];

fn run(sim: &mut Simulation, steps: usize) -> Vec<[f64; 6]> {
    (0..steps)
        .map(|_| {
            let dt = sim.cfl_dt(0.2).min(0.02);
            sim.step_prescribed(dt, U).unwrap().force
        })
        .collect()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn towed_sphere_grows_an_eddy_viscosity_at_the_wall() {
    let mut sim = Simulation::new(case()).unwrap();
    run(&mut sim, 20);
    let sa = sim.spalart_allmaras().unwrap();
    let nu_tilde = sim.nu_tilde().unwrap();
    let nu = 1e-6;
    assert!(sa.wall_cell_count() > 0);
    assert!(nu_tilde.iter().all(|x| x.is_finite() && *x >= 0.0));
    // The wall cells hold κ u_τ d, with u_τ ~ 0.04–0.1 U (a young layer) and d up to a cell,
    // 0.125 m: ν̃ ~ 10⁻³, 10³ ν; ask for ≥ 50 ν.
    let max = SpalartAllmaras::max_nu_tilde(nu_tilde);
    eprintln!("max ν̃ = {max:.3e} m²/s = {:.1} ν", max / nu);
    assert!(max > 50.0 * nu, "{max}");
    // ν_t = ν̃ f_v1 ≤ ν̃ everywhere.
    assert!(sim
        .eddy_viscosity()
        .iter()
        .zip(nu_tilde)
        .all(|(t, n)| *t <= *n && *t >= 0.0));
    // The free stream ahead of the body (it moves along +x) keeps ν̃_∞ = 3ν: the cell on the
    // axis 4 R ahead sees only irrotational flow and a destruction rate c_w1 f_w ν̃/d² ~ 1e-5/s
    // (d = 1.5 m), so ν̃ moves ≤ 1e-5 relative in 0.4 s; the inflow is ν̃_∞ itself.
    let g = sim.grid();
    let (ip, jp, kp) = ((0..g.dim[0]).find(|&i| g.centre[0][i] > 2.0).unwrap(), 2, 2);
    let v = nu_tilde[g.at(ip, jp, kp)];
    assert!((v / (3.0 * nu) - 1.0).abs() < 1e-5, "{v}");
}

#[test]
fn restart_and_threads_are_bit_exact() {
    let dir = std::env::temp_dir().join(format!("flow-sa-ckpt-{}", std::process::id()));
    let path = dir.join("state.ckpt");
    let mut a = Simulation::new(case()).unwrap();
    run(&mut a, 4);
    a.save_checkpoint(&path).unwrap();
    let tail_a = run(&mut a, 4);
    let mut b = Simulation::load_checkpoint(case(), &path).unwrap();
    // The resumed run's first Δt comes from cfl_dt, which reads ν_t: it must be restored.
    assert_eq!(a.step_count(), 8);
    let tail_b = run(&mut b, 4);
    assert_eq!(tail_a, tail_b);
    assert_eq!(a.state(), b.state());
    assert_eq!(bits(a.nu_tilde().unwrap()), bits(b.nu_tilde().unwrap()));
    assert_eq!(bits(a.eddy_viscosity()), bits(b.eddy_viscosity()));

    // A laminar case must refuse the SA checkpoint by name, not read it as its own.
    let mut lam = case();
    lam.turbulence = Turbulence::Laminar;
    let err = Simulation::load_checkpoint(lam, &path).err().unwrap();
    let msg = err.to_string();
    assert!(msg.contains("Spalart"), "{msg}");
    let _ = std::fs::remove_dir_all(&dir);

    let go = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = Simulation::new(case()).unwrap();
            let forces = run(&mut sim, 6);
            (
                forces,
                bits(&sim.velocity()[0]),
                bits(sim.nu_tilde().unwrap()),
            )
        })
    };
    let (f1, u1, n1) = go(1);
    let (f2, u2, n2) = go(2);
    assert_eq!(f1, f2);
    assert_eq!(u1, u2);
    assert_eq!(n1, n2);
}

#[test]
fn spalart_allmaras_needs_a_viscous_fluid() {
    let mut c = case();
    c.wall = Wall::FreeSlip;
    c.fluid.nu = 0.0;
    match Simulation::new(c) {
        Err(FlowError::Invalid(e)) => assert_eq!(e.field, "fluid.nu"),
        other => panic!("expected fluid.nu to be refused, got {:?}", other.err()),
    }
}

#[test]
fn case_files_write_it_as_a_unit_variant() {
    let t: Turbulence = ron::from_str("SpalartAllmaras").unwrap();
    assert_eq!(t, Turbulence::SpalartAllmaras);
}

/// Under no-slip and free slip the closure runs with nothing imposed at the wall (the wall acts
/// through d alone): no wall cells, ν̃ finite and ≥ 0. (That ν̃ → 0 at a no-slip wall holds as
/// d → 0, for first cells in the viscous sublayer; at 8 cells/D the cut cells' d is floored at
/// h/4 = 31 mm and they hold the largest ν̃, 1.23 ν̃_∞ after 10 steps: the wall vorticity
/// produces faster than (ν̃/d)² destroys. Not asserted: it is a property of this grid.)
#[test]
fn no_slip_and_free_slip_run_with_the_wall_through_d() {
    for wall in [Wall::NoSlip, Wall::FreeSlip] {
        let mut c = case();
        c.wall = wall;
        let mut sim = Simulation::new(c).unwrap();
        run(&mut sim, 10);
        let sa = sim.spalart_allmaras().unwrap();
        let nu_tilde = sim.nu_tilde().unwrap();
        assert_eq!(sa.wall_cell_count(), 0);
        assert!(nu_tilde.iter().all(|x| x.is_finite() && *x >= 0.0));
        assert!(
            SpalartAllmaras::max_nu_tilde(nu_tilde) > 3e-6,
            "the resolved vorticity produces ν̃"
        );
    }
}
