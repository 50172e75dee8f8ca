//! Tests of the multigrid-preconditioned pressure solver (`cargo test -p flow --release poisson`).

use super::{Boundary, Poisson, PoissonGrid};

/// Uniform core of `n_core` cells of width `h`, then `n_str` cells growing by `ratio` each.
fn stretched_widths(n_core: usize, n_str: usize, h: f64, ratio: f64) -> Vec<f64> {
    let mut w = vec![h; n_core];
    let mut wi = h;
    for _ in 0..n_str {
        wi *= ratio;
        w.push(wi);
    }
    w
}

/// Symmetry planes at the low sides (Neumann), far field at the high sides (Dirichlet).
fn octant_grid(widths: Vec<f64>) -> PoissonGrid {
    let n = widths.len();
    let bc = [Boundary::Neumann, Boundary::Dirichlet];
    PoissonGrid {
        n: [n; 3],
        widths: [widths.clone(), widths.clone(), widths],
        boundary: [bc; 3],
    }
}

/// Face positions (cumulative widths) per direction.
fn faces_pos(g: &PoissonGrid) -> [Vec<f64>; 3] {
    let f = |w: &Vec<f64>| {
        let mut x = vec![0.0];
        for wi in w {
            x.push(x.last().copied().unwrap_or(0.0) + wi);
        }
        x
    };
    [f(&g.widths[0]), f(&g.widths[1]), f(&g.widths[2])]
}

/// Face fluid fractions for a sphere of `radius` at the origin: 4×4 samples per face.
fn sphere_apertures(g: &PoissonGrid, radius: f64) -> [Vec<f64>; 3] {
    let xf = faces_pos(g);
    let mut beta: [Vec<f64>; 3] = Default::default();
    for d in 0..3 {
        let (a, b) = ((d + 1) % 3, (d + 2) % 3);
        let mut m = g.n;
        m[d] += 1;
        let mut v = vec![0.0; g.faces(d)];
        for k in 0..m[2] {
            for j in 0..m[1] {
                for i in 0..m[0] {
                    let idx = [i, j, k];
                    let mut wet = 0;
                    for sa in 0..4 {
                        for sb in 0..4 {
                            let mut x = [0.0; 3];
                            x[d] = xf[d][idx[d]];
                            x[a] = xf[a][idx[a]] + (sa as f64 + 0.5) / 4.0 * g.widths[a][idx[a]];
                            x[b] = xf[b][idx[b]] + (sb as f64 + 0.5) / 4.0 * g.widths[b][idx[b]];
                            if x[0] * x[0] + x[1] * x[1] + x[2] * x[2] > radius * radius {
                                wet += 1;
                            }
                        }
                    }
                    v[idx[0] + m[0] * (idx[1] + m[1] * idx[2])] = wet as f64 / 16.0;
                }
            }
        }
        beta[d] = v;
    }
    beta
}

fn ones(g: &PoissonGrid) -> [Vec<f64>; 3] {
    [
        vec![1.0; g.faces(0)],
        vec![1.0; g.faces(1)],
        vec![1.0; g.faces(2)],
    ]
}

/// Deterministic pseudo-random right-hand side in [−1, 1] (all wavelengths present).
fn random_rhs(n: usize) -> Vec<f64> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
        .collect()
}

#[derive(Clone, Copy, Debug)]
enum Case {
    Uniform,
    Stretched,
    StretchedSphere,
}

/// The three study cases at n³ cells. Uniform: [0,1]³. Stretched: core [0,1] with n/2 cells,
/// then n/2 cells growing by 1.1. Sphere: radius 0.5 at the origin on the stretched grid.
fn case(kind: Case, n: usize) -> (PoissonGrid, [Vec<f64>; 3]) {
    let g = match kind {
        Case::Uniform => octant_grid(vec![1.0 / n as f64; n]),
        _ => octant_grid(stretched_widths(n / 2, n / 2, 2.0 / n as f64, 1.1)),
    };
    let beta = match kind {
        Case::StretchedSphere => sphere_apertures(&g, 0.5),
        _ => ones(&g),
    };
    (g, beta)
}

fn iterations(kind: Case, n: usize) -> usize {
    let (g, beta) = case(kind, n);
    let mut solver = Poisson::new(g.clone(), [&beta[0], &beta[1], &beta[2]]);
    let rhs = random_rhs(g.cells());
    let mut p = vec![0.0; g.cells()];
    let stats = solver.solve(&rhs, &mut p, 1e-8, 200).expect("converges");
    // Independent check of the claimed residual with the public operator.
    let mut ap = vec![0.0; g.cells()];
    solver.apply(&p, &mut ap);
    let active: Vec<bool> = (0..g.cells()).map(|c| solver.is_active(c)).collect();
    let (mut rr, mut bb) = (0.0, 0.0);
    for c in 0..g.cells() {
        bb += rhs[c] * rhs[c];
        if active[c] {
            rr += (rhs[c] - ap[c]).powi(2);
        }
    }
    let true_rel = (rr / bb).sqrt();
    assert!(true_rel < 2e-8, "{kind:?} {n}: true residual {true_rel:e}");
    stats.iterations
}

#[test]
fn poisson_converges_on_body_case_with_bounded_iterations() {
    // Stretched grid + sphere apertures, Dirichlet far field + 3 symmetry planes.
    let it32 = iterations(Case::StretchedSphere, 32);
    let it64 = iterations(Case::StretchedSphere, 64);
    // Grid-independent convergence is the claim of multigrid; 1.5× allows for the growing
    // cell aspect ratio of a fixed-ratio stretching (the far cells get longer with n).
    assert!(
        it64 as f64 <= 1.5 * it32 as f64,
        "iterations 32³: {it32}, 64³: {it64}"
    );
}

#[test]
#[ignore = "study: prints the iteration table (run with --ignored --nocapture)"]
fn poisson_iteration_table() {
    for kind in [Case::Uniform, Case::Stretched, Case::StretchedSphere] {
        for n in [32, 64, 128] {
            println!("{kind:?} {n}³: {} iterations", iterations(kind, n));
        }
    }
}

#[test]
#[ignore = "experiment"]
fn poisson_experiment() {
    let r: f64 = std::env::var("R")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1.1);
    let axes: usize = std::env::var("AXES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    for n in [32, 64] {
        let ws = stretched_widths(n / 2, n / 2, 2.0 / n as f64, r);
        let wu = vec![2.0 / n as f64; n];
        let mut g = octant_grid(ws.clone());
        for d in axes..3 {
            g.widths[d] = wu.clone();
        }
        let beta = ones(&g);
        let mut solver = Poisson::new(g.clone(), [&beta[0], &beta[1], &beta[2]]);
        let rhs = random_rhs(g.cells());
        let mut p = vec![0.0; g.cells()];
        let stats = solver.solve(&rhs, &mut p, 1e-8, 400);
        println!("r {r} axes {axes} n {n}: {stats:?}");
    }
}
