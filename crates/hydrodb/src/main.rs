//! `hydrodb`: steady tows for the static hydrodynamic database.
//!
//! Exit status: 0 done; 1 input refused (bad case file or flag, an output folder in use or
//! holding an interrupted run); 2 the flow diverged (its history is kept in
//! `<out>.diverged/`); 3 interrupted by SIGINT or SIGTERM (checkpoint in `<out>.unfinished/`,
//! continue with `--resume`); 4 any other failure. A second SIGINT ends the process at once
//! with 130.

use clap::{Args, Parser, Subcommand};
use hydrodb::{run_tow, Stopped, TowCase, TowRun};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

mod exit {
    pub const INPUT: u8 = 1;
    pub const DIVERGED: u8 = 2;
    pub const INTERRUPTED: u8 = 3;
    pub const FAILED: u8 = 4;
    pub const FORCED: i32 = 130;
}

#[derive(Parser)]
#[command(
    name = "hydrodb",
    version,
    about = "Steady tows of a hull in the flow solver: forces and moments for the hydrodynamic database",
    after_help = "Exit status: 0 done, 1 input refused, 2 diverged (history kept in <out>.diverged), 3 interrupted (resume with --resume), 4 other failure."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// How a tow runs: the flags `tow` and `drift` share.
#[derive(Args, Clone, Debug)]
struct RunArgs {
    /// Checkpoint every this many body lengths of travel.
    #[arg(long, default_value_t = 0.5)]
    checkpoint_every: f64,
    /// rayon threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Also write the final flow field (velocity, pressure, face aperture β and, where the
    /// case has one, the eddy viscosity at the cells) to field.vtr in the output folder, for
    /// ParaView (about 50 bytes per cell), and the wall-model columns (position, matching
    /// height, area, slip, wall stress, y⁺) to wall.csv.
    #[arg(long)]
    field: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Tow the body at constant speed, α and β until the force coefficients settle; write
    /// history.csv (streamed), force_history.png/svg, summary.txt and results.ron to --out.
    Tow {
        case: PathBuf,
        /// Output folder (default out/<case name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Continue the interrupted run in <out>.unfinished/ from its checkpoint.
        #[arg(long, conflicts_with = "restart")]
        resume: bool,
        /// Discard an interrupted run in <out>.unfinished/ and start over.
        #[arg(long)]
        restart: bool,
        /// Drift angle β [deg], replacing the case's.
        #[arg(long, allow_hyphen_values = true)]
        beta: Option<f64>,
        /// Angle of attack α [deg], replacing the case's.
        #[arg(long, allow_hyphen_values = true)]
        alpha: Option<f64>,
        #[command(flatten)]
        run: RunArgs,
        /// Stop as if interrupted after this many steps (tests of --resume).
        #[arg(long, hide = true)]
        interrupt_after: Option<u64>,
    },
    /// Tow the case at each drift angle (one folder per point under --out, finished points
    /// reused), then write drift.csv and drift.png/svg against the reference derivatives.
    Drift {
        case: PathBuf,
        /// Drift angles β [deg], comma-separated.
        #[arg(
            long,
            value_delimiter = ',',
            allow_hyphen_values = true,
            required = true
        )]
        beta: Vec<f64>,
        /// Output folder (default out/<case name>-drift).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Recompute finished points.
        #[arg(long)]
        rerun: bool,
        /// Discard interrupted points in the way and start them over.
        #[arg(long)]
        restart: bool,
        /// Reference static derivatives Y_v',N_v' drawn as lines (e.g. Roddy's bare SUBOFF:
        /// -0.005948,-0.012795).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        reference: Option<Vec<f64>>,
        #[command(flatten)]
        run: RunArgs,
    },
    /// The drift table and plot (drift.csv, drift.png/svg) of finished tows, from their
    /// folders' results.ron.
    Collect {
        /// Finished tow folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
        /// Plot title.
        #[arg(long, default_value = "tows")]
        title: String,
        /// Reference static derivatives Y_v',N_v' drawn as lines.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        reference: Option<Vec<f64>>,
        /// Another code's points (CSV: beta_deg,x_prime,y_prime,n_prime in these axes).
        #[arg(long)]
        peer: Option<PathBuf>,
        /// Legend label of the peer's points.
        #[arg(long, default_value = "peer")]
        peer_label: String,
    },
    /// Plot the load along the hull of finished tows (their sections.csv) side by side:
    /// axial and side force per unit length, and the side force summed from the stern.
    Sections {
        /// sections.csv files, or the tow folders holding them.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Legend labels, comma-separated, one per input (default: the folder names).
        #[arg(long, value_delimiter = ',')]
        labels: Option<Vec<String>>,
        /// Output stem: writes <out>.png and <out>.svg.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Plot title.
        #[arg(long, default_value = "load along the hull")]
        title: String,
        /// Also print the load on the stretches of x between these edges [m], ascending,
        /// comma-separated (slices that straddle an edge split by length), e.g.
        /// `--stretches=-2.0,-1.6,-1.1,1.0`.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        stretches: Option<Vec<f64>>,
    },
    /// Redraw force_history.png/svg of a finished or interrupted tow from its history.csv.
    Replot {
        case: PathBuf,
        /// The tow's folder (holding history.csv).
        dir: PathBuf,
        #[arg(long, allow_hyphen_values = true)]
        beta: Option<f64>,
        #[arg(long, allow_hyphen_values = true)]
        alpha: Option<f64>,
    },
    /// Check a tow case and print its grid, time step, Reynolds number and warnings; run
    /// nothing.
    Check {
        case: PathBuf,
        /// Drift angle β [deg], replacing the case's (as `tow --beta`)
        #[arg(long, allow_hyphen_values = true)]
        beta: Option<f64>,
        /// Angle of attack α [deg], replacing the case's (as `tow --alpha`)
        #[arg(long, allow_hyphen_values = true)]
        alpha: Option<f64>,
    },
}

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct InputError(String);

fn interrupt_flag() -> Option<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_conditional_shutdown(sig, exit::FORCED, flag.clone()).ok()?;
        signal_hook::flag::register(sig, flag.clone()).ok()?;
    }
    Some(flag)
}

fn load(
    path: &std::path::Path,
    alpha: Option<f64>,
    beta: Option<f64>,
) -> anyhow::Result<(TowCase, hydrodb::TowSetup)> {
    let (mut case, mut setup) = TowCase::load(path)?;
    if alpha.is_some() || beta.is_some() {
        if let Some(a) = alpha {
            case.alpha_deg = a;
        }
        if let Some(b) = beta {
            case.beta_deg = b;
        }
        // The mirror planes the new angles break go, and the run's name says the angles.
        if case.beta_deg != 0.0 {
            case.grid.symmetry[1] = false;
        }
        if case.alpha_deg != 0.0 {
            case.grid.symmetry[2] = false;
        }
        case.name = Some(format!(
            "{}-a{}-b{}",
            case.name(),
            case.alpha_deg,
            case.beta_deg
        ));
        setup = case
            .resolve()
            .map_err(|e| InputError(format!("{}: {e}", path.display())))?;
    }
    Ok((case, setup))
}

impl RunArgs {
    /// A positive checkpoint interval, and the thread count (the global pool, built once).
    fn check(&self) -> anyhow::Result<()> {
        let every = self.checkpoint_every;
        if !(every > 0.0 && every.is_finite()) {
            return Err(InputError(format!(
                "--checkpoint-every {every}: must be a positive number of body lengths"
            ))
            .into());
        }
        if let Some(n) = self.threads {
            if n == 0 {
                return Err(InputError("--threads 0: at least 1".into()).into());
            }
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build_global()?;
        }
        Ok(())
    }
}

/// `--reference Y_v',N_v'`: two finite numbers.
fn reference_pair(r: Option<&[f64]>) -> anyhow::Result<Option<(f64, f64)>> {
    match r {
        None => Ok(None),
        Some([yv, nv]) if yv.is_finite() && nv.is_finite() => Ok(Some((*yv, *nv))),
        Some(r) => {
            Err(InputError(format!("--reference {r:?}: two finite numbers Y_v',N_v'")).into())
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Check { case, beta, alpha } => {
            let (case, setup) = load(&case, alpha, beta)?;
            let g = &setup.flow.grid;
            let e = addmass::limits::estimate_grid(g, setup.flow.pivot);
            println!(
                "{}: V = {} m/s, α = {}°, β = {}°, Re = {:.4e} on L = {} m",
                case.name(),
                setup.speed,
                case.alpha_deg,
                case.beta_deg,
                setup.reynolds,
                setup.reference_length
            );
            println!(
                "  grid: h = {:.4} m, uniform box ±{:?} m, far field {} m, {:.0} × {:.0} × {:.0} = {:.0} cells (≈ {:.2} GiB)",
                g.h,
                g.uniform_half_size,
                g.far_field,
                e.cells_per_axis[0],
                e.cells_per_axis[1],
                e.cells_per_axis[2],
                e.cells,
                e.memory_bytes / 1024f64.powi(3)
            );
            println!(
                "  Δt ≤ {:.4e} s (cfl {}), travel {:.1}–{:.1} L, window {:.2} L, tolerance {:.1e}; ≤ {} steps",
                setup.dt_max,
                setup.cfl,
                setup.min_travel / setup.reference_length,
                setup.max_travel / setup.reference_length,
                setup.window / setup.reference_length,
                setup.tolerance,
                setup.max_steps()
            );
            println!(
                "  reference area {:.5} m² ({})",
                setup.reference_area, setup.area_source
            );
            for w in hydrodb::coefficients::validity_warnings(&case, &setup, g.h) {
                println!("  warning: {w}");
            }
            Ok(())
        }
        Command::Sections {
            inputs,
            labels,
            out,
            title,
            stretches,
        } => {
            if out.is_none() && stretches.is_none() {
                return Err(InputError(
                    "sections: nothing to do; give --out (the plot) or --stretches (the table)"
                        .into(),
                )
                .into());
            }
            if let Some(e) = &stretches {
                if e.is_empty()
                    || e.iter().any(|x| !x.is_finite())
                    || e.windows(2).any(|w| w[1] <= w[0])
                {
                    return Err(InputError(format!(
                        "--stretches: {e:?}: finite edges in ascending order expected"
                    ))
                    .into());
                }
            }
            if let Some(l) = &labels {
                if l.len() != inputs.len() {
                    return Err(InputError(format!(
                        "--labels: {} labels for {} inputs",
                        l.len(),
                        inputs.len()
                    ))
                    .into());
                }
            }
            let mut runs = Vec::new();
            for (k, input) in inputs.iter().enumerate() {
                let file = if input.is_dir() {
                    input.join(hydrodb::sections::SECTIONS_FILE)
                } else {
                    input.clone()
                };
                let label = match &labels {
                    Some(l) => l[k].clone(),
                    None => input.file_name().map_or_else(
                        || input.display().to_string(),
                        |n| n.to_string_lossy().into_owned(),
                    ),
                };
                runs.push((label, hydrodb::sections::read_csv(&file)?));
            }
            if let Some(e) = &stretches {
                print!("{}", hydrodb::sections::stretch_table(&runs, e));
            }
            if let Some(out) = &out {
                hydrodb::sections::plot(out, &title, &runs)?;
                println!("{}.png and .svg written", out.display());
            }
            Ok(())
        }
        Command::Replot {
            case,
            dir,
            beta,
            alpha,
        } => {
            let (case, setup) = load(&case, alpha, beta)?;
            let samples = hydrodb::run::read_history(&dir.join(hydrodb::run::HISTORY_FILE))?;
            hydrodb::report::plot_history(&dir, case.name(), &setup, &samples)?;
            println!("force_history.png in {}", dir.display());
            Ok(())
        }
        Command::Collect {
            dirs,
            out,
            title,
            reference,
            peer,
            peer_label,
        } => {
            let reference = reference_pair(reference.as_deref())?;
            let peer = peer
                .map(|p| hydrodb::drift::read_peer(&p, &peer_label))
                .transpose()?;
            let results = hydrodb::drift::collect(&dirs, &out, &title, reference, peer.as_ref())?;
            print!("{}", hydrodb::drift::table(&results));
            println!("  drift.csv and drift.png in {}", out.display());
            Ok(())
        }
        Command::Drift {
            case,
            beta,
            out,
            rerun,
            restart,
            reference,
            run,
        } => {
            run.check()?;
            for b in &beta {
                if !(b.is_finite() && b.abs() <= hydrodb::case::MAX_ANGLE_DEG) {
                    return Err(InputError(format!(
                        "--beta {b}: must lie in [−{0}°, {0}°]",
                        hydrodb::case::MAX_ANGLE_DEG
                    ))
                    .into());
                }
            }
            let (case, _) = load(&case, None, None)?;
            let root =
                out.unwrap_or_else(|| PathBuf::from("out").join(format!("{}-drift", case.name())));
            let opts = TowRun {
                out_dir: root.clone(),
                resume: false,
                restart,
                progress: !run.quiet,
                write_field: run.field,
                checkpoint_every_lengths: run.checkpoint_every,
                interrupt: interrupt_flag(),
                interrupt_after: None,
            };
            let reference = reference_pair(reference.as_deref())?;
            let results = hydrodb::drift::run_drift(&case, &beta, &root, &opts, rerun, reference)?;
            print!("{}", hydrodb::drift::table(&results));
            println!("  drift.csv and drift.png in {}", root.display());
            Ok(())
        }
        Command::Tow {
            case,
            out,
            resume,
            restart,
            beta,
            alpha,
            run,
            interrupt_after,
        } => {
            run.check()?;
            let (case, setup) = load(&case, alpha, beta)?;
            let e = addmass::limits::estimate_grid(&setup.flow.grid, setup.flow.pivot);
            let limit = addmass::limits::MEMORY_FRACTION
                * addmass::limits::physical_memory().unwrap_or(16.0 * 1024f64.powi(3));
            if e.memory_bytes > limit {
                return Err(InputError(format!(
                    "{}: refused before allocating: the grid of {:.0} cells needs ≈ {:.1} GiB, more than {:.1} GiB (80 % of this machine)",
                    case.name(),
                    e.cells,
                    e.memory_bytes / 1024f64.powi(3),
                    limit / 1024f64.powi(3)
                ))
                .into());
            }
            for w in hydrodb::coefficients::validity_warnings(&case, &setup, setup.flow.grid.h) {
                eprintln!("warning: {w}");
            }
            let out = out.unwrap_or_else(|| PathBuf::from("out").join(case.name()));
            let opts = TowRun {
                out_dir: out.clone(),
                resume,
                restart,
                progress: !run.quiet,
                write_field: run.field,
                checkpoint_every_lengths: run.checkpoint_every,
                interrupt: interrupt_flag(),
                interrupt_after,
            };
            let result = run_tow(&case, &setup, &opts)?;
            print!("{}", hydrodb::report::summary(&result));
            println!("  results in {}", out.display());
            Ok(())
        }
    }
}

fn exit_code(e: &anyhow::Error) -> u8 {
    if let Some(s) = e.downcast_ref::<Stopped>() {
        return match s {
            Stopped::Diverged { .. } => exit::DIVERGED,
            Stopped::Interrupted { .. } => exit::INTERRUPTED,
        };
    }
    if e.downcast_ref::<InputError>().is_some()
        || e.downcast_ref::<casefile::CaseError>().is_some()
        || e.downcast_ref::<addmass::output_dir::OutputError>()
            .is_some()
        || matches!(
            e.downcast_ref::<flow::FlowError>(),
            Some(flow::FlowError::Invalid(_))
        )
    {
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
            return if e.use_stderr() {
                ExitCode::from(exit::INPUT)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_code(&e))
        }
    }
}
