//! From the mode runs to one added-mass file (`amfile::AddedMassFile`, the schema `sim6dof`
//! reads): each diagonal entry from the finest grid run, with an uncertainty from the grid
//! study (Richardson's GCI where three levels converge monotonically, the difference of the
//! two finest levels otherwise) combined with the period fit's own uncertainty; the coupling
//! entries from the cross-force fits.

use crate::modes::{mode_name, Level, RunSummary, LEVEL_RATIO};

use amfile::{AddedMassFile, Dof, Entry, OscillationRun};
use std::path::Path;

/// A mode's grid study: summaries ordered coarse → fine.
#[derive(Clone, Debug)]
pub struct ModeStudy {
    pub mode: Dof,
    pub runs: Vec<RunSummary>,
    /// Set when the runs are the cruciform-symmetric partner's, mapped onto this mode.
    pub from_symmetry: Option<String>,
}

/// The 90° rotation about x that maps the body (hull + 4 fins in + configuration) onto itself
/// takes y → z, z → −y: sway ↔ heave and yaw ↔ pitch, with the couplings' sign flipped
/// (M_A[Sway][Yaw] = −M_A[Heave][Pitch], M_A[Yaw][Sway] = −M_A[Pitch][Heave]).
pub fn symmetric_partner(mode: Dof) -> Option<Dof> {
    match mode {
        Dof::Sway => Some(Dof::Heave),
        Dof::Heave => Some(Dof::Sway),
        Dof::Yaw => Some(Dof::Pitch),
        Dof::Pitch => Some(Dof::Yaw),
        _ => None,
    }
}

/// Image of a DOF under that rotation and the sign it picks up: e_y → e_z, e_z → −e_y, and
/// the same for the rotation axes (pitch → yaw, yaw → −pitch). M_A is invariant, so
/// M_A[i'][j'] = s_i s_j M_A[i][j].
fn rotate_dof(d: Dof) -> (Dof, f64) {
    match d {
        Dof::Heave => (Dof::Sway, -1.0),
        Dof::Sway => (Dof::Heave, 1.0),
        Dof::Pitch => (Dof::Yaw, 1.0),
        Dof::Yaw => (Dof::Pitch, -1.0),
        other => (other, 1.0),
    }
}

impl ModeStudy {
    /// `partner`'s study mapped onto `mode` by the cruciform symmetry (the diagonal is the
    /// same; a coupling M_A[i][j] maps to s_i s_j M_A[i'][j']).
    pub fn mapped_from(partner: &ModeStudy, mode: Dof) -> ModeStudy {
        let (_, s_col) = rotate_dof(partner.mode);
        let runs = partner
            .runs
            .iter()
            .map(|r| {
                let mut r = r.clone();
                r.mode = mode;
                r.cross = r
                    .cross
                    .iter()
                    .map(|(row, v, e)| {
                        let (row2, s_row) = rotate_dof(*row);
                        (row2, s_row * s_col * v, *e)
                    })
                    .collect();
                let g = r.grid_added_mass;
                let mut g2 = [[0.0; 6]; 6];
                for (i, row) in g.iter().enumerate() {
                    for (j, value) in row.iter().enumerate() {
                        let (ri, si) = rotate_dof(Dof::ALL[i]);
                        let (rj, sj) = rotate_dof(Dof::ALL[j]);
                        g2[ri.index()][rj.index()] = si * sj * value;
                    }
                }
                r.grid_added_mass = g2;
                r
            })
            .collect();
        ModeStudy {
            mode,
            runs,
            from_symmetry: Some(format!(
                "the {} runs, mapped by the cruciform symmetry",
                mode_name(partner.mode)
            )),
        }
    }
}

/// The value, its uncertainty and how the uncertainty was obtained.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub uncertainty: f64,
    /// Richardson-extrapolated value where available.
    pub extrapolated: Option<f64>,
    pub observed_order: Option<f64>,
    pub how: String,
}

impl ModeStudy {
    /// Read out/remus/<level>/<dir>/summary.ron for every level present (`dir`: the mode's
    /// name, or e.g. `roll-auto` for the `mass: Auto` variant).
    pub fn load(out: &Path, mode: Dof, dir: &str) -> anyhow::Result<Option<Self>> {
        let mut runs = Vec::new();
        for lv in Level::ALL {
            let p = out.join(lv.name()).join(dir).join("summary.ron");
            if p.exists() {
                let s: RunSummary = casefile::load(&p).map_err(|e| anyhow::anyhow!("{e}"))?;
                runs.push(s);
            }
        }
        Ok((!runs.is_empty()).then_some(Self {
            mode,
            runs,
            from_symmetry: None,
        }))
    }

    /// The finest run.
    pub fn finest(&self) -> &RunSummary {
        &self.runs[self.runs.len() - 1]
    }

    /// The diagonal entry with its uncertainty.
    pub fn estimate(&self) -> Estimate {
        let f = self.finest();
        let u_fit = f.fit_uncertainty;
        match self.runs.len() {
            n if n >= 3 => {
                let (f1, f2, f3) = (
                    self.runs[n - 1].added_mass,
                    self.runs[n - 2].added_mass,
                    self.runs[n - 3].added_mass,
                );
                let r = addmass::studies::richardson(f1, f2, f3, LEVEL_RATIO);
                // The observed order is capped at the scheme's formal 2 (Roache's advice: a
                // higher observed order is luck of the three grids, not accuracy).
                let (u_grid, how) = match r.observed_order {
                    Some(p) if p > 2.0 => (
                        1.25 * (f1 - f2).abs() / (LEVEL_RATIO.powi(2) - 1.0),
                        format!("GCI of 3 grids (observed order {p:.2}, capped at 2)"),
                    ),
                    Some(p) => (
                        r.gci_fine * f1.abs(),
                        format!("GCI of 3 grids (observed order {p:.2})"),
                    ),
                    None => (
                        (f1 - f2).abs().max((f2 - f3).abs()),
                        if (f1 - f2) * (f2 - f3) < 0.0 {
                            "non-monotone over 3 grids: largest level difference".to_string()
                        } else {
                            "not yet converging over 3 grids (differences not shrinking): largest level difference".to_string()
                        },
                    ),
                };
                Estimate {
                    value: f1,
                    uncertainty: u_grid.hypot(u_fit),
                    extrapolated: r.observed_order.map(|_| r.extrapolated),
                    observed_order: r.observed_order,
                    how,
                }
            }
            2 => Estimate {
                value: f.added_mass,
                uncertainty: (f.added_mass - self.runs[0].added_mass).abs().hypot(u_fit),
                extrapolated: None,
                observed_order: None,
                how: "difference of 2 grids".into(),
            },
            _ => Estimate {
                value: f.added_mass,
                uncertainty: u_fit,
                extrapolated: None,
                observed_order: None,
                how: "one grid only: period-fit uncertainty, no grid error".into(),
            },
        }
    }

    /// Cross term M_A[row][mode] from the finest run: (value, fit standard error, level
    /// difference to the next coarser run if there is one).
    pub fn cross(&self, row: Dof) -> Option<(f64, f64, Option<f64>)> {
        let pick = |s: &RunSummary| s.cross.iter().find(|c| c.0 == row).map(|c| (c.1, c.2));
        let (v, se) = pick(self.finest())?;
        let diff = (self.runs.len() >= 2)
            .then(|| pick(&self.runs[self.runs.len() - 2]).map(|(c, _)| (v - c).abs()))
            .flatten();
        Some((v, se, diff))
    }
}

/// Pairs of coupling entries the cross-forces give: (row, col) from the run in `col`.
pub const COUPLINGS: [(Dof, Dof); 4] = [
    (Dof::Pitch, Dof::Heave), // M_ẇ (from the heave run's pitch moment)
    (Dof::Heave, Dof::Pitch), // Z_q̇ (from the pitch run's heave force)
    (Dof::Yaw, Dof::Sway),    // N_v̇ (from the sway run's yaw moment)
    (Dof::Sway, Dof::Yaw),    // Y_ṙ (from the yaw run's sway force)
];

/// The added-mass file: the diagonal of every mode studied and the coupling entries.
/// `rho` is the water the cases ran in (1000 kg/m³; sim6dof rescales to its own ρ).
pub fn build_file(studies: &[ModeStudy], rho: f64, provenance: &str) -> AddedMassFile {
    let mut file = AddedMassFile::new(
        format!("REMUS 100 hull + 4 cruciform fins (flow::Shape::remus100(true)), moments about the CB; {provenance}"),
        rho,
        [0.0; 3],
    );
    for st in studies {
        let e = st.estimate();
        file.set(Entry {
            row: st.mode,
            col: st.mode,
            value: e.value,
            uncertainty: Some(e.uncertainty),
            method: format!(
                "free oscillation (thesis §3.2), finest grid {} (h = {:.4} m), uncertainty: {}{}",
                st.finest().level,
                st.finest().h,
                e.how,
                st.from_symmetry
                    .as_ref()
                    .map_or(String::new(), |s| format!("; from {s}"))
            ),
        });
        let f = st.finest();
        file.runs.push(OscillationRun {
            mode: st.mode,
            virtual_mass: f.mass,
            spring: f.spring,
            excitation: f.excitation.unwrap_or(0.05),
            t_vacuum: f.t_vacuum,
            t_water: f.t_water,
            omega_d: 2.0 * std::f64::consts::PI / f.t_water,
            decay_rate: f.sigma,
            omega_n: (f.spring / (f.mass + f.added_mass)).sqrt(),
            damping_ratio: f.damping_ratio,
            linear_damping: f.linear_damping,
            added_mass: f.added_mass,
            added_mass_from_damped: f.added_mass_thesis_way,
            uncertainty: f.fit_uncertainty,
            cells: f.cells,
            dt: f.dt,
            periods: f.steps as f64 * f.dt / f.t_water,
            wall_time_s: f.wall_time_s,
        });
    }
    for (row, col) in COUPLINGS {
        let Some(st) = studies.iter().find(|s| s.mode == col) else {
            continue;
        };
        let Some((v, se, diff)) = st.cross(row) else {
            continue;
        };
        // The transpose from the other run, where there is one: potential-flow M_A is
        // symmetric, so their disagreement is part of the uncertainty.
        let transpose = studies
            .iter()
            .find(|s| s.mode == row)
            .and_then(|s| s.cross(col))
            .map(|(t, _, _)| (v - t).abs() / 2.0)
            .unwrap_or(0.0);
        let u = se.hypot(diff.unwrap_or(0.0)).hypot(transpose);
        file.set(Entry {
            row,
            col,
            value: v,
            uncertainty: Some(u),
            method: format!(
                "in-phase cross-force of the {} run regressed on its acceleration{}",
                mode_name(col),
                st.from_symmetry
                    .as_ref()
                    .map_or(String::new(), |s| format!("; from {s}"))
            ),
        });
    }
    file
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(level: &str, h: f64, m_a: f64, cross: Vec<(Dof, f64, f64)>) -> RunSummary {
        RunSummary {
            mode: Dof::Heave,
            level: level.into(),
            h,
            cells: 1,
            dt: 0.01,
            steps: 100,
            mass: 30.5,
            spring: 4392.0,
            t_vacuum: std::f64::consts::FRAC_PI_6,
            t_water: 0.75,
            added_mass: m_a,
            added_mass_thesis_way: m_a,
            fit_uncertainty: 0.01,
            sigma: 0.1,
            damping_ratio: 0.01,
            linear_damping: 1.0,
            wall_time_s: 1.0,
            excitation: None,
            grid_added_mass: [[0.0; 6]; 6],
            cross,
        }
    }

    #[test]
    fn second_order_grid_study_gives_the_gci_and_the_limit() {
        // m_a(h) = 30 + 100 h²: exact second-order convergence, ratio √2.
        let hs = [0.04, 0.04 / LEVEL_RATIO, 0.02];
        let runs: Vec<_> = ["coarse", "medium", "production"]
            .iter()
            .zip(hs)
            .map(|(l, h)| run(l, h, 30.0 + 100.0 * h * h, vec![(Dof::Pitch, 1.5, 0.01)]))
            .collect();
        let st = ModeStudy {
            mode: Dof::Heave,
            runs,
            from_symmetry: None,
        };
        let e = st.estimate();
        assert!((e.observed_order.unwrap() - 2.0).abs() < 1e-9);
        assert!((e.extrapolated.unwrap() - 30.0).abs() < 1e-9);
        // GCI = 1.25 |f2 − f1| / (r^p − 1) = 1.25 · 0.04 / 1 = 0.05, combined with the fit's 0.01.
        assert!((e.uncertainty - 0.05f64.hypot(0.01)).abs() < 1e-9, "{e:?}");
        let f = build_file(&[st], 1000.0, "test");
        assert_eq!(f.get(Dof::Heave, Dof::Heave).unwrap().value, 30.04);
        assert_eq!(f.get(Dof::Pitch, Dof::Heave).unwrap().value, 1.5);
        f.validate().unwrap();
    }

    #[test]
    fn cruciform_mapping_flips_the_coupling_sign() {
        // Measured at the coarse grid: pitch run's heave force gives +1.3267, the yaw run's
        // sway force −1.3267 (and Prestero: Z_q̇ = −1.93, Y_ṙ = +1.93).
        let mut r = run("coarse", 0.045, 3.7, vec![(Dof::Heave, 1.3267, 0.01)]);
        r.mode = Dof::Pitch;
        r.grid_added_mass[4][4] = 3.2;
        r.grid_added_mass[2][4] = 1.05;
        let pitch = ModeStudy {
            mode: Dof::Pitch,
            runs: vec![r],
            from_symmetry: None,
        };
        let yaw = ModeStudy::mapped_from(&pitch, Dof::Yaw);
        assert_eq!(yaw.runs[0].cross, vec![(Dof::Sway, -1.3267, 0.01)]);
        assert_eq!(yaw.runs[0].grid_added_mass[5][5], 3.2);
        assert_eq!(yaw.runs[0].grid_added_mass[1][5], -1.05);
        assert_eq!(yaw.estimate().value, 3.7);
    }
}
