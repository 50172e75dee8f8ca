//! Throughput of the flow solver: a no-slip sphere moving at U = 1 (Re = 1000 on D = 1),
//! quarter domain, 64 cells per diameter, far field 20 R with stretching 1.1 (≈ 0.88 M cells),
//! on 1 and 2 threads. Criterion's throughput is in cells·steps per second, so
//! ns/cell/step = 1e9 / throughput. The Poisson share is the ratio of the `pressure_solve`
//! group (the step's own pressure system, solved from a zero guess: an upper bound, the step
//! warm-starts) to the `step` group. Memory per cell (resident set growth over the build) is
//! printed once.
//!
//! cargo bench -p flow --bench solver

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};

fn config(cells_per_d: f64) -> FlowConfig {
    let r = 0.5;
    let h = 2.0 * r / cells_per_d;
    FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [r + 2.0 * h; 3],
            far_field: 20.0 * r,
            stretch: 1.1,
            symmetry: [false, true, true],
            refine: Vec::new(),
        },
        fluid: Fluid {
            rho: 1000.0,
            nu: 1e-3,
        },
        body: Shape::Sphere { radius: r },
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall: Wall::NoSlip,
    }
}

fn rss_bytes() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

fn bench(c: &mut Criterion) {
    let cells_per_d: f64 = std::env::var("FLOW_BENCH_CELLS_PER_D")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(64.0);
    let cfg = config(cells_per_d);
    let h = cfg.grid.h;
    let rss0 = rss_bytes();
    let mut sim = Simulation::new(cfg).expect("bench case");
    let rss1 = rss_bytes();
    let v = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    sim.set_body_state([0.0; 6], v);
    let dt = 0.25 * h;
    // A few steps so the flow (and the AB2 history) is developed.
    for _ in 0..5 {
        sim.step_prescribed(dt, v).expect("warm-up step");
    }
    let cells = sim.cells();
    if let (Some(a), Some(b)) = (rss0, rss1) {
        eprintln!("solver bench: {cells} cells, memory {:.0} bytes/cell (RSS growth over Simulation::new + first steps excluded)", (b - a) / cells as f64);
    }
    let mut group = c.benchmark_group("sphere_step");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(20));
    group.throughput(Throughput::Elements(cells as u64));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        group.bench_function(format!("step/{threads}_threads"), |b| {
            pool.install(|| b.iter(|| sim.step_prescribed(dt, v).expect("step")))
        });
        group.bench_function(format!("pressure_solve/{threads}_threads"), |b| {
            pool.install(|| b.iter(|| sim.bench_pressure_solve().expect("solve")))
        });
    }
    group.finish();
    let iters = sim.step_prescribed(dt, v).expect("step").poisson_iterations;
    eprintln!("solver bench: {iters} MG-PCG iterations per step (warm start)");
}

criterion_group!(benches, bench);
criterion_main!(benches);
