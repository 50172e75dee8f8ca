//! Cost of the slip-wall ghost values per step (ghost.rs): the flat continuation (free slip,
//! the laminar wall model) against the law-of-the-wall continuation of the turbulent wall
//! model, on the sphere of the `solver` bench (64 cells per diameter, quarter domain) towed
//! at 1 m/s in water. Criterion's throughput is in cells per second, so ns/cell/step of the
//! fill = 1e9 / throughput, to set beside the step's (`solver` bench). Also the
//! law-of-the-wall factor alone, per call.
//!
//! cargo bench -p flow --bench ghosts

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use flow::ghost::{law_of_the_wall_continuation, SlipGhosts, Tangential};
use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall, WallLayer};

fn bench(c: &mut Criterion) {
    let r = 0.5;
    let h = 2.0 * r / 64.0;
    let nu = 1e-6;
    let body = Shape::Sphere { radius: r };
    let cfg = FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [r + 2.0 * h; 3],
            far_field: 20.0 * r,
            stretch: 1.1,
            symmetry: [false, true, true],
            refine: Vec::new(),
        },
        fluid: Fluid { rho: 1000.0, nu },
        body: body.clone(),
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall: Wall::Model(WallLayer::MixingLength),
    };
    let sim = Simulation::new(cfg).expect("bench case");
    let (grid, mask) = (sim.grid(), sim.mask());
    // A potential-flow-like field: the stream past the sphere at rest is enough for the cost.
    let mut u = sim.velocity().clone();
    u[0].iter_mut().for_each(|x| *x = 1.0);
    let cells = sim.cells() as u64;
    let mut group = c.benchmark_group("ghost_fill");
    group.throughput(Throughput::Elements(cells));
    for (name, tangential) in [
        ("flat", Tangential::Slip),
        ("law_of_the_wall", Tangential::LawOfTheWall { nu }),
    ] {
        let ghosts = SlipGhosts::new(grid, mask, &body, tangential);
        println!("{name}: {} ghosts, {cells} cells", ghosts.len());
        group.bench_function(name, |b| {
            b.iter(|| ghosts.fill(black_box(&mut u), &[0.0; 6], [0.0; 3]))
        });
    }
    group.finish();
    let re: Vec<f64> = (0..64).map(|k| 10f64.powf(k as f64 / 8.0)).collect();
    let mut group = c.benchmark_group("law_of_the_wall");
    group.throughput(Throughput::Elements(re.len() as u64));
    group.bench_function("continuation", |b| {
        b.iter(|| {
            re.iter()
                .map(|&x| law_of_the_wall_continuation(black_box(x)))
                .sum::<f64>()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
