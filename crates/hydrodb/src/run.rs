//! One tow: step the flow with the body at constant velocity until the force coefficients
//! settle, streaming the history to disk, and report the steady coefficients.

use crate::case::{TowCase, TowSetup};
use crate::coefficients::{self, WallReport};
use addmass::output_dir::{OpenMode, RunDir, STATUS_FILE};
use anyhow::Context;
use flow::{FlowError, Simulation};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

pub const HISTORY_FILE: &str = "history.csv";
pub const CHECKPOINT_FILE: &str = "flow.ckp";
/// The run's own part of the checkpoint (the case it belongs to, the history length).
pub const RUN_STATE_FILE: &str = "run.ron";
pub const RESULTS_FILE: &str = "results.ron";
/// The final flow field of a run with `write_field` (VTK XML rectilinear grid).
pub const FIELD_FILE: &str = "field.vtr";

/// One step of the history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub step: u64,
    pub time: f64,
    /// Distance the body has moved through the water [m].
    pub travel: f64,
    /// Fluid force and moment on the body about the moment point, body axes [N, N·m].
    pub force: [f64; 6],
    /// Its pressure part.
    pub pressure: [f64; 6],
    /// `force` non-dimensional (coefficients::nondimensional).
    pub coef: [f64; 6],
    pub poisson_iterations: usize,
}

/// How a run is driven.
#[derive(Clone, Debug)]
pub struct TowRun {
    pub out_dir: PathBuf,
    pub resume: bool,
    pub restart: bool,
    pub progress: bool,
    /// Checkpoint every this many body lengths of travel.
    pub checkpoint_every_lengths: f64,
    /// Write the final flow field to [`FIELD_FILE`].
    pub write_field: bool,
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Behave as if interrupted once this many steps are done (tests of the resume path).
    pub interrupt_after: Option<u64>,
}

/// Why a tow stopped before its end.
#[derive(Debug, thiserror::Error)]
pub enum Stopped {
    #[error("{name}: the flow diverged: {message}; its history is in {kept}", kept = kept.display())]
    Diverged {
        name: String,
        message: String,
        kept: PathBuf,
    },
    #[error("{name}: interrupted at step {step} ({travel:.3} L travelled); continue with --resume (checkpoint in {work})", work = work.display())]
    Interrupted {
        name: String,
        step: u64,
        travel: f64,
        work: PathBuf,
    },
}

/// The steady result of a tow (results.ron).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TowResult {
    pub name: String,
    /// FNV-1a hash of the case as RON: which case these results belong to (empty in results
    /// written before it was recorded: they are never reused for a point).
    #[serde(default)]
    pub case_hash: String,
    pub speed: f64,
    pub alpha_deg: f64,
    pub beta_deg: f64,
    pub reynolds: f64,
    pub cells: usize,
    pub h: f64,
    pub steps: u64,
    /// Travel at the end [L].
    pub travel_lengths: f64,
    /// Whether the stopping rule was met (false: stopped at stop.max_lengths).
    pub converged: bool,
    /// The stopping rule's last residual.
    pub residual: f64,
    /// Mean over the last window: X' Y' Z' (/ ½ρV²L²), K' M' N' (/ ½ρV²L³), body axes, about
    /// the moment point.
    pub coefficients: [f64; 6],
    /// Pressure and friction (wall shear) parts.
    pub pressure: [f64; 6],
    pub friction: [f64; 6],
    /// (max − min) over the last window: the unsteadiness left.
    pub spread: [f64; 6],
    /// Mean force and moment [N, N·m].
    pub force: [f64; 6],
    /// Resistance R = −X [N] and C_T = R/(½ρV²S).
    pub resistance: f64,
    pub c_t: f64,
    pub reference_area: f64,
    /// ITTC-1957 friction line at this Reynolds number, for comparison.
    pub c_f_ittc: f64,
    /// Non-dimensional lateral velocities and the static derivatives they give: v' = v/V,
    /// Y'/v', N'/v' (and w', Z'/w', M'/w'), where v' (w') ≠ 0.
    pub v_prime: f64,
    pub w_prime: f64,
    pub derivatives: Vec<(String, f64)>,
    pub wall: Option<WallReport>,
    pub warnings: Vec<String>,
    pub wall_time_s: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct RunState {
    /// The case as RON: a checkpoint continues only the case it was written for.
    case: String,
    step: u64,
    wall_time_s: f64,
}

/// FNV-1a (64 bit) of a case's RON text, as 16 hex digits (stable across builds, unlike
/// std's hasher).
pub fn case_hash(ron_text: &str) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in ron_text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

fn status(dir: &Path, text: &str) {
    // Best effort: the status file only explains the folder.
    let _ = casefile::write_atomic(&dir.join(STATUS_FILE), text.as_bytes());
}

const HEADER: &str = "step,t_s,travel_m,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm,px_n,py_n,pz_n,pmx_nm,pmy_nm,pmz_nm,x_prime,y_prime,z_prime,k_prime,m_prime,n_prime,poisson_iterations";

fn csv_row(s: &Sample) -> String {
    let mut line = format!("{},{:e},{:e}", s.step, s.time, s.travel);
    for v in s.force.iter().chain(&s.pressure).chain(&s.coef) {
        line.push_str(&format!(",{v:e}"));
    }
    line.push_str(&format!(",{}\n", s.poisson_iterations));
    line
}

/// Read back a history this module wrote.
pub fn read_history(path: &Path) -> anyhow::Result<Vec<Sample>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 22 {
            // A row cut short by a kill: the checkpoint is older than it anyway.
            break;
        }
        let num = |i: usize| -> anyhow::Result<f64> {
            f[i].parse::<f64>()
                .with_context(|| format!("{}: line {}, column {}", path.display(), n + 1, i + 1))
        };
        let arr = |o: usize| -> anyhow::Result<[f64; 6]> {
            let mut a = [0.0; 6];
            for (j, x) in a.iter_mut().enumerate() {
                *x = num(o + j)?;
            }
            Ok(a)
        };
        out.push(Sample {
            step: f[0]
                .parse()
                .with_context(|| format!("{}: line {}", path.display(), n + 1))?,
            time: num(1)?,
            travel: num(2)?,
            force: arr(3)?,
            pressure: arr(9)?,
            coef: arr(15)?,
            poisson_iterations: f[21].parse().unwrap_or(0),
        });
    }
    Ok(out)
}

/// Running time averages of the coefficients by travel (prefix sums), for the stopping rule.
#[derive(Default)]
pub struct Averages {
    travel: Vec<f64>,
    /// Σ Δs·C up to and including each sample.
    sums: Vec<[f64; 6]>,
}

impl Averages {
    pub fn push(&mut self, s: &Sample) {
        let last_travel = self.travel.last().copied().unwrap_or(0.0);
        let ds = s.travel - last_travel;
        let mut sum = self.sums.last().copied().unwrap_or([0.0; 6]);
        for j in 0..6 {
            sum[j] += ds * s.coef[j];
        }
        self.travel.push(s.travel);
        self.sums.push(sum);
    }

    /// Index of the last sample at or before travel s (None: before the first).
    fn at(&self, s: f64) -> Option<usize> {
        let n = self.travel.partition_point(|&t| t <= s);
        n.checked_sub(1)
    }

    /// Mean over the travel (a, b] (sample-held values: each sample stands for the interval
    /// of travel that ends at it), None if the history does not reach back to a.
    pub fn mean(&self, a: f64, b: f64) -> Option<[f64; 6]> {
        let (ia, ib) = (self.at(a)?, self.at(b)?);
        let span = self.travel[ib] - self.travel[ia];
        if ib <= ia || span <= 0.0 {
            return None;
        }
        Some(std::array::from_fn(|j| {
            (self.sums[ib][j] - self.sums[ia][j]) / span
        }))
    }

    /// The stopping rule's residual at the last sample over the components `active`: the
    /// largest change between the means of the last two windows, relative to the larger of
    /// the component's mean and |X'|. None while two windows are not yet available.
    pub fn residual(&self, window: f64, active: &[bool; 6]) -> Option<(f64, [f64; 6])> {
        let end = *self.travel.last()?;
        let last = self.mean(end - window, end)?;
        let before = self.mean(end - 2.0 * window, end - window)?;
        let scale_x = last[0].abs();
        let mut r: f64 = 0.0;
        for j in 0..6 {
            if active[j] {
                let scale = last[j].abs().max(scale_x).max(f64::MIN_POSITIVE);
                r = r.max((last[j] - before[j]).abs() / scale);
            }
        }
        Some((r, last))
    }
}

/// Run a tow (see the module documentation); the folder is committed whole at the end.
pub fn run_tow(case: &TowCase, setup: &TowSetup, opts: &TowRun) -> anyhow::Result<TowResult> {
    let name = case.name().to_string();
    let case_ron = casefile::to_ron(case)?;
    let dir = RunDir::open(
        &opts.out_dir,
        if opts.resume {
            OpenMode::Resume
        } else {
            OpenMode::Fresh {
                restart: opts.restart,
            }
        },
    )?;
    let work = dir.work().to_path_buf();
    let started = std::time::Instant::now();
    let (mut sim, mut samples, wall_before) = if opts.resume {
        let state_path = work.join(RUN_STATE_FILE);
        if !state_path.exists() || !work.join(CHECKPOINT_FILE).exists() {
            return Err(addmass::output_dir::OutputError::NothingToResume {
                work: work.clone(),
                detail: String::new(),
            }
            .into());
        }
        let state: RunState = casefile::load(&state_path)?;
        if state.case != case_ron {
            anyhow::bail!(
                "{}: the checkpoint belongs to another version of this case; --restart to start over",
                work.display()
            );
        }
        let sim = Simulation::load_checkpoint(setup.flow.clone(), &work.join(CHECKPOINT_FILE))?;
        if sim.step_count() != state.step {
            anyhow::bail!(
                "{}: flow checkpoint at step {}, run state at step {}; --restart to start over",
                work.display(),
                sim.step_count(),
                state.step
            );
        }
        let mut samples = read_history(&work.join(HISTORY_FILE))?;
        samples.retain(|s| s.step <= state.step);
        if samples.len() as u64 != state.step {
            anyhow::bail!(
                "{}: the history holds {} of the checkpoint's {} steps; --restart to start over",
                work.display(),
                samples.len(),
                state.step
            );
        }
        (sim, samples, state.wall_time_s)
    } else {
        (Simulation::new(setup.flow.clone())?, Vec::new(), 0.0)
    };
    for w in crate::coefficients::grid_warnings(&sim) {
        eprintln!("warning: {w}");
    }
    // The history file holds exactly the samples so far, then is streamed.
    {
        let mut text = String::from(HEADER);
        text.push('\n');
        for s in &samples {
            text.push_str(&csv_row(s));
        }
        casefile::write_atomic(&work.join(HISTORY_FILE), text.as_bytes())?;
    }
    let mut history = std::io::BufWriter::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(work.join(HISTORY_FILE))?,
    );
    status(
        &work,
        &format!(
            "running (process {}); the results move to {} when the run completes\n",
            std::process::id(),
            opts.out_dir.display()
        ),
    );
    let mut averages = Averages::default();
    for s in &samples {
        averages.push(s);
    }
    let sym = sim.symmetry_factor();
    let active: [bool; 6] = std::array::from_fn(|j| sym[j] != 0.0);
    let l = setup.reference_length;
    let q = 0.5 * case.fluid.rho * setup.speed * setup.speed;
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new((setup.max_travel / l * 1000.0).ceil() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {pos:>5}/{len} mL travelled, {elapsed} {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let mut next_checkpoint =
        samples.last().map_or(0.0, |s| s.travel) + opts.checkpoint_every_lengths * l;
    let mut residual = f64::INFINITY;
    let mut converged = false;
    let save_checkpoint = |sim: &Simulation,
                           wall: f64,
                           history: &mut std::io::BufWriter<std::fs::File>|
     -> anyhow::Result<()> {
        history.flush()?;
        sim.save_checkpoint(&work.join(CHECKPOINT_FILE))?;
        let state = RunState {
            case: case_ron.clone(),
            step: sim.step_count(),
            wall_time_s: wall,
        };
        casefile::write_atomic(
            &work.join(RUN_STATE_FILE),
            casefile::to_ron(&state)?.as_bytes(),
        )?;
        Ok(())
    };
    loop {
        let travel = samples.last().map_or(0.0, |s| s.travel);
        if travel >= setup.max_travel {
            break;
        }
        if opts
            .interrupt
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
            || opts.interrupt_after.is_some_and(|n| sim.step_count() >= n)
        {
            save_checkpoint(
                &sim,
                wall_before + started.elapsed().as_secs_f64(),
                &mut history,
            )?;
            status(
                &work,
                &format!(
                    "interrupted at step {} ({:.3} L travelled); continue with --resume\n",
                    sim.step_count(),
                    travel / l
                ),
            );
            return Err(Stopped::Interrupted {
                name,
                step: sim.step_count(),
                travel: travel / l,
                work,
            }
            .into());
        }
        let dt = sim.cfl_dt(setup.cfl).min(setup.dt_max);
        let info = match sim.step_prescribed(dt, setup.v_body) {
            Ok(i) => i,
            Err(e @ FlowError::Diverged { .. }) => {
                let _ = history.flush();
                let message = e.to_string();
                status(&work, &format!("diverged: {message}\n"));
                drop(history);
                let kept = dir.keep_diverged()?;
                return Err(Stopped::Diverged {
                    name,
                    message,
                    kept,
                }
                .into());
            }
            Err(e) => return Err(e.into()),
        };
        let s = Sample {
            step: sim.step_count(),
            time: sim.time(),
            travel: travel + setup.speed * dt,
            force: info.force,
            pressure: sim.pressure_force(),
            coef: coefficients::nondimensional(&info.force, q, l),
            poisson_iterations: info.poisson_iterations,
        };
        history.write_all(csv_row(&s).as_bytes())?;
        averages.push(&s);
        samples.push(s);
        if let Some((r, _)) = averages.residual(setup.window, &active) {
            residual = r;
        }
        if let Some(b) = &bar {
            b.set_position((s.travel / l * 1000.0) as u64);
            b.set_message(format!(
                "X' {:.4e} Y' {:.3e} N' {:.3e} residual {:.2e}",
                s.coef[0], s.coef[1], s.coef[5], residual
            ));
        }
        if s.travel >= setup.min_travel && residual < setup.tolerance {
            converged = true;
            break;
        }
        if s.travel >= next_checkpoint {
            save_checkpoint(
                &sim,
                wall_before + started.elapsed().as_secs_f64(),
                &mut history,
            )?;
            next_checkpoint += opts.checkpoint_every_lengths * l;
        }
    }
    history.flush()?;
    drop(history);
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let wall_time_s = wall_before + started.elapsed().as_secs_f64();
    let mut result = coefficients::summarise(
        case,
        setup,
        &sim,
        &samples,
        converged,
        residual,
        wall_time_s,
    );
    result.case_hash = case_hash(&case_ron);
    let write = || -> anyhow::Result<()> {
        crate::report::plot_history(&work, &name, setup, &samples)?;
        casefile::write_atomic(
            &work.join("summary.txt"),
            crate::report::summary(&result).as_bytes(),
        )?;
        casefile::write_atomic(
            &work.join(crate::sections::SECTIONS_FILE),
            crate::sections::to_csv(&crate::sections::sectional_loads(&sim, case.fluid.rho))
                .as_bytes(),
        )?;
        if opts.write_field {
            sim.write_vtk(&work.join(FIELD_FILE))?;
            casefile::write_atomic(
                &work.join(crate::sections::WALL_FILE),
                crate::sections::wall_columns_csv(&sim).as_bytes(),
            )?;
        }
        for f in [CHECKPOINT_FILE, RUN_STATE_FILE, STATUS_FILE] {
            let _ = std::fs::remove_file(work.join(f));
        }
        // Last: results.ron marks the folder complete.
        casefile::write_atomic(
            &work.join(RESULTS_FILE),
            casefile::to_ron(&result)?.as_bytes(),
        )?;
        Ok(())
    };
    if let Err(e) = write() {
        print!("{}", crate::report::summary(&result));
        status(
            &work,
            &format!("completed, but the results could not be written: {e:#}\n"),
        );
        return Err(e.context(format!(
            "{name}: the tow completed (summary above) but its results could not be written to {}",
            work.display()
        )));
    }
    dir.commit()?;
    Ok(result)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(step: u64, travel: f64, c: f64) -> Sample {
        Sample {
            step,
            time: travel,
            travel,
            force: [0.0; 6],
            pressure: [0.0; 6],
            coef: [c, 0.0, 0.0, 0.0, 0.0, 0.0],
            poisson_iterations: 0,
        }
    }

    /// Window means of a linear ramp are the ramp's value at the window's centre, and the
    /// residual of two windows is their difference over the last mean.
    #[test]
    fn window_means_and_residual() {
        let mut a = Averages::default();
        for n in 1..=400 {
            let s = n as f64 * 0.01;
            a.push(&sample(n, s, 1.0 + s));
        }
        // Sample-held: the value at the end of each 0.01 interval; mean over (3, 4] is the
        // mean of 1 + s at s = 3.01 … 4.00 = 4.505.
        let m = a.mean(3.0, 4.0).unwrap();
        assert!((m[0] - 4.505).abs() < 1e-12, "{}", m[0]);
        let active = [true, false, false, false, false, false];
        let (r, last) = a.residual(1.0, &active).unwrap();
        assert!((last[0] - 4.505).abs() < 1e-12);
        assert!((r - 1.0 / 4.505).abs() < 1e-12, "{r}");
        assert!(a.residual(2.5, &active).is_none(), "needs 5 of 4 travelled");
    }

    /// The history written is read back to the bit.
    #[test]
    fn history_round_trip() {
        let dir = std::env::temp_dir().join(format!("hydrodb-hist-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let s = Sample {
            step: 7,
            time: 0.1 + 0.2,
            travel: 1.0 / 3.0,
            force: [1.0 / 7.0, -2e-300, 3.5, f64::MIN_POSITIVE, 5.0, -6.0],
            pressure: [0.1; 6],
            coef: [-1e-3, 2e-5, 0.0, -0.0, 1.0, 2.0],
            poisson_iterations: 3,
        };
        let path = dir.join("h.csv");
        std::fs::write(&path, format!("{HEADER}\n{}", csv_row(&s))).unwrap();
        let back = read_history(&path).unwrap();
        assert_eq!(back.len(), 1);
        assert_eq!(back[0].step, s.step);
        for (a, b) in back[0].force.iter().zip(&s.force) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(back[0].travel.to_bits(), s.travel.to_bits());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
