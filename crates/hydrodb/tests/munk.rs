//! A tow against potential flow: a prolate spheroid towed at drift angle β through an
//! inviscid fluid feels the Munk moment N = −(m₂₂ − m₁₁) u v and no side force (Lamb 1932,
//! §124; Newman 1977, §4.17), m₁₁ and m₂₂ its exact added masses. This checks the whole tow
//! pipeline (body velocity from β, the pressure force and moment about the moment point,
//! Roddy's non-dimensions and signs) and the slip-wall ghost values (without them the same
//! tow read Y' = −1.2e-2 and N' 30 % low: flow/src/ghost.rs).

use amfile::Dof;
use hydrodb::{run_tow, TowCase, TowRun};

const CASE: &str = r#"TowCase(
    body: Ellipsoid(semi_axes: (0.5, 0.125, 0.125)),
    fluid: (rho: 1000.0, nu: 0.0),
    speed: 1.0,
    beta_deg: 10.0,
    reference: (length: 1.0),
    grid: (resolution: CellsPerLength(32.0), far_field: 2.0, stretch: 1.1, symmetry: (false, false, true)),
    wall: FreeSlip,
    stop: (min_lengths: 0.25, max_lengths: 0.25, window_lengths: 0.05, tolerance: 0.01),
)"#;

#[test]
fn inviscid_spheroid_at_drift_feels_the_munk_moment() {
    let dir = std::env::temp_dir().join(format!("hydrodb-munk-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("spheroid.ron");
    std::fs::write(&path, CASE).unwrap();
    let (case, setup) = TowCase::load(&path).unwrap();
    let opts = TowRun {
        write_field: false,
        out_dir: dir.join("out"),
        resume: false,
        restart: false,
        progress: false,
        checkpoint_every_lengths: 10.0,
        interrupt: None,
        interrupt_after: None,
    };
    let r = run_tow(&case, &setup, &opts).unwrap();
    let rho = 1000.0;
    let m11 = addmass::reference::reference(&case.body, Dof::Surge, rho)
        .unwrap()
        .value;
    let m22 = addmass::reference::reference(&case.body, Dof::Sway, rho)
        .unwrap()
        .value;
    let (u, v) = (setup.v_body[0], setup.v_body[1]);
    let n_munk = -(m22 - m11) * u * v / (0.5 * rho * 1.0);
    let n = r.coefficients[5];
    let y = r.coefficients[1];
    eprintln!(
        "N' = {n:.5e} (Munk {n_munk:.5e}, {:+.2} %), Y' = {y:.3e}",
        100.0 * (n / n_munk - 1.0)
    );
    // Measured −0.40 % (mean over 0.20–0.25 L of travel): the grid's own lateral added mass
    // is 1–2 % low at this resolution (8 cells across the diameter; validation's ellipsoid
    // lateral row reads −1.45 % at 14), and the wake the discrete flow slowly sheds takes
    // moment off as it grows. 4 % holds both with room; the former rigid-value stencils read
    // −30 % (N' = −6.1e-3 at 2 L, 40 cells per length).
    assert!((n / n_munk - 1.0).abs() < 0.04, "N' {n} vs Munk {n_munk}");
    // No side force in potential flow: measured |Y'| = 0.10 |N'|, growing with the numerical
    // wake; the former stencils read 2.0 |N'|.
    assert!(y.abs() < 0.2 * n.abs(), "Y' {y} vs N' {n}");
    check_sections(&dir.join("out"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The slices of `sections.csv` add up to the last step's pressure force in the history (the
/// same cells' p g, binned: equal to rounding), there is no friction under free slip, and the
/// side force is the potential flow's couple: slender-body theory puts a lateral force
/// −ρπUv d(r²)/dx per unit length on the hull (Newman 1977, §7.11), of one sign on the fore
/// half and the other on the aft half, cancelling in the sum, with the moment of the couple
/// turning the body the way N does.
fn check_sections(out: &std::path::Path) {
    let text = std::fs::read_to_string(out.join("sections.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() >= 10, "{} slices", rows.len());
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = hist.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = hist
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let col = |name: &str| last[header.iter().position(|h| *h == name).unwrap()];
    let (px, py, mz) = (col("px_n"), col("py_n"), col("pmz_nm"));
    let sum = |j: usize| rows.iter().map(|r| r[j]).sum::<f64>();
    let scale = rows.iter().map(|r| r[2].abs() + r[3].abs()).sum::<f64>();
    // Summation order differs from the solver's (cell order): rounding only.
    assert!((sum(2) - px).abs() <= 1e-9 * scale, "X {} vs {px}", sum(2));
    assert!((sum(3) - py).abs() <= 1e-9 * scale, "Y {} vs {py}", sum(3));
    for j in 5..8 {
        assert_eq!(sum(j), 0.0, "friction under free slip");
    }
    let (mut fore, mut aft, mut couple) = (0.0, 0.0, 0.0);
    for r in &rows {
        let x = 0.5 * (r[0] + r[1]);
        if x > 0.0 {
            fore += r[3];
        } else {
            aft += r[3];
        }
        couple += x * r[3];
    }
    eprintln!("sections: Y fore {fore:.4e} N, aft {aft:.4e} N, couple {couple:.4e} N m, pressure N {mz:.4e} N m");
    assert!(fore * aft < 0.0, "fore {fore}, aft {aft}");
    // Measured |Y| = 0.10 |N'| in coefficients (above), i.e. a net force well below each
    // half's: 5x leaves room for the wake's growth.
    assert!(
        fore.abs() > 5.0 * (fore + aft).abs(),
        "fore {fore}, aft {aft}"
    );
    // The couple is N about the origin (moment point), bar the slices' widths: binned at the
    // slice centres the arm of each cell is off by at most half a slice, so 25 % here.
    assert!(
        couple * mz > 0.0 && (couple / mz - 1.0).abs() < 0.25,
        "couple {couple} vs N {mz}"
    );
}
