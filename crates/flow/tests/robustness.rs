//! Safety and reproducibility: bad input names its field, divergence is caught with where and
//! when, a checkpoint restart continues bit for bit, and 1 and 2 threads agree bit for bit.

mod common;
use flow::{FlowError, FreeBody, Simulation, Turbulence, Wall};

fn field_of(e: FlowError) -> String {
    match e {
        FlowError::Invalid(f) => f.field,
        other => panic!("expected Invalid, got {other}"),
    }
}

#[test]
fn bad_input_names_the_field() {
    let base = common::sphere(8.0, 1e-3, Wall::NoSlip);
    let mut c = base.clone();
    c.grid.h = 0.0;
    assert_eq!(field_of(Simulation::new(c).err().unwrap()), "grid.h");
    let mut c = base.clone();
    c.grid.stretch = 1.2;
    assert_eq!(field_of(Simulation::new(c).err().unwrap()), "grid.stretch");
    let mut c = base.clone();
    c.grid.stretch = 1.0;
    assert_eq!(field_of(Simulation::new(c).err().unwrap()), "grid.stretch");
    let mut c = base.clone();
    c.grid.far_field = 0.6;
    assert_eq!(
        field_of(Simulation::new(c).err().unwrap()),
        "grid.far_field"
    );
    let mut c = base.clone();
    c.grid.uniform_half_size = [0.3; 3];
    assert_eq!(field_of(Simulation::new(c).err().unwrap()), "body");
    let mut c = base.clone();
    c.fluid.rho = -1.0;
    assert_eq!(field_of(Simulation::new(c).err().unwrap()), "fluid.rho");
    let mut c = base.clone();
    c.fluid.nu = -1e-6;
    assert_eq!(field_of(Simulation::new(c).err().unwrap()), "fluid.nu");
    let mut c = base.clone();
    c.turbulence = Turbulence::Smagorinsky { cs: f64::NAN };
    assert_eq!(field_of(Simulation::new(c).err().unwrap()), "turbulence.cs");

    let mut sim = Simulation::new(base).unwrap();
    assert_eq!(
        field_of(sim.step_prescribed(0.0, [0.0; 6]).unwrap_err()),
        "dt"
    );
    assert_eq!(
        field_of(sim.step_prescribed(f64::NAN, [0.0; 6]).unwrap_err()),
        "dt"
    );
    // Sway breaks the y = 0 mirror plane of the quarter domain.
    assert_eq!(
        field_of(
            sim.step_prescribed(0.01, [0.0, 1.0, 0.0, 0.0, 0.0, 0.0])
                .unwrap_err()
        ),
        "v_new[1]"
    );
    let mut body = free_surge(1.0, 1.0);
    body.mass[0][0] = -1.0;
    assert_eq!(
        field_of(sim.step_free(0.01, &body).unwrap_err()),
        "free_body.mass"
    );
    let mut body = free_surge(1.0, 1.0);
    body.free[1] = true;
    assert_eq!(
        field_of(sim.step_free(0.01, &body).unwrap_err()),
        "free_body.free[1]"
    );
}

fn free_surge(m: f64, k: f64) -> FreeBody {
    FreeBody::single_dof(0, m, k, 0.0)
}

#[test]
fn divergence_is_reported_with_step_time_and_place() {
    let cfg = common::sphere(8.0, 0.0, Wall::FreeSlip);
    let h = cfg.grid.h;
    let mut sim = Simulation::new(cfg).unwrap();
    let v = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    sim.set_body_state([0.0; 6], v);
    // Courant number 3 on an explicit scheme: must blow up, and be caught.
    let mut caught = None;
    for _ in 0..200 {
        match sim.step_prescribed(3.0 * h, v) {
            Ok(_) => {}
            Err(e) => {
                caught = Some(e);
                break;
            }
        }
    }
    match caught {
        Some(FlowError::Diverged {
            step,
            time,
            location,
            max_velocity,
        }) => {
            assert!(step >= 1 && time > 0.0);
            assert!(
                location.iter().all(|x| x.is_finite() && x.abs() <= 10.5),
                "{location:?}"
            );
            assert!(max_velocity > 1.0 || max_velocity.is_nan());
        }
        other => panic!("expected Diverged, got {other:?}"),
    }
}

/// Steps of a viscous, no-slip sphere moving at 1 m/s (prescribed) then free on a spring.
fn run(sim: &mut Simulation, steps: usize) -> Vec<[f64; 6]> {
    let dt = 0.01;
    let body = free_surge(300.0, 1e4);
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

fn case() -> flow::FlowConfig {
    let mut c = common::sphere(8.0, 1e-3, Wall::NoSlip);
    c.turbulence = Turbulence::Smagorinsky { cs: 0.17 };
    c.grid.far_field = 4.0;
    c
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn checkpoint_restart_continues_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("flow-ckpt-{}", std::process::id()));
    let path = dir.join("state.ckpt");
    let mut a = Simulation::new(case()).unwrap();
    run(&mut a, 3);
    a.save_checkpoint(&path).unwrap();
    // What the driver reads between steps: Smagorinsky's ν_t of the last predictor, and
    // the Δt limit made from it (the viscous limit uses its largest value).
    let (nu_t_a, dt_a) = (bits(a.eddy_viscosity()), a.cfl_dt(0.2).to_bits());
    assert!(a.eddy_viscosity().iter().any(|v| *v > 0.0));
    let tail_a = run(&mut a, 4);
    let mut b = Simulation::load_checkpoint(case(), &path).unwrap();
    assert_eq!(b.step_count(), 3);
    assert!(bits(b.eddy_viscosity()) == nu_t_a, "ν_t after the load");
    assert_eq!(b.cfl_dt(0.2).to_bits(), dt_a);
    let tail_b = run(&mut b, 4);
    assert_eq!(tail_a, tail_b);
    assert_eq!(a.state(), b.state());
    assert_eq!(a.time().to_bits(), b.time().to_bits());
    for d in 0..3 {
        assert!(a.velocity()[d]
            .iter()
            .zip(&b.velocity()[d])
            .all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn one_and_two_threads_agree_bit_for_bit() {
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

#[test]
fn vtk_snapshot_is_written() {
    let dir = std::env::temp_dir().join(format!("flow-vtk-{}", std::process::id()));
    let path = dir.join("sphere.vtr");
    let mut sim = Simulation::new(case()).unwrap();
    run(&mut sim, 1);
    sim.write_vtk(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("RectilinearGrid") && text.contains("\"beta\""));
    let _ = std::fs::remove_dir_all(&dir);
}
