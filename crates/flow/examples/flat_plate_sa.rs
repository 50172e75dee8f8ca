//! Flat-plate skin friction with Spalart–Allmaras and the mixing-length wall model (issue 9,
//! item 2, check d): a thin cuboid (length L along x, thickness t along z, span B along y)
//! towed edge-on at U through still fluid, mirror planes y = 0 and z = 0 (a quarter of the
//! plate on the grid). The friction part of the drag, total force − `pressure_force`, over the
//! wetted area of the two long faces (2LB; the tip faces 2Lt add t/B of it and are reported
//! apart) gives C_F, set against the ITTC-1957 line 0.075/(log₁₀Re − 2)² and Schoenherr's
//! 0.242/√C_F = log₁₀(Re C_F). Nothing here is tuned: the figures are what the method gives.
//!
//! cargo run --release -p flow --example flat_plate_sa -- [Re_L] [cells per L] [t_end in L/U] [laminar|smagorinsky]
//!
//! `laminar` and `smagorinsky` (C_s = 0.17) swap the closure for comparison (and to split the
//! cost of SA into its own transport and the eddy form of the momentum diffusion).
//! PLATE_THICKNESS_CELLS (default 1.5) sets the thickness in cells; 2 puts the faces on grid
//! lines.
use flow::{Simulation, Turbulence};

fn schoenherr(re: f64) -> f64 {
    // Fixed point on 0.242/√C = log₁₀(Re C), from the ITTC value (converges in a few steps).
    let mut c: f64 = 0.075 / (re.log10() - 2.0).powi(2);
    for _ in 0..100 {
        c = (0.242 / (re * c).log10()).powi(2);
    }
    c
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let re: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1e6);
    let n: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(20.0);
    let t_end: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(3.0);
    let closure = args.next().unwrap_or_default();
    let (l, u, rho) = (flow::plate::LENGTH, flow::plate::SPEED, flow::plate::RHO);
    let h = l / n;
    // Thickness 1.5 cells, so that its faces lie inside cells (0.75 h above the z mirror; a face
    // on a grid line is the cut-cell method's degenerate case), span one length.
    let thickness_cells: f64 = std::env::var("PLATE_THICKNESS_CELLS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1.5);
    let (t, b) = (thickness_cells * h, l);
    let turbulence = match closure.as_str() {
        "laminar" => Turbulence::Laminar,
        "smagorinsky" => Turbulence::Smagorinsky { cs: 0.17 },
        _ => Turbulence::SpalartAllmaras,
    };
    let cfg = flow::plate::flat_plate(re, n, thickness_cells, turbulence);
    let mut sim = Simulation::new(cfg)?;
    let v = [u, 0.0, 0.0, 0.0, 0.0, 0.0];
    sim.set_body_state([0.0; 6], v);
    let q = 0.5 * rho * u * u;
    let area_long = 2.0 * l * b;
    let area_tips = 2.0 * l * t;
    println!(
        "flat plate L = {l} m, B = {b} m, t = {t} m, Re_L = {re:.3e}, h = {h} m, {} cells, {}",
        sim.cells(),
        if closure.is_empty() {
            "Spalart–Allmaras"
        } else {
            &closure
        }
    );
    let t0 = std::time::Instant::now();
    let mut steps = 0usize;
    let mut next_report = 0.0;
    // Running mean of the friction over the last third of the run (steady state).
    let (mut sum, mut count) = (0.0, 0usize);
    while sim.time() < t_end * l / u {
        let dt = sim.cfl_dt(0.2);
        let info = sim.step_prescribed(dt, v)?;
        steps += 1;
        let friction = -(info.force[0] - sim.pressure_force()[0]);
        if sim.time() > 2.0 / 3.0 * t_end * l / u {
            sum += friction;
            count += 1;
        }
        if sim.time() >= next_report {
            next_report += 0.1 * t_end * l / u;
            let max_nt = sim
                .nu_tilde()
                .map_or(0.0, flow::spalart_allmaras::SpalartAllmaras::max_nu_tilde);
            println!(
                "t = {:5.2}  C_F(long faces) = {:.5}  C_D,pressure = {:.5}  max ν̃/ν = {:.0}  Δt = {:.2e}  {:.0} s",
                sim.time(),
                friction / (q * area_long),
                -sim.pressure_force()[0] / (q * area_long),
                max_nt / (u * l / re),
                dt,
                t0.elapsed().as_secs_f64()
            );
        }
    }
    // The wall model's view at the end: slip U_e = u_f − U and τ_w on the x-shear columns of
    // the long faces (those whose face centre lies within the plate's length and span).
    if let (Some(wm), Some(profiles)) = (sim.wall_model(), sim.wall_profiles()) {
        let (mut n_c, mut slip, mut tau, mut height) = (0.0, 0.0, 0.0, 0.0);
        for (c, col) in wm.columns.iter().enumerate() {
            let x = col.x_face;
            if col.comp == 0 && x[0].abs() < 0.5 * l && x[1] < 0.5 * b && x[2] > 0.5 * t {
                n_c += 1.0;
                slip += sim.velocity()[0][col.padded] - u;
                tau += wm.stress(profiles, c);
                height += col.height;
            }
        }
        println!(
            "long-face x-columns: {n_c}, mean slip U_e = {:.4} m/s, mean τ_w/ρ = {:.4e} m²/s² (C_f {:.5}), mean matching height {:.4} m",
            slip / n_c,
            tau / n_c,
            (tau / n_c).abs() / q * rho,
            height / n_c
        );
    }
    // Absolute u_x above the plate at mid-chord, quarter span, and at the trailing edge.
    let g = sim.grid();
    let near = |d: usize, x: f64, centres: bool| {
        let tab = if centres { &g.centre[d] } else { &g.edge[d] };
        (2..2 + g.n[d])
            .min_by(|&a, &b| (tab[a] - x).abs().total_cmp(&(tab[b] - x).abs()))
            .unwrap_or(2)
    };
    for xs in [0.0, 0.5 * l] {
        let (ip, jp) = (near(0, xs, false), near(1, 0.25 * b, true));
        let row: Vec<String> = (2..2 + g.n[2].min(12))
            .map(|kp| {
                format!(
                    "{:.3}:{:.3}",
                    g.centre[2][kp],
                    sim.velocity()[0][g.at(ip, jp, kp)]
                )
            })
            .collect();
        println!("u_x(z) at x = {:.3}: {}", g.edge[0][ip], row.join(" "));
    }
    let mean = sum / count.max(1) as f64;
    let wall_s = t0.elapsed().as_secs_f64();
    println!(
        "mean over the last third: C_F = {:.5} on 2LB, {:.5} on 2LB + 2Lt",
        mean / (q * area_long),
        mean / (q * (area_long + area_tips))
    );
    println!(
        "ITTC-1957 {:.5}, Schoenherr {:.5}",
        0.075 / (re.log10() - 2.0).powi(2),
        schoenherr(re)
    );
    println!(
        "{steps} steps, {wall_s:.1} s, {:.2} µs/cell/step",
        1e6 * wall_s / (steps as f64 * sim.cells() as f64)
    );
    Ok(())
}
