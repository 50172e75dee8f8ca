//! `addmass geometry CASE`: what the body is and how it sits on the grid — volume, displaced
//! mass, wetted area, centroid, bounding box, mesh statistics, cells per length and cut cells —
//! the mask as VTK, and the body as an STL file (closed shells, `flow::body::surface`).

use crate::case::{Case, Setup, Shape};
use flow::body::mesh::MeshStats;
use std::fmt::Write as _;
use std::path::Path;

/// The body's numbers.
#[derive(Clone, Debug)]
pub struct BodyReport {
    pub volume: f64,
    pub centroid: [f64; 3],
    pub bbox: ([f64; 3], [f64; 3]),
    /// Wetted area [m²] and how it was obtained.
    pub wetted_area: (f64, String),
    pub meshes: Vec<(String, MeshStats)>,
}

/// Volume, centroid, box, wetted area and mesh statistics of a prepared shape.
pub fn body_report(shape: &Shape) -> BodyReport {
    let (volume, centroid) = shape.volume_and_centroid(1e-6);
    let bbox = shape.bounding_box();
    let meshes = shape
        .meshes()
        .iter()
        .filter_map(|m| {
            m.loaded()
                .map(|l| (m.file.display().to_string(), l.stats.clone()))
        })
        .collect();
    BodyReport {
        volume,
        centroid,
        bbox,
        wetted_area: wetted_area(shape),
        meshes,
    }
}

/// Wetted area: exact from the triangles for a mesh of non-overlapping shells, by profile
/// quadrature for the SUBOFF hull (both scaled by a placement), otherwise the area of the single-surface tessellation at 1/400 of the body's
/// length (O(h²) from the curvature; a sharp edge is cut there as a chamfer of that width).
pub fn wetted_area(shape: &Shape) -> (f64, String) {
    match shape {
        Shape::Mesh(m) => {
            if let Some(l) = m.loaded().filter(|l| !l.stats.shells_overlap) {
                return (l.stats.area, "exact, from the triangles".into());
            }
        }
        Shape::Suboff(_) => {
            let (_, _, area) = flow::body::SuboffHull::volume_centroid_area();
            return (
                area,
                "profile quadrature of the published offsets (Gauss–Legendre)".into(),
            );
        }
        Shape::Placed(p) => {
            if let Shape::Mesh(_) | Shape::Suboff(_) = p.shape.as_ref() {
                let (a, how) = wetted_area(&p.shape);
                return (a * p.scale * p.scale, how);
            }
        }
        _ => {}
    }
    let (lo, hi) = shape.bounding_box();
    let l = (0..3).map(|d| hi[d] - lo[d]).fold(0.0, f64::max);
    let h = l / 400.0;
    let m = flow::body::tessellate::tessellate(shape, h);
    let area: f64 = m
        .triangles
        .iter()
        .map(|t| {
            let p = t.map(|i| m.vertices[i as usize]);
            let a = [0, 1, 2].map(|d| p[1][d] - p[0][d]);
            let b = [0, 1, 2].map(|d| p[2][d] - p[0][d]);
            let c = [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ];
            0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
        })
        .sum();
    (
        area,
        format!("single-surface tessellation of the union at h = {h:.2e} m"),
    )
}

/// The report as text, with the grid of `case` (its mirror planes as the case has them).
pub fn report(case: &Case, setup: &Setup, vtk: Option<&Path>) -> anyhow::Result<String> {
    let b = body_report(&case.body);
    let rho = case.fluid.rho;
    let mut s = String::new();
    writeln!(s, "body: {}", case.name())?;
    writeln!(s, "  volume                 {:.6e} m³", b.volume)?;
    writeln!(
        s,
        "  displaced mass         {:.4} kg at ρ = {rho} kg/m³",
        rho * b.volume
    )?;
    writeln!(
        s,
        "  wetted area            {:.5} m² ({})",
        b.wetted_area.0, b.wetted_area.1
    )?;
    writeln!(
        s,
        "  volume centroid (CB)   ({:+.5}, {:+.5}, {:+.5}) m, body frame",
        b.centroid[0], b.centroid[1], b.centroid[2]
    )?;
    writeln!(
        s,
        "  bounding box           x [{:+.4}, {:+.4}], y [{:+.4}, {:+.4}], z [{:+.4}, {:+.4}] m",
        b.bbox.0[0], b.bbox.1[0], b.bbox.0[1], b.bbox.1[1], b.bbox.0[2], b.bbox.1[2]
    )?;
    for (file, m) in &b.meshes {
        writeln!(s, "  mesh {file}")?;
        writeln!(
            s,
            "    {} triangles, {} vertices, {} edges, {} closed shell(s){}; edges {:.3e} – {:.3e} m (in the file's frame, metres)",
            m.triangles,
            m.vertices,
            m.edges,
            m.shells,
            if m.shells_overlap { " whose boxes overlap (their union is the body)" } else { "" },
            m.shortest_edge,
            m.longest_edge
        )?;
        writeln!(
            s,
            "    watertight, manifold, consistently oriented; Σ shell volumes {:.6e} m³, area {:.5} m²",
            m.volume_sum, m.area
        )?;
    }
    let t0 = std::time::Instant::now();
    let sim = flow::Simulation::new(crate::cfd::flow_config(case, setup))
        .map_err(|e| anyhow::anyhow!("{}: {e}", case.name()))?;
    let set_up = t0.elapsed().as_secs_f64();
    let g = &setup.grid;
    writeln!(
        s,
        "grid: h = {:.5} m, {:.1} cells per body length ({:.4} m), {:.1} across the thinnest dimension; {} cells (mirror planes {:?}); {} cut cells; set up in {set_up:.1} s",
        g.h,
        setup.body_length / g.h,
        setup.body_length,
        2.0 * setup.half_extent.iter().copied().fold(f64::INFINITY, f64::min) / g.h,
        sim.cells(),
        g.symmetry,
        sim.mask().cut_cells
    )?;
    if let Some(path) = vtk {
        sim.write_vtk(path)
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        writeln!(s, "mask (β per face, u, p) written to {}", path.display())?;
    }
    Ok(s)
}

/// Write the body as binary STL (closed shells at spacing `h`); returns the triangle count.
pub fn write_stl(shape: &Shape, h: f64, path: &Path) -> anyhow::Result<usize> {
    let m = flow::body::surface::surface_mesh(shape, h);
    flow::body::mesh::check(&m, &path.display().to_string())
        .map_err(|e| anyhow::anyhow!("export failed its own check: {e}"))?;
    flow::body::mesh::write_stl(path, &m)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(m.triangles.len())
}
