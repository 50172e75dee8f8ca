//! REMUS 100's oscillation runs (thesis §4.2.2, Tables 4.5/4.6) as a user of addmass's matrix
//! path: the hull and fins are the body of one matrix case (`configs/matrix/remus100.ron`,
//! written by `remus write-configs` from [`matrix_case`]), each grid level and each physics is
//! that case with its grid or flow changed, and `addmass::matrix::run` runs the modes as jobs
//! (`<out>/<level>/<physics>[<variation>]/<mode>/`). What this crate adds is the grid study
//! over the levels and the report; the run loop, the case types and the column fits are
//! addmass's.

use addmass::case::{Amount, GridCase, Resolution, TimeStep};
use addmass::column::Column;
use addmass::matrix::{BodySymmetry, Excitation, MatrixCase};
use amfile::Dof;
use std::path::{Path, PathBuf};

/// Grid resolutions, as cells across the body's largest dimension (its bounding box: 1.443 m,
/// twice the tail's 0.7216 m distance from the CB). Ratio √2 between levels (Richardson);
/// costs measured in docs/remus.md.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum Level {
    /// 32 cells/L: h = 45 mm (4.2 cells across the hull diameter).
    Coarse,
    /// 45.25 cells/L: h = 31.9 mm (6 cells across the diameter).
    Medium,
    /// 64 cells/L: h = 22.5 mm (8.5 cells across the diameter).
    Production,
    /// 90.5 cells/L: h = 15.9 mm (12 cells across the diameter): the grid study's finest
    /// level, beyond the production grid that the 30-minute aim is stated for.
    Fine,
}

impl Level {
    pub const ALL: [Level; 4] = [Level::Coarse, Level::Medium, Level::Production, Level::Fine];

    /// Cells across the body's length.
    pub fn cells_per_length(self) -> f64 {
        match self {
            Level::Coarse => 32.0,
            Level::Medium => 32.0 * std::f64::consts::SQRT_2,
            Level::Production => 64.0,
            Level::Fine => 64.0 * std::f64::consts::SQRT_2,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Level::Coarse => "coarse",
            Level::Medium => "medium",
            Level::Production => "production",
            Level::Fine => "fine",
        }
    }
}

/// Which flow the oscillation runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Physics {
    /// The case file as written: the thesis's water (ν = 1e-6), laminar, no-slip wall, its
    /// amplitude e_i = 0.05 m or rad.
    Viscous,
    /// ν = 0 and a free-slip wall at the thesis's amplitude: no wall-layer bias (the no-slip
    /// wall on these grids reads as a layer of fluid dragged with the body: +5.5 % on a sphere
    /// at 16 cells/D, docs/validation.md), but the fins' and the flat ends' sharp edges still
    /// shed vorticity at this amplitude (Keulegan–Carpenter number ≈ 3 on the fins).
    Inviscid,
    /// The potential-flow limit: ν = 0, free slip and a small amplitude, e_i = 0.01 m or rad
    /// (KC ≈ 0.7 on the fins), where the oscillation reproduces the grid's potential-flow M_A
    /// (docs/remus.md). The linear added mass the equations of motion and Prestero's
    /// slender-body values mean; the workflow's default.
    Potential,
    /// The thesis's water and amplitude as [`Physics::Viscous`] (ν = 1e-6, e_i = 0.05), but the
    /// wall is `flow::Wall::Model(Laminar)`: free-slip cut cells plus a Stokes-layer column at
    /// every wall face (docs/numerics.md "Wall model"). The no-slip wall cannot resolve the
    /// 0.5 mm Stokes layer on 16–45 mm cells and reads +7–13 % high; the laminar column is
    /// Stokes' second problem exactly, so this flow is the viscous case as a measurement.
    WallModel,
}

/// The amplitude of [`Physics::Potential`] [m or rad].
pub const POTENTIAL_EXCITATION: f64 = 0.01;

impl Physics {
    pub fn name(self) -> &'static str {
        match self {
            Physics::Viscous => "viscous",
            Physics::Inviscid => "inviscid",
            Physics::Potential => "potential",
            Physics::WallModel => "wall-model",
        }
    }

    /// What the runs are, for tables.
    pub fn describe(self) -> &'static str {
        match self {
            Physics::Viscous => "viscous (ν = 1e-6, no-slip), e_i = 0.05",
            Physics::Inviscid => "inviscid (ν = 0, free slip), e_i = 0.05",
            Physics::Potential => "potential-flow limit (ν = 0, free slip), e_i = 0.01",
            Physics::WallModel => "viscous (ν = 1e-6, laminar wall model), e_i = 0.05",
        }
    }

    /// Suffix of the run folders (`heave`, `heave-inviscid`, `heave-potential`).
    pub fn suffix(self) -> &'static str {
        match self {
            Physics::Viscous => "",
            Physics::Inviscid => "-inviscid",
            Physics::Potential => "-potential",
            Physics::WallModel => "-wall-model",
        }
    }

    /// Set the case's fluid, wall and amplitude to this physics (the matrix case as written is
    /// the potential one).
    pub fn apply(self, case: &mut MatrixCase) {
        let (nu, wall, e) = match self {
            Physics::Viscous => (1.0e-6, flow::Wall::NoSlip, 0.05),
            Physics::Inviscid => (0.0, flow::Wall::FreeSlip, 0.05),
            Physics::Potential => (0.0, flow::Wall::FreeSlip, POTENTIAL_EXCITATION),
            Physics::WallModel => (1.0e-6, flow::Wall::Model(flow::WallLayer::Laminar), 0.05),
        };
        case.fluid.nu = nu;
        case.wall = wall;
        case.excitation = Excitation {
            linear: e,
            angular: e,
        };
    }
}

/// Refinement ratio between successive levels.
pub const LEVEL_RATIO: f64 = std::f64::consts::SQRT_2;

/// The body's symmetries about the CB: mirror planes y = 0 and z = 0 (the + fins map onto
/// themselves, tested in tests/geometry.rs; the hull is not symmetric fore–aft, so never x)
/// and the quarter turn about x (the cruciform tail). Each mode then runs on the half or
/// quarter grid its motion keeps (surge y and z, sway z, roll none, pitch y), and heave and
/// yaw are the images of sway and pitch.
pub const SYMMETRY: BodySymmetry = BodySymmetry {
    mirror: [false, true, true],
    quarter_turn: [true, false, false],
};

/// File-name stem of a mode: surge, sway, …
pub fn mode_name(mode: Dof) -> &'static str {
    match mode {
        Dof::Surge => "surge",
        Dof::Sway => "sway",
        Dof::Heave => "heave",
        Dof::Roll => "roll",
        Dof::Pitch => "pitch",
        Dof::Yaw => "yaw",
    }
}

/// The matrix case (thesis Tables 4.5/4.6: k = 4392, m = 30.5 kg or I = 30.5 kg·m², pivot
/// at the CB; roll with I = 0.1 kg·m² and the spring of the thesis's vacuum period 0.5236 s,
/// because its K_p ≈ 0.007 kg·m² would have a sensitivity of 10⁴ with I = 30.5), hull + four
/// fins, ρ = 1000, potential physics, production grid.
pub fn matrix_case() -> MatrixCase {
    let t_vacuum = std::f64::consts::FRAC_PI_6;
    let roll_spring = 0.1 * (2.0 * std::f64::consts::PI / t_vacuum).powi(2);
    let mut case = MatrixCase {
        name: Some("remus100".into()),
        body: flow::Shape::remus100(true),
        pivot: [0.0; 3],
        fluid: flow::Fluid {
            rho: 1000.0,
            nu: 0.0,
        },
        symmetry: SYMMETRY,
        mass: Amount::Value(30.5),
        masses: [(Dof::Roll, 0.1)].into_iter().collect(),
        spring: Amount::Value(4392.0),
        springs: [(Dof::Roll, (roll_spring * 1e3).round() / 1e3)]
            .into_iter()
            .collect(),
        target_period: None,
        excitation: Excitation {
            linear: POTENTIAL_EXCITATION,
            angular: POTENTIAL_EXCITATION,
        },
        grid: GridCase {
            resolution: Resolution::CellsPerLength(Level::Production.cells_per_length()),
            // Uniform cells ≥ 10 cm beyond the fin tips (radius 0.132 m) and the ends (±0.72 m).
            uniform_half_size: Some([0.85, 0.23, 0.23]),
            // 3 hull lengths: p = 0 there; a dipole's far field decays as r⁻³, so the domain's
            // effect on M_A is O((D/R)³) (checked by the far-field row in docs/remus.md).
            far_field: 4.0,
            stretch: 1.1,
            symmetry: [false; 3],
            refine: Vec::new(),
        },
        // Translations at T/52 (surge's convective CFL at its peak speed breaks 0.25 there:
        // the matrix case doubles its step to T/104). Rotations: the grid turns with the body,
        // so the grid velocity Ω × r reaches e_i ω R ≈ 2.3 m/s at the far boundary at
        // e_i = 0.05, where the cells along the boundary are still the uniform h: at T/52 the
        // first pitch production run diverged (step 81); T/104.8 is the thesis's own step
        // (π/52 non-dimensional, Table 3.1 case 3).
        time_step: TimeStep {
            steps_per_period: 52.0,
        },
        rotation_steps_per_period: Some(104.8),
        periods: 3.0,
        turbulence: flow::Turbulence::Laminar,
        wall: flow::Wall::FreeSlip,
        reference_point: None,
    };
    Physics::Potential.apply(&mut case);
    case
}

/// configs/matrix/remus100.ron
pub fn config_path(root: &Path) -> PathBuf {
    root.join("configs").join("matrix").join("remus100.ron")
}

/// A run's departure from its case file, for the Δt and amplitude studies.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Variation {
    /// Time step as steps per vacuum period.
    pub steps_per_period: Option<f64>,
    /// Initial displacement e_i [m or rad].
    pub excitation: Option<f64>,
}

impl Variation {
    /// Suffix of the run folder: `-spp<N>`, `-e<e_i>`, or nothing.
    pub fn suffix(&self) -> String {
        let mut s = String::new();
        if let Some(n) = self.steps_per_period {
            s += &format!("-spp{n}");
        }
        if let Some(e) = self.excitation {
            s += &format!("-e{e}");
        }
        s
    }
}

/// The matrix case of `path` at `cells_per_length` in `physics`, with `vary` applied.
/// Without a time-step variation Δt keeps the file's up to the production grid and shrinks
/// in proportion to h beyond it (the Courant number stays the production grid's: the inviscid
/// heave run on the fine grid at T/52 passed the convective check, 0.248, and diverged at step
/// 57 beside the tail cone, where the edges' local speed exceeds the body's).
pub fn level_case(
    path: &Path,
    cells_per_length: f64,
    physics: Physics,
    vary: Variation,
) -> anyhow::Result<MatrixCase> {
    let mut case = MatrixCase::load(path).map_err(|e| anyhow::anyhow!("{e}"))?;
    case.grid.resolution = Resolution::CellsPerLength(cells_per_length);
    physics.apply(&mut case);
    match vary.steps_per_period {
        Some(n) => {
            case.time_step.steps_per_period = n;
            case.rotation_steps_per_period = Some(n);
        }
        None => {
            let f = (cells_per_length / Level::Production.cells_per_length()).max(1.0);
            case.time_step.steps_per_period *= f;
            case.rotation_steps_per_period = case.rotation_steps_per_period.map(|n| n * f);
        }
    }
    if let Some(e) = vary.excitation {
        case.excitation = Excitation {
            linear: e,
            angular: e,
        };
    }
    case.validate()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(case)
}

/// Folder of a level's runs in one physics and variation: `<out>/<level>/<physics><suffix>`.
pub fn level_dir(out: &Path, level: Level, physics: Physics, vary: Variation) -> PathBuf {
    out.join(level.name())
        .join(format!("{}{}", physics.name(), vary.suffix()))
}

/// What a finished run leaves in summary.ron (read back by `remus report`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunSummary {
    pub mode: Dof,
    pub level: String,
    pub h: f64,
    pub cells: usize,
    pub dt: f64,
    pub steps: u64,
    pub mass: f64,
    pub spring: f64,
    pub t_vacuum: f64,
    pub t_water: f64,
    pub added_mass: f64,
    pub added_mass_thesis_way: f64,
    pub fit_uncertainty: f64,
    pub sigma: f64,
    pub damping_ratio: f64,
    pub linear_damping: f64,
    pub wall_time_s: f64,
    /// Initial displacement e_i [m or rad] (absent in summaries written before it was
    /// recorded: those ran at the case files' 0.05).
    #[serde(default)]
    pub excitation: Option<f64>,
    pub grid_added_mass: [[f64; 6]; 6],
    /// Coupling terms regressed from the cross-forces: (row, value, fit standard error).
    pub cross: Vec<(Dof, f64, f64)>,
}

impl RunSummary {
    /// The summary of a finished job folder (its `case.ron`, and addmass's `column.ron`,
    /// `results.ron`, `analysis.ron` in the job's `run/`), written as `summary.ron` in the job
    /// folder for the report.
    pub fn from_job(dir: &Path, level: Level) -> anyhow::Result<RunSummary> {
        let run_dir = dir.join(jobs::manifest::RUN_DIR);
        let col: Column = casefile::load(&run_dir.join(addmass::column::COLUMN_FILE))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let res = amfile::AddedMassFile::load(&run_dir.join("results.ron"))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let run = res
            .runs
            .first()
            .ok_or_else(|| anyhow::anyhow!("{}: results.ron has no run", dir.display()))?;
        let analysis: AnalysisNumbers =
            casefile::load(&run_dir.join("analysis.ron")).map_err(|e| anyhow::anyhow!("{e}"))?;
        let case = addmass::case::Case::parse(&dir.join("case.ron"))
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        let setup = case
            .resolve()
            .map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
        let j = col.mode.index();
        let mut grid = [[0.0; 6]; 6];
        if let Some(g) = col.grid {
            for (i, row) in grid.iter_mut().enumerate() {
                row[j] = g[i];
            }
        }
        let cross = Dof::ALL
            .iter()
            .filter(|d| d.index() != j)
            .filter_map(|d| {
                col.fitted[d.index()]
                    .as_ref()
                    .map(|e| (*d, e.value, e.uncertainty))
            })
            .collect();
        Ok(RunSummary {
            mode: col.mode,
            level: level.name().into(),
            h: setup.grid.h,
            cells: col.cells,
            dt: col.dt,
            steps: col.steps,
            mass: run.virtual_mass,
            spring: run.spring,
            t_vacuum: run.t_vacuum,
            t_water: run.t_water,
            added_mass: run.added_mass,
            added_mass_thesis_way: run.added_mass_from_damped,
            fit_uncertainty: run.uncertainty,
            sigma: analysis.sigma_corrected,
            damping_ratio: run.damping_ratio,
            linear_damping: run.linear_damping,
            wall_time_s: col.wall_time_s,
            excitation: Some(run.excitation),
            grid_added_mass: grid,
            cross,
        })
    }
}

/// The numbers of addmass's analysis.ron this crate reads (the file holds more).
#[derive(serde::Deserialize)]
#[serde(rename = "Analysis")]
struct AnalysisNumbers {
    sigma_corrected: f64,
}
