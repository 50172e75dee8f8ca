//! `validation --tier ci|full`: runs the added-mass cases (issue 4 item 7) and checks them
//! against the potential-flow references of `shared/reference/added-mass.md`.
//!
//! Each case is a config of `configs/` with the tier's resolution, time step and duration
//! put over it. The table (case, T_vacuum, T_water, m_a, reference, error, the thesis's
//! error, cells, Δt, wall time) is printed and written as markdown; the exit status is
//! non-zero when any case is outside its tolerance or fails to run.

mod matrix_rows;
mod tow_rows;

use addmass::case::{Case, Resolution};
use addmass::{run_case, studies, CaseRun, Solver};
use clap::{Parser, ValueEnum};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Tier {
    /// CI: all cases ≤ 15 min on 2 cores, each within 3 % (offset and extrapolated rows:
    /// their own tolerances, with the reason in the notes).
    Ci,
    /// Full: each within 1 % (sphere 0.3 %), finer grids, grid extrapolation where asked.
    Full,
    /// Smoke: the sphere on its coarsest grid, seconds (tests of the binary itself).
    Smoke,
}

#[derive(Parser)]
#[command(
    name = "validation",
    about = "Added-mass validation against potential flow"
)]
struct Cli {
    #[arg(long, value_enum, default_value_t = Tier::Ci)]
    tier: Tier,
    /// Run only the cases whose name contains this.
    #[arg(long)]
    only: Option<String>,
    /// Where the markdown table goes (default out/validation/<tier>.md).
    #[arg(long)]
    markdown: Option<PathBuf>,
    /// Output folder of the runs.
    #[arg(long, default_value = "out/validation")]
    out: PathBuf,
}

/// Settings of one case in one tier.
#[derive(Clone, Copy, Debug)]
struct TierSettings {
    /// Cells across the body's largest dimension.
    cells_per_length: f64,
    steps_per_period: f64,
    periods: f64,
    /// Relative tolerance on m_a against the reference.
    tolerance: f64,
    /// Run three grids (×1, ×r, ×r²) and judge the Richardson-extrapolated value.
    extrapolate: Option<f64>,
}

struct CaseDef {
    name: &'static str,
    config: &'static str,
    /// The thesis's error against the same reference (thesis-cases.md / issue 4).
    thesis_error: &'static str,
    ci: TierSettings,
    full: TierSettings,
    smoke: Option<TierSettings>,
    /// Move the body along x by this fraction of the cell size (the grid stays centred on the
    /// pivot): the surface cuts the cells elsewhere than in the centred row.
    offset_cells: f64,
    /// Why this row's tolerance differs from the tier's, if it does.
    tolerance_reason: &'static str,
}

/// The cases. Resolutions were chosen from the grid's own added mass against h (`addmass
/// grid-mass`, docs/validation.md) and measured run times: the CI tier is the cheapest grid
/// with a margin of at least 1 % to its 3 % tolerance; the full tier the grid that is within
/// 1 % (sphere 0.3 %) without extrapolation.
fn cases() -> Vec<CaseDef> {
    // 26 steps per vacuum period and 2 periods: the time-step study (docs/validation.md) shows
    // the phase-corrected m_a of an inviscid small-amplitude run flat to 0.004 % from T/10 to
    // T/208, and 2 periods leave 1.5 cycles to fit after the skipped half period.
    let t = |cells_per_length: f64, tolerance: f64, extrapolate: Option<f64>| TierSettings {
        cells_per_length,
        steps_per_period: 26.0,
        periods: 2.0,
        tolerance,
        extrapolate,
    };
    vec![
        CaseDef {
            name: "cube (small amplitude)",
            config: "cube-small.ron",
            thesis_error: "+3.4 % (vs 0.638); +1.49 % vs handbook 0.67",
            ci: t(16.0, 0.03, None),
            full: t(24.0, 0.01, None),
            smoke: None,
            offset_cells: 0.0,
            tolerance_reason: "",
        },
        CaseDef {
            name: "sphere (small amplitude)",
            config: "sphere-small.ron",
            thesis_error: "−1.9 %",
            ci: t(16.0, 0.03, None),
            full: t(48.0, 0.003, None),
            // 8 cells/D: the grid's own M_A is −2.21 % (docs/validation.md grid table).
            smoke: Some(t(8.0, 0.03, None)),
            offset_cells: 0.0,
            tolerance_reason: "",
        },
        CaseDef {
            name: "ellipsoid axial",
            config: "ellipsoid-auto.ron",
            thesis_error: "−0.9 % (vs Lamb 0.918); −2.2 % vs 0.93",
            ci: t(56.0, 0.03, None),
            full: t(112.0, 0.01, None),
            smoke: None,
            offset_cells: 0.0,
            tolerance_reason: "",
        },
        CaseDef {
            name: "ellipsoid lateral",
            config: "ellipsoid-lateral-small.ron",
            thesis_error: "— (not computed)",
            ci: t(56.0, 0.03, None),
            full: t(112.0, 0.01, None),
            smoke: None,
            offset_cells: 0.0,
            tolerance_reason: "",
        },
        CaseDef {
            name: "ellipsoid pitch",
            config: "ellipsoid-pitch-auto.ron",
            thesis_error: "— (not computed)",
            ci: t(80.0, 0.03, None),
            full: t(140.0, 0.01, None),
            smoke: None,
            offset_cells: 0.0,
            tolerance_reason: "",
        },
        // The rows above put the cube's faces on cell faces (a/2h an integer). Here a/2h =
        // 8.5 (12.5): every face lies half a cell inside a cell.
        CaseDef {
            name: "cube, faces half a cell off the grid",
            config: "cube-small.ron",
            thesis_error: "—",
            ci: t(17.0, 0.05, None),
            full: t(25.0, 0.03, None),
            smoke: None,
            offset_cells: 0.0,
            tolerance_reason: "5 % (full 3 %): a flat face inside a cell leaves the cut-cell boundary an O(h^4/3) error at the cube's edges (the r^(2/3) edge singularity; flow example cube_offset); the grid's own M_A is −3.51 % at 17 cells/a and −2.07 % at 25 (addmass grid-mass), against −0.50 % and −0.002 % aligned",
        },
        CaseDef {
            name: "ellipsoid axial, shifted 0.3 cell",
            config: "ellipsoid-auto.ron",
            thesis_error: "—",
            ci: t(56.0, 0.03, None),
            full: t(112.0, 0.01, None),
            smoke: None,
            offset_cells: 0.3,
            tolerance_reason: "the tier's: a curved surface cuts cells at every fraction wherever it sits, so a shift only moves the O(h) surface error (grid's own M_A at h = L/56: −1.57 % shifted 0.3 h, −0.94 % centred), as the centred rows' non-monotone steps between resolutions do (lateral: −1.46 % at 56, −1.74 % at 64 cells/L)",
        },
        // The grid-study path: three grids at ratio √2 and Richardson extrapolation.
        CaseDef {
            name: "sphere, Richardson over 8/11.3/16 cells/D",
            config: "sphere-small.ron",
            thesis_error: "−1.9 %",
            ci: t(8.0, 0.02, Some(std::f64::consts::SQRT_2)),
            full: t(16.0, 0.01, Some(std::f64::consts::SQRT_2)),
            smoke: None,
            offset_cells: 0.0,
            tolerance_reason: "2 % (full 1 %) on the extrapolated value: it is only as good as its grid convergence index, 1.34 % at 8/11.3/16 cells/D, where the triple is not in the asymptotic range (the 11.3-cell grid sits badly on the sphere: no observed order, p = 2 assumed); the row runs the grid-study path, it does not sharpen the answer",
        },
    ]
}

struct Row {
    name: String,
    grid_added_mass: Option<f64>,
    cpu_s: Option<f64>,
    t_vacuum: f64,
    t_water: f64,
    added_mass: f64,
    added_mass_uncorrected: f64,
    reference: f64,
    error: f64,
    tolerance: f64,
    thesis_error: String,
    cells: usize,
    dt: f64,
    wall_s: f64,
    unit: &'static str,
    note: String,
}

/// CPU time of this process (all threads) from /proc/self/stat, where there is one: the
/// machine is shared, so wall time alone overstates the cost.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    // USER_HZ is 100 on Linux for every architecture we run on.
    Some(ticks / 100.0)
}

fn configs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs")
}

fn run_one(def: &CaseDef, tier: Tier, out: &Path) -> anyhow::Result<Row> {
    let path = configs_dir().join(def.config);
    let (mut case, _) = Case::load(&path).map_err(|e| anyhow::anyhow!("{e}"))?;
    let s = match tier {
        Tier::Ci => def.ci,
        Tier::Full => def.full,
        Tier::Smoke => def
            .smoke
            .ok_or_else(|| anyhow::anyhow!("{}: not in the smoke tier", def.name))?,
    };
    if def.offset_cells != 0.0 {
        // The cell size of the centred case, then the body shifted by a fraction of it.
        let h = case
            .resolve()
            .map(|st| st.body_length / s.cells_per_length)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        case.body = addmass::case::Shape::Translated {
            offset: [def.offset_cells * h, 0.0, 0.0],
            shape: Box::new(case.body.clone()),
        };
        case.grid.resolution = Resolution::H(h);
    } else {
        case.grid.resolution = Resolution::CellsPerLength(s.cells_per_length);
    }
    case.time_step.steps_per_period = s.steps_per_period;
    case.periods = s.periods;
    let slug: String = def
        .name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    case.name = Some(slug.clone());
    let setup = case
        .resolve()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let reference = addmass::reference::reference(&case.body, case.mode, case.fluid.rho)
        .ok_or_else(|| anyhow::anyhow!("{}: no reference for this shape and mode", def.name))?;
    let start = Instant::now();
    let cpu0 = cpu_seconds();
    let grid_added_mass;
    let (m_a, m_a_unc, t_water, cells, note) = if let Some(ratio) = s.extrapolate {
        let base = CaseRun {
            progress: true,
            restart: true,
            ..CaseRun::new(out.join(&slug), Solver::Cfd)
        };
        // Rerun: the validation's timings are of this run, not of a kept job.
        let how = studies::StudyRun {
            rerun: true,
            ..Default::default()
        };
        let (rows, r) = studies::grid_study(&case, ratio, &out.join(&slug), &base, &how)?
            .ok_or_else(|| anyhow::anyhow!("{}: the grid study ran nothing", def.name))?;
        let fine = &rows[2];
        grid_added_mass = fine.grid_added_mass;
        (
            r.extrapolated,
            fine.added_mass,
            fine.t_water,
            fine.cells,
            format!(
                "Richardson over h = {:.4}/{:.4}/{:.4} m (m_a {:.4}/{:.4}/{:.4}), order {}, GCI {:.2} %; the m_a columns: extrapolated, and the finest grid's",
                rows[0].h,
                rows[1].h,
                rows[2].h,
                rows[0].added_mass,
                rows[1].added_mass,
                rows[2].added_mass,
                r.observed_order.map_or("—".into(), |p| format!("{p:.2}")),
                100.0 * r.gci_fine
            ),
        )
    } else {
        let o = run_case(
            &case,
            &setup,
            &CaseRun {
                progress: true,
                restart: true,
                ..CaseRun::new(out.join(&slug), Solver::Cfd)
            },
        )?;
        grid_added_mass = o.grid_added_mass;
        (
            o.analysis.added_mass,
            o.analysis.added_mass_uncorrected,
            o.analysis.t_water,
            o.cells,
            format!(
                "m = {:.4}, sensitivity {:.1}",
                setup.mass, o.analysis.sensitivity
            ),
        )
    };
    let note = if def.tolerance_reason.is_empty() {
        note
    } else {
        format!("{note}; tolerance: {}", def.tolerance_reason)
    };
    let wall_s = start.elapsed().as_secs_f64();
    let cpu_s = cpu_seconds().zip(cpu0).map(|(a, b)| a - b);
    Ok(Row {
        name: def.name.to_string(),
        grid_added_mass,
        cpu_s,
        t_vacuum: setup.t_vacuum,
        t_water,
        added_mass: m_a,
        added_mass_uncorrected: m_a_unc,
        reference: reference.value,
        error: (m_a - reference.value) / reference.value,
        tolerance: s.tolerance,
        thesis_error: def.thesis_error.to_string(),
        cells,
        dt: setup.dt,
        wall_s,
        unit: amfile::units(case.mode, case.mode),
        note,
    })
}

/// Whether a row fails its tolerance. A NaN error fails (`NaN > tol` is false, so the old
/// filter let it through while the table marked it ✗).
fn out_of_tolerance(r: &Row) -> bool {
    r.error.is_nan() || r.error.abs() > r.tolerance
}

fn tier_name(tier: Tier) -> &'static str {
    match tier {
        Tier::Ci => "ci",
        Tier::Full => "full",
        Tier::Smoke => "smoke",
    }
}

fn table(rows: &[Row], failed: &[(String, String)], tier: Tier, total_s: f64) -> String {
    let mut s = format!(
        "Tier `{}`: {} cases, total wall time {:.0} s.\n\n| case | T_vacuum [s] | T_water [s] | m_a (phase-corrected) | m_a (uncorrected) | grid's own M_A | reference | error | tolerance | thesis error | cells | Δt [s] | wall [s] | CPU [s] | notes |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        tier_name(tier),
        rows.len() + failed.len(),
        total_s
    );
    for r in rows {
        let pass = !out_of_tolerance(r);
        s.push_str(&format!(
            "| {} | {:.5} | {:.5} | {:.4} {u} | {:.4} {u} | {} | {:.4} {u} | {:+.2} % {} | {:.1} % | {} | {} | {:.3e} | {:.0} | {} | {} |\n",
            r.name,
            r.t_vacuum,
            r.t_water,
            r.added_mass,
            r.added_mass_uncorrected,
            r.grid_added_mass.map_or("—".into(), |g| format!("{g:.4}")),
            r.reference,
            100.0 * r.error,
            if pass { "✓" } else { "✗" },
            100.0 * r.tolerance,
            r.thesis_error,
            r.cells,
            r.dt,
            r.wall_s,
            r.cpu_s.map_or("—".into(), |c| format!("{c:.0}")),
            r.note,
            u = r.unit
        ));
    }
    for (name, e) in failed {
        s.push_str(&format!(
            "| {name} | — | — | — | — | — | failed: {e} | | | | | | | | |\n"
        ));
    }
    s
}

/// The 6×6 matrix rows of the full tier (issue 10), by name.
const MATRIX_ROWS: [&str; 3] = [
    "ellipsoid 3:2:1 rotated",
    "sphere offset",
    "REMUS STL round trip",
];

/// The steady-tow rows of the full tier (issue 9), by name.
const TOW_ROWS: [&str; 2] = ["SUBOFF resistance", "SUBOFF side-force slope"];

fn main() -> ExitCode {
    let cli = Cli::parse();
    let start = Instant::now();
    let mut rows = Vec::new();
    let mut failed = Vec::new();
    let selected: Vec<CaseDef> = cases()
        .into_iter()
        .filter(|d| {
            cli.only
                .as_ref()
                .is_none_or(|o| d.name.contains(o.as_str()))
        })
        .filter(|d| cli.tier != Tier::Smoke || d.smoke.is_some())
        .collect();
    let matrix_selected = cli.tier == Tier::Full
        && MATRIX_ROWS
            .iter()
            .chain(TOW_ROWS.iter())
            .any(|n| cli.only.as_ref().is_none_or(|o| n.contains(o.as_str())));
    if selected.is_empty() && !matrix_selected {
        eprintln!(
            "no case of tier `{}` matches --only {:?}; the cases: {} (full tier also: {})",
            tier_name(cli.tier),
            cli.only.as_deref().unwrap_or(""),
            cases()
                .iter()
                .map(|d| format!("\"{}\"", d.name))
                .collect::<Vec<_>>()
                .join(", "),
            MATRIX_ROWS
                .iter()
                .chain(TOW_ROWS.iter())
                .map(|n| format!("\"{n}\""))
                .collect::<Vec<_>>()
                .join(", ")
        );
        return ExitCode::FAILURE;
    }
    for def in selected {
        eprintln!("== {} ({})", def.name, def.config);
        match run_one(&def, cli.tier, &cli.out) {
            Ok(r) => {
                eprintln!(
                    "   m_a = {:.5} {} vs {:.5}: {:+.3} % in {:.0} s",
                    r.added_mass,
                    r.unit,
                    r.reference,
                    100.0 * r.error,
                    r.wall_s
                );
                rows.push(r);
            }
            Err(e) => {
                eprintln!("   failed: {e:#}");
                failed.push((def.name.to_string(), format!("{e:#}")));
            }
        }
    }
    // The 6×6 matrix rows (issue 10), full tier only: each runs several modes or grids.
    let mut matrix_rows = Vec::new();
    let mut matrix_failed = Vec::new();
    if cli.tier == Tier::Full {
        type RowFn = Box<dyn Fn() -> anyhow::Result<matrix_rows::MatrixRow>>;
        let (cfg, out) = (configs_dir(), cli.out.clone());
        let defs: Vec<(&str, RowFn)> = vec![
            // Grid's own matrix at 48 cells/L: ≤ 0.31 % (translation) and 0.58 % (rotation)
            // of the blocks' largest entries; the oscillation adds ~0.02 % (docs/addmass.md).
            (MATRIX_ROWS[0], {
                let (c, o) = (cfg.clone(), out.clone());
                Box::new(move || matrix_rows::ellipsoid(&c, &o, 48.0, 0.01))
            }),
            // 48 cells per 0.3 m = 32 cells/D: the sphere's grid error is −0.23 %.
            (MATRIX_ROWS[1], {
                let (c, o) = (cfg.clone(), out.clone());
                Box::new(move || matrix_rows::sphere_offset(&c, &o, 48.0, 0.005))
            }),
            (MATRIX_ROWS[2], {
                let o = out.clone();
                Box::new(move || matrix_rows::remus_stl(&o, 64.0, 0.005))
            }),
        ];
        for (name, f) in defs {
            if cli
                .only
                .as_ref()
                .is_some_and(|o| !name.contains(o.as_str()))
            {
                continue;
            }
            eprintln!("== {name} (matrix)");
            match f() {
                Ok(r) => {
                    eprintln!(
                        "   blocks {:.3} / {:.3} / {:.3} % in {:.0} s",
                        100.0 * r.block_errors[0],
                        100.0 * r.block_errors[1],
                        100.0 * r.block_errors[2],
                        r.wall_s
                    );
                    matrix_rows.push(r);
                }
                Err(e) => {
                    eprintln!("   failed: {e:#}");
                    matrix_failed.push((name.to_string(), format!("{e:#}")));
                }
            }
        }
    }
    // The steady-tow rows (issue 9), full tier only.
    let mut tow_rows = Vec::new();
    let mut tow_failed = Vec::new();
    for (k, name) in TOW_ROWS.iter().enumerate() {
        if cli.tier != Tier::Full || !cli.only.as_ref().is_none_or(|o| name.contains(o.as_str())) {
            continue;
        }
        eprintln!("== {name} (tow)");
        let row = match k {
            // The 10 % on the resistance; the estimate's own uncertainty (a friction
            // line and a form factor, not a measurement) is a few per cent of it.
            0 => tow_rows::suboff_resistance(&configs_dir(), &cli.out, 0.10),
            // The 15 % on Y_v'; Roddy states 4–5 % for his own derivative.
            _ => tow_rows::suboff_side_force_slope(&configs_dir(), &cli.out, 3.0, 0.15),
        };
        match row {
            Ok(r) => {
                eprintln!(
                    "   {:.3} against {:.3} ({:+.2} %) in {:.0} s",
                    r.value,
                    r.reference,
                    100.0 * r.error,
                    r.wall_s
                );
                tow_rows.push(r);
            }
            Err(e) => {
                eprintln!("   failed: {e:#}");
                tow_failed.push((name.to_string(), format!("{e:#}")));
            }
        }
    }
    let mut md = table(&rows, &failed, cli.tier, start.elapsed().as_secs_f64());
    if !matrix_rows.is_empty() || !matrix_failed.is_empty() {
        md.push_str(&matrix_rows::table(&matrix_rows, &matrix_failed));
    }
    if !tow_rows.is_empty() || !tow_failed.is_empty() {
        md.push_str(&tow_rows::table(&tow_rows, &tow_failed));
    }
    print!("{md}");
    let path = cli
        .markdown
        .unwrap_or_else(|| cli.out.join(format!("{}.md", tier_name(cli.tier))));
    if let Err(e) = casefile::write_atomic(&path, md.as_bytes()) {
        eprintln!("cannot write {}: {e}", path.display());
        return ExitCode::FAILURE;
    }
    let bad: Vec<&Row> = rows.iter().filter(|r| out_of_tolerance(r)).collect();
    for r in matrix_rows.iter().filter(|r| !r.passed()) {
        eprintln!("OUT OF TOLERANCE: {}", r.name);
        failed.push((r.name.clone(), "out of tolerance".into()));
    }
    failed.extend(matrix_failed);
    for r in tow_rows.iter().filter(|r| !r.passed()) {
        eprintln!("OUT OF TOLERANCE: {}", r.name);
        failed.push((r.name.clone(), "out of tolerance".into()));
    }
    failed.extend(tow_failed);
    if !failed.is_empty() || !bad.is_empty() {
        for r in bad {
            eprintln!(
                "OUT OF TOLERANCE: {}: {:+.3} % (tolerance {:.1} %)",
                r.name,
                100.0 * r.error,
                100.0 * r.tolerance
            );
        }
        for (n, _) in &failed {
            eprintln!("FAILED: {n}");
        }
        return ExitCode::FAILURE;
    }
    eprintln!("all cases within tolerance");
    ExitCode::SUCCESS
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(error: f64) -> Row {
        Row {
            name: "x".into(),
            grid_added_mass: None,
            cpu_s: None,
            t_vacuum: 1.0,
            t_water: 1.0,
            added_mass: 1.0,
            added_mass_uncorrected: 1.0,
            reference: 1.0,
            error,
            tolerance: 0.03,
            thesis_error: String::new(),
            cells: 1,
            dt: 1.0,
            wall_s: 0.0,
            unit: "kg",
            note: String::new(),
        }
    }

    #[test]
    fn a_nan_error_fails_the_tolerance() {
        assert!(out_of_tolerance(&row(f64::NAN)));
        assert!(out_of_tolerance(&row(0.031)));
        assert!(out_of_tolerance(&row(-0.031)));
        assert!(!out_of_tolerance(&row(0.029)));
        let t = table(&[row(f64::NAN)], &[], Tier::Ci, 0.0);
        assert!(t.contains("✗"), "{t}");
    }

    #[test]
    fn every_case_has_a_tier_setting_and_distinct_name() {
        let c = cases();
        let mut names: Vec<&str> = c.iter().map(|d| d.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), c.len());
        assert!(c.iter().any(|d| d.offset_cells != 0.0));
        assert!(c.iter().any(|d| d.ci.extrapolate.is_some()));
        assert!(c.iter().any(|d| d.smoke.is_some()));
    }
}
