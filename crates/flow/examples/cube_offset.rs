//! Cube added mass (potential flow, `Simulation::added_mass`, no time stepping) with the cube's
//! faces on grid planes and offset from them by a fraction of a cell.
//!
//! The grid (cell size h, mirror planes y = 0 and z = 0 through the cube's centre) is fixed;
//! the side is s = (2k + 2δ)·h, so each face lies δ cells beyond the grid plane k·h. Reference
//! 0.638 ρ s³ (translation normal to a face). First a 1-D wall check (one row of cells, mirror
//! sides, p = 0 at the far end): the discrete added mass of a plane wall moving normal to
//! itself is the fluid mass behind it, exact to rounding for any offset.
//!
//! cargo run --release -p flow --example cube_offset -- 12 16
//! Diagnostics (2-D, seconds): `-- 12 24 2d` square cylinder table; `-- 12 24 scan` error vs
//! δ in steps of 0.05 (grows about linearly from δ = 0, jumps back at δ = 1); `-- 12 round`
//! square with corners rounded to 2h; `-- dump 0.5` apertures, dual distances and g around
//! the corner; env CUBE_OFFSET_GEOMETRIC_DELTA=1 replaces the dual distance by the centre
//! distance (identical at δ = 0.5, where every δ_f is h already).
//! Finding: the bias comes from the edges (2-D corners), not from the faces; at δ = 0.5 the
//! 2-D offset error converges at order ≈ 4/3 (−2.9/−1.5/−0.69/−0.31 % against the aligned
//! square at 12/24/48/96 cells per side), the order of the r^(2/3) edge singularity.
use flow::grid::{Grid, Side, PAD};
use flow::mask::{Geometry, Mask};
use flow::poisson::Poisson;
use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};

const RHO: f64 = 1000.0;

fn cube(h: f64, side: f64) -> FlowConfig {
    FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [0.5 * side + 2.0 * h; 3],
            // ≥ 10 sides from the centre to each far boundary (blockage ≲ 0.1 %).
            far_field: 10.0 * side,
            stretch: 1.1,
            symmetry: [false, true, true],
            refine: Vec::new(),
        },
        fluid: Fluid { rho: RHO, nu: 0.0 },
        body: Shape::Cuboid { size: [side; 3] },
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall: Wall::FreeSlip,
    }
}

/// A `Geometry` for the mask from a `Shape` (as the solver builds it).
struct Geom<'a>(&'a Shape);

impl Geometry for Geom<'_> {
    fn distance(&self, x: [f64; 3]) -> f64 {
        self.0.distance(x)
    }
    fn face_fraction(&self, centre: [f64; 3], axis: usize, size: [f64; 2]) -> (f64, [f64; 3]) {
        flow::body::face_fluid_fraction(self.0, centre, axis, size)
    }
    fn cell_fraction(&self, centre: [f64; 3], size: [f64; 3]) -> f64 {
        flow::body::cell_fluid_fraction(self.0, centre, size)
    }
}

/// Discrete added mass −ρ g_xᵀ L⁻¹ g_x of `shape` on `grid` (the same mask, operator and
/// force vectors as `Simulation::added_mass`), without mirror factors.
fn grid_added_mass_x(grid: &Grid, shape: &Shape) -> Result<f64, Box<dyn std::error::Error>> {
    let mask = Mask::new(grid, &Geom(shape), [0.0; 3], false).expect("grid within memory");
    // Diagnostic variant: the plain centre distance instead of the fluid-volume dual distance.
    let geometric = std::env::var("CUBE_OFFSET_GEOMETRIC_DELTA").is_ok();
    let coef: [Vec<f64>; 3] = [0, 1, 2].map(|d| {
        let mut m = grid.n;
        m[d] += 1;
        let mut out = vec![0.0; m[0] * m[1] * m[2]];
        for k in 0..m[2] {
            for j in 0..m[1] {
                for i in 0..m[0] {
                    let p = [i + PAD, j + PAD, k + PAD];
                    let f = grid.at(p[0], p[1], p[2]);
                    let link_over_delta = if geometric {
                        1.0
                    } else {
                        grid.link[d][p[d]] * mask.inv_dist[d][f]
                    };
                    out[i + m[0] * (j + m[1] * k)] = mask.beta[d][f] * link_over_delta;
                }
            }
        }
        out
    });
    let mut poisson = Poisson::new(grid.poisson_grid(), [&coef[0], &coef[1], &coef[2]]);
    let mut rhs = vec![0.0; grid.cells()];
    flow::projection::add_body_flux(&mask, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], 1.0, &mut rhs);
    let mut p = vec![0.0; grid.cells()];
    poisson.solve(&rhs, &mut p, 1e-12, 20_000)?;
    let f: f64 = mask.body_cells.iter().map(|bc| p[bc.cell] * bc.g[0]).sum();
    Ok(-RHO * f)
}

/// 1-D slab check: the plane x = x_wall (solid for x < x_wall) on a row of uniform cells in
/// x, one cell in y and z with mirror (Neumann) sides, p = 0 at x = x_far. The exact
/// discrete added mass per unit area is ρ (x_far − x_wall): u = U in all the fluid.
fn slab_error(h: f64, cells: usize, x_wall: f64) -> Result<f64, Box<dyn std::error::Error>> {
    let edges_x: Vec<f64> = (0..=cells).map(|i| i as f64 * h).collect();
    let x_far = cells as f64 * h;
    let grid = Grid::from_edges(
        [edges_x, vec![0.0, h], vec![0.0, h]],
        [
            [Side::Symmetry, Side::FarField],
            [Side::Symmetry, Side::Symmetry],
            [Side::Symmetry, Side::Symmetry],
        ],
    );
    // Cuboid centred at the origin reaching x_wall, far larger than the row in y and z.
    let shape = Shape::Cuboid {
        size: [2.0 * x_wall, 1e3, 1e3],
    };
    let ma = grid_added_mass_x(&grid, &shape)?;
    let exact = RHO * (x_far - x_wall) * h * h;
    Ok(ma / exact - 1.0)
}

/// Edges of one direction: uniform cells h out to `uniform` from 0, growth `r` to `far`;
/// mirrored to negative values unless `half`.
fn stretched_edges(h: f64, uniform: f64, far: f64, r: f64, half: bool) -> Vec<f64> {
    let n_uniform = (uniform / h - 1e-9).ceil() as usize;
    let mut e: Vec<f64> = (0..=n_uniform).map(|m| m as f64 * h).collect();
    let mut w = h;
    while *e.last().unwrap_or(&0.0) < far {
        w *= r;
        let last = *e.last().unwrap_or(&0.0);
        e.push(last + w);
    }
    if half {
        return e;
    }
    let mut full: Vec<f64> = e.iter().rev().map(|x| -x).collect();
    full.extend(e.iter().skip(1));
    full
}

/// 2-D check: square cylinder of side s (long in z; one cell in z with mirror sides),
/// moving along x, mirror plane y = 0; far field 10 s. Added mass per unit length / (ρ s²).
fn square_2d(h: f64, side: f64) -> Result<f64, Box<dyn std::error::Error>> {
    let shape = Shape::Cuboid {
        size: [side, side, 1e3],
    };
    Ok(shape_2d(h, side, &shape)? / (side * side))
}

/// Square of side s with corners rounded to radius r (long in z), as a union.
fn rounded_square(side: f64, r: f64) -> Shape {
    let a = 0.5 * side - r;
    let mut parts = vec![
        Shape::Cuboid {
            size: [side, side - 2.0 * r, 1e3],
        },
        Shape::Cuboid {
            size: [side - 2.0 * r, side, 1e3],
        },
    ];
    for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
        parts.push(Shape::Translated {
            offset: [sx * a, sy * a, 0.0],
            shape: Box::new(Shape::Ellipsoid {
                semi_axes: [r, r, 1e6],
            }),
        });
    }
    Shape::Union(parts)
}

fn shape_2d(h: f64, side: f64, shape: &Shape) -> Result<f64, Box<dyn std::error::Error>> {
    let u = 0.5 * side + 2.0 * h;
    let grid = Grid::from_edges(
        [
            stretched_edges(h, u, 10.0 * side, 1.1, false),
            stretched_edges(h, u, 10.0 * side, 1.1, true),
            vec![0.0, h],
        ],
        [
            [Side::FarField, Side::FarField],
            [Side::Symmetry, Side::FarField],
            [Side::Symmetry, Side::Symmetry],
        ],
    );
    Ok(2.0 * grid_added_mass_x(&grid, shape)? / (RHO * h))
}

/// Print apertures, dual distances and body fluxes around the (+x, +y) corner of a 2-D square.
fn dump_corner(h: f64, k2: usize, delta: f64) {
    let side = (k2 as f64 + 2.0 * delta) * h;
    let u = 0.5 * side + 2.0 * h;
    let grid = Grid::from_edges(
        [
            stretched_edges(h, u, 10.0 * side, 1.1, false),
            stretched_edges(h, u, 10.0 * side, 1.1, true),
            vec![0.0, h],
        ],
        [
            [Side::FarField, Side::FarField],
            [Side::Symmetry, Side::FarField],
            [Side::Symmetry, Side::Symmetry],
        ],
    );
    let shape = Shape::Cuboid {
        size: [side, side, 1e3],
    };
    let mask = Mask::new(&grid, &Geom(&shape), [0.0; 3], false).expect("grid within memory");
    let k = k2 / 2;
    // cell i spans [i h, (i+1) h] in x: padded index of x = 0 edge.
    let i0 = (0..grid.edge[0].len())
        .find(|&i| grid.edge[0][i].abs() < 1e-12)
        .unwrap_or(PAD);
    let j0 = PAD;
    println!(
        "side {side}, X = Y = {} h; cells (i, j) spanning [i h, (i+1) h]:",
        0.5 * side / h
    );
    for j in (k - 2..=k + 2).rev() {
        for i in k - 2..=k + 2 {
            let c = grid.at(i0 + i, j0 + j, PAD);
            let g = mask
                .body_cells
                .iter()
                .find(|b| b.padded == c)
                .map(|b| [b.g[0] / (h * h), b.g[1] / (h * h)])
                .unwrap_or([0.0, 0.0]);
            print!(
                "({i},{j}) vf {:.3} bx- {:.3} dx- {:.3} by- {:.3} dy- {:.3} g ({:+.3},{:+.3}) | ",
                mask.volume_fraction[c],
                mask.beta[0][c],
                if mask.inv_dist[0][c] > 0.0 {
                    1.0 / (h * mask.inv_dist[0][c])
                } else {
                    0.0
                },
                mask.beta[1][c],
                if mask.inv_dist[1][c] > 0.0 {
                    1.0 / (h * mask.inv_dist[1][c])
                } else {
                    0.0
                },
                g[0],
                g[1]
            );
            println!();
        }
        println!();
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let res: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let res = if res.is_empty() { vec![12, 16] } else { res };
    let offsets = [0.0, 0.25, 0.5, 0.75];
    let h = 0.01;

    println!("1-D wall (plane moving normal to itself), 20 cells of h = {h}:");
    println!("| wall offset δ [cells] | m_a(grid) / exact − 1 |");
    println!("|---|---|");
    for &delta in &[0.0, 0.1, 0.25, 0.5, 0.75, 0.9] {
        let err = slab_error(h, 20, (4.0 + delta) * h)?;
        println!("| {delta:.2} | {:+.2e} |", err);
    }
    if let Some(pos) = args.iter().position(|a| a == "dump") {
        let delta: f64 = args[pos + 1].parse()?;
        dump_corner(h, 8, delta);
        return Ok(());
    }
    if args.iter().any(|a| a == "round") {
        for &k2 in &res {
            for m in 0..=20 {
                let delta = 0.05 * m as f64;
                let side = (k2 as f64 + 2.0 * delta) * h;
                let c = shape_2d(h, side, &rounded_square(side, 2.0 * h))? / (side * side);
                println!("{k2} {delta:.2} {c:.5}");
            }
        }
        return Ok(());
    }
    if args.iter().any(|a| a == "scan") {
        for &k2 in &res {
            for m in 0..=20 {
                let delta = 0.05 * m as f64;
                let c = square_2d(h, (k2 as f64 + 2.0 * delta) * h)?;
                // Reference: square of side 2a, 4.754 ρ a² (standard potential-flow value, e.g.
                // Newman, Marine Hydrodynamics, table 4.2): 1.1885 ρ s².
                println!("{k2} {delta:.2} {:+.3} %", 100.0 * (c / 1.1885 - 1.0));
            }
        }
        return Ok(());
    }
    if args.iter().any(|a| a == "2d") {
        println!();
        println!("2-D square cylinder, m_a/(ρ s²) per unit length, far field 10 s:");
        println!("| cells per side (aligned) | offset δ | m_a/(ρ s²) | vs aligned |");
        println!("|---|---|---|---|");
        for &k2 in &res {
            let aligned = square_2d(h, k2 as f64 * h)?;
            for &delta in &offsets {
                let c = square_2d(h, (k2 as f64 + 2.0 * delta) * h)?;
                println!(
                    "| {k2} | {delta:.2} | {c:.5} | {:+.3} % |",
                    100.0 * (c / aligned - 1.0)
                );
            }
        }
        return Ok(());
    }
    println!();
    println!("cube, translation normal to a face, reference 0.638 ρ s³, far field 10 s:");
    println!("| cells per side (aligned) | offset δ [cells] | s/h | cells | m_a/(ρ s³) | error |");
    println!("|---|---|---|---|---|---|");
    for &k2 in &res {
        for &delta in &offsets {
            let side_cells = k2 as f64 + 2.0 * delta;
            let side = side_cells * h;
            let mut sim = Simulation::new(cube(h, side))?;
            let cells = sim.cells();
            let ma = sim.added_mass()?;
            let c = ma[0][0] / (RHO * side.powi(3));
            println!(
                "| {k2} | {delta:.2} | {side_cells:.1} | {cells} | {c:.5} | {:+.3} % |",
                100.0 * (c / 0.638 - 1.0)
            );
        }
    }
    Ok(())
}
