//! The tables of docs/remus.md, written from the results (between the markers
//! `<!-- remus:begin -->` and `<!-- remus:end -->`; the text around them is kept).

use crate::matrix::{ModeStudy, COUPLINGS};
use crate::modes::{mode_name, Physics, RunSummary};
use crate::trajectories::Comparison;
use amfile::{AddedMassFile, Dof};
use std::fmt::Write;
use std::path::Path;

pub const BEGIN: &str =
    "<!-- remus:begin (written by `remus report`; edit outside the markers) -->";
pub const END: &str = "<!-- remus:end -->";

/// Prestero's M_A entries (his Appendix B set, ρ = 1030), as M_A = −derivative.
pub fn prestero(mode: Dof) -> f64 {
    match mode {
        Dof::Surge => 0.93,
        Dof::Sway | Dof::Heave => 35.5,
        Dof::Roll => 0.0704,
        Dof::Pitch | Dof::Yaw => 4.88,
    }
}

/// The thesis's values (ρ = 1000), from its Table 4.7 periods: k (T/2π)² − m (its Table 4.8
/// swaps lateral and vertical; see thesis-cases.md). Roll: not obtained.
pub fn thesis(mode: Dof) -> Option<(f64, f64)> {
    // (T_water, value)
    match mode {
        Dof::Surge => Some((0.5387, 1.785)),
        Dof::Sway => Some((0.7393, 30.30)),
        Dof::Heave => Some((0.7458, 31.38)),
        Dof::Roll => None,
        Dof::Pitch => Some((0.5489, 3.02)),
        Dof::Yaw => Some((0.5506, 3.23)),
    }
}

/// The mode's name in the tables, saying when the runs are its cruciform partner's.
fn label(st: &ModeStudy) -> String {
    match &st.from_symmetry {
        Some(src) => format!("{} ({src})", mode_name(st.mode)),
        None => mode_name(st.mode).to_string(),
    }
}

fn sname(mode: Dof) -> String {
    format!("{}_{}̇", mode.force_letter(), mode.velocity_letter())
}

/// The tables (markdown). `sets[0]` holds the studies the added-mass `file` was made from;
/// the others, other physics' (reported beside it); `dt`: the Δt- and amplitude-study runs
/// with their folder names.
pub fn tables(
    sets: &[(Physics, Vec<ModeStudy>)],
    dt: &[(String, RunSummary)],
    file: &AddedMassFile,
    trajectories: &[Comparison],
    geometry: &[String],
) -> String {
    let (physics, studies) = (&sets[0].0, &sets[0].1);
    let others: Vec<&(Physics, Vec<ModeStudy>)> =
        sets[1..].iter().filter(|(_, st)| !st.is_empty()).collect();
    // The other physics' study of `mode`, one per other physics (None where missing).
    let others_of = |mode: Dof| -> Vec<Option<&ModeStudy>> {
        others
            .iter()
            .map(|(_, st)| st.iter().find(|s| s.mode == mode))
            .collect()
    };
    let other_cols: String = others
        .iter()
        .map(|(p, _)| format!(" {} (finest grid) |", p.name()))
        .collect();
    let mut s = String::new();
    let _ = writeln!(s, "{BEGIN}\n");
    let _ = writeln!(s, "### Geometry (`remus geometry`)\n");
    for g in geometry {
        let _ = writeln!(s, "- {g}");
    }
    let _ = writeln!(
        s,
        "\n### Added mass, diagonal (ρ = 1000 kg/m³; Prestero's at 1030 and rescaled)\n\nThe file's values come from the {} oscillation runs: {}{}.\n",
        physics.name(),
        physics.describe(),
        others
            .iter()
            .map(|(p, _)| format!("; beside them the {} runs' finest value ({})", p.name(), p.describe()))
            .collect::<String>()
    );
    let _ = writeln!(s, "| mode | virtual m or I | T vacuum [s] | T water [s] | computed (finest grid) | uncertainty source | Richardson extrapolated | grid's own −ρgᵀL⁻¹g |{other_cols} thesis T [s] / value | Prestero (ρ=1030) / at ρ=1000 |");
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|{}---|---|",
        "---|".repeat(others.len())
    );
    for st in studies {
        let e = st.estimate();
        let f = st.finest();
        let i = st.mode.index();
        let th = thesis(st.mode).map_or("not obtained".to_string(), |(t, v)| {
            format!("{t:.4} / {v:.3}")
        });
        let o: String = others_of(st.mode)
            .iter()
            .map(|o| {
                o.map_or(" — |".to_string(), |o| {
                    format!(" {:.4} ({}) |", o.finest().added_mass, o.finest().level)
                })
            })
            .collect();
        let _ = writeln!(
            s,
            "| {} ({}) | {} | {:.4} | {:.5} | **{:.4} ± {:.4}** {} | {} | {} | {:.4} |{} {} | {:.4} / {:.4} |",
            label(st),
            sname(st.mode),
            f.mass,
            f.t_vacuum,
            f.t_water,
            e.value,
            e.uncertainty,
            amfile::units(st.mode, st.mode),
            e.how,
            e.extrapolated.map_or("—".into(), |x| format!("{x:.4}")),
            f.grid_added_mass[i][i],
            o,
            th,
            prestero(st.mode),
            prestero(st.mode) * 1000.0 / 1030.0
        );
    }
    let _ = writeln!(s, "\n### Grid study, every run\n\nA mode whose runs are its cruciform partner's, mapped (sway ← heave, yaw ← pitch), is not repeated here; its own runs, where made, show the symmetry.\n");
    let _ = writeln!(s, "| mode | flow | level | h [m] | cells | Δt [s] | steps | T water [s] | m_a (oscillation) | fit ± | m_a thesis way k/ω_d²−m | grid's own | σ [1/s] | wall [s] |");
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (ph, sts) in sets {
        for st in sts.iter().filter(|st| st.from_symmetry.is_none()) {
            for r in &st.runs {
                let i = st.mode.index();
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {:.4} | {} | {:.5} | {} | {:.5} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.0} |",
                    label(st), ph.name(), r.level, r.h, r.cells, r.dt, r.steps, r.t_water, r.added_mass,
                    r.fit_uncertainty, r.added_mass_thesis_way, r.grid_added_mass[i][i], r.sigma, r.wall_time_s
                );
            }
        }
    }
    if !dt.is_empty() {
        let _ = writeln!(s, "\n### Time-step and amplitude study\n\nFolder names: `<mode>` viscous, `<mode>-inviscid`, `<mode>-potential`; `-spp<N>` a step of T_vacuum/N, `-e<e_i>` an amplitude. The reference run of each (the case file's step, the flow's own amplitude) is the same level's row of the grid-study table.\n");
        let _ = writeln!(s, "| run | h [m] | e_i | Δt [s] | T_vacuum/Δt | steps | T water [s] | m_a (phase-corrected) | m_a thesis way k/ω_d²−m | σ [1/s] |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
        for (name, r) in dt {
            let _ = writeln!(
                s,
                "| {} | {:.4} | {} | {:.5} | {:.1} | {} | {:.5} | {:.4} | {:.4} | {:.4} |",
                name,
                r.h,
                r.excitation.unwrap_or(0.05),
                r.dt,
                r.t_vacuum / r.dt,
                r.steps,
                r.t_water,
                r.added_mass,
                r.added_mass_thesis_way,
                r.sigma
            );
        }
    }
    let _ = writeln!(
        s,
        "\n### Damping (finest grid): decay rate and equivalent linear damping\n"
    );
    let _ = writeln!(s, "| mode | flow | σ [1/s] | ζ | 2σ(m + m_a) |");
    let _ = writeln!(s, "|---|---|---|---|---|");
    for (ph, sts) in sets {
        for st in sts.iter().filter(|st| st.from_symmetry.is_none()) {
            let f = st.finest();
            let unit = if st.mode.is_angular() {
                "N·m·s/rad"
            } else {
                "N·s/m"
            };
            let _ = writeln!(
                s,
                "| {} | {} | {:.4} | {:.5} | {:.3} {unit} |",
                mode_name(st.mode),
                ph.name(),
                f.sigma,
                f.damping_ratio,
                f.linear_damping
            );
        }
    }
    let _ = writeln!(
        s,
        "\n### Coupling terms (in-phase cross-force regression, finest grid)\n"
    );
    let _ = writeln!(
        s,
        "| M_A entry | SNAME | computed ± u ({}) |{} grid's own | Prestero (ρ=1030) |",
        physics.name(),
        others
            .iter()
            .map(|(p, _)| format!(" {} |", p.name()))
            .collect::<String>()
    );
    let _ = writeln!(s, "|---|---|---|{}---|---|", "---|".repeat(others.len()));
    for (row, col) in COUPLINGS {
        let (Some(e), Some(st)) = (file.get(row, col), studies.iter().find(|s| s.mode == col))
        else {
            continue;
        };
        // Prestero: Z_q̇ = M_ẇ = −1.93, Y_ṙ = N_v̇ = +1.93 → M_A = +1.93, −1.93.
        let p = if matches!(row, Dof::Heave | Dof::Pitch) {
            1.93
        } else {
            -1.93
        };
        let o: String = others_of(col)
            .iter()
            .map(|o| {
                o.and_then(|o| o.cross(row))
                    .map_or(" — |".to_string(), |(v, _, _)| format!(" {v:+.4} |"))
            })
            .collect();
        let _ = writeln!(
            s,
            "| M_A[{:?}][{:?}] | {}_{}̇ = {:+.4} | {:+.4} ± {:.4} |{} {:+.4} | {:+.2} |",
            row,
            col,
            row.force_letter(),
            col.velocity_letter(),
            -e.value,
            e.value,
            e.uncertainty.unwrap_or(f64::NAN),
            o,
            st.finest().grid_added_mass[row.index()][col.index()],
            p
        );
    }
    // Own runs only (a symmetry-mapped study repeats its partner's wall time).
    let prod: Vec<&RunSummary> = studies
        .iter()
        .filter(|s| s.from_symmetry.is_none())
        .filter_map(|s| s.runs.iter().find(|r| r.level == "production"))
        .collect();
    let total: f64 = prod.iter().map(|r| r.wall_time_s).sum();
    let _ = writeln!(
        s,
        "\n### Timing\n\nProduction-grid {} oscillation runs ({} modes: {}): total wall time {:.0} s = {:.1} min (stepping only; see the conditions below).\n",
        physics.name(),
        prod.len(),
        prod.iter().map(|r| mode_name(r.mode)).collect::<Vec<_>>().join(", "),
        total,
        total / 60.0
    );
    if !trajectories.is_empty() {
        let _ = writeln!(s, "### Trajectories at t = 4 s\n");
        let _ = writeln!(s, "| scenario | depth, Prestero M_A [m] | depth, computed M_A [m] | Δ depth [m] | pitch, Prestero M_A [°] | pitch, computed M_A [°] | Δ pitch [°] |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        for c in trajectories {
            let (p, q) = c.final_depth_pitch();
            let _ = writeln!(
                s,
                "| {} | {:.4} | {:.4} | {:+.4} | {:.3} | {:.3} | {:+.3} |",
                c.scenario,
                p[0],
                q[0],
                q[0] - p[0],
                p[1],
                q[1],
                q[1] - p[1]
            );
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "![grid study](img/remus-grid-study.png)\n");
        for c in trajectories {
            let stem = c.scenario.trim_start_matches("remus100-");
            let _ = writeln!(s, "![{}](img/remus-{stem}.png)\n", c.scenario);
        }
    }
    let _ = writeln!(s, "{END}");
    s
}

/// Replace the marked block of `doc` (or append it, or create the file).
pub fn write_into(doc: &Path, block: &str) -> anyhow::Result<()> {
    let old = std::fs::read_to_string(doc).unwrap_or_default();
    let new = match (old.find(BEGIN), old.find(END)) {
        (Some(a), Some(b)) if b > a => {
            format!("{}{}{}", &old[..a], block.trim_end(), &old[b + END.len()..])
        }
        _ => format!("{old}\n{block}"),
    };
    casefile::write_atomic(doc, new.as_bytes())?;
    Ok(())
}

/// Grid-study plot: each mode's oscillation values (every physics in `sets`) and the grid's
/// own inviscid M_A against h (`<stem>.png` / `.svg`).
pub fn grid_study_plot(sets: &[(Physics, Vec<ModeStudy>)], stem: &Path) -> anyhow::Result<()> {
    let charts: Vec<plot::Chart> = sets[0]
        .1
        .iter()
        .filter(|s| s.from_symmetry.is_none())
        .map(|st| {
            let i = st.mode.index();
            let mut chart = plot::Chart::new(
                format!("{} ({})", mode_name(st.mode), sname(st.mode)),
                "h [mm]",
                format!("M_A [{}]", amfile::units(st.mode, st.mode)),
            );
            for (ph, sts) in sets {
                if let Some(o) = sts.iter().find(|o| o.mode == st.mode) {
                    let pts = o.runs.iter().map(|r| (r.h * 1e3, r.added_mass)).collect();
                    chart = chart.with(plot::Series::markers(
                        format!("free oscillation, {}", ph.name()),
                        pts,
                    ));
                }
            }
            let inv = st
                .runs
                .iter()
                .map(|r| (r.h * 1e3, r.grid_added_mass[i][i]))
                .collect();
            chart.with(plot::Series::markers("grid's own (potential flow)", inv))
        })
        .collect();
    plot::save_panels(stem, &charts, 2, (520, 380)).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    Ok(())
}
