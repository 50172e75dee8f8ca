//! `addmass`: added mass from a free oscillation on a virtual spring (thesis §3.2).

use addmass::case::Case;
use addmass::{reference, run_case, studies, CaseRun, Solver};
use amfile::Dof;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "addmass",
    version,
    about = "Added mass from the free oscillation of a body on a virtual spring (thesis §3.2)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a free oscillation and extract the added mass.
    Oscillate {
        /// Case file (RON).
        case: PathBuf,
        /// Output folder (default out/<case>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue from out/<case>/checkpoint.bin.
        #[arg(long)]
        resume: bool,
    },
    /// Periods for several time steps (thesis Tables 3.1/3.2).
    TimestepStudy {
        case: PathBuf,
        /// Steps per vacuum period, comma separated.
        #[arg(long, value_delimiter = ',', default_values_t = vec![10.0, 20.0, 52.0, 104.0, 208.0])]
        steps: Vec<f64>,
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Three resolutions, Richardson extrapolation and grid convergence index.
    GridStudy {
        case: PathBuf,
        /// Refinement ratio between consecutive grids (the case's own grid is the coarsest).
        #[arg(long, default_value_t = std::f64::consts::SQRT_2)]
        ratio: f64,
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The grid's own added mass (one Poisson solve per grid, no time stepping) at several
    /// resolutions: how the discretisation converges, cheaply.
    GridMass {
        case: PathBuf,
        /// Cells per body length, comma separated.
        #[arg(long, value_delimiter = ',', default_values_t = vec![8.0, 12.0, 16.0, 24.0, 32.0])]
        cells: Vec<f64>,
    },
    /// Reference added mass for a shape (RON, e.g. "Sphere(radius: 0.31)") or a case file.
    Reference {
        shape_or_case: String,
        /// Fluid density for a bare shape [kg/m³].
        #[arg(long, default_value_t = 1000.0)]
        rho: f64,
    },
}

fn load(path: &Path) -> anyhow::Result<(Case, addmass::case::Setup)> {
    Case::load(path).map_err(|e| anyhow::anyhow!("{e}"))
}

fn print_reference(shape: &addmass::case::Shape, rho: f64, modes: &[Dof]) {
    for &m in modes {
        let unit = amfile::units(m, m);
        match reference::reference(shape, m, rho) {
            Some(r) => {
                print!(
                    "{:<6} {:>12.6} {unit:<6} {}",
                    format!("{m:?}"),
                    r.value,
                    r.source
                );
                if let Some((v, s)) = r.alternative {
                    print!("; also {v:.6} {unit} ({s})");
                }
                println!();
            }
            None => println!("{:<6} no reference known for this shape", format!("{m:?}")),
        }
    }
}

fn real_main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Oscillate { case, out, resume } => {
            let (c, setup) = load(&case)?;
            let out = out.unwrap_or_else(|| addmass::default_out_dir(&c));
            run_case(
                &c,
                &setup,
                &CaseRun {
                    out_dir: out.clone(),
                    solver: Solver::Cfd,
                    resume,
                    progress: true,
                    print_summary: true,
                },
            )?;
            println!("  results in {}", out.display());
        }
        Command::TimestepStudy { case, steps, out } => {
            let (c, _) = load(&case)?;
            let out = out.unwrap_or_else(|| addmass::default_out_dir(&c).join("timestep-study"));
            let rows = studies::timestep_study(&c, &steps, &out, Solver::Cfd)?;
            let table = studies::timestep_table(&rows);
            print!("{table}");
            casefile::write_atomic(&out.join("timestep-study.md"), table.as_bytes())?;
        }
        Command::GridStudy { case, ratio, out } => {
            let (c, _) = load(&case)?;
            let out = out.unwrap_or_else(|| addmass::default_out_dir(&c).join("grid-study"));
            let (rows, r) = studies::grid_study(&c, ratio, &out, Solver::Cfd)?;
            let mut s = String::from(
                "| h [m] | cells | T water [s] | m_a | grid's own M_A | wall [s] |\n|---|---|---|---|---|---|\n",
            );
            for g in &rows {
                s.push_str(&format!(
                    "| {:.5} | {} | {:.6} | {:.6} | {} | {:.1} |\n",
                    g.h,
                    g.cells,
                    g.t_water,
                    g.added_mass,
                    g.grid_added_mass.map_or("—".into(), |m| format!("{m:.6}")),
                    g.wall_time_s
                ));
            }
            s.push_str(&format!(
                "\nRichardson (ratio {:.4}): extrapolated m_a = {:.6}, observed order {}, GCI(fine) = {:.3} %\n",
                r.ratio,
                r.extrapolated,
                r.observed_order.map_or("— (not monotone; p = 2 assumed)".into(), |p| format!("{p:.2}")),
                100.0 * r.gci_fine
            ));
            print!("{s}");
            casefile::write_atomic(&out.join("grid-study.md"), s.as_bytes())?;
        }
        Command::GridMass { case, cells } => {
            let (c, _) = load(&case)?;
            let reference = reference::reference(&c.body, c.mode, c.fluid.rho);
            println!("| cells/L | h [m] | cells | grid M_A | vs reference | setup [s] |\n|---|---|---|---|---|---|");
            for n in cells {
                let mut c2 = c.clone();
                c2.grid.resolution = addmass::case::Resolution::CellsPerLength(n);
                let setup = c2
                    .resolve()
                    .map_err(|e| anyhow::anyhow!("{}: {e}", case.display()))?;
                let t0 = std::time::Instant::now();
                let (m, cells) = addmass::cfd::grid_added_mass(&c2, &setup)?;
                let err = reference
                    .as_ref()
                    .filter(|r| r.value != 0.0)
                    .map_or("—".into(), |r| {
                        format!("{:+.3} %", 100.0 * (m - r.value) / r.value)
                    });
                println!(
                    "| {n} | {:.5} | {cells} | {m:.6} | {err} | {:.1} |",
                    setup.grid.h,
                    t0.elapsed().as_secs_f64()
                );
            }
        }
        Command::Reference { shape_or_case, rho } => {
            let p = Path::new(&shape_or_case);
            if p.is_file() {
                let (c, setup) = load(p)?;
                print_reference(&c.body, c.fluid.rho, &[c.mode]);
                if let reference::KnownBody::Sphere { radius } =
                    reference::classify(&c.body).unwrap_or(reference::KnownBody::Cube { side: 0.0 })
                {
                    if !c.mode.is_angular() && c.fluid.nu > 0.0 {
                        let w = 2.0 * std::f64::consts::PI / setup.t_expected;
                        let cm = reference::stokes_sphere_cm(radius, c.fluid.nu, w);
                        println!(
                            "       Stokes layer at ω = {w:.4} rad/s: C_m = {cm:.5}, m_a = {:.6} kg",
                            cm * reference::sphere_added_mass(c.fluid.rho, radius) * 2.0
                        );
                    }
                    let f = reference::sphere_blockage_factor(radius, c.grid.far_field);
                    println!(
                        "       blockage (spherical container at the far-field distance {} m): ×{f:.6}",
                        c.grid.far_field
                    );
                }
            } else {
                let shape: addmass::case::Shape =
                    casefile::parse(&shape_or_case, Path::new("<shape>"))
                        .map_err(|e| anyhow::anyhow!("{e}"))?;
                print_reference(&shape, rho, &Dof::ALL);
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match real_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
