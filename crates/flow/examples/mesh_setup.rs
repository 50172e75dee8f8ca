//! Set-up cost of a mesh body against the analytic shape it was made from: the REMUS 100 hull
//! with fins tessellated at spacing h_t (≈ 200 k triangles at 3.2 mm), written to STL, read
//! back and put on the REMUS roll grid (whole domain, 64 cells per length: ≈ 0.89 M cells);
//! `Simulation::new` (grid, cut-cell mask, Poisson set-up) timed for both bodies, with the
//! resident-memory growth. A wall-clock measurement: say what else ran on the machine.
//!
//! `cargo run --release -p flow --example mesh_setup -- [h_t] [cells_per_length] [lattice]`

use flow::body::mesh::{read_mesh, write_stl, LengthUnit, MeshBody};
use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};
use std::time::Instant;

fn rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmRSS:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<f64>().ok())
            })
        })
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

fn config(body: Shape, cells_per_length: f64) -> FlowConfig {
    FlowConfig {
        grid: GridSpec {
            h: 1.4433 / cells_per_length,
            uniform_half_size: [0.85, 0.23, 0.23],
            far_field: 4.0,
            stretch: 1.1,
            symmetry: [false; 3],
            refine: Vec::new(),
        },
        fluid: Fluid {
            rho: 1000.0,
            nu: 0.0,
        },
        body,
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall: Wall::FreeSlip,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .take(2)
        .map(|a| a.parse::<f64>())
        .collect::<Result<_, _>>()?;
    let h_t = args.first().copied().unwrap_or(0.0032);
    let cpl = args.get(1).copied().unwrap_or(64.0);
    let remus = Shape::remus100(true);
    let t0 = Instant::now();
    // Surface shells (vertices on the exact surface) by default; `lattice` as a third
    // argument: the single-surface marching-tetrahedra tessellation.
    let lattice = std::env::args().nth(3).is_some_and(|a| a == "lattice");
    let mesh = if lattice {
        flow::body::tessellate::tessellate(&remus, h_t)
    } else {
        flow::body::surface::surface_mesh(&remus, h_t)
    };
    let t_tess = t0.elapsed().as_secs_f64();
    let path = std::env::temp_dir().join(format!("remus-{h_t}.stl"));
    write_stl(&path, &mesh)?;
    let t1 = Instant::now();
    let (mesh, stats) = read_mesh(&path, LengthUnit::Metre)?;
    let t_read = t1.elapsed().as_secs_f64();
    println!(
        "tessellated at h_t = {h_t} m in {t_tess:.1} s: {} triangles, {} vertices; read + checked in {t_read:.2} s",
        stats.triangles, stats.vertices
    );
    for (name, body) in [
        ("analytic REMUS (Union of Myring + 4 fins)", remus.clone()),
        ("mesh (STL read back)", {
            let t = Instant::now();
            let m = Shape::Mesh(MeshBody::from_mesh(mesh.clone(), "remus.stl")?);
            println!("BVH built in {:.2} s", t.elapsed().as_secs_f64());
            m
        }),
    ] {
        let rss0 = rss_mib();
        let t = Instant::now();
        let mut sim = Simulation::new(config(body, cpl))?;
        let t_new = t.elapsed().as_secs_f64();
        let rss1 = rss_mib();
        let t = Instant::now();
        let ma = sim.added_mass()?;
        println!(
            "{name}: {} cells, Simulation::new {t_new:.1} s, RSS +{:.0} MiB; grid M_A (6 Poisson solves, {:.1} s): heave {:.4} kg, pitch {:.4} kg·m², surge {:.4} kg",
            sim.cells(),
            rss1 - rss0,
            t.elapsed().as_secs_f64(),
            ma[2][2],
            ma[4][4],
            ma[0][0]
        );
    }
    Ok(())
}
