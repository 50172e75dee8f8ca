//! Pressure Poisson solver throughput: stretched grid (uniform core + ratio 1.1) with a
//! sphere's apertures, symmetry planes at the low sides, Dirichlet far field.
//! Reports one MG-PCG solve to 1e-8 and one V-cycle, as elements (cells) per second:
//! ns per cell = 1e9 / throughput.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use flow::poisson::{Boundary, Poisson, PoissonGrid};
use std::hint::black_box;

/// n/2 uniform cells of width 2/n over [0, 1], then n/2 cells growing by 1.1.
fn stretched_grid(n: usize) -> PoissonGrid {
    let h = 2.0 / n as f64;
    let mut w = vec![h; n / 2];
    let mut wi = h;
    for _ in n / 2..n {
        wi *= 1.1;
        w.push(wi);
    }
    let bc = [Boundary::Neumann, Boundary::Dirichlet];
    PoissonGrid {
        n: [n; 3],
        widths: [w.clone(), w.clone(), w],
        boundary: [bc; 3],
    }
}

/// Fluid fraction of each face outside a sphere of `radius` at the origin (4×4 samples).
fn sphere_apertures(g: &PoissonGrid, radius: f64) -> [Vec<f64>; 3] {
    let pos: Vec<Vec<f64>> = g
        .widths
        .iter()
        .map(|w| {
            std::iter::once(0.0)
                .chain(w.iter().scan(0.0, |x, wi| {
                    *x += wi;
                    Some(*x)
                }))
                .collect()
        })
        .collect();
    let mut beta: [Vec<f64>; 3] = Default::default();
    for (d, beta_d) in beta.iter_mut().enumerate() {
        let (a, b) = ((d + 1) % 3, (d + 2) % 3);
        let mut m = g.n;
        m[d] += 1;
        *beta_d = vec![0.0; g.faces(d)];
        for k in 0..m[2] {
            for j in 0..m[1] {
                for i in 0..m[0] {
                    let idx = [i, j, k];
                    let mut wet = 0;
                    for s in 0..16 {
                        let mut x = [0.0; 3];
                        x[d] = pos[d][idx[d]];
                        x[a] = pos[a][idx[a]] + ((s % 4) as f64 + 0.5) / 4.0 * g.widths[a][idx[a]];
                        x[b] = pos[b][idx[b]] + ((s / 4) as f64 + 0.5) / 4.0 * g.widths[b][idx[b]];
                        if x.iter().map(|v| v * v).sum::<f64>() > radius * radius {
                            wet += 1;
                        }
                    }
                    beta_d[i + m[0] * (j + m[1] * k)] = wet as f64 / 16.0;
                }
            }
        }
    }
    beta
}

fn bench_poisson(c: &mut Criterion) {
    let mut group = c.benchmark_group("poisson_stretched_sphere");
    group.sample_size(10);
    for n in [64usize, 128] {
        let g = stretched_grid(n);
        let beta = sphere_apertures(&g, 0.5);
        let mut solver = Poisson::new(g.clone(), [&beta[0], &beta[1], &beta[2]]);
        // Deterministic sawtooth source on the active cells (all wavelengths present).
        let rhs: Vec<f64> = (0..g.cells())
            .map(|c| {
                if solver.is_active(c) {
                    ((c % 97) as f64 - 48.0) / 48.0
                } else {
                    0.0
                }
            })
            .collect();
        let mut p = vec![0.0; g.cells()];
        let stats = solver.solve(&rhs, &mut p, 1e-8, 200).expect("converges");
        eprintln!(
            "{n}³: {} levels, {} MG-PCG iterations to 1e-8",
            solver.levels(),
            stats.iterations
        );
        group.throughput(Throughput::Elements(g.cells() as u64));
        group.bench_with_input(BenchmarkId::new("solve_1e-8", n), &n, |bench, _| {
            bench.iter(|| {
                p.iter_mut().for_each(|v| *v = 0.0);
                black_box(solver.solve(&rhs, &mut p, 1e-8, 200).expect("converges"))
            })
        });
        let mut z = vec![0.0; g.cells()];
        group.bench_with_input(BenchmarkId::new("vcycle", n), &n, |bench, _| {
            bench.iter(|| solver.vcycle(black_box(&rhs), &mut z))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_poisson);
criterion_main!(benches);
