//! Where the set-up time goes (issue 11 item 5): the grid, each phase of the mask
//! (`Mask::new_timed`), the whole `Simulation::new` (grid + mask + multigrid + slip ghosts),
//! and one unit-pressure solve (the grid's own added mass of the oscillating DOF), for the
//! validation cases' grids built as `addmass` builds them (uniform region = body + max(4h,
//! L/10), free slip, inviscid) and the REMUS 100 matrix case's production grid. A wall-clock
//! measurement: say what else ran on the machine (`uptime`).
//!
//! `cargo run --release -p flow --example setup_phases -- <case> [cells_per_length]`
//! with case `sphere` (validation sphere-small.ron, full tier 48), `ellipsoid` (axial,
//! ellipsoid-auto.ron, full tier 112), `cube` (cube-small.ron), `remus` (hull + fins, the
//! matrix case, production 64), `suboff`.

use flow::mask::Mask;
use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};
use std::time::Instant;

struct Config {
    body: Shape,
    length: f64,
    half: [f64; 3],
    far_field: f64,
    stretch: f64,
    symmetry: [bool; 3],
    /// Uniform half-size when the case fixes it (REMUS matrix case).
    uniform: Option<[f64; 3]>,
}

fn case(name: &str) -> Option<(Config, f64)> {
    Some(match name {
        "sphere" => (
            Config {
                body: Shape::Sphere { radius: 0.31 },
                length: 0.62,
                half: [0.31; 3],
                far_field: 6.2,
                stretch: 1.08,
                symmetry: [false, true, true],
                uniform: None,
            },
            48.0,
        ),
        "ellipsoid" => {
            let a = [0.665, 0.0955, 0.0955];
            (
                Config {
                    body: Shape::Ellipsoid { semi_axes: a },
                    length: 1.33,
                    half: a,
                    far_field: 6.65,
                    stretch: 1.08,
                    symmetry: [false, true, true],
                    uniform: None,
                },
                112.0,
            )
        }
        "cube" => (
            Config {
                body: Shape::Cuboid { size: [0.1; 3] },
                length: 0.1,
                half: [0.05; 3],
                far_field: 1.0,
                stretch: 1.08,
                symmetry: [false, true, true],
                uniform: None,
            },
            24.0,
        ),
        "remus" => (
            Config {
                body: Shape::remus100(true),
                length: 1.4433,
                half: [0.0; 3],
                far_field: 4.0,
                stretch: 1.1,
                symmetry: [false; 3],
                uniform: Some([0.85, 0.23, 0.23]),
            },
            64.0,
        ),
        "suboff" => {
            let body = Shape::Suboff(Default::default());
            let (lo, hi) = body.bounding_box();
            let half = [0, 1, 2].map(|k| lo[k].abs().max(hi[k].abs()));
            (
                Config {
                    body,
                    length: hi[0] - lo[0],
                    half,
                    far_field: 3.0 * (hi[0] - lo[0]),
                    stretch: 1.1,
                    symmetry: [false, true, false],
                    uniform: None,
                },
                64.0,
            )
        }
        _ => return None,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "sphere".into());
    let (c, default_cpl) = case(&name).ok_or(format!(
        "unknown case {name:?}: sphere, ellipsoid, cube, remus, suboff"
    ))?;
    let cpl: f64 = match args.next() {
        Some(a) => a.parse()?,
        None => default_cpl,
    };
    let h = c.length / cpl;
    // addmass's rule (case.rs): margin max(1.5·amplitude, 4h, L/10) around the body.
    let margin = (4.0 * h).max(0.1 * c.length);
    let uniform = c
        .uniform
        .unwrap_or_else(|| [0, 1, 2].map(|d| c.half[d] + margin));
    let cfg = FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: uniform,
            far_field: c.far_field,
            stretch: c.stretch,
            symmetry: c.symmetry,
            refine: Vec::new(),
        },
        fluid: Fluid {
            rho: 1000.0,
            nu: 0.0,
        },
        body: c.body,
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall: Wall::FreeSlip,
    };
    let t = Instant::now();
    let grid = flow::grid::Grid::from_spec(&cfg.grid, cfg.pivot)?;
    let t_grid = t.elapsed().as_secs_f64();
    let (mask, tm) = Mask::new_timed(&grid, &cfg.body, cfg.pivot, false)?;
    let cells = grid.cells();
    println!(
        "{name} at {cpl} cells/L: {cells} cells {:?}, {} cut cells, {} wall links",
        grid.n,
        mask.cut_cells,
        mask.wall_links.len()
    );
    println!(
        "grid {t_grid:.3} s; mask {:.3} s = faces {:.3} + cells {:.3} + dual volumes {:.3} + body cells {:.3} + links {:.3} ({:.0} ns/cell)",
        tm.total(),
        tm.faces,
        tm.cells,
        tm.dual_volumes,
        tm.body_cells,
        tm.links,
        1e9 * tm.total() / cells as f64
    );
    drop(mask);
    let t = Instant::now();
    let mut sim = Simulation::new(cfg)?;
    let t_sim = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let col = sim.added_mass_column(0)?;
    let t_unit = t.elapsed().as_secs_f64();
    println!(
        "Simulation::new {t_sim:.3} s (grid + mask + multigrid + ghosts; so {:.3} s beyond grid + mask); one unit-pressure solve {t_unit:.3} s (grid M_A[0][0] = {:?})",
        t_sim - t_grid - tm.total(),
        col[0]
    );
    Ok(())
}
