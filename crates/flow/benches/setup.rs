//! Set-up throughput (issue 11 item 5): `Mask::new` for the validation cases' bodies on
//! ≈ 0.85–1.1 M-cell grids built as `addmass` builds them (uniform region = body + L/10,
//! stretching 1.08 to the far field, mirror planes y and z, free slip): the full-tier sphere
//! (R = 0.31 m, 48 cells/D, 843 750 cells), the axial ellipsoid (0.665 × 0.0955², 112 cells/L,
//! 1 104 552 cells) and the REMUS 100 hull with fins on the matrix case's production grid
//! (64 cells/L, whole domain, 887 568 cells). Throughput in cells per second: ns per cell =
//! 1e9 / throughput. Wall-clock on a shared machine: say what else ran (`uptime`).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use flow::grid::Grid;
use flow::mask::Mask;
use flow::{GridSpec, Shape};
use std::hint::black_box;

fn case(body: Shape, length: f64, half: [f64; 3], cpl: f64, far: f64) -> (Shape, Grid) {
    let h = length / cpl;
    let margin = (4.0 * h).max(0.1 * length);
    let spec = GridSpec {
        h,
        uniform_half_size: half.map(|x| x + margin),
        far_field: far,
        stretch: 1.08,
        symmetry: [false, true, true],
        refine: Vec::new(),
    };
    (body, Grid::from_spec(&spec, [0.0; 3]).expect("grid"))
}

fn bench(c: &mut Criterion) {
    let a = [0.665, 0.0955, 0.0955];
    let remus = {
        let spec = GridSpec {
            h: 1.4433 / 64.0,
            uniform_half_size: [0.85, 0.23, 0.23],
            far_field: 4.0,
            stretch: 1.1,
            symmetry: [false; 3],
            refine: Vec::new(),
        };
        (
            Shape::remus100(true),
            Grid::from_spec(&spec, [0.0; 3]).expect("grid"),
        )
    };
    let cases = [
        (
            "sphere",
            case(Shape::Sphere { radius: 0.31 }, 0.62, [0.31; 3], 48.0, 6.2),
        ),
        (
            "ellipsoid",
            case(Shape::Ellipsoid { semi_axes: a }, 1.33, a, 112.0, 6.65),
        ),
        ("remus", remus),
    ];
    let mut g = c.benchmark_group("mask");
    g.sample_size(10);
    for (name, (body, grid)) in &cases {
        g.throughput(Throughput::Elements(grid.cells() as u64));
        g.bench_with_input(BenchmarkId::new(*name, grid.cells()), grid, |b, grid| {
            b.iter(|| Mask::new(black_box(grid), body, [0.0; 3], false).expect("mask"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
