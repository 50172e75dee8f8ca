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
    UniformSphere,
    Stretched,
    StretchedSphere,
    /// GridSpec-like: core [0,1] of n/2 cells, ratio 1.1 out to a fixed far field at 8.
    FarFieldSphere,
}

/// Core [0, 1] of `n_core` cells, then cells growing by `ratio` until the far field `far`
/// (the last cell clipped to end exactly there), as `GridSpec` builds it.
fn far_field_widths(n_core: usize, ratio: f64, far: f64) -> Vec<f64> {
    let h = 1.0 / n_core as f64;
    let mut w = vec![h; n_core];
    let (mut x, mut wi) = (1.0, h);
    while x < far - 1e-12 {
        wi *= ratio;
        let step = wi.min(far - x);
        w.push(step);
        x += step;
    }
    w
}

/// The three study cases at n³ cells. Uniform: [0,1]³. Stretched: core [0,1] with n/2 cells,
/// then n/2 cells growing by 1.1. Sphere: radius 0.5 at the origin on the stretched grid.
/// The finest multigrid level of grid `g` with apertures `beta`, and the grid's smallest
/// cell width (the coarsening limits of `Multigrid::new` are multiples of it).
fn finest_level(g: &PoissonGrid, beta: &[Vec<f64>; 3]) -> (super::level::Level, f64) {
    let fine = super::level::Level::finest(
        g.n,
        g.widths.clone(),
        g.boundary,
        [&beta[0], &beta[1], &beta[2]],
    );
    let h_min = g
        .widths
        .iter()
        .flatten()
        .fold(f64::INFINITY, |a, b| a.min(*b));
    (fine, h_min)
}

fn case(kind: Case, n: usize) -> (PoissonGrid, [Vec<f64>; 3]) {
    let g = match kind {
        Case::Uniform => octant_grid(vec![1.0 / n as f64; n]),
        Case::UniformSphere => octant_grid(vec![2.0 / n as f64; n]),
        Case::FarFieldSphere => octant_grid(far_field_widths(n / 2, 1.1, 8.0)),
        _ => octant_grid(stretched_widths(n / 2, n / 2, 2.0 / n as f64, 1.1)),
    };
    let beta = match kind {
        Case::StretchedSphere | Case::UniformSphere | Case::FarFieldSphere => {
            sphere_apertures(&g, 0.5)
        }
        _ => ones(&g),
    };
    (g, beta)
}

fn iterations(kind: Case, n: usize) -> usize {
    let (g, beta) = case(kind, n);
    assert!(g.n[0] <= 160, "keep the study within memory");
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
    let kinds = [
        Case::Uniform,
        Case::UniformSphere,
        Case::Stretched,
        Case::StretchedSphere,
        Case::FarFieldSphere,
    ];
    for kind in kinds {
        for n in [32, 64, 128] {
            let (g, _) = case(kind, n);
            let w = &g.widths[0];
            let aspect = w.iter().fold(0.0f64, |a, b| a.max(*b))
                / w.iter().fold(f64::INFINITY, |a, b| a.min(*b));
            println!(
                "{kind:?} n={n} cells {:?}, max aspect {aspect:.0}: {} iterations",
                g.n,
                iterations(kind, n)
            );
        }
    }
}

/// Manufactured solution p = Π_d cos(a_d x_d) on a smoothly stretched grid of n³ cells
/// (uniform core [0,1] with n/2 cells, then n/2 cells growing by 1.1^(16/n): the same
/// mapping x(ξ) resolved ever finer). Dirichlet far sides: a_d = π/(2L_d) (p'(0) = 0,
/// p(L) = 0); all Neumann: a_d = π/L_d. Returns the max-norm error and the iterations.
fn manufactured_error(n: usize, dirichlet: bool) -> (f64, usize) {
    let ratio = 1.1f64.powf(16.0 / n as f64);
    let mut g = octant_grid(stretched_widths(n / 2, n / 2, 2.0 / n as f64, ratio));
    if !dirichlet {
        g.boundary = [[Boundary::Neumann; 2]; 3];
    }
    let xf = faces_pos(&g);
    let a: Vec<f64> = (0..3)
        .map(|d| {
            let l = xf[d][g.n[d]];
            if dirichlet {
                std::f64::consts::FRAC_PI_2 / l
            } else {
                std::f64::consts::PI / l
            }
        })
        .collect();
    let lap = -(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    let [nx, ny, nz] = g.n;
    let mut rhs = vec![0.0; g.cells()];
    let mut exact = vec![0.0; g.cells()];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let idx = [i, j, k];
                let c = i + nx * (j + ny * k);
                let (mut integral, mut centre) = (1.0, 1.0);
                for d in 0..3 {
                    let (x0, x1) = (xf[d][idx[d]], xf[d][idx[d] + 1]);
                    integral *= ((a[d] * x1).sin() - (a[d] * x0).sin()) / a[d];
                    centre *= (a[d] * 0.5 * (x0 + x1)).cos();
                }
                // The operator is in volume-integrated form: rhs = ∫_cell ∇²p dV, exactly.
                rhs[c] = lap * integral;
                exact[c] = centre;
            }
        }
    }
    let ones = ones(&g);
    let mut solver = Poisson::new(g.clone(), [&ones[0], &ones[1], &ones[2]]);
    let mut p = vec![0.0; g.cells()];
    let stats = solver.solve(&rhs, &mut p, 1e-10, 100).expect("converges");
    let err = if dirichlet {
        p.iter()
            .zip(&exact)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
    } else {
        // Defined up to a constant: the max-norm error for the best constant.
        let (lo, hi) = p
            .iter()
            .zip(&exact)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (a, b)| {
                (lo.min(a - b), hi.max(a - b))
            });
        0.5 * (hi - lo)
    };
    (err, stats.iterations)
}

#[test]
fn poisson_manufactured_solution_second_order_on_stretched_grid() {
    // Cell-centred finite volumes on a smooth non-uniform mapping: the local truncation
    // error is only first order where the cell centre is off the midpoint of its
    // neighbours, but the error is second order (supraconvergence), as is the half-cell
    // Dirichlet closure, so the observed order must approach 2.
    // Symmetry + Dirichlet far field (the flow solver's case): measured 2.07, 2.04 → ≥ 1.8.
    // All Neumann (a full half-wave: largest curvature at both ends, in the stretched
    // cells): measured 1.73, 1.77 and 1.85 for 64→128 (slowly approaching 2, pre-asymptotic)
    // → ≥ 1.7; a first-order scheme would give ≈ 1 and fail both.
    for (dirichlet, min_order) in [(true, 1.8), (false, 1.7)] {
        let e: Vec<(f64, usize)> = [16, 32, 64]
            .iter()
            .map(|&n| manufactured_error(n, dirichlet))
            .collect();
        let order_fine = (e[1].0 / e[2].0).log2();
        let order_coarse = (e[0].0 / e[1].0).log2();
        println!("dirichlet {dirichlet}: errors {e:?}, orders {order_coarse:.3} {order_fine:.3}");
        assert!(
            order_fine >= min_order && order_coarse >= min_order,
            "dirichlet {dirichlet}: {e:?}"
        );
    }
}

#[test]
fn poisson_singular_neumann_with_body() {
    // All sides Neumann, sphere inside: rhs with zero sum over active cells (a compatible
    // problem); the solution must converge, and come back with zero mean over active cells.
    let (mut g, beta) = case(Case::StretchedSphere, 32);
    g.boundary = [[Boundary::Neumann; 2]; 3];
    let mut solver = Poisson::new(g.clone(), [&beta[0], &beta[1], &beta[2]]);
    let mut rhs = random_rhs(g.cells());
    let active: Vec<bool> = (0..g.cells()).map(|c| solver.is_active(c)).collect();
    let n_active = active.iter().filter(|a| **a).count() as f64;
    let mean = rhs
        .iter()
        .zip(&active)
        .filter(|(_, a)| **a)
        .map(|(v, _)| v)
        .sum::<f64>()
        / n_active;
    for (v, a) in rhs.iter_mut().zip(&active) {
        *v = if *a { *v - mean } else { 0.0 };
    }
    let mut p = vec![0.0; g.cells()];
    let stats = solver.solve(&rhs, &mut p, 1e-8, 100).expect("converges");
    let mut ap = vec![0.0; g.cells()];
    solver.apply(&p, &mut ap);
    let rr: f64 = (0..g.cells())
        .filter(|c| active[*c])
        .map(|c| (rhs[c] - ap[c]).powi(2))
        .sum();
    let bb: f64 = rhs.iter().map(|v| v * v).sum();
    assert!(
        (rr / bb).sqrt() < 2e-8,
        "true residual {:e}",
        (rr / bb).sqrt()
    );
    let p_mean = p
        .iter()
        .zip(&active)
        .filter(|(_, a)| **a)
        .map(|(v, _)| v)
        .sum::<f64>()
        / n_active;
    let p_max = p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        p_mean.abs() < 1e-12 * p_max,
        "mean {p_mean:e} vs max {p_max:e}"
    );
    assert!(stats.iterations <= 30, "{stats:?}");
}

#[test]
fn poisson_odd_sizes_and_mixed_boundaries() {
    // Odd counts (a coarse cell covering one fine cell), a direction too short to coarsen,
    // one Dirichlet side only.
    let g = PoissonGrid {
        n: [37, 20, 3],
        widths: [
            stretched_widths(20, 17, 0.05, 1.1),
            vec![0.05; 20],
            vec![0.07; 3],
        ],
        boundary: [
            [Boundary::Neumann, Boundary::Dirichlet],
            [Boundary::Neumann, Boundary::Neumann],
            [Boundary::Neumann, Boundary::Neumann],
        ],
    };
    let beta = ones(&g);
    let mut solver = Poisson::new(g.clone(), [&beta[0], &beta[1], &beta[2]]);
    let rhs = random_rhs(g.cells());
    let mut p = vec![0.0; g.cells()];
    let stats = solver.solve(&rhs, &mut p, 1e-8, 100).expect("converges");
    let mut ap = vec![0.0; g.cells()];
    solver.apply(&p, &mut ap);
    let rr: f64 = rhs.iter().zip(&ap).map(|(b, a)| (b - a).powi(2)).sum();
    let bb: f64 = rhs.iter().map(|v| v * v).sum();
    assert!(
        (rr / bb).sqrt() < 2e-8 && stats.iterations <= 30,
        "{stats:?}"
    );
}

#[test]
fn poisson_vcycle_is_symmetric() {
    // CG needs a symmetric preconditioner: ⟨V r₁, r₂⟩ = ⟨r₁, V r₂⟩ up to round-off.
    let (g, beta) = case(Case::StretchedSphere, 32);
    let mut solver = Poisson::new(g.clone(), [&beta[0], &beta[1], &beta[2]]);
    let r1 = random_rhs(g.cells());
    let r2: Vec<f64> = random_rhs(2 * g.cells())[g.cells()..].to_vec();
    let (mut z1, mut z2) = (vec![0.0; g.cells()], vec![0.0; g.cells()]);
    solver.vcycle(&r1, &mut z1);
    solver.vcycle(&r2, &mut z2);
    let a: f64 = z1.iter().zip(&r2).map(|(x, y)| x * y).sum();
    let b: f64 = r1.iter().zip(&z2).map(|(x, y)| x * y).sum();
    let scale: f64 = z1.iter().zip(&r1).map(|(x, y)| (x * y).abs()).sum();
    // The V-cycle runs in f32 (multigrid.rs): symmetric in exact arithmetic, to about
    // 1e-7 relative in f32 (a sum over the grid of products with unit roundoff 6e-8);
    // 1e-5 leaves room for the accumulation, and a real asymmetry (a smoother out of
    // adjoint order) shows at 1e-2.
    assert!(
        (a - b).abs() <= 1e-5 * scale,
        "⟨Vr1,r2⟩ = {a:e}, ⟨r1,Vr2⟩ = {b:e}"
    );
    assert!(
        z1.iter().zip(&r1).map(|(x, y)| x * y).sum::<f64>() > 0.0,
        "positive"
    );
}

#[test]
fn poisson_bit_identical_on_1_and_2_threads() {
    let (g, beta) = case(Case::StretchedSphere, 48);
    let rhs = random_rhs(g.cells());
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        pool.install(|| {
            let mut solver = Poisson::new(g.clone(), [&beta[0], &beta[1], &beta[2]]);
            let mut p = vec![0.0; g.cells()];
            let stats = solver.solve(&rhs, &mut p, 1e-8, 100).expect("converges");
            (p, stats)
        })
    };
    let (p1, s1) = run(1);
    let (p2, s2) = run(2);
    assert_eq!(s1.iterations, s2.iterations);
    assert_eq!(s1.rel_residual.to_bits(), s2.rel_residual.to_bits());
    assert!(
        p1.iter().zip(&p2).all(|(a, b)| a.to_bits() == b.to_bits()),
        "p differs between 1 and 2 threads"
    );
}

#[test]
/// The stored operator (tables + irregular rows, level.rs) against the operator written face
/// by face from the module docs, on a stretched grid with a sphere's apertures.
fn poisson_apply_matches_the_face_by_face_operator() {
    let (g, beta) = case(Case::StretchedSphere, 8);
    let solver = Poisson::new(g.clone(), [&beta[0], &beta[1], &beta[2]]);
    let [nx, ny, nz] = g.n;
    let x: Vec<f64> = (0..g.cells())
        .map(|c| ((c * 7919) % 13) as f64 - 6.0)
        .collect();
    let mut ap = vec![0.0; g.cells()];
    solver.apply(&x, &mut ap);
    let mut worst = 0.0f64;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let idx = [i, j, k];
                let c = i + nx * (j + ny * k);
                let mut s = 0.0;
                for d in 0..3 {
                    let (a, b) = ((d + 1) % 3, (d + 2) % 3);
                    let area = g.widths[a][idx[a]] * g.widths[b][idx[b]];
                    let w = &g.widths[d];
                    for up in [false, true] {
                        let mut fi = idx;
                        if up {
                            fi[d] += 1;
                        }
                        let mut m = g.n;
                        m[d] += 1;
                        let f = fi[0] + m[0] * (fi[1] + m[1] * fi[2]);
                        let bt = beta[d][f];
                        let edge = if up {
                            idx[d] + 1 == g.n[d]
                        } else {
                            idx[d] == 0
                        };
                        if edge {
                            if g.boundary[d][usize::from(up)] == Boundary::Dirichlet {
                                s += bt * area * 2.0 / w[idx[d]] * (0.0 - x[c]);
                            }
                        } else {
                            let nb_i = if up { idx[d] + 1 } else { idx[d] - 1 };
                            let mut nb = idx;
                            nb[d] = nb_i;
                            let cn = nb[0] + nx * (nb[1] + ny * nb[2]);
                            s += bt * area * 2.0 / (w[idx[d]] + w[nb_i]) * (x[cn] - x[c]);
                        }
                    }
                }
                let active = solver.is_active(c);
                let want = if active { s } else { 0.0 };
                worst = worst.max((want - ap[c]).abs());
                if (want - ap[c]).abs() > 1e-9 * (1.0 + want.abs()) {
                    panic!("cell {idx:?} active {active}: want {want}, got {}", ap[c]);
                }
            }
        }
    }
    assert!(worst.is_finite());
}

#[test]
/// The AVX2 builds of the row kernels (smoother.rs) give the same bits as the baseline
/// builds: half-sweeps (from zero and not), residual + restriction, prolongation, and the
/// operator in f32 and f64 with its plane sums. nx = 22 leaves a tail after the 8-lane
/// blocks; the sphere gives irregular rows.
fn poisson_avx2_kernels_match_the_baseline_bit_for_bit() {
    use super::smoother::{apply_plane_isa, half_sweep_isa};
    use super::transfer::{prolong_add_isa, residual_restrict_isa};
    use crate::simd::Isa;
    if Isa::detect() == Isa::Baseline {
        eprintln!("no AVX2 on this CPU: only the baseline build runs, nothing to compare");
        return;
    }
    let (g, beta) = case(Case::StretchedSphere, 22);
    let (fine, h_min) = finest_level(&g, &beta);
    let (coarse, map) = fine.coarsen(2.5 * h_min).expect("the level coarsens");
    let cells = fine.cells();
    let rhs = random_rhs(2 * cells);
    let b: Vec<f32> = rhs[..cells].iter().map(|v| *v as f32).collect();
    let x0: Vec<f32> = rhs[cells..].iter().map(|v| *v as f32).collect();
    let b32 = |v: &[f32]| v.iter().map(|x| u64::from(x.to_bits())).collect::<Vec<_>>();
    let run = |isa: Isa| {
        let mut out = Vec::new();
        let mut x = x0.clone();
        for (colour, zero_start) in [(0, true), (1, false), (0, false)] {
            half_sweep_isa(isa, &fine, &mut x, &b, colour, zero_start);
            out.push(b32(&x));
        }
        let mut bc = vec![0f32; coarse.cells()];
        residual_restrict_isa(isa, &fine, coarse.n, &map, &x, &b, &mut bc, false);
        out.push(b32(&bc));
        prolong_add_isa(isa, fine.n, coarse.n, &map, &bc, &mut x, false);
        out.push(b32(&x));
        let plane = fine.n[0] * fine.n[1];
        let (mut o32, mut o64) = (vec![0f32; plane], vec![0f64; plane]);
        for k in 0..fine.n[2] {
            let s32 = apply_plane_isa(isa, &fine, &x, k, &mut o32);
            let s64 = apply_plane_isa(isa, &fine, &rhs[..cells], k, &mut o64);
            out.push(b32(&o32));
            out.push(o64.iter().chain([&s64]).map(|v| v.to_bits()).collect());
            out.push(vec![u64::from(s32.to_bits())]);
        }
        out
    };
    let (base, avx2) = (run(Isa::Baseline), run(Isa::detect()));
    for (q, (a, b)) in base.iter().zip(&avx2).enumerate() {
        assert!(
            a == b,
            "result {q} differs between the baseline and AVX2 builds"
        );
    }
}

#[test]
/// The colour-only half-sweep (both builds) gives the bits of the full-row form it replaced
/// (each row segment computed whole, both colours, then blended): from a zero start and not,
/// both colours, rows whose length leaves 0–15 cells after the 16-cell AVX2 blocks (nx from
/// 1 to 41, and 600: longer than the old form's 512-cell segments; stretched, with a
/// sphere's irregular rows), and an iterate with signed zeros
/// (an update must not turn −0 into +0 or the reverse).
fn colour_only_half_sweep_matches_the_full_row_form_bit_for_bit() {
    use super::level::Level;
    use super::smoother::{half_sweep_full_rows, half_sweep_isa};
    use crate::simd::Isa;
    for n in [1usize, 2, 3, 5, 16, 17, 18, 23, 33, 41, 600] {
        let (mut g, _) = case(Case::StretchedSphere, 8);
        g.widths[0] = stretched_widths(n.div_ceil(2), n / 2, 2.0 / 8.0, 1.1);
        g.n[0] = n;
        let beta = sphere_apertures(&g, 0.5);
        let fine = Level::finest(
            g.n,
            g.widths.clone(),
            g.boundary,
            [&beta[0], &beta[1], &beta[2]],
        );
        let cells = fine.cells();
        let rhs = random_rhs(2 * cells);
        let b: Vec<f32> = rhs[..cells].iter().map(|v| *v as f32).collect();
        let mut x0: Vec<f32> = rhs[cells..].iter().map(|v| *v as f32).collect();
        for (c, v) in x0.iter_mut().enumerate() {
            if c % 7 == 3 {
                *v = if c % 2 == 0 { -0.0 } else { 0.0 };
            }
        }
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let mut isas = vec![Isa::Baseline];
        if Isa::detect() != Isa::Baseline {
            isas.push(Isa::detect());
        }
        for (colour, zero_start) in [(0, true), (1, true), (0, false), (1, false)] {
            let mut reference = x0.clone();
            half_sweep_full_rows(&fine, &mut reference, &b, colour, zero_start);
            for &isa in &isas {
                let mut x = x0.clone();
                half_sweep_isa(isa, &fine, &mut x, &b, colour, zero_start);
                assert!(
                    bits(&x) == bits(&reference),
                    "nx = {n}, colour {colour}, zero start {zero_start}, {isa:?}: \
                     the colour-only half-sweep differs from the full-row form"
                );
            }
        }
    }
}

/// A stretched grid with a sphere's apertures whose planes (35 × 22 = 770 cells) leave a
/// tail after the blocks of 4 of the CG kernels; 18 480 cells, above `PAR_MIN_CELLS`, so the
/// planes run as parallel tasks. Far field (Dirichlet) at the high sides, or all Neumann.
fn odd_sphere_case(singular: bool) -> (PoissonGrid, [Vec<f64>; 3]) {
    let high = if singular {
        Boundary::Neumann
    } else {
        Boundary::Dirichlet
    };
    let g = PoissonGrid {
        n: [35, 22, 24],
        widths: [
            stretched_widths(20, 15, 0.05, 1.1),
            vec![0.05; 22],
            stretched_widths(14, 10, 0.05, 1.15),
        ],
        boundary: [[Boundary::Neumann, high]; 3],
    };
    let beta = sphere_apertures(&g, 0.5);
    (g, beta)
}

#[test]
/// The fused CG (pcg.rs, reduce.rs kernels), in the baseline and the AVX2 builds, gives the
/// bits of the unfused solve kept as a test-only reference copy: p, iteration count and
/// residual, for the residual and the energy stops, from zero and warm started (p and the
/// search direction carried from the previous solve), non-singular and singular.
fn poisson_fused_cg_matches_the_unfused_solve_bit_for_bit() {
    use crate::simd::Isa;
    let mut isas = vec![Isa::Baseline];
    if Isa::detect() != Isa::Baseline {
        isas.push(Isa::detect());
    }
    for singular in [false, true] {
        let (g, beta) = odd_sphere_case(singular);
        let cells = g.cells();
        let probe = Poisson::new(g.clone(), [&beta[0], &beta[1], &beta[2]]);
        let active: Vec<bool> = (0..cells).map(|c| probe.is_active(c)).collect();
        let all = random_rhs(2 * cells);
        // Two right-hand sides; the singular problem needs them compatible (zero sum over
        // the active cells, 0 in the inactive ones).
        let compatible = |v: &[f64]| -> Vec<f64> {
            let n_active = active.iter().filter(|a| **a).count() as f64;
            let on: f64 = v
                .iter()
                .zip(&active)
                .filter(|(_, a)| **a)
                .map(|(x, _)| x)
                .sum();
            let mean = if singular { on / n_active } else { 0.0 };
            let keep = |(x, a): (&f64, &bool)| if *a || !singular { x - mean } else { 0.0 };
            v.iter().zip(&active).map(keep).collect()
        };
        let (rhs1, rhs2) = (compatible(&all[..cells]), compatible(&all[cells..]));
        let solves = [
            (&rhs1, 1e-8, false),
            (&rhs2, 1e-5, true),
            (&rhs1, 1e-3, true),
        ];
        let run = |isa: Option<Isa>| {
            let mut solver = Poisson::new(g.clone(), [&beta[0], &beta[1], &beta[2]]);
            let mut p = vec![0.0; cells];
            let mut out = Vec::new();
            for (rhs, tol, energy) in solves {
                let res = match isa {
                    None => solver.solve_reference(rhs, &mut p, tol, 100, energy),
                    Some(isa) => solver.solve_isa(isa, rhs, &mut p, tol, 100, energy),
                };
                let (ok, it, rel) = match res {
                    Ok(s) => (true, s.iterations, s.rel_residual),
                    Err(e) => (false, e.iterations, e.rel_residual),
                };
                let bits: Vec<u64> = p.iter().map(|v| v.to_bits()).collect();
                out.push((ok, it, rel.to_bits(), bits));
            }
            out
        };
        let reference = run(None);
        for (q, r) in reference.iter().enumerate() {
            // Each solve must iterate and converge, or the comparison proves little.
            assert!(
                r.0 && r.1 > 0,
                "singular {singular}, solve {q}: {:?}",
                (r.0, r.1)
            );
        }
        for isa in &isas {
            let fused = run(Some(*isa));
            for (q, (a, b)) in reference.iter().zip(&fused).enumerate() {
                assert!(
                    a.0 == b.0 && a.1 == b.1 && a.2 == b.2,
                    "singular {singular}, {isa:?}, solve {q}: (ok, iterations, residual bits) \
                     {:?} vs reference {:?}",
                    (b.0, b.1, b.2),
                    (a.0, a.1, a.2)
                );
                assert!(
                    a.3 == b.3,
                    "singular {singular}, {isa:?}, solve {q}: p differs from the reference"
                );
            }
        }
    }
}

/// The grid transfers as they were before the run tables (`Coarsening::runs_x`): a scalar
/// scatter `out[parent[i]] += s[i]` and gather `x[i] += xc[parent[i]]` per fine cell. Kept
/// here only to check the run-wise kernels of transfer.rs bit for bit.
mod scatter_transfers {
    use super::super::level::{Coarsening, Level, ROW};
    use super::super::smoother::row_ctx;
    use super::super::transfer::residual_segment;
    use crate::simd::Isa;

    #[inline(always)]
    fn restrict_plane(
        fine: &Level,
        nc: [usize; 3],
        map: &Coarsening,
        x: &[f32],
        b: &[f32],
        kc: usize,
        out: &mut [f32],
    ) {
        let n = fine.n;
        let [nx, ny, _] = n;
        let t = &fine.t32;
        let irr = &fine.irr;
        let st = &map.start;
        let pa = &map.parent;
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut s = [0f32; ROW];
        for k in st[2][kc]..st[2][kc + 1] {
            let mut q = irr.plane_start[k];
            let q_end = irr.plane_start[k + 1];
            for j in 0..ny {
                let r = row_ctx(t, n, j, k);
                let row_c = nc[0] * pa[1][j];
                let mut i0 = 0;
                while i0 < nx {
                    let len = ROW.min(nx - i0);
                    let s = &mut s[..len];
                    residual_segment(fine, &r, x, b, k, i0, &mut q, q_end, s);
                    let px = &pa[0][i0..i0 + len];
                    for i in 0..len {
                        out[row_c + px[i]] += s[i];
                    }
                    i0 += len;
                }
            }
        }
    }

    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn restrict_plane_avx2(
        fine: &Level,
        nc: [usize; 3],
        map: &Coarsening,
        x: &[f32],
        b: &[f32],
        kc: usize,
        out: &mut [f32],
    ) {
        restrict_plane(fine, nc, map, x, b, kc, out);
    }

    pub(super) fn residual_restrict(
        isa: Isa,
        fine: &Level,
        nc: [usize; 3],
        map: &Coarsening,
        x: &[f32],
        b: &[f32],
        bc: &mut [f32],
    ) {
        assert!(x.len() == fine.cells() && b.len() == fine.cells());
        for (kc, out) in bc.chunks_mut(nc[0] * nc[1]).enumerate() {
            match isa {
                Isa::Baseline => restrict_plane(fine, nc, map, x, b, kc, out),
                // SAFETY: the caller passes Avx2 only where `Isa::detect` found it.
                #[cfg(target_arch = "x86_64")]
                Isa::Avx2 => unsafe { restrict_plane_avx2(fine, nc, map, x, b, kc, out) },
            }
        }
    }

    #[inline(always)]
    fn prolong_plane(
        nf: [usize; 3],
        nc: [usize; 3],
        map: &Coarsening,
        xc: &[f32],
        kf: usize,
        xp: &mut [f32],
    ) {
        let pa = &map.parent;
        let kc = pa[2][kf];
        for jf in 0..nf[1] {
            let row = &xc[nc[0] * (pa[1][jf] + nc[1] * kc)..];
            let xr = &mut xp[nf[0] * jf..nf[0] * (jf + 1)];
            for (v, &p) in xr.iter_mut().zip(&pa[0]) {
                *v += row[p];
            }
        }
    }

    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn prolong_plane_avx2(
        nf: [usize; 3],
        nc: [usize; 3],
        map: &Coarsening,
        xc: &[f32],
        kf: usize,
        xp: &mut [f32],
    ) {
        prolong_plane(nf, nc, map, xc, kf, xp);
    }

    pub(super) fn prolong_add(
        isa: Isa,
        nf: [usize; 3],
        nc: [usize; 3],
        map: &Coarsening,
        xc: &[f32],
        x: &mut [f32],
    ) {
        for (kf, xp) in x.chunks_mut(nf[0] * nf[1]).enumerate() {
            match isa {
                Isa::Baseline => prolong_plane(nf, nc, map, xc, kf, xp),
                // SAFETY: as in `residual_restrict`.
                #[cfg(target_arch = "x86_64")]
                Isa::Avx2 => unsafe { prolong_plane_avx2(nf, nc, map, xc, kf, xp) },
            }
        }
    }
}

#[test]
/// The run-wise transfers (transfer.rs) give the bits of the cell-by-cell scatter/gather
/// (`scatter_transfers`) in both builds, on every level of two hierarchies whose x-maps mix
/// 2:1 and 1:1 runs: the stretched sphere case (cut cells, cells inside the body) and a long
/// row (nx = 1100 > ROW) whose pairs start at odd cells, so that a pair straddles the old
/// segment end at 512, with closed and partly open faces near it.
fn poisson_run_transfers_match_the_cell_by_cell_scatter_bit_for_bit() {
    use super::transfer::{prolong_add_isa, residual_restrict_isa};
    use crate::simd::Isa;

    let (g1, beta1) = case(Case::StretchedSphere, 22);
    // x: one wide cell (it does not merge with its neighbour at the first coarsening), 1000
    // uniform cells, 99 stretched ones; y, z short and uniform (odd counts: 1:1 ends).
    let h = 0.01;
    let mut wx = vec![2.0 * h];
    wx.extend(stretched_widths(1000, 99, h, 1.05));
    let g2 = PoissonGrid {
        n: [wx.len(), 3, 5],
        widths: [wx, vec![h; 3], vec![1.5 * h; 5]],
        boundary: [
            [Boundary::Neumann, Boundary::Dirichlet],
            [Boundary::Neumann, Boundary::Neumann],
            [Boundary::Dirichlet, Boundary::Neumann],
        ],
    };
    let mut beta2 = ones(&g2);
    let noise = random_rhs(g2.faces(0) + g2.faces(1) + g2.faces(2));
    let mut noise = noise.iter();
    for (d, bd) in beta2.iter_mut().enumerate() {
        let nxf = g2.n[0] + usize::from(d == 0);
        for (f, v) in bd.iter_mut().enumerate() {
            let r = noise.next().copied().unwrap_or(0.0);
            // Faces near x = 512 (and a few elsewhere): closed or partly open.
            if (505..520).contains(&(f % nxf)) || r > 0.95 {
                *v = if r > 0.0 { 0.5 * r } else { 0.0 };
            }
        }
    }
    let isas: Vec<Isa> = if Isa::detect() == Isa::Baseline {
        eprintln!("no AVX2 on this CPU: only the baseline builds are compared");
        vec![Isa::Baseline]
    } else {
        vec![Isa::Baseline, Isa::detect()]
    };
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let mut levels_checked = 0;
    let mut mixed = 0;
    let mut odd_pairs = 0;
    for (g, beta) in [(g1, beta1), (g2, beta2)] {
        let (mut fine, h_min) = finest_level(&g, &beta);
        // The widths limits of Multigrid::new: 1.25·2^(l+1)·h_min.
        let mut max_width = 2.5 * h_min;
        while let Some((coarse, map)) = fine.coarsen(max_width) {
            let ratios: Vec<usize> = map.runs_x.iter().map(|r| r.ratio).collect();
            if ratios.contains(&1) && ratios.contains(&2) {
                mixed += 1;
            }
            if map.runs_x.iter().any(|r| r.ratio == 2 && r.fine % 2 == 1) {
                odd_pairs += 1;
            }
            let cells = fine.cells();
            let r = random_rhs(2 * cells + coarse.cells());
            let x: Vec<f32> = r[..cells].iter().map(|v| *v as f32).collect();
            let b: Vec<f32> = r[cells..2 * cells].iter().map(|v| *v as f32).collect();
            let xc: Vec<f32> = r[2 * cells..].iter().map(|v| *v as f32).collect();
            for &isa in &isas {
                let (mut bc_new, mut bc_old) =
                    (vec![1f32; coarse.cells()], vec![2f32; coarse.cells()]);
                residual_restrict_isa(isa, &fine, coarse.n, &map, &x, &b, &mut bc_new, false);
                scatter_transfers::residual_restrict(
                    isa,
                    &fine,
                    coarse.n,
                    &map,
                    &x,
                    &b,
                    &mut bc_old,
                );
                assert!(
                    bits(&bc_new) == bits(&bc_old),
                    "{isa:?} level {:?}: restriction differs from the scatter",
                    fine.n
                );
                // x = 0, b = −0: every residual is −0 (an inactive cell's +0), their sums
                // +0, which a kernel storing the first contribution instead of adding it to
                // +0 would give as −0.
                let (zero, neg) = (vec![0f32; cells], vec![-0f32; cells]);
                residual_restrict_isa(isa, &fine, coarse.n, &map, &zero, &neg, &mut bc_new, false);
                assert!(
                    bc_new.iter().all(|v| v.to_bits() == 0),
                    "{isa:?} level {:?}: −0 residuals do not sum to +0",
                    fine.n
                );
                let (mut x_new, mut x_old) = (b.clone(), b.clone());
                prolong_add_isa(isa, fine.n, coarse.n, &map, &xc, &mut x_new, false);
                scatter_transfers::prolong_add(isa, fine.n, coarse.n, &map, &xc, &mut x_old);
                assert!(
                    bits(&x_new) == bits(&x_old),
                    "{isa:?} level {:?}: prolongation differs from the gather",
                    fine.n
                );
            }
            levels_checked += 1;
            fine = coarse;
            max_width *= 2.0;
        }
    }
    // The claim needs levels with both kinds of run, and a pair starting at an odd cell.
    assert!(
        levels_checked >= 6 && mixed >= 3 && odd_pairs >= 1,
        "{levels_checked} {mixed} {odd_pairs}"
    );
}
