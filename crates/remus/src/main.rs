//! `remus`: the thesis's chapter 4 as one workflow (issue 5). See docs/remus.md.

use amfile::{AddedMassFile, Dof};
use clap::{Parser, Subcommand};
use remus::matrix::{self, ModeStudy};
use remus::modes::{self, Level};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "remus",
    about = "REMUS 100 end to end: added mass from the hull, then trajectories (thesis ch. 4)"
)]
struct Cli {
    /// Output folder of the oscillation runs and the added-mass file.
    #[arg(long, global = true, default_value = "out/remus")]
    out: PathBuf,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Hull volume, displaced mass, centroid, end radii, fin planform.
    Geometry,
    /// Write configs/remus-<mode>.ron and -auto.ron from the geometry in flow::body::remus.
    WriteConfigs,
    /// Run single oscillation modes at one or more resolutions (out/<level>/<mode>/).
    Run {
        #[arg(long, value_enum, num_args = 1.., default_values = ["production"])]
        level: Vec<Level>,
        /// Modes (surge sway heave roll pitch yaw); default all six.
        #[arg(long, num_args = 1..)]
        mode: Vec<String>,
        /// Use the `mass: Auto` variants (configs/remus-<mode>-auto.ron).
        #[arg(long)]
        auto: bool,
    },
    /// All six modes at a resolution (and the coarser ones with --study), then one added-mass
    /// file (diagonal with uncertainties, couplings) at <out>/added-mass.ron. Runs whose
    /// summary.ron exists are reused unless --rerun.
    AddedMass {
        #[arg(long, value_enum, default_value = "production")]
        resolution: Level,
        /// Also run the coarser levels (grid study: Richardson where monotone).
        #[arg(long)]
        study: bool,
        #[arg(long)]
        rerun: bool,
        /// Run nothing: build the file from the runs already in <out> (a mode missing a level
        /// takes its cruciform partner's study where that one is finer).
        #[arg(long)]
        collect: bool,
    },
    /// Fly thesis cases 1, 2 and Prestero's pitch-up/down with Prestero's and the computed M_A.
    Trajectories {
        /// Computed added-mass file (default <out>/added-mass.ron if present, else the
        /// committed configs/remus100-added-mass.ron that configs/remus100-cfd.ron names).
        #[arg(long)]
        added_mass: Option<PathBuf>,
        #[arg(long, default_value = "docs/img")]
        img: PathBuf,
    },
    /// The grid's own (inviscid, potential-flow) M_A of a mode's grid, with and without the
    /// fins: one Poisson solve per DOF, no time stepping.
    GridAddedMass {
        #[arg(long, value_enum, default_value = "production")]
        level: Level,
        #[arg(long, default_value = "heave")]
        mode: String,
    },
    /// Write the docs/remus.md tables from the results in <out>.
    Report {
        #[arg(long, default_value = "docs/remus.md")]
        doc: PathBuf,
    },
    /// Everything: geometry, added mass with the grid study at production, the committed copy
    /// configs/remus100-added-mass.ron, trajectories, docs/remus.md.
    All {
        #[arg(long, value_enum, default_value = "production")]
        resolution: Level,
    },
}

/// The case-file variant and output folder of a mode: roll uses the `mass: Auto` variant
/// (I = 0.1 kg·m²): with the thesis's I = 30.5 kg·m² the sensitivity 2(I + I_a)/I_a of
/// K_ṗ ≈ 0.07 kg·m² to the period is ≈ 900.
fn variant(mode: Dof) -> (bool, String) {
    let auto = mode == Dof::Roll;
    (
        auto,
        format!(
            "{}{}",
            modes::mode_name(mode),
            if auto { "-auto" } else { "" }
        ),
    )
}

fn parse_mode(s: &str) -> anyhow::Result<Dof> {
    Dof::ALL
        .into_iter()
        .find(|d| modes::mode_name(*d) == s)
        .ok_or_else(|| {
            anyhow::anyhow!("--mode: unknown mode `{s}` (surge sway heave roll pitch yaw)")
        })
}

fn run_one(out: &Path, mode: Dof, auto: bool, dir: &str, level: Level) -> anyhow::Result<()> {
    let path = modes::config_path(Path::new("."), mode, auto);
    let (case, setup) = modes::load_case(&path, level)?;
    let run_dir = out.join(level.name()).join(dir);
    let run = modes::run_mode(&case, &setup, level, &run_dir, &mut |s| eprintln!("{s}"))?;
    let s = run.summary();
    let i = mode.index();
    println!(
        "{:?} {}: T = {:.5} s, m_a = {:.4} ± {:.4} (grid's own {:.4}), σ = {:.4} 1/s, {} cells, dt = {:.5} s, {:.0} s wall, cross {:?}",
        mode, level.name(), s.t_water, s.added_mass, s.fit_uncertainty,
        s.grid_added_mass[i][i], s.sigma, s.cells, s.dt, s.wall_time_s, s.cross
    );
    Ok(())
}

/// The studies of all modes found in `out`. A mode whose finest grid is coarser than its
/// cruciform partner's (sway ↔ heave, yaw ↔ pitch) takes the partner's study, mapped, and
/// says so; its own runs still show the symmetry holds (docs/remus.md).
fn studies(out: &Path) -> anyhow::Result<Vec<ModeStudy>> {
    let mut own = Vec::new();
    for mode in Dof::ALL {
        let (_, dir) = variant(mode);
        own.push((mode, ModeStudy::load(out, mode, &dir)?));
    }
    let level_of = |s: &Option<ModeStudy>| s.as_ref().map(|s| s.runs.len());
    let mut v = Vec::new();
    for (mode, st) in &own {
        let partner = matrix::symmetric_partner(*mode)
            .and_then(|p| own.iter().find(|(m, _)| *m == p))
            .and_then(|(_, s)| s.as_ref());
        match (st, partner) {
            (_, Some(p))
                if level_of(st).unwrap_or(0) < p.runs.len() && p.from_symmetry.is_none() =>
            {
                v.push(ModeStudy::mapped_from(p, *mode))
            }
            (Some(s), _) => v.push(s.clone()),
            _ => {}
        }
    }
    Ok(v)
}

fn added_mass(
    out: &Path,
    resolution: Level,
    study: bool,
    rerun: bool,
    collect: bool,
) -> anyhow::Result<AddedMassFile> {
    let levels: Vec<Level> = Level::ALL
        .into_iter()
        .filter(|l| *l == resolution || (study && (*l as usize) < (resolution as usize)))
        .collect();
    for level in levels.iter().filter(|_| !collect) {
        for mode in Dof::ALL {
            let (auto, dir) = variant(mode);
            if !rerun
                && out
                    .join(level.name())
                    .join(&dir)
                    .join("summary.ron")
                    .exists()
            {
                eprintln!("reusing {}/{}/{dir}", out.display(), level.name());
                continue;
            }
            run_one(out, mode, auto, &dir, *level)?;
        }
    }
    let st = studies(out)?;
    let names: Vec<&str> = levels.iter().map(|l| l.name()).collect();
    let file = matrix::build_file(
        &st,
        1000.0,
        &format!(
            "written by `remus added-mass --resolution {}{}{}` (levels {}; ρ = 1000, ν = 1e-6)",
            resolution.name(),
            if study { " --study" } else { "" },
            if collect { " --collect" } else { "" },
            names.join(", ")
        ),
    );
    let path = out.join("added-mass.ron");
    file.save(&path)?;
    println!("wrote {}", path.display());
    for e in &file.entries {
        println!(
            "  M_A[{:?}][{:?}] = {:.4} ± {:.4} {}  ({})",
            e.row,
            e.col,
            e.value,
            e.uncertainty.unwrap_or(f64::NAN),
            amfile::units(e.row, e.col),
            e.method
        );
    }
    Ok(file)
}

fn trajectories(
    out: &Path,
    added: Option<PathBuf>,
    img: &Path,
) -> anyhow::Result<Vec<remus::trajectories::Comparison>> {
    let path = added.or_else(|| {
        let p = out.join("added-mass.ron");
        p.exists().then_some(p)
    });
    let am = match &path {
        Some(p) => Some((
            AddedMassFile::load(p).map_err(|e| anyhow::anyhow!("{e}"))?,
            p.display().to_string(),
        )),
        None => None,
    };
    let comps = remus::trajectories::run_all(
        Path::new("configs"),
        Path::new("configs/remus100-cfd.ron"),
        am.as_ref().map(|(f, s)| (f, s.as_str())),
        img,
    )?;
    for c in &comps {
        let (p, q) = c.final_depth_pitch();
        println!(
            "{}: at 4 s depth {:.4} m (Prestero M_A) vs {:.4} m (computed), pitch {:.3}° vs {:.3}°",
            c.scenario, p[0], q[0], p[1], q[1]
        );
    }
    Ok(comps)
}

fn report(out: &Path, doc: &Path, comps: &[remus::trajectories::Comparison]) -> anyhow::Result<()> {
    let st = studies(out)?;
    let file =
        AddedMassFile::load(&out.join("added-mass.ron")).map_err(|e| anyhow::anyhow!("{e}"))?;
    let block = remus::report::tables(&st, &file, comps, &remus::geometry::report_lines());
    remus::report::grid_study_plot(&st, Path::new("docs/img/remus-grid-study"))?;
    remus::report::write_into(doc, &block)?;
    println!("wrote the tables into {}", doc.display());
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let out = cli.out;
    match cli.command {
        Command::Geometry => {
            for line in remus::geometry::report_lines() {
                println!("{line}");
            }
        }
        Command::WriteConfigs => {
            for mode in Dof::ALL {
                for auto in [false, true] {
                    let case = modes::thesis_case(mode, auto);
                    let path = modes::config_path(Path::new("."), mode, auto);
                    let text = format!(
                        "// Written by `remus write-configs` from flow::body::remus (hull + 4 fins, CB origin).\n// Thesis Tables 4.5/4.6: k = 4392, e_i = 0.05, m = 30.5 kg or I = 30.5 kg·m²{}.\n// `remus run --level` replaces grid.resolution (coarse 32, medium 45.25, production 64 cells/L).\n{}\n",
                        if auto { "; this is the mass: Auto variant" } else { "" },
                        casefile::to_ron(&case)?
                    );
                    casefile::write_atomic(&path, text.as_bytes())?;
                    println!("wrote {}", path.display());
                }
            }
        }
        Command::Run { level, mode, auto } => {
            let modes_list: Vec<Dof> = if mode.is_empty() {
                Dof::ALL.to_vec()
            } else {
                mode.iter()
                    .map(|m| parse_mode(m))
                    .collect::<anyhow::Result<_>>()?
            };
            for lv in &level {
                for m in &modes_list {
                    let dir = format!(
                        "{}{}",
                        modes::mode_name(*m),
                        if auto { "-auto" } else { "" }
                    );
                    run_one(&out, *m, auto, &dir, *lv)?;
                }
            }
        }
        Command::AddedMass {
            resolution,
            study,
            rerun,
            collect,
        } => {
            added_mass(&out, resolution, study, rerun, collect)?;
        }
        Command::Trajectories { added_mass, img } => {
            trajectories(&out, added_mass, &img)?;
        }
        Command::GridAddedMass { level, mode } => {
            let m = parse_mode(&mode)?;
            for fins in [true, false] {
                let (mut case, _) =
                    modes::load_case(&modes::config_path(Path::new("."), m, false), level)?;
                case.body = flow::Shape::remus100(fins);
                let setup = case.resolve().map_err(|e| anyhow::anyhow!("{e}"))?;
                let t0 = std::time::Instant::now();
                let mut sim = flow::Simulation::new(addmass::cfd::flow_config(&case, &setup))
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                let ma = sim.added_mass().map_err(|e| anyhow::anyhow!("{e}"))?;
                let i = m.index();
                println!(
                    "{} {} {}: {} cells, h = {:.4} m: grid's own M_A[{m:?}][{m:?}] = {:.4}; column: {:?} ({:.0} s)",
                    modes::mode_name(m),
                    level.name(),
                    if fins { "hull + fins" } else { "hull only" },
                    sim.cells(),
                    setup.grid.h,
                    ma[i][i],
                    (0..6).map(|r| ma[r][i]).collect::<Vec<_>>(),
                    t0.elapsed().as_secs_f64()
                );
            }
        }
        Command::Report { doc } => {
            let comps = trajectories(&out, None, Path::new("docs/img"))?;
            report(&out, &doc, &comps)?;
        }
        Command::All { resolution } => {
            for line in remus::geometry::report_lines() {
                println!("{line}");
            }
            let file = added_mass(&out, resolution, true, false, false)?;
            let copy = Path::new("configs/remus100-added-mass.ron");
            file.save(copy)?;
            println!(
                "copied to {} (the file configs/remus100-cfd.ron names)",
                copy.display()
            );
            let comps = trajectories(&out, None, Path::new("docs/img"))?;
            report(&out, Path::new("docs/remus.md"), &comps)?;
        }
    }
    Ok(())
}
