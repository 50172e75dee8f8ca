//! Potential-flow added mass of a body thinner than a grid cell: the grid's
//! `Simulation::added_mass` (one Poisson solve per DOF, no time stepping) of a thin oblate
//! ellipsoid, semi-axes (R, R, c) with c/R = 0.1 and 0.05, against the exact ellipsoid value.
//!
//! Why: the REMUS 100 tail fins (NACA 0012, chord 75–94 mm, 7–11 mm thick) are 1–4 cells in
//! chord and thinner than a cell (h = 11–45 mm), with their mid-plane on a grid face plane.
//! Here the disk's mid-plane z = 0 is a face plane ("centred") or lies half a cell off it
//! ("offset": the body is shifted by h/2 in z, so its mid-plane is mid-way between faces).
//!
//! Cases, each at 1, 1.5, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64 cells per R (override with
//! numbers on the command line): normal (heave, z) motion for c/R = 0.1 and 0.05, centred
//! and offset, and c/R = 0.02 centred; edgewise (x) motion for c/R = 0.1, centred and offset.
//! Mirror planes x = 0 and y = 0 for z motion (the z = 0 plane must stay free), y = 0 (and
//! z = 0 when centred) for x motion. Uniform cells h = R/n out to 2h beyond the body, stretch
//! 1.1 to the far field at 8 R. Domain checks at 8 and 32 cells per R: no mirror planes, far
//! field at 16 R, stretch 1.05.
//!
//! Exact value (Lamb §373): α₀ = a b c ∫₀^∞ dλ / ((a_k² + λ) Δ), Δ = √((a²+λ)(b²+λ)(c²+λ)),
//! for the axis k of motion; m_a = ρ V α₀ / (2 − α₀), V = 4/3 π a b c. The integral is taken
//! by adaptive Simpson quadrature after λ = L tan²θ (finite interval, smooth integrand) and
//! checked against the closed-form oblate-spheroid coefficients, the sphere (α₀ = 2/3, m_a =
//! ½ρV) and the disk limit c → 0 (m_a → 8/3 ρ R³); the run stops if a check fails.
//!
//! cargo run --release -p flow --example thin_body
//! (docs/thin-bodies.md; RAYON_NUM_THREADS=1 gives the same numbers bit for bit, slower.)
use flow::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};
use std::f64::consts::PI;

const RHO: f64 = 1000.0;
/// Disk radius [m] (about a fin's half-chord scale; the results are scale-free).
const RADIUS: f64 = 0.1;

/// Adaptive Simpson on [a, b] to absolute tolerance `tol` (Richardson-corrected).
fn simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    fn rec(
        f: &dyn Fn(f64) -> f64,
        (a, fa): (f64, f64),
        (m, fm): (f64, f64),
        (b, fb): (f64, f64),
        whole: f64,
        tol: f64,
        depth: u32,
    ) -> f64 {
        let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
        let (flm, frm) = (f(lm), f(rm));
        let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
        let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
        let diff = left + right - whole;
        if depth == 0 || diff.abs() <= 15.0 * tol {
            return left + right + diff / 15.0;
        }
        rec(f, (a, fa), (lm, flm), (m, fm), left, 0.5 * tol, depth - 1)
            + rec(f, (m, fm), (rm, frm), (b, fb), right, 0.5 * tol, depth - 1)
    }
    let m = 0.5 * (a + b);
    let (fa, fm, fb) = (f(a), f(m), f(b));
    let whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
    rec(f, (a, fa), (m, fm), (b, fb), whole, tol, 50)
}

/// Lamb's α₀ for motion along axis `k` of the ellipsoid with semi-axes `semi`, by quadrature
/// to relative tolerance `tol`. With λ = L tan²θ (L the smallest a_i², so the near-field
/// scale is resolved) dλ = 2L tanθ sec²θ dθ and the integrand tends to 0 like cos²θ at θ = π/2:
/// a smooth integrand on [0, π/2].
fn alpha_quadrature(semi: [f64; 3], k: usize, tol: f64) -> f64 {
    let l = semi.iter().fold(f64::INFINITY, |m, a| m.min(a * a));
    let abc = semi[0] * semi[1] * semi[2];
    let integrand = |theta: f64| {
        let (s, c) = theta.sin_cos();
        if c <= 0.0 {
            return 0.0;
        }
        let t = s / c;
        let lambda = l * t * t;
        let delta = semi.iter().map(|a| a * a + lambda).product::<f64>().sqrt();
        abc * 2.0 * l * t / (c * c) / ((semi[k] * semi[k] + lambda) * delta)
    };
    // α₀ ≤ 2: an absolute tolerance 2·tol is a relative one on the larger coefficients.
    simpson(&integrand, 0.0, 0.5 * PI, tol)
}

/// Closed-form α₀ of the oblate spheroid (R, R, c), c < R, e² = 1 − c²/R²: along the axis
/// γ₀ = (2/e²)(1 − √(1−e²) arcsin(e)/e), in the plane α₀ = (2 − γ₀)/2 (α₀ + β₀ + γ₀ = 2).
fn alpha_oblate_closed(c_over_r: f64, k: usize) -> f64 {
    let e2 = 1.0 - c_over_r * c_over_r;
    let e = e2.sqrt();
    let gamma = 2.0 / e2 * (1.0 - c_over_r * e.asin() / e);
    if k == 2 {
        gamma
    } else {
        0.5 * (2.0 - gamma)
    }
}

/// Exact added mass [kg] along axis k (Lamb §373).
fn exact_added_mass(semi: [f64; 3], k: usize) -> f64 {
    let alpha = alpha_quadrature(semi, k, 1e-13);
    RHO * 4.0 / 3.0 * PI * semi[0] * semi[1] * semi[2] * alpha / (2.0 - alpha)
}

/// Check the quadrature against the closed form, the sphere and the disk limit.
fn check_exact() -> Result<(), String> {
    let check = |what: &str, got: f64, want: f64, tol: f64| {
        let rel = (got / want - 1.0).abs();
        println!("  {what}: {got:.12} vs {want:.12} (rel. diff {rel:.1e})");
        if rel > tol {
            Err(format!("exact-value check failed: {what}"))
        } else {
            Ok(())
        }
    };
    println!("Exact-value checks:");
    // Quadrature converged: tolerance 1e-10 vs 1e-13 agree.
    for k in [2, 0] {
        let coarse = alpha_quadrature([1.0, 1.0, 0.1], k, 1e-10);
        let fine = alpha_quadrature([1.0, 1.0, 0.1], k, 1e-13);
        check(
            &format!("c/R = 0.1 axis {k}: quadrature tol 1e-10 vs 1e-13"),
            coarse,
            fine,
            1e-9,
        )?;
    }
    check(
        "sphere α₀ (quadrature)",
        alpha_quadrature([1.0; 3], 2, 1e-13),
        2.0 / 3.0,
        1e-11,
    )?;
    check(
        "sphere m_a / (½ρV)",
        exact_added_mass([RADIUS; 3], 2),
        0.5 * RHO * 4.0 / 3.0 * PI * RADIUS.powi(3),
        1e-11,
    )?;
    for cr in [0.1, 0.05, 0.5] {
        for k in [2, 0] {
            check(
                &format!("oblate c/R = {cr}, axis {k}: quadrature vs closed form"),
                alpha_quadrature([1.0, 1.0, cr], k, 1e-13),
                alpha_oblate_closed(cr, k),
                1e-10,
            )?;
        }
    }
    // Disk limit: m_a → 8/3 ρ R³; expanding the closed form, m_a/(8/3 ρR³) − 1 ≈
    // (4/π − π/2) c/R ≈ −0.30 c/R, so a bound of 0.5 c/R must hold and shrink ∝ c.
    for cr in [1e-2, 1e-3, 1e-4] {
        check(
            &format!("disk limit c/R = {cr:.0e}: m_a vs 8/3 ρ R³"),
            exact_added_mass([RADIUS, RADIUS, cr * RADIUS], 2),
            8.0 / 3.0 * RHO * RADIUS.powi(3),
            0.5 * cr,
        )?;
    }
    Ok(())
}

/// Motion and placement of one table.
#[derive(Clone, Copy)]
struct Case {
    c_over_r: f64,
    /// Axis of motion: 2 normal (heave), 0 edgewise.
    axis: usize,
    /// Mid-plane half a cell above the z = 0 face plane.
    offset: bool,
}

/// Far field and mirror options of the grid (the defaults: 8 R, stretch 1.1, mirrors on).
#[derive(Clone, Copy)]
struct Domain {
    far_over_r: f64,
    stretch: f64,
    mirrors: bool,
}

const DEFAULT_DOMAIN: Domain = Domain {
    far_over_r: 8.0,
    stretch: 1.1,
    mirrors: true,
};

fn config(case: Case, cells_per_r: f64, domain: Domain) -> FlowConfig {
    let h = RADIUS / cells_per_r;
    let c = case.c_over_r * RADIUS;
    let z_shift = if case.offset { 0.5 * h } else { 0.0 };
    let semi = [RADIUS, RADIUS, c];
    let body = if case.offset {
        Shape::Translated {
            offset: [0.0, 0.0, z_shift],
            shape: Box::new(Shape::Ellipsoid { semi_axes: semi }),
        }
    } else {
        Shape::Ellipsoid { semi_axes: semi }
    };
    // Mirror planes through the pivot (origin): a translation along `axis` survives the planes
    // normal to the other axes; z = 0 is a mirror of the body only when it is centred.
    let symmetry = if !domain.mirrors {
        [false; 3]
    } else if case.axis == 2 {
        [true, true, false]
    } else {
        [false, true, !case.offset]
    };
    FlowConfig {
        grid: GridSpec {
            h,
            uniform_half_size: [RADIUS + 2.0 * h, RADIUS + 2.0 * h, c + z_shift + 2.0 * h],
            far_field: domain.far_over_r * RADIUS,
            stretch: domain.stretch,
            symmetry,
            refine: Vec::new(),
        },
        fluid: Fluid { rho: RHO, nu: 0.0 },
        body,
        pivot: [0.0; 3],
        turbulence: Turbulence::Laminar,
        wall: Wall::FreeSlip,
    }
}

/// Grid added mass along the case's axis [kg], cell count and wall seconds.
fn grid_added_mass(
    case: Case,
    cells_per_r: f64,
    domain: Domain,
) -> Result<(f64, usize, f64), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    let mut sim = Simulation::new(config(case, cells_per_r, domain))?;
    let ma = sim.added_mass()?;
    Ok((
        ma[case.axis][case.axis],
        sim.cells(),
        t0.elapsed().as_secs_f64(),
    ))
}

fn table(case: Case, resolutions: &[f64]) -> Result<(), Box<dyn std::error::Error>> {
    let semi = [RADIUS, RADIUS, case.c_over_r * RADIUS];
    let exact = exact_added_mass(semi, case.axis);
    println!();
    println!(
        "c/R = {}, motion {} ({}), {}; exact m_a = {:.6e} kg = {:.6} ρR³:",
        case.c_over_r,
        if case.axis == 2 { "z" } else { "x" },
        if case.axis == 2 { "normal" } else { "edgewise" },
        if case.offset {
            "offset (mid-plane h/2 off the face plane)"
        } else {
            "centred (mid-plane on a face plane)"
        },
        exact,
        exact / (RHO * RADIUS.powi(3))
    );
    println!(
        "| cells per R | h/R | 2c/h | cells | m_a/(ρR³) | exact/(ρR³) | rel. error | order | s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut prev: Option<(f64, f64)> = None;
    for &n in resolutions {
        let (ma, cells, secs) = grid_added_mass(case, n, DEFAULT_DOMAIN)?;
        let err = ma / exact - 1.0;
        // Observed order between successive resolutions, where the error keeps its sign.
        // (none where the body is invisible, error −100 %).
        let order = match prev {
            Some((_, e0)) if e0 <= -0.999 || err <= -0.999 => "—".to_string(),
            Some((n0, e0)) if e0 * err > 0.0 => {
                format!("{:.2}", (e0 / err).abs().ln() / (n / n0).ln())
            }
            Some(_) => "sign change".to_string(),
            None => "—".to_string(),
        };
        let ma_scaled = ma / (RHO * RADIUS.powi(3));
        // Zero to rounding where the body is invisible: show the magnitude.
        let ma_text = if ma_scaled.abs() < 1e-3 {
            format!("{ma_scaled:.1e}")
        } else {
            format!("{ma_scaled:.5}")
        };
        println!(
            "| {n} | {:.4} | {:.3} | {cells} | {ma_text} | {:.5} | {:+.3} % | {order} | {secs:.1} |",
            1.0 / n,
            2.0 * case.c_over_r * n,
            exact / (RHO * RADIUS.powi(3)),
            100.0 * err,
        );
        prev = Some((n, err));
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let resolutions = if args.is_empty() {
        vec![
            1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0, 48.0, 64.0,
        ]
    } else {
        args
    };
    check_exact()?;
    let cases = [
        (0.1, 2, false),
        (0.1, 2, true),
        (0.05, 2, false),
        (0.05, 2, true),
        (0.02, 2, false),
        (0.1, 0, false),
        (0.1, 0, true),
    ];
    for (c_over_r, axis, offset) in cases {
        table(
            Case {
                c_over_r,
                axis,
                offset,
            },
            &resolutions,
        )?;
    }
    // Domain checks at one resolution, centred: the mirror planes against the whole domain
    // (must agree to the solver tolerance), the far boundary at 16 R and a finer stretch 1.05
    // (the error floor that refining h near the body does not remove).
    println!();
    println!("Domain checks, centred (m_a/(ρR³); change against the default domain):");
    println!("| case | cells per R | default (8 R, 1.1, mirrors) | no mirrors | far 16 R | stretch 1.05 | far 16 R + stretch 1.05 |");
    println!("|---|---|---|---|---|---|---|");
    let variants = [
        Domain {
            mirrors: false,
            ..DEFAULT_DOMAIN
        },
        Domain {
            far_over_r: 16.0,
            ..DEFAULT_DOMAIN
        },
        Domain {
            stretch: 1.05,
            ..DEFAULT_DOMAIN
        },
        Domain {
            far_over_r: 16.0,
            stretch: 1.05,
            ..DEFAULT_DOMAIN
        },
    ];
    for (c_over_r, axis, n) in [
        (0.1, 2, 8.0),
        (0.1, 2, 32.0),
        (0.05, 2, 32.0),
        (0.1, 0, 4.0),
        (0.1, 0, 8.0),
        (0.1, 0, 32.0),
    ] {
        let case = Case {
            c_over_r,
            axis,
            offset: false,
        };
        let scale = RHO * RADIUS.powi(3);
        let (base, _, _) = grid_added_mass(case, n, DEFAULT_DOMAIN)?;
        let mut row = format!(
            "| c/R = {c_over_r}, {} | {n} | {:.5} |",
            if axis == 2 { "z" } else { "x" },
            base / scale
        );
        for (m, domain) in variants.iter().enumerate() {
            // The whole domain (8× the cells) only at the coarse resolution.
            if m == 0 && n > 8.0 {
                row.push_str(" — |");
                continue;
            }
            let (ma, _, _) = grid_added_mass(case, n, *domain)?;
            row.push_str(&format!(
                " {:.5} ({:+.3} %) |",
                ma / scale,
                100.0 * (ma / base - 1.0)
            ));
        }
        println!("{row}");
    }
    Ok(())
}
