//! `remus`: the thesis's chapter 4 as one workflow (issue 5). See docs/remus.md.

use amfile::{AddedMassFile, Dof};
use clap::{Parser, Subcommand};
use remus::matrix::{self, ModeStudy};
use remus::modes::{self, Level, Physics, Variation};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "remus",
    about = "REMUS 100 end to end: added mass from the hull, then trajectories (thesis ch. 4)"
)]
struct Cli {
    /// Output folder of the oscillation runs, the added-mass file, the report and its plots.
    #[arg(long, global = true, default_value = "out/remus")]
    out: PathBuf,
    /// The repository whose configs/ (and docs/) are read, and written with --update-configs
    /// or --update-docs (default: the first folder from the current one upwards holding
    /// configs/remus100.ron, else the source tree remus was built from).
    #[arg(long, global = true)]
    root: Option<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Hull volume, displaced mass, centroid, end radii, fin planform.
    Geometry,
    /// Write the matrix case matrix/remus100.ron from the geometry in flow::body::remus into
    /// <out>/configs/ (the tracked configs/ with --update-configs).
    WriteConfigs {
        /// Write into the repository's configs/ (tracked files).
        #[arg(long)]
        update_configs: bool,
    },
    /// Run single oscillation modes at one or more resolutions
    /// (<out>/<level>/<physics>[-spp<N>][-e<e_i>]/<mode>/, addmass matrix jobs).
    Run {
        #[arg(long, value_enum, num_args = 1.., default_values = ["production"])]
        level: Vec<Level>,
        /// Modes (surge sway heave roll pitch yaw); default the four the symmetry needs.
        #[arg(long, num_args = 1..)]
        mode: Vec<String>,
        /// viscous (ν = 1e-6, no-slip, e_i = 0.05), wall-model (ν = 1e-6, laminar wall model,
        /// e_i = 0.05), inviscid (ν = 0, free slip, e_i = 0.05) or potential (ν = 0, free
        /// slip, e_i = 0.01: the case file as written).
        #[arg(long, value_enum, default_value = "potential")]
        physics: Physics,
        /// Time step as steps per vacuum period (a Δt study: the run goes to
        /// <out>/<level>/<mode>[-inviscid]-spp<N>/ and is not part of the grid study).
        #[arg(long)]
        steps_per_period: Option<f64>,
        /// Initial displacement e_i [m or rad] instead of the file's 0.05 (an amplitude study:
        /// the run goes to <out>/<level>/<mode>…-e<e_i>/).
        #[arg(long)]
        excitation: Option<f64>,
    },
    /// `addmass matrix` at a resolution (and the coarser ones with --study), then one
    /// added-mass file (diagonal with the grid study's uncertainties, couplings) at
    /// <out>/added-mass.ron. Finished jobs are reused unless --rerun.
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
        /// The flow of the runs the file is made from.
        #[arg(long, value_enum, default_value = "potential")]
        physics: Physics,
        /// Submit each level's jobs not done as a Slurm job array (with --wait: then build the
        /// file; without: build it later with --collect).
        #[command(flatten)]
        slurm: jobs::cli::SlurmArgs,
    },
    /// One job of a campaign (what each Slurm array task runs), or a campaign's state.
    Job {
        #[command(subcommand)]
        command: jobs::cli::JobCommand,
    },
    /// Fly thesis cases 1, 2 and Prestero's pitch-up/down with Prestero's and the computed M_A.
    Trajectories {
        /// Computed added-mass file (default <out>/added-mass.ron if present, else the
        /// committed configs/remus100-added-mass.ron that configs/remus100-cfd.ron names).
        #[arg(long)]
        added_mass: Option<PathBuf>,
        /// Folder of the plots (default <out>/img; docs/img with --update-docs).
        #[arg(long)]
        img: Option<PathBuf>,
        /// Write the plots into the repository's docs/img (tracked files).
        #[arg(long)]
        update_docs: bool,
    },
    /// The grid's own (inviscid, potential-flow) M_A of a mode's grid, with and without the
    /// fins: one Poisson solve per DOF, no time stepping.
    GridAddedMass {
        #[arg(long, value_enum, default_value = "production")]
        level: Level,
        /// Any resolution instead of a level (cells per body length, 1.443 m): the potential
        /// flow's grid convergence beyond what the oscillation runs can afford.
        #[arg(long)]
        cells_per_length: Option<f64>,
        #[arg(long, default_value = "heave")]
        mode: String,
        /// Only the body with fins (skip the bare hull).
        #[arg(long)]
        fins_only: bool,
        /// Distance to the far boundary [m] instead of the case files' 4 m (a domain study).
        #[arg(long)]
        far_field: Option<f64>,
        /// Memory the grid may plan for [GiB] (default: 80 % of this machine's).
        #[arg(long, value_name = "GIB")]
        max_memory_gib: Option<f64>,
    },
    /// Write the report tables from the results in <out> into <out>/remus.md (docs/remus.md
    /// with --update-docs).
    Report {
        /// The markdown file the tables go into (between its markers, else appended).
        #[arg(long)]
        doc: Option<PathBuf>,
        /// Write into the repository's docs/remus.md and docs/img (tracked files).
        #[arg(long)]
        update_docs: bool,
        /// The flow of the runs <out>/added-mass.ron was made from.
        #[arg(long, value_enum, default_value = "potential")]
        physics: Physics,
    },
    /// Everything: geometry, added mass with the grid study at production, a copy of the file
    /// as remus100-added-mass.ron, trajectories, the report — all under <out> unless
    /// --update-configs (configs/remus100-added-mass.ron) and --update-docs (docs/remus.md,
    /// docs/img) ask for the tracked files.
    All {
        #[arg(long, value_enum, default_value = "production")]
        resolution: Level,
        /// Write the added-mass file into the repository's configs/ (tracked).
        #[arg(long)]
        update_configs: bool,
        /// Write the report and plots into the repository's docs/ (tracked).
        #[arg(long)]
        update_docs: bool,
        /// The flow of the runs the added-mass file is made from (the other physics' runs, if
        /// present in <out>, are reported beside it).
        #[arg(long, value_enum, default_value = "potential")]
        physics: Physics,
    },
}

/// The jobs' folder of a mode relative to <out>/<level>: `<physics>/<mode>`.
fn variant(mode: Dof, physics: Physics) -> String {
    format!("{}/{}", physics.name(), modes::mode_name(mode))
}

fn parse_mode(s: &str) -> anyhow::Result<Dof> {
    Dof::ALL
        .into_iter()
        .find(|d| modes::mode_name(*d) == s)
        .ok_or_else(|| {
            anyhow::anyhow!("--mode: unknown mode `{s}` (surge sway heave roll pitch yaw)")
        })
}

/// Run `addmass matrix` on the level's case (only `only`'s modes where given), then write each
/// finished job's summary.ron for the report.
fn run_level(
    root: &Path,
    out: &Path,
    level: Level,
    physics: Physics,
    vary: Variation,
    only: Option<Vec<Dof>>,
    rerun: bool,
) -> anyhow::Result<()> {
    let case = modes::level_case(
        &modes::config_path(root),
        level.cells_per_length(),
        physics,
        vary,
    )?;
    let dir = modes::level_dir(out, level, physics, vary);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let result = addmass::matrix::run(
        &case,
        &dir,
        &addmass::matrix::MatrixRun {
            jobs: cores,
            threads_per_job: 1,
            rerun,
            collect: false,
            only: only.clone(),
        },
        &|s: &str| eprintln!("{s}"),
    );
    for mode in case.symmetry.modes_to_run() {
        let job = dir.join(modes::mode_name(mode));
        if job
            .join(jobs::manifest::RUN_DIR)
            .join(addmass::column::COLUMN_FILE)
            .exists()
        {
            let s = modes::RunSummary::from_job(&job, level)?;
            casefile::write_atomic(&job.join("summary.ron"), casefile::to_ron(&s)?.as_bytes())?;
            let i = mode.index();
            println!(
                "{:?} {}: T = {:.5} s, m_a = {:.4} ± {:.4} (grid's own {:.4}), σ = {:.4} 1/s, {} cells, dt = {:.5} s, {:.0} s wall, cross {:?}",
                mode, level.name(), s.t_water, s.added_mass, s.fit_uncertainty,
                s.grid_added_mass[i][i], s.sigma, s.cells, s.dt, s.wall_time_s, s.cross
            );
        }
    }
    result.map(|_| ())
}

/// The studies of all modes found in `out`. A mode whose finest grid is coarser than its
/// cruciform partner's (sway ↔ heave, yaw ↔ pitch) takes the partner's study, mapped, and
/// says so; its own runs still show the symmetry holds (docs/remus.md).
fn studies(out: &Path, physics: Physics) -> anyhow::Result<Vec<ModeStudy>> {
    let mut own = Vec::new();
    for mode in Dof::ALL {
        own.push((mode, ModeStudy::load(out, mode, &variant(mode, physics))?));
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

/// The level `resolution`, and the coarser ones with `study`.
fn levels_of(resolution: Level, study: bool) -> Vec<Level> {
    Level::ALL
        .into_iter()
        .filter(|l| *l == resolution || (study && (*l as usize) < (resolution as usize)))
        .collect()
}

/// Submit each level's matrix jobs not done as a Slurm job array (one array per level), and
/// wait for them with `slurm.wait`. Returns whether every level is done (waited for or
/// nothing to submit).
fn submit_levels(
    root: &Path,
    out: &Path,
    levels: &[Level],
    physics: Physics,
    rerun: bool,
    slurm: &jobs::cli::SlurmArgs,
) -> anyhow::Result<bool> {
    let exe = std::env::current_exe()?;
    let command = vec![exe.to_string_lossy().into_owned()];
    let mut submitted = Vec::new();
    for &level in levels {
        let case = modes::level_case(
            &modes::config_path(root),
            level.cells_per_length(),
            physics,
            Variation::default(),
        )?;
        let dir = modes::level_dir(out, level, physics, Variation::default());
        match addmass::matrix::submit(&case, &dir, rerun, 1, &slurm.options(), &command)? {
            None => eprintln!("{}: every job is done; nothing submitted", dir.display()),
            Some(sub) => {
                eprintln!(
                    "{}: submitted Slurm job {} (array tasks {:?})",
                    dir.display(),
                    sub.job_id,
                    sub.indices
                );
                submitted.push(sub.job_id);
            }
        }
    }
    if !slurm.wait {
        return Ok(submitted.is_empty());
    }
    for id in &submitted {
        jobs::slurm::wait(id, std::time::Duration::from_secs(5))?;
    }
    Ok(true)
}

fn added_mass(
    root: &Path,
    out: &Path,
    resolution: Level,
    study: bool,
    rerun: bool,
    collect: bool,
    physics: Physics,
) -> anyhow::Result<AddedMassFile> {
    let levels = levels_of(resolution, study);
    for level in levels.iter().filter(|_| !collect) {
        run_level(
            root,
            out,
            *level,
            physics,
            Variation::default(),
            None,
            rerun,
        )?;
    }
    let st = studies(out, physics)?;
    // The levels the file is made from: every level found in <out>, which may be more than
    // this call ran (an earlier `run --level fine`, say).
    let names: Vec<&str> = Level::ALL
        .iter()
        .map(|l| l.name())
        .filter(|n| st.iter().any(|s| s.runs.iter().any(|r| r.level == *n)))
        .collect();
    let file = matrix::build_file(
        &st,
        1000.0,
        &format!(
            "written by `remus added-mass --resolution {}{}{} --physics {}` (levels {}; ρ = 1000; {})",
            resolution.name(),
            if study { " --study" } else { "" },
            if collect { " --collect" } else { "" },
            physics.name(),
            names.join(", "),
physics.describe()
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
    root: &Path,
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
        &root.join("configs"),
        &root.join("configs/remus100-cfd.ron"),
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

/// The Δt- and amplitude-study runs (`run --steps-per-period`, `--excitation`): folders
/// `<level>/<physics>-spp<N>` or `…-e<e_i>` with their modes, with the folder name.
fn dt_runs(out: &Path) -> anyhow::Result<Vec<(String, modes::RunSummary)>> {
    let mut v = Vec::new();
    for lv in Level::ALL {
        let Ok(rd) = std::fs::read_dir(out.join(lv.name())) else {
            continue;
        };
        let mut dirs: Vec<_> = rd.filter_map(|e| e.ok()).map(|e| e.path()).collect();
        dirs.sort();
        for d in dirs {
            let Some(name) = d.file_name().map(|n| n.to_string_lossy().to_string()) else {
                continue;
            };
            if !is_variation(&name) {
                continue;
            }
            for mode in Dof::ALL {
                let summary = d.join(modes::mode_name(mode)).join("summary.ron");
                if summary.exists() {
                    let s: modes::RunSummary =
                        casefile::load(&summary).map_err(|e| anyhow::anyhow!("{e}"))?;
                    v.push((
                        format!("{}/{name}/{}", lv.name(), modes::mode_name(mode)),
                        s,
                    ));
                }
            }
        }
    }
    Ok(v)
}

/// Whether a run folder is a Δt or amplitude variation (`Variation::suffix`: `-spp<N>`,
/// `-e<e_i>`) rather than a grid-study run.
fn is_variation(dir: &str) -> bool {
    ["-spp", "-e"].iter().any(|tag| {
        dir.split(tag)
            .skip(1)
            .any(|rest| rest.starts_with(|c: char| c.is_ascii_digit()))
    })
}

fn report(
    out: &Path,
    doc: &Path,
    img: &Path,
    physics: Physics,
    comps: &[remus::trajectories::Comparison],
) -> anyhow::Result<()> {
    // The file's physics first, then the others found in <out>.
    let mut sets = vec![(physics, studies(out, physics)?)];
    for p in [Physics::Potential, Physics::Inviscid, Physics::Viscous] {
        if p != physics {
            let st = studies(out, p)?;
            if !st.is_empty() {
                sets.push((p, st));
            }
        }
    }
    let file =
        AddedMassFile::load(&out.join("added-mass.ron")).map_err(|e| anyhow::anyhow!("{e}"))?;
    let block = remus::report::tables(
        &sets,
        &dt_runs(out)?,
        &file,
        comps,
        &remus::geometry::report_lines(),
    );
    remus::report::grid_study_plot(&sets, &img.join("remus-grid-study"))?;
    remus::report::write_into(doc, &block)?;
    println!("wrote the tables into {}", doc.display());
    Ok(())
}

/// The repository: `--root`, else the first folder from the current one upwards that holds
/// configs/remus100.ron, else the source tree this binary was built from.
fn repo_root(given: Option<PathBuf>) -> anyhow::Result<PathBuf> {
    let holds = |d: &Path| d.join("configs").join("remus100.ron").is_file();
    if let Some(r) = given {
        anyhow::ensure!(
            holds(&r),
            "--root {}: no configs/remus100.ron there",
            r.display()
        );
        return Ok(r);
    }
    let mut d = std::env::current_dir()?;
    loop {
        if holds(&d) {
            return Ok(d);
        }
        if !d.pop() {
            break;
        }
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    anyhow::ensure!(
        holds(&built),
        "cannot find the repository (configs/remus100.ron) from {} upwards; give --root",
        std::env::current_dir()?.display()
    );
    Ok(built)
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let out = cli.out;
    let root = repo_root(cli.root)?;
    let docs = |update: bool| -> (PathBuf, PathBuf) {
        if update {
            (root.join("docs/remus.md"), root.join("docs/img"))
        } else {
            (out.join("remus.md"), out.join("img"))
        }
    };
    match cli.command {
        Command::Geometry => {
            for line in remus::geometry::report_lines() {
                println!("{line}");
            }
        }
        Command::WriteConfigs { update_configs } => {
            let base = if update_configs {
                root.clone()
            } else {
                out.clone()
            };
            let path = modes::config_path(&base);
            let text = format!(
                "// Written by `remus write-configs` from flow::body::remus (hull + 4 fins, CB origin):\n// the REMUS 100 matrix case, potential physics, production grid. `remus run --level` and\n// `--physics` change its grid and flow; `addmass matrix` runs it as it is.\n{}\n",
                casefile::to_ron(&modes::matrix_case())?
            );
            casefile::write_atomic(&path, text.as_bytes())?;
            println!("wrote {}", path.display());
        }
        Command::Run {
            level,
            mode,
            physics,
            steps_per_period,
            excitation,
        } => {
            let only = if mode.is_empty() {
                None
            } else {
                Some(
                    mode.iter()
                        .map(|m| parse_mode(m))
                        .collect::<anyhow::Result<Vec<_>>>()?,
                )
            };
            // A mode the symmetry maps from another runs as that one's image.
            let reps = modes::SYMMETRY.modes_to_run();
            if let Some(o) = &only {
                if let Some(m) = o.iter().find(|m| !reps.contains(m)) {
                    anyhow::bail!(
                        "--mode {}: the symmetry gives it from {:?} (the modes run are {:?})",
                        modes::mode_name(*m),
                        reps,
                        reps
                    );
                }
            }
            let vary = Variation {
                steps_per_period,
                excitation,
            };
            for lv in &level {
                run_level(&root, &out, *lv, physics, vary, only.clone(), false)?;
            }
        }
        Command::AddedMass {
            resolution,
            study,
            rerun,
            collect,
            physics,
            slurm,
        } => {
            if slurm.slurm && !collect {
                let levels = levels_of(resolution, study);
                if !submit_levels(&root, &out, &levels, physics, rerun, &slurm)? {
                    println!(
                        "follow with `remus job status <out>/<level>/{}`; build the file with --collect",
                        physics.name()
                    );
                    return Ok(());
                }
            }
            // After a Slurm array the jobs are done: the local pass only collects them (and
            // writes their summaries); --rerun was the submission's.
            let rerun = rerun && !slurm.slurm;
            added_mass(&root, &out, resolution, study, rerun, collect, physics)?;
        }
        Command::Job { command } => match command {
            jobs::cli::JobCommand::Status { campaign } => {
                print!("{}", jobs::status_table(&campaign)?)
            }
            jobs::cli::JobCommand::Run {
                campaign,
                index,
                threads,
            } => {
                let c = jobs::Campaign::load(&campaign)?;
                if c.kind != addmass::matrix::JOB_KIND {
                    anyhow::bail!(
                        "{}: campaign kind `{}`; remus runs `{}`",
                        campaign.display(),
                        c.kind,
                        addmass::matrix::JOB_KIND
                    );
                }
                let o = jobs::cli::run_indexed(
                    &campaign,
                    index,
                    threads,
                    &addmass::matrix::oscillate_worker,
                )?;
                println!("job {index} of {}: {o:?}", campaign.display());
            }
        },
        Command::Trajectories {
            added_mass,
            img,
            update_docs,
        } => {
            let img = img.unwrap_or_else(|| docs(update_docs).1);
            trajectories(&root, &out, added_mass, &img)?;
        }
        Command::GridAddedMass {
            level,
            cells_per_length,
            mode,
            fins_only,
            far_field,
            max_memory_gib,
        } => {
            let m = parse_mode(&mode)?;
            let cpl = cells_per_length.unwrap_or(level.cells_per_length());
            for fins in [true, false].into_iter().filter(|f| *f || !fins_only) {
                // Inviscid: the grid's own M_A does not depend on the fluid, but the case's
                // CFL check does on the step, which this solve does not take.
                let m_case = modes::level_case(
                    &modes::config_path(&root),
                    cpl,
                    Physics::Inviscid,
                    Variation::default(),
                )?;
                let mut case = m_case.mode_case(m).map_err(|e| anyhow::anyhow!("{e}"))?;
                case.grid.symmetry = modes::SYMMETRY.grid_mirrors(m);
                case.body = flow::Shape::remus100(fins);
                if let Some(r) = far_field {
                    case.grid.far_field = r;
                }
                let setup = case.resolve().map_err(|e| anyhow::anyhow!("{e}"))?;
                // Refuse what the memory cannot hold before flow allocates anything.
                let limits = addmass::limits::Limits::default().with(max_memory_gib, None, None);
                addmass::limits::check_memory(
                    &addmass::limits::estimate_grid(&setup.grid, setup.pivot),
                    &limits,
                )
                .map_err(|e| anyhow::anyhow!("{} {cpl} cells/L: {e}", modes::mode_name(m)))?;
                let t0 = std::time::Instant::now();
                let mut sim = flow::Simulation::new(addmass::cfd::flow_config(&case, &setup))
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                let ma = sim.added_mass().map_err(|e| anyhow::anyhow!("{e}"))?;
                let i = m.index();
                println!(
                    "{} {:.2} cells/L, far field {} m, {}: {} cells, h = {:.4} m: grid's own M_A[{m:?}][{m:?}] = {:.4}; column: {:?} ({:.0} s)",
                    modes::mode_name(m),
                    cpl,
                    case.grid.far_field,
                    if fins { "hull + fins" } else { "hull only" },
                    sim.cells(),
                    setup.grid.h,
                    ma[i][i],
                    (0..6).map(|r| ma[r][i]).collect::<Vec<_>>(),
                    t0.elapsed().as_secs_f64()
                );
            }
        }
        Command::Report {
            doc,
            update_docs,
            physics,
        } => {
            let (default_doc, img) = docs(update_docs);
            let comps = trajectories(&root, &out, None, &img)?;
            report(&out, &doc.unwrap_or(default_doc), &img, physics, &comps)?;
        }
        Command::All {
            resolution,
            update_configs,
            update_docs,
            physics,
        } => {
            for line in remus::geometry::report_lines() {
                println!("{line}");
            }
            let file = added_mass(&root, &out, resolution, true, false, false, physics)?;
            let copy = if update_configs {
                root.join("configs/remus100-added-mass.ron")
            } else {
                out.join("remus100-added-mass.ron")
            };
            file.save(&copy)?;
            println!(
                "copied to {}{}",
                copy.display(),
                if update_configs {
                    " (the file configs/remus100-cfd.ron names)"
                } else {
                    " (--update-configs puts it where configs/remus100-cfd.ron looks)"
                }
            );
            let (doc, img) = docs(update_docs);
            let comps = trajectories(&root, &out, None, &img)?;
            report(&out, &doc, &img, physics, &comps)?;
        }
    }
    Ok(())
}
