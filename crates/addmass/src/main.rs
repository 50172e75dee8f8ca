//! `addmass`: added mass from a free oscillation on a virtual spring (thesis §3.2).
//!
//! Exit status: 0 done; 1 input refused (bad case file or flag, a resource limit, an output
//! folder in use or holding an interrupted run); 2 stopped early: the run diverged (its history
//! is kept in `<out>.diverged/`); 3 interrupted by SIGINT or SIGTERM (checkpoint and history in
//! `<out>.unfinished/`, continue with `--resume`); 4 any other failure (I/O, solver). A second
//! SIGINT while the first is being handled ends the process at once with 130.

use addmass::case::{Case, Setup, Shape};
use addmass::limits::{self, Limits};
use addmass::matrix::{MatrixCase, MatrixRun};
use addmass::{reference, run_case, studies, CaseRun, Solver, Stopped};
use amfile::AddedMassFile;
use amfile::Dof;
use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Exit codes (see the module documentation and docs/addmass.md).
mod exit {
    pub const INPUT: u8 = 1;
    pub const DIVERGED: u8 = 2;
    pub const INTERRUPTED: u8 = 3;
    pub const FAILED: u8 = 4;
    /// A second SIGINT/SIGTERM: ended without a checkpoint.
    pub const FORCED: i32 = 130;
}

#[derive(Parser)]
#[command(
    name = "addmass",
    version,
    about = "Added mass from the free oscillation of a body on a virtual spring (thesis §3.2)",
    after_help = "Exit status: 0 done, 1 input refused, 2 diverged (history kept in <out>.diverged), 3 interrupted (resume with --resume), 4 other failure."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// How a study's campaign of runs goes: the flags the grid and time-step studies share.
#[derive(Args, Clone, Debug)]
struct StudyArgs {
    /// Discard interrupted runs in the way and start them over.
    #[arg(long)]
    restart: bool,
    /// Recompute finished jobs.
    #[arg(long)]
    rerun: bool,
    /// Run nothing: build the table from the finished jobs.
    #[arg(long, conflicts_with = "slurm")]
    collect: bool,
    #[command(flatten)]
    limits: LimitArgs,
    #[command(flatten)]
    slurm: jobs::cli::SlurmArgs,
}

impl StudyArgs {
    /// The options of each of the study's runs, into `out`.
    fn case_run(&self, out: &Path) -> anyhow::Result<CaseRun> {
        Ok(CaseRun {
            restart: self.restart,
            progress: true,
            limits: self.limits.limits()?,
            interrupt: interrupt_flag(),
            ..CaseRun::new(out, Solver::Cfd)
        })
    }

    /// Where and how the jobs run.
    fn study_run(&self) -> anyhow::Result<studies::StudyRun> {
        study_run(&self.slurm, self.rerun, self.collect)
    }
}

/// Resource limits, checked before anything is allocated.
#[derive(Args, Clone, Debug, Default)]
struct LimitArgs {
    /// Memory a run may plan for [GiB] (default: 80 % of this machine's).
    #[arg(long, value_name = "GIB")]
    max_memory_gib: Option<f64>,
    /// Time steps (= history rows) a run may take (default 10 000 000).
    #[arg(long, value_name = "N")]
    max_steps: Option<u64>,
    /// Cells × steps a run may take (default 1e12, about a week on 2 cores).
    #[arg(long, value_name = "N")]
    max_cell_steps: Option<f64>,
}

impl LimitArgs {
    fn limits(&self) -> anyhow::Result<Limits> {
        for (flag, v) in [
            ("--max-memory-gib", self.max_memory_gib),
            ("--max-cell-steps", self.max_cell_steps),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return Err(
                        InputError(format!("{flag}: must be finite and > 0, got {v}")).into(),
                    );
                }
            }
        }
        Ok(Limits::default().with(self.max_memory_gib, self.max_steps, self.max_cell_steps))
    }
}

#[derive(Subcommand)]
enum Command {
    /// Run a free oscillation and extract the added mass.
    Oscillate {
        /// Case file (RON, see docs/addmass.md), e.g. configs/sphere.ron.
        case: PathBuf,
        /// Results folder (default out/<case name>). The run writes into <out>.unfinished/ and
        /// moves it into place when it completes.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue the interrupted run in <out>.unfinished/ from its checkpoint (the case file
        /// must be the one it was started with).
        #[arg(long, conflicts_with = "restart")]
        resume: bool,
        /// Discard an interrupted run in <out>.unfinished/ and start over.
        #[arg(long)]
        restart: bool,
        /// Keep the last checkpoint in the results folder (removed by default).
        #[arg(long)]
        keep_checkpoint: bool,
        /// Checkpoint every N steps (default: a tenth of the run, at least 50).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        checkpoint_every: Option<u64>,
        /// Write the flow field every N steps and at the end (<out>/fields/step-<n>.vtr, VTK
        /// XML for ParaView).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        vtk_every: Option<u64>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Periods for several time steps (thesis Tables 3.1/3.2).
    TimestepStudy {
        /// Case file (RON).
        case: PathBuf,
        /// Steps per vacuum period, comma separated.
        #[arg(long, value_delimiter = ',', default_values_t = vec![10.0, 20.0, 52.0, 104.0, 208.0])]
        steps: Vec<f64>,
        /// Study folder (default out/<case name>-timestep-study): one run per step in dt<N>/
        /// and the table timestep-study.md.
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// Three resolutions, Richardson extrapolation and grid convergence index.
    GridStudy {
        /// Case file (RON); its own grid is the coarsest of the three.
        case: PathBuf,
        /// Refinement ratio between consecutive grids (the case's own grid is the coarsest).
        #[arg(long, default_value_t = std::f64::consts::SQRT_2)]
        ratio: f64,
        /// Study folder (default out/<case name>-grid-study): runs grid0..2/ and grid-study.md.
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        study: StudyArgs,
    },
    /// The grid's own added mass (one Poisson solve per grid, no time stepping) at several
    /// resolutions: how the discretisation converges, cheaply.
    GridMass {
        /// Case file (RON); its body, mode and domain are used, its resolution replaced.
        case: PathBuf,
        /// Cells per body length, comma separated.
        #[arg(long, value_delimiter = ',', default_values_t = vec![8.0, 12.0, 16.0, 24.0, 32.0])]
        cells: Vec<f64>,
        #[command(flatten)]
        limits: LimitArgs,
        /// The whole 6×6 matrix of the case's own grid (six Poisson solves on the full domain),
        /// beside the oscillation matrix of `addmass matrix` where it has been run.
        #[arg(long)]
        matrix: bool,
    },
    /// The full 6×6 M_A by oscillation: one job per mode the body's symmetry needs
    /// (<out>/<mode>/case.ron + results), run in parallel, finished jobs kept; the matrix
    /// about the reference point goes to <out>/added-mass.ron (the file sim6dof reads).
    Matrix {
        /// Matrix case file (RON `Matrix(…)`).
        case: PathBuf,
        /// Output folder (default out/<case>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Jobs at once (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// rayon threads per job (default: cores / jobs).
        #[arg(long)]
        threads_per_job: Option<usize>,
        /// Recompute finished jobs (and replace results of a changed case).
        #[arg(long)]
        rerun: bool,
        /// Run nothing: assemble the finished jobs (refused, naming them, where any is not
        /// done or its result is not of its case).
        #[arg(long, conflicts_with_all = ["slurm", "status"])]
        collect: bool,
        /// Run nothing: print the state of every job (as `addmass job status <out>`).
        #[arg(long, conflicts_with = "slurm")]
        status: bool,
        #[command(flatten)]
        slurm: jobs::cli::SlurmArgs,
    },
    /// One job of a campaign (what each Slurm array task runs), or a campaign's state.
    Job {
        #[command(subcommand)]
        command: jobs::cli::JobCommand,
    },
    /// Volume, displaced mass, wetted area, centroid, bounding box, mesh statistics, cells per
    /// length and cut cells of a case's body (oscillation or matrix case); the mask as VTK and
    /// the body as STL on request.
    Geometry {
        case: PathBuf,
        /// Write the body as binary STL (closed shells; a union as its parts' shells).
        #[arg(long)]
        stl: Option<PathBuf>,
        /// Spacing of the STL's vertices along the surface [m] (default: body length / 200).
        #[arg(long)]
        stl_h: Option<f64>,
        /// Write the grid with the mask (face apertures β) as VTK for ParaView.
        #[arg(long)]
        vtk: Option<PathBuf>,
    },
    /// Reference added mass: of the thesis's bodies (`sphere`, `cube`, `ellipsoid`), of a shape
    /// (RON, e.g. "Sphere(radius: 0.5)") or of a case file's body and mode.
    Reference {
        /// `sphere`, `cube`, `ellipsoid`, a shape in RON, or a case file.
        shape_or_case: String,
        /// Fluid density for a bare shape [kg/m³].
        #[arg(long, default_value_t = 1000.0)]
        rho: f64,
    },
}

/// A bad command-line value (exit 1).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct InputError(String);

fn load(path: &Path) -> anyhow::Result<(Case, Setup)> {
    Ok(Case::load(path)?)
}

/// Whether a case file is a matrix case (`Matrix(…)`) rather than an oscillation case.
fn is_matrix_case(path: &Path) -> bool {
    std::fs::read_to_string(path).is_ok_and(|t| {
        t.lines()
            .map(str::trim_start)
            .find(|l| !l.is_empty() && !l.starts_with("//") && !l.starts_with("#!"))
            .is_some_and(|l| l.starts_with("Matrix"))
    })
}

/// An oscillation case from either kind of file: a matrix case gives its first mode's.
fn load_any(path: &Path) -> anyhow::Result<(Case, addmass::case::Setup, Option<MatrixCase>)> {
    if is_matrix_case(path) {
        let m = MatrixCase::load(path).map_err(|e| anyhow::anyhow!("{e}"))?;
        let mode = m.symmetry.modes_to_run()[0];
        let c = m
            .mode_case(mode)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        let s = c
            .resolve()
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        Ok((c, s, Some(m)))
    } else {
        let (c, s) = load(path)?;
        Ok((c, s, None))
    }
}

fn grid_matrix(case: &Path) -> anyhow::Result<()> {
    let (mut c, _, m) = load_any(case)?;
    c.grid.symmetry = [false; 3];
    let setup = c
        .resolve()
        .map_err(|e| anyhow::anyhow!("{}: {e}", case.display()))?;
    let t0 = std::time::Instant::now();
    let mut sim = flow::Simulation::new(addmass::cfd::flow_config(&c, &setup))
        .map_err(|e| anyhow::anyhow!("{}: {e}", case.display()))?;
    let ma = sim.added_mass().map_err(|e| anyhow::anyhow!("{e}"))?;
    let to = m
        .as_ref()
        .and_then(|m| m.reference_point)
        .unwrap_or([0.0; 3]);
    let ma = amfile::move_reference_point(&ma, c.pivot, to);
    println!(
        "grid's own M_A (−ρ gᵀL⁻¹g, six Poisson solves) about {to:?}: h = {:.5} m, {} cells (whole domain), {:.1} s",
        setup.grid.h,
        sim.cells(),
        t0.elapsed().as_secs_f64()
    );
    let osc = m.as_ref().and_then(|m| {
        AddedMassFile::load(&Path::new("out").join(m.name()).join("added-mass.ron")).ok()
    });
    println!("| | u | v | w | p | q | r |\n|---|---|---|---|---|---|---|");
    let osc_m = osc.as_ref().map(|f| f.matrix());
    for (r, row) in ma.iter().enumerate() {
        let mut line = format!("| {} |", Dof::ALL[r].force_letter());
        for (col, v) in row.iter().enumerate() {
            line += &match &osc_m {
                Some(f) => format!(" {v:.5} (osc. {:.5}) |", f[r][col]),
                None => format!(" {v:.5} |"),
            };
        }
        println!("{line}");
    }
    if osc.is_some() {
        println!("(osc.: out/<case>/added-mass.ron from `addmass matrix`)");
    }
    Ok(())
}

fn print_reference(shape: &Shape, rho: f64, modes: &[Dof]) {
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

/// The thesis's bodies by name (`addmass reference sphere`).
fn shorthand(word: &str) -> Option<(Shape, &'static str)> {
    match word.trim().to_ascii_lowercase().as_str() {
        "sphere" => Some((
            Shape::Sphere { radius: 0.31 },
            "the thesis's sphere, R = 0.31 m (configs/sphere.ron)",
        )),
        "cube" => Some((
            Shape::Cuboid { size: [0.1; 3] },
            "the thesis's cube, a = 0.1 m (configs/cube.ron)",
        )),
        "ellipsoid" | "spheroid" => Some((
            Shape::Ellipsoid {
                semi_axes: [0.665, 0.0955, 0.0955],
            },
            "the thesis's spheroid, L = 1.33 m, D = 0.191 m (configs/ellipsoid.ron)",
        )),
        _ => None,
    }
}

/// Stop after the current step on SIGINT or SIGTERM; a second one ends the process at once.
fn interrupt_flag() -> Option<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_conditional_shutdown(sig, exit::FORCED, flag.clone()).ok()?;
        signal_hook::flag::register(sig, flag.clone()).ok()?;
    }
    Some(flag)
}

fn real_main(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Oscillate {
            case,
            out,
            resume,
            restart,
            keep_checkpoint,
            checkpoint_every,
            vtk_every,
            limits,
        } => {
            let (c, setup) = load(&case)?;
            let out = out.unwrap_or_else(|| addmass::default_out_dir(&c));
            let opts = CaseRun {
                resume,
                restart,
                progress: true,
                print_summary: true,
                keep_checkpoint,
                checkpoint_every,
                vtk_every,
                limits: limits.limits()?,
                interrupt: interrupt_flag(),
                ..CaseRun::new(out.clone(), Solver::Cfd)
            };
            match run_case(&c, &setup, &opts) {
                Ok(o) => println!("  results in {}", o.out_dir.display()),
                Err(e) => {
                    if let Some(Stopped::Interrupted {
                        checkpoint_written: true,
                        ..
                    }) = e.downcast_ref::<Stopped>()
                    {
                        eprintln!(
                            "resume with: addmass oscillate {} --out {} --resume",
                            case.display(),
                            out.display()
                        );
                    }
                    return Err(e);
                }
            }
        }
        Command::TimestepStudy {
            case,
            steps,
            out,
            study,
        } => {
            let (c, _) = load(&case)?;
            let out = out.unwrap_or_else(|| study_dir(&c, "timestep-study"));
            let base = study.case_run(&out)?;
            let Some(rows) = studies::timestep_study(&c, &steps, &out, &base, &study.study_run()?)?
            else {
                println!(
                    "follow with `addmass job status {}`; build the table with --collect",
                    out.display()
                );
                return Ok(());
            };
            let table = studies::timestep_table(&rows);
            print!("{table}");
            casefile::write_atomic(&out.join("timestep-study.md"), table.as_bytes())?;
        }
        Command::GridStudy {
            case,
            ratio,
            out,
            study,
        } => {
            let (c, _) = load(&case)?;
            if !(ratio.is_finite() && ratio > 1.0) {
                return Err(InputError(format!("--ratio: must be > 1, got {ratio}")).into());
            }
            let out = out.unwrap_or_else(|| study_dir(&c, "grid-study"));
            let base = study.case_run(&out)?;
            let Some((rows, r)) = studies::grid_study(&c, ratio, &out, &base, &study.study_run()?)?
            else {
                println!(
                    "follow with `addmass job status {}`; build the table with --collect",
                    out.display()
                );
                return Ok(());
            };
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
        Command::Matrix {
            case,
            out,
            jobs,
            threads_per_job,
            rerun,
            collect,
            status,
            slurm,
        } => {
            let m = MatrixCase::load(&case).map_err(|e| anyhow::anyhow!("{e}"))?;
            let out = out.unwrap_or_else(|| Path::new("out").join(m.name()));
            if status {
                print!("{}", jobs::status_table(&out)?);
                return Ok(());
            }
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            let n_modes = m.symmetry.modes_to_run().len();
            let jobs = jobs.unwrap_or(cores.min(n_modes)).max(1);
            let threads = threads_per_job.unwrap_or((cores / jobs).max(1));
            let t0 = std::time::Instant::now();
            if slurm.slurm {
                // Each array task runs one job; threads come from --cpus-per-task (the task's
                // CPUs), else the estimate (1 per job unless --threads-per-job).
                let threads = threads_per_job.unwrap_or(1);
                let exe = std::env::current_exe()?;
                let command = vec![exe.to_string_lossy().into_owned()];
                match addmass::matrix::submit(&m, &out, rerun, threads, &slurm.options(), &command)?
                {
                    None => eprintln!("{}: every job is done; nothing submitted", out.display()),
                    Some(sub) => {
                        eprintln!(
                            "submitted Slurm job {} (array tasks {:?}, script {})",
                            sub.job_id,
                            sub.indices,
                            sub.script.display()
                        );
                        if !slurm.wait {
                            println!(
                                "follow with `addmass matrix {} --out {} --status`; assemble with --collect",
                                case.display(),
                                out.display()
                            );
                            return Ok(());
                        }
                        jobs::slurm::wait(&sub.job_id, std::time::Duration::from_secs(2))?;
                    }
                }
            }
            let (a, file) = addmass::matrix::run(
                &m,
                &out,
                &MatrixRun {
                    jobs,
                    threads_per_job: threads,
                    rerun,
                    // After a Slurm array: assemble what its tasks left.
                    collect: collect || slurm.slurm,
                    only: None,
                },
                &|s: &str| eprintln!("{s}"),
            )?
            .ok_or_else(|| anyhow::anyhow!("no matrix assembled"))?;
            let about = if m.pivot == [0.0; 3] {
                "body origin".to_string()
            } else {
                format!("pivot {:?}", m.pivot)
            };
            let mut text = addmass::matrix::table(&a, &about);
            if file.reference_point != m.pivot {
                text += &format!(
                    "\nThe file holds it moved to the reference point {:?} (rigid-body transform).\n",
                    file.reference_point
                );
            }
            text += &format!(
                "\n{} modes ({:?}), {} jobs × {} threads, wall time {:.0} s\n",
                n_modes,
                m.symmetry.modes_to_run(),
                jobs,
                threads,
                t0.elapsed().as_secs_f64()
            );
            print!("{text}");
            casefile::write_atomic(&out.join("matrix.md"), text.as_bytes())?;
            println!("wrote {}", out.join("added-mass.ron").display());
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
                let rules = studies::rules_of_kind(&c.kind).ok_or_else(|| {
                    InputError(format!(
                        "{}: campaign kind `{}`; addmass runs `{}` and `{}`",
                        campaign.display(),
                        c.kind,
                        addmass::matrix::JOB_KIND,
                        studies::TIMESTEP_KIND
                    ))
                })?;
                let worker = |ctx: &jobs::JobContext| addmass::matrix::oscillate_job(ctx, &rules);
                let o = jobs::cli::run_indexed(&campaign, index, threads, &worker)?;
                println!("job {index} of {}: {o:?}", campaign.display());
            }
        },
        Command::Geometry {
            case,
            stl,
            stl_h,
            vtk,
        } => {
            let (c, setup, _) = load_any(&case)?;
            print!("{}", addmass::geometry::report(&c, &setup, vtk.as_deref())?);
            if let Some(path) = stl {
                let h = stl_h.unwrap_or(setup.body_length / 200.0);
                let n = addmass::geometry::write_stl(&c.body, h, &path)?;
                println!(
                    "STL: {n} triangles at h = {h:.4} m (closed shells) written to {}",
                    path.display()
                );
            }
        }
        Command::GridMass {
            case, matrix: true, ..
        } => grid_matrix(&case)?,
        Command::GridMass {
            case,
            cells,
            limits,
            ..
        } => {
            let (c, _) = load(&case)?;
            let limits = limits.limits()?;
            let reference = reference::reference(&c.body, c.mode, c.fluid.rho);
            println!("| cells/L | h [m] | cells | grid M_A | vs reference | setup [s] |\n|---|---|---|---|---|---|");
            for n in cells {
                let mut c2 = c.clone();
                c2.grid.resolution = addmass::case::Resolution::CellsPerLength(n);
                let setup = c2.resolve().map_err(|e| e.in_file(&case))?;
                limits::check_memory(&limits::estimate_grid(&setup.grid, setup.pivot), &limits)?;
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
                if let Some(reference::KnownBody::Sphere { radius }) = reference::classify(&c.body)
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
                casefile::require_positive("--rho", rho).map_err(|e| InputError(e.to_string()))?;
                let shape: Shape = match shorthand(&shape_or_case) {
                    Some((s, what)) => {
                        println!("{what}:");
                        s
                    }
                    None => casefile::parse(&shape_or_case, Path::new("<shape>")).map_err(|e| {
                        InputError(format!(
                            "{e}\n  (give `sphere`, `cube` or `ellipsoid`, a shape such as \"Sphere(radius: 0.5)\" or \"Cuboid(size: (0.1, 0.1, 0.1))\", or a case file that exists)"
                        ))
                    })?,
                };
                shape.validate().map_err(|e| {
                    InputError(format!("<shape>: field `{}`: {}", e.field, e.message))
                })?;
                print_reference(&shape, rho, &Dof::ALL);
            }
        }
    }
    Ok(())
}

/// Where a study's jobs run, from its command line.
fn study_run(
    slurm: &jobs::cli::SlurmArgs,
    rerun: bool,
    collect: bool,
) -> anyhow::Result<studies::StudyRun> {
    let slurm = if slurm.slurm {
        let exe = std::env::current_exe()?;
        Some((
            slurm.options(),
            vec![exe.to_string_lossy().into_owned()],
            slurm.wait,
        ))
    } else {
        None
    };
    Ok(studies::StudyRun {
        slurm,
        rerun,
        collect,
    })
}

/// Default folder of a study: beside the case's own results, not inside them (a completed
/// `oscillate` run replaces out/<name> whole).
fn study_dir(case: &Case, what: &str) -> PathBuf {
    Path::new("out").join(format!("{}-{what}", case.name()))
}

/// The exit status an error stands for.
fn exit_code(e: &anyhow::Error) -> u8 {
    if let Some(s) = e.chain().find_map(|c| c.downcast_ref::<Stopped>()) {
        return match s {
            Stopped::Diverged { .. } => exit::DIVERGED,
            Stopped::Interrupted { .. } => exit::INTERRUPTED,
        };
    }
    let refused = e.chain().any(|c| {
        c.is::<casefile::CaseError>()
            || c.is::<casefile::FieldError>()
            || c.is::<limits::LimitError>()
            || c.is::<InputError>()
            || c.is::<addmass::checkpoint::CheckpointError>()
            || matches!(
                c.downcast_ref::<addmass::output_dir::OutputError>(),
                Some(o) if !matches!(o, addmass::output_dir::OutputError::Io { .. })
            )
    });
    if refused {
        exit::INPUT
    } else {
        exit::FAILED
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            // Help and version are not errors; every usage error is refused input (1), not
            // clap's 2, which here means "diverged".
            return if e.use_stderr() {
                ExitCode::from(exit::INPUT)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match real_main(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_code(&e))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_map_to_distinct_exit_codes() {
        let diverged: anyhow::Error = Stopped::Diverged {
            name: "c".into(),
            message: "blew up".into(),
            kept: "out/c.diverged".into(),
        }
        .into();
        assert_eq!(exit_code(&diverged), 2);
        let interrupted: anyhow::Error = Stopped::Interrupted {
            name: "c".into(),
            step: 3,
            t: 0.1,
            work: "out/c.unfinished".into(),
            checkpoint_written: true,
        }
        .into();
        assert_eq!(exit_code(&interrupted), 3);
        let limit: anyhow::Error = anyhow::Error::new(limits::LimitError {
            what: "memory".into(),
            estimate: "1 PiB".into(),
            limit: "19 GiB".into(),
            flag: "--max-memory-gib",
        })
        .context("c: refused");
        assert_eq!(exit_code(&limit), 1);
        let io: anyhow::Error = std::io::Error::other("disk").into();
        assert_eq!(exit_code(&io), 4);
        assert_eq!(exit_code(&anyhow::Error::new(InputError("x".into()))), 1);
    }

    #[test]
    fn thesis_bodies_by_name() {
        assert_eq!(
            shorthand("Sphere").map(|s| s.0),
            Some(Shape::Sphere { radius: 0.31 })
        );
        assert!(shorthand("cube").is_some() && shorthand("ellipsoid").is_some());
        assert!(shorthand("torus").is_none());
    }
}
