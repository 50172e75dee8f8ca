//! End to end with the analytic body (ideal fluid of known added mass + linear damping,
//! integrated with the flow solver's trapezoidal coupling): run → history CSV → period fit →
//! phase correction → results file. Recovers the known added mass and damping.

use addmass::case::Case;
use addmass::{run_case, CaseRun, Solver};
use std::path::PathBuf;

fn case(text_mass: &str, steps: f64) -> Case {
    let text = format!(
        r#"Case(
    name: Some("sphere-analytic"),
    body: Sphere(radius: 0.31),
    fluid: (rho: 1000.0, nu: 1.0e-6),
    mode: Surge,
    mass: {text_mass},
    spring: Value(17280.0),
    excitation: 0.05,
    grid: (resolution: CellsPerLength(16.0), far_field: 6.2, stretch: 1.08, symmetry: (false, true, true)),
    time_step: (steps_per_period: {steps:.1}),
    periods: 6.0,
)"#
    );
    casefile::parse(&text, std::path::Path::new("inline.ron")).unwrap()
}

fn out(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("addmass-pipeline-{}-{name}", std::process::id()))
}

#[test]
fn recovers_known_added_mass_and_damping() {
    let c = case("Value(120.0)", 52.0);
    let setup = c.resolve().unwrap();
    let (m_a, damping) = (62.394, 15.0); // damping ratio ≈ 0.004
    let dir = out("damped");
    let o = run_case(
        &c,
        &setup,
        &CaseRun {
            out_dir: dir.clone(),
            solver: Solver::Analytic {
                added_mass: m_a,
                damping,
            },
            resume: false,
            progress: false,
            print_summary: false,
        },
    )
    .unwrap();
    let a = &o.analysis;
    // The analytic body is exactly a damped oscillator under the trapezoidal rule, so the
    // exact inversion returns the continuous eigenvalue: only the fit's round-off remains.
    assert!((a.added_mass - m_a).abs() < 1e-6 * m_a, "{a:?}");
    assert!((a.linear_damping - damping).abs() < 1e-5 * damping, "{a:?}");
    // Uncorrected, the trapezoidal rule's period error at T/52 (vacuum), (ωΔt)²/12 ≈ 0.08 %
    // at the water frequency, shows up amplified by 2(m + m_a)/m_a ≈ 5.8: ≈ +0.46 %.
    let bias = (a.added_mass_uncorrected - m_a) / m_a;
    let w = 2.0 * std::f64::consts::PI / 0.64553;
    let predicted = (w * setup.dt).powi(2) / 12.0 * 2.0 * (120.0 + m_a) / m_a;
    assert!(
        (bias - predicted).abs() < 0.1 * predicted,
        "{bias} vs {predicted}"
    );
    // Files.
    for f in [
        "history.csv",
        "results.ron",
        "analysis.ron",
        "velocity.png",
        "velocity.svg",
        "period.png",
        "period.svg",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let file = amfile::AddedMassFile::load(&dir.join("results.ron")).unwrap();
    let e = file.get(amfile::Dof::Surge, amfile::Dof::Surge).unwrap();
    assert!((e.value - a.added_mass).abs() < 1e-12);
    assert_eq!(file.runs.len(), 1);
    assert!(
        (file.runs[0].t_vacuum - 2.0 * std::f64::consts::PI * (120.0f64 / 17280.0).sqrt()).abs()
            < 1e-12
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn auto_mass_lowers_the_sensitivity() {
    let c = case("Auto", 52.0);
    let setup = c.resolve().unwrap();
    assert!((setup.mass - 62.394).abs() < 1e-3, "{setup:?}");
    let o = run_case(
        &c,
        &setup,
        &CaseRun {
            out_dir: out("auto"),
            solver: Solver::Analytic {
                added_mass: 62.394,
                damping: 0.0,
            },
            resume: false,
            progress: false,
            print_summary: false,
        },
    )
    .unwrap();
    // m = m_a: sensitivity 2(m + m_a)/m_a = 4 (evaluated with the measured m_a, whose
    // setup value 62.394124 differs from the fluid's 62.394 by 2e-6 relative).
    assert!(
        (o.analysis.sensitivity - 4.0).abs() < 1e-4,
        "{:?}",
        o.analysis
    );
    assert!((o.analysis.added_mass - 62.394).abs() < 1e-6 * 62.394);
    std::fs::remove_dir_all(out("auto")).ok();
}
