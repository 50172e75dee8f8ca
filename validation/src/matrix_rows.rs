//! Rows of the full tier for the 6×6 matrix (issue 10): every entry of an oscillation matrix
//! against an exact one, judged against the largest entry of its 3×3 block.
//!
//! - `ellipsoid 3:2:1 rotated`: `addmass matrix` on configs/matrix/ellipsoid-321.ron, all 21
//!   independent entries against Lamb's closed form turned by (20°, 30°, 40°)
//!   (`addmass::triaxial`); tolerance 1 % of each block's largest entry.
//! - `sphere offset`: configs/matrix/sphere-offset.ron, the coupling and rotational entries
//!   against the parallel-axis transform of ½ρV (`amfile::move_reference_point`).
//! - `REMUS STL round trip`: the built-in hull with fins, written to STL
//!   (`flow::body::surface`, 5 mm) and read back: the grid's own 6×6 matrix of both bodies on
//!   the production grid (whole domain, six Poisson solves each), within 0.5 %.

use addmass::case::Resolution;
use addmass::matrix::{MatrixCase, MatrixRun};
use std::path::Path;
use std::time::Instant;

/// One matrix row's result.
pub struct MatrixRow {
    pub name: String,
    /// Largest |error| / largest |exact| of each block (translation, coupling, rotation).
    pub block_errors: [f64; 3],
    pub tolerance: f64,
    pub wall_s: f64,
    pub note: String,
}

impl MatrixRow {
    pub fn passed(&self) -> bool {
        self.block_errors.iter().all(|e| *e <= self.tolerance)
    }
}

/// Blocks: 0 translation (rows, cols < 3), 1 coupling, 2 rotation. The coupling block of a
/// centred body is exactly zero; its scale is then √(max translation × max rotation) [kg·m].
fn block_errors(m: &[[f64; 6]; 6], exact: &[[f64; 6]; 6]) -> [f64; 3] {
    let block = |r: usize, c: usize| match (r < 3, c < 3) {
        (true, true) => 0,
        (false, false) => 2,
        _ => 1,
    };
    let mut scale = [0.0f64; 3];
    let mut err = [0.0f64; 3];
    for r in 0..6 {
        for c in 0..6 {
            let b = block(r, c);
            scale[b] = scale[b].max(exact[r][c].abs());
            err[b] = err[b].max((m[r][c] - exact[r][c]).abs());
        }
    }
    if scale[1] == 0.0 {
        scale[1] = (scale[0] * scale[2]).sqrt();
    }
    [0, 1, 2].map(|b| err[b] / scale[b])
}

fn run_matrix(config: &Path, cells: f64, out: &Path) -> anyhow::Result<[[f64; 6]; 6]> {
    let mut m = MatrixCase::load(config).map_err(|e| anyhow::anyhow!("{e}"))?;
    m.grid.resolution = Resolution::CellsPerLength(cells);
    m.validate()
        .map_err(|e| anyhow::anyhow!("{}: {e}", config.display()))?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (_, file) = addmass::matrix::run(
        &m,
        out,
        &MatrixRun {
            jobs: cores,
            threads_per_job: 1,
            rerun: false,
            collect: false,
            only: None,
        },
        &|s: &str| eprintln!("   {s}"),
    )?
    .ok_or_else(|| anyhow::anyhow!("no matrix"))?;
    Ok(file.matrix())
}

/// The triaxial ellipsoid row.
pub fn ellipsoid(configs: &Path, out: &Path, cells: f64, tol: f64) -> anyhow::Result<MatrixRow> {
    let t0 = Instant::now();
    let path = configs.join("matrix/ellipsoid-321.ron");
    let measured = run_matrix(&path, cells, &out.join("ellipsoid-321"))?;
    let m = MatrixCase::load(&path).map_err(|e| anyhow::anyhow!("{e}"))?;
    let flow::Shape::Placed(p) = &m.body else {
        anyhow::bail!("{}: the body is not a placed ellipsoid", path.display());
    };
    let flow::Shape::Ellipsoid { semi_axes } = p.shape.as_ref() else {
        anyhow::bail!("{}: the body is not a placed ellipsoid", path.display());
    };
    let exact = addmass::triaxial::rotated(
        &addmass::triaxial::added_mass(semi_axes.map(|a| a * p.scale), m.fluid.rho),
        &p.rotation(),
    );
    Ok(MatrixRow {
        name: format!("ellipsoid 3:2:1 turned (20°, 30°, 40°), 21 entries, {cells} cells/L"),
        block_errors: block_errors(&measured, &exact),
        tolerance: tol,
        wall_s: t0.elapsed().as_secs_f64(),
        note: format!(
            "exact M_uu {:.4} kg, M_ww {:.4} kg, M_pp {:.5} kg·m²; measured {:.4}, {:.4}, {:.5}",
            exact[0][0], exact[2][2], exact[3][3], measured[0][0], measured[2][2], measured[3][3]
        ),
    })
}

/// The offset sphere row.
pub fn sphere_offset(
    configs: &Path,
    out: &Path,
    cells: f64,
    tol: f64,
) -> anyhow::Result<MatrixRow> {
    let t0 = Instant::now();
    let path = configs.join("matrix/sphere-offset.ron");
    let measured = run_matrix(&path, cells, &out.join("sphere-offset"))?;
    let m = MatrixCase::load(&path).map_err(|e| anyhow::anyhow!("{e}"))?;
    let flow::Shape::Translated { offset, shape } = &m.body else {
        anyhow::bail!("{}: the body is not a translated sphere", path.display());
    };
    let flow::Shape::Sphere { radius } = shape.as_ref() else {
        anyhow::bail!("{}: the body is not a translated sphere", path.display());
    };
    let half = addmass::reference::sphere_added_mass(m.fluid.rho, *radius);
    let mut about_centre = [[0.0; 6]; 6];
    for (i, row) in about_centre.iter_mut().enumerate().take(3) {
        row[i] = half;
    }
    let exact = amfile::move_reference_point(&about_centre, *offset, [0.0; 3]);
    Ok(MatrixRow {
        name: format!("sphere offset {offset:?} from the origin, {cells} cells/L"),
        block_errors: block_errors(&measured, &exact),
        tolerance: tol,
        wall_s: t0.elapsed().as_secs_f64(),
        note: format!(
            "½ρV = {half:.5} kg; X_q exact {:.5}, measured {:.5} kg·m; K_p exact {:.6}, measured {:.6} kg·m²",
            exact[0][4], measured[0][4], exact[3][3], measured[3][3]
        ),
    })
}

/// The REMUS STL round trip (the grid's own matrices).
pub fn remus_stl(out: &Path, cells: f64, tol: f64) -> anyhow::Result<MatrixRow> {
    let t0 = Instant::now();
    let built_in = flow::Shape::remus100(true);
    let stl = out.join("remus100.stl");
    std::fs::create_dir_all(out)?;
    let mesh = flow::body::surface::surface_mesh(&built_in, 0.005);
    flow::body::mesh::write_stl(&stl, &mesh)?;
    let mut from_stl = flow::Shape::Mesh(flow::body::MeshBody::new(
        stl.clone(),
        flow::body::LengthUnit::Metre,
    ));
    from_stl
        .prepare(Path::new("."))
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let grid = |body: flow::Shape| -> anyhow::Result<[[f64; 6]; 6]> {
        let cfg = flow::FlowConfig {
            grid: flow::GridSpec {
                h: 1.4433 / cells,
                uniform_half_size: [0.85, 0.23, 0.23],
                far_field: 4.0,
                stretch: 1.1,
                symmetry: [false; 3],
                refine: Vec::new(),
            },
            fluid: flow::Fluid {
                rho: 1000.0,
                nu: 0.0,
            },
            body,
            pivot: [0.0; 3],
            turbulence: flow::Turbulence::Laminar,
            wall: flow::Wall::FreeSlip,
        };
        let mut sim = flow::Simulation::new(cfg).map_err(|e| anyhow::anyhow!("{e}"))?;
        sim.added_mass().map_err(|e| anyhow::anyhow!("{e}"))
    };
    let a = grid(built_in)?;
    let b = grid(from_stl)?;
    let worst_rel = (0..6)
        .flat_map(|r| (0..6).map(move |c| (r, c)))
        .filter(|&(r, c)| a[r][c].abs() > 1e-6 * a[r][r].abs().max(a[c][c].abs()))
        .map(|(r, c)| ((b[r][c] - a[r][c]) / a[r][c]).abs())
        .fold(0.0, f64::max);
    Ok(MatrixRow {
        name: format!(
            "REMUS hull + fins, STL ({} triangles) vs built-in, grid M_A at {cells} cells/L",
            mesh.triangles.len()
        ),
        block_errors: block_errors(&b, &a),
        tolerance: tol,
        wall_s: t0.elapsed().as_secs_f64(),
        note: format!(
            "worst entry relative to itself {:.3} %; heave {:.4} vs {:.4} kg, pitch {:.4} vs {:.4} kg·m², roll {:.5} vs {:.5} kg·m²",
            100.0 * worst_rel,
            b[2][2],
            a[2][2],
            b[4][4],
            a[4][4],
            b[3][3],
            a[3][3]
        ),
    })
}

/// The markdown table of the matrix rows.
pub fn table(rows: &[MatrixRow], failed: &[(String, String)]) -> String {
    let mut s = String::from("\n| matrix case | translation block | coupling block | rotation block | tolerance | wall [s] | notes |\n|---|---|---|---|---|---|---|\n");
    for r in rows {
        let mark = if r.passed() { "✓" } else { "✗" };
        s.push_str(&format!(
            "| {} | {:.3} % | {:.3} % | {:.3} % {mark} | {:.1} % | {:.0} | {} |\n",
            r.name,
            100.0 * r.block_errors[0],
            100.0 * r.block_errors[1],
            100.0 * r.block_errors[2],
            100.0 * r.tolerance,
            r.wall_s,
            r.note
        ));
    }
    for (n, e) in failed {
        s.push_str(&format!("| {n} | failed: {e} | | | | | |\n"));
    }
    s
}
