//! The load distribution along the body's x axis: the force on each slice of the hull, its
//! pressure and friction parts apart, written by every tow as `sections.csv`. Where along
//! the hull a side force or a drag comes from is what a designer and a model check need
//! (a slender-body estimate puts the potential side force on the ends, the viscous one on
//! the afterbody).
//!
//! Pressure: each cut cell's share p_c g_c of the pressure force (the same sum as the solver's
//! pressure force, binned by the cell centre's x). Friction: each wall-model column's
//! ρ τ_w S along its component at the column's face centre (τ_w at the last step; the force
//! history's friction uses the predictor's AB2 weights, so the two differ by a step's
//! change). Under no-slip or free slip the friction columns are zero. Whole body: the mirror
//! planes' factors are applied, so the slices add up to the history's force.

use flow::Simulation;
use std::fmt::Write as _;

/// The file a tow writes its sections to.
pub const SECTIONS_FILE: &str = "sections.csv";

/// One slice x ∈ [x_lo, x_hi) of the hull (body axes, in the coordinates the body is defined in).
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    pub x_lo: f64,
    pub x_hi: f64,
    /// Pressure force (X, Y, Z) on the slice [N].
    pub pressure: [f64; 3],
    /// Friction force (X, Y, Z) on the slice [N].
    pub friction: [f64; 3],
}

/// The loads of `sim`'s body in slices two grid cells wide along x, from the first to the
/// last cell that the body cuts (so the slices of two runs on one grid are the same), fluid
/// density `rho`. A wall column belongs to the cell its face centre lies in (an x-face to
/// the cell above its edge), clamped to the first and last slice.
pub fn sectional_loads(sim: &Simulation, rho: f64) -> Vec<Section> {
    let g = sim.grid();
    let mask = sim.mask();
    let p = sim.pressure();
    let sym = sim.symmetry_factor();
    let cell_i: Vec<usize> = mask
        .body_cells
        .iter()
        .map(|bc| g.position(bc.padded)[0])
        .collect();
    let (Some(&lo), Some(&hi)) = (cell_i.iter().min(), cell_i.iter().max()) else {
        return Vec::new();
    };
    let bins = (hi - lo) / 2 + 1;
    let bin = |i: usize| (i.saturating_sub(lo) / 2).min(bins - 1);
    let mut out: Vec<Section> = (0..bins)
        .map(|b| Section {
            x_lo: g.edge[0][lo + 2 * b],
            x_hi: g.edge[0][(lo + 2 * b + 2).min(hi + 1)],
            pressure: [0.0; 3],
            friction: [0.0; 3],
        })
        .collect();
    for (bc, &i) in mask.body_cells.iter().zip(&cell_i) {
        let s = &mut out[bin(i)];
        for j in 0..3 {
            s.pressure[j] += p[bc.cell] * bc.g[j] * sym[j];
        }
    }
    if let (Some(wm), Some(profiles)) = (sim.wall_model(), sim.wall_profiles()) {
        for (c, col) in wm.columns.iter().enumerate() {
            let f = rho * wm.stress(profiles, c) * col.unit_load[col.comp];
            out[bin(g.position(col.padded)[0])].friction[col.comp] += f * sym[col.comp];
        }
    }
    out
}

/// The sections as CSV: slice bounds [m], the forces per slice [N] and per unit length
/// [N/m], pressure and friction apart.
pub fn to_csv(sections: &[Section]) -> String {
    let mut s = String::from(
        "x_lo_m,x_hi_m,px_n,py_n,pz_n,fx_n,fy_n,fz_n,px_n_per_m,py_n_per_m,pz_n_per_m,fx_n_per_m,fy_n_per_m,fz_n_per_m\n",
    );
    for sec in sections {
        let w = sec.x_hi - sec.x_lo;
        let _ = write!(s, "{:e},{:e}", sec.x_lo, sec.x_hi);
        for v in sec.pressure.iter().chain(&sec.friction) {
            let _ = write!(s, ",{v:e}");
        }
        for v in sec.pressure.iter().chain(&sec.friction) {
            let _ = write!(s, ",{:e}", v / w);
        }
        s.push('\n');
    }
    s
}

/// The file a tow with `--field` writes its wall-model columns to.
pub const WALL_FILE: &str = "wall.csv";

/// Every wall-model column of `sim` at the last step, one row each: its face centre [m]
/// (body coordinates), velocity component, matching height [m], the wall area it stands for
/// [m²], the resolved slip relative to the wall U_e [m/s], its wall stress τ_w/ρ [m²/s²]
/// (along the component, on the body) and y_m⁺ = y_m |τ_w/ρ|^{1/2}/ν of its own component.
/// Where on the hull the friction comes from, and how the matching height and the slip vary
/// with the cut (a grid-aligned wall against an inclined one). Empty (header only) without a
/// wall model.
pub fn wall_columns_csv(sim: &Simulation) -> String {
    let mut s = String::from(
        "x_m,y_m,z_m,comp,height_m,area_m2,slip_m_per_s,tau_over_rho_m2_per_s2,y_plus\n",
    );
    let (Some(wm), Some(profiles)) = (sim.wall_model(), sim.wall_profiles()) else {
        return s;
    };
    let u = sim.velocity();
    let v_body = sim.state().v;
    let pivot = sim.config().pivot;
    let nu = sim.config().fluid.nu;
    for (c, col) in wm.columns.iter().enumerate() {
        let slip = u[col.comp][col.padded]
            - flow::mask::rigid_velocity(&v_body, col.x_face, pivot, col.comp);
        let tau = wm.stress(profiles, c);
        let y_plus = col.height * tau.abs().sqrt() / nu;
        let [x, y, z] = col.x_face;
        let _ = writeln!(
            s,
            "{x:e},{y:e},{z:e},{},{:e},{:e},{slip:e},{tau:e},{y_plus:e}",
            col.comp, col.height, col.unit_load[col.comp]
        );
    }
    s
}

/// Read a `sections.csv` (ours, or another code's in the same columns).
pub fn read_csv(path: &std::path::Path) -> anyhow::Result<Vec<Section>> {
    let text =
        std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("");
    if !header.starts_with("x_lo_m,x_hi_m,px_n,py_n,pz_n,fx_n,fy_n,fz_n") {
        anyhow::bail!("{}: not a sections.csv (header {header:?})", path.display());
    }
    let mut out = Vec::new();
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let v: Vec<f64> = line
            .split(',')
            .take(8)
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| anyhow::anyhow!("{}: line {}: {e}", path.display(), n + 2))?;
        if v.len() != 8 {
            anyhow::bail!("{}: line {}: 8 numbers expected", path.display(), n + 2);
        }
        out.push(Section {
            x_lo: v[0],
            x_hi: v[1],
            pressure: [v[2], v[3], v[4]],
            friction: [v[5], v[6], v[7]],
        });
    }
    Ok(out)
}

/// The force (pressure + friction, X Y Z) [N] on each stretch of x between consecutive
/// `edges` (ascending), with one open stretch below the first edge and one above the last. A
/// slice that straddles an edge is split in proportion to its length (its load taken as
/// uniform along it): assigning whole slices by their centre moves up to half a slice's load
/// across an edge, and two grids' slices (two cells wide) differ in width, which on SUBOFF at
/// 6° shifted up to 10 N between the stern and the afterbody.
pub fn stretch_loads(sections: &[Section], edges: &[f64]) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]; edges.len() + 1];
    for sec in sections {
        let w = sec.x_hi - sec.x_lo;
        for (k, load) in out.iter_mut().enumerate() {
            let lo = if k == 0 {
                f64::NEG_INFINITY
            } else {
                edges[k - 1]
            };
            let hi = edges.get(k).copied().unwrap_or(f64::INFINITY);
            let overlap = sec.x_hi.min(hi) - sec.x_lo.max(lo);
            if overlap <= 0.0 {
                continue;
            }
            let share = if w > 0.0 { overlap / w } else { 1.0 };
            for (j, l) in load.iter_mut().enumerate() {
                *l += share * (sec.pressure[j] + sec.friction[j]);
            }
        }
    }
    out
}

/// The stretch table of [`stretch_loads`] for labelled runs, as text: one row per run and
/// force component (X, Y), one column per stretch and the whole body.
pub fn stretch_table(runs: &[(String, Vec<Section>)], edges: &[f64]) -> String {
    let mut head = match (edges.first(), edges.last()) {
        (Some(first), Some(last)) => {
            let mut h = vec![format!("< {first}")];
            h.extend(edges.windows(2).map(|w| format!("{} to {}", w[0], w[1])));
            h.push(format!("> {last}"));
            h
        }
        _ => vec!["all x".to_string()],
    };
    head.push("whole body".into());
    let mut s = format!(
        "load [N] over stretches of x [m]\n| run | force | {} |\n",
        head.join(" | ")
    );
    let _ = writeln!(s, "|---|---|{}", "---|".repeat(head.len()));
    for (label, sections) in runs {
        let loads = stretch_loads(sections, edges);
        for (j, name) in [(0, "X"), (1, "Y")] {
            let mut row = format!("| {label} | {name} |");
            for l in &loads {
                let _ = write!(row, " {:+.1} |", l[j]);
            }
            let total: f64 = loads.iter().map(|l| l[j]).sum();
            let _ = writeln!(s, "{row} {total:+.1} |");
        }
    }
    s
}

/// `stem`.png/svg: for each labelled set of sections, the axial and side force per unit
/// length (pressure + friction) along x, and each summed from the stern (where along the
/// hull two runs part).
pub fn plot(
    stem: &std::path::Path,
    title: &str,
    runs: &[(String, Vec<Section>)],
) -> anyhow::Result<()> {
    use plot::{Chart, Series};
    let per_m = |s: &[Section], j: usize| -> Vec<(f64, f64)> {
        s.iter()
            .map(|c| {
                let w = c.x_hi - c.x_lo;
                (0.5 * (c.x_lo + c.x_hi), (c.pressure[j] + c.friction[j]) / w)
            })
            .collect()
    };
    let from_stern = |s: &[Section], j: usize| -> Vec<(f64, f64)> {
        let mut total = 0.0;
        let mut pts = vec![(s.first().map_or(0.0, |c| c.x_lo), 0.0)];
        for c in s {
            total += c.pressure[j] + c.friction[j];
            pts.push((c.x_hi, total));
        }
        pts
    };
    let names = ["axial", "side"];
    let letters = ["X", "Y"];
    let mut charts = Vec::new();
    // Row 1 per unit length, row 2 summed from the stern; column 1 X, column 2 Y.
    for cumulative in [false, true] {
        for j in 0..2 {
            let (suffix, y_label) = if cumulative {
                (" from the stern", format!("Σ {} aft of x [N]", letters[j]))
            } else {
                ("", format!("{} per length [N/m]", letters[j]))
            };
            let mut c = Chart::new(
                format!("{title}: {} force{suffix}", names[j]),
                "x [m]",
                y_label,
            );
            for (label, s) in runs {
                let pts = if cumulative {
                    from_stern(s, j)
                } else {
                    per_m(s, j)
                };
                c = c.with(Series::line(label.clone(), pts));
            }
            charts.push(c);
        }
    }
    plot::save_panels(stem, &charts, 2, (620, 400))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Slices straddling the edges are split by length: a uniform load of 10 N/m along
    /// x ∈ [0, 1) in slices 0.3 m wide (the last 0.1 m) gives 10 N/m × the stretch's length on
    /// each stretch, the stretches add up to the whole, and a slice wholly inside one stretch
    /// goes there whole.
    #[test]
    fn stretches_split_the_slices_by_length() {
        let secs: Vec<Section> = [0.0, 0.3, 0.6, 0.9]
            .iter()
            .map(|&x0: &f64| {
                let x1 = (x0 + 0.3).min(1.0);
                Section {
                    x_lo: x0,
                    x_hi: x1,
                    pressure: [0.0, 6.0 * (x1 - x0), 0.0],
                    friction: [1.0 * (x1 - x0), 4.0 * (x1 - x0), 0.0],
                }
            })
            .collect();
        let loads = stretch_loads(&secs, &[0.25, 0.7]);
        let want = [2.5, 4.5, 3.0];
        for (l, w) in loads.iter().zip(want) {
            assert!((l[1] - w).abs() < 1e-12, "{loads:?}");
            assert!((l[0] - 0.1 * w).abs() < 1e-12, "{loads:?}");
        }
        let whole = stretch_loads(&secs, &[-1.0, 2.0]);
        assert!((whole[1][1] - 10.0).abs() < 1e-12 && whole[0] == [0.0; 3] && whole[2] == [0.0; 3]);
        let t = stretch_table(&[("a".into(), secs.clone())], &[0.25, 0.7]);
        assert!(t.contains("| a | Y | +2.5 | +4.5 | +3.0 | +10.0 |"), "{t}");
        // No edges: one stretch, the whole hull (no panic).
        let t = stretch_table(&[("a".into(), secs)], &[]);
        assert!(
            t.contains("| all x | whole body |") && t.contains("| a | Y | +10.0 | +10.0 |"),
            "{t}"
        );
    }
}
