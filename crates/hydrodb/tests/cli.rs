//! `hydrodb` end to end: bad input is refused by field with exit status 1, a tow runs to its
//! stopping rule and writes its folder whole, and an interrupted tow resumes bit for bit.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A small inviscid tow (a 4:1 spheroid at 5° drift; 20 cells per length, ~40 k cells): the
/// plumbing, not the physics.
const GOOD: &str = r#"TowCase(
    body: Ellipsoid(semi_axes: (0.5, 0.125, 0.125)),
    fluid: (rho: 1000.0, nu: 1.0e-6),
    speed: 1.0,
    beta_deg: 5.0,
    reference: (length: 1.0),
    grid: (resolution: CellsPerLength(20.0), far_field: 2.0, stretch: 1.1, symmetry: (false, false, true)),
    wall: Model(MixingLength),
    stop: (min_lengths: 0.2, max_lengths: 0.4, window_lengths: 0.1, tolerance: 1e-9),
)"#;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_hydrodb")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hydrodb-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write_case(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("tow.ron");
    std::fs::write(&p, text).unwrap();
    p
}

/// (exit status, stderr) of `hydrodb check` on the good case with one substitution.
fn check_with(from: &str, to: &str, name: &str) -> (i32, String) {
    let text = GOOD.replace(from, to);
    assert_ne!(text, GOOD, "substitution {from} did nothing");
    let dir = tmp(name);
    let out = Command::new(bin())
        .args(["check"])
        .arg(write_case(&dir, &text))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn good_case_checks() {
    let dir = tmp("good");
    let out = Command::new(bin())
        .arg("check")
        .arg(write_case(&dir, GOOD))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Re = 1.0000e6"), "{text}");
}

#[test]
fn bad_input_is_refused_by_field() {
    let cases = [
        ("speed: 1.0", "speed: 0.0", "speed"),
        ("speed: 1.0", "speed: -2.0", "speed"),
        ("beta_deg: 5.0", "beta_deg: 60.0", "beta_deg"),
        (
            "beta_deg: 5.0",
            "beta_deg: 5.0, alpha_deg: -50.0",
            "alpha_deg",
        ),
        (
            "(false, false, true)",
            "(false, true, true)",
            "grid.symmetry[1]",
        ),
        (
            "(false, false, true)",
            "(true, false, true)",
            "grid.symmetry[0]",
        ),
        ("length: 1.0", "length: 0.0", "reference.length"),
        ("length: 1.0", "length: 1.0, area: -1.0", "reference.area"),
        ("rho: 1000.0", "rho: 0.0", "fluid.rho"),
        ("nu: 1.0e-6", "nu: 0.0", "wall"),
        ("tolerance: 1e-9", "tolerance: 1e-9), cfl: 0.4, x: (", "cfl"),
        ("max_lengths: 0.4", "max_lengths: 0.1", "stop.max_lengths"),
        ("far_field: 2.0", "far_field: 0.5", "grid.far_field"),
        (
            "far_field: 2.0",
            "far_field: 2.0, refine: [(lo: (0.0, 0.0, 0.0), hi: (0.1, 0.1, 0.1), h: 0.05)]",
            "grid.refine[0].h",
        ),
        (
            "far_field: 2.0",
            "far_field: 2.0, refine: [(lo: (0.0, 0.0, 0.0), hi: (0.1, -0.1, 0.1), h: 0.01)]",
            "grid.refine[0].hi[1]",
        ),
        (
            "CellsPerLength(20.0)",
            "CellsPerLength(5.0)",
            "grid.resolution",
        ),
    ];
    for (i, (from, to, field)) in cases.iter().enumerate() {
        // The cfl case needs a well-formed file: put cfl as its own field.
        let (from, to) = if *field == "cfl" {
            (
                "wall: Model(MixingLength),",
                "wall: Model(MixingLength),\n    cfl: 0.4,",
            )
        } else {
            (*from, *to)
        };
        let (code, err) = check_with(from, to, &format!("bad{i}"));
        assert_eq!(code, 1, "{field}: exit status {code}: {err}");
        assert!(err.contains(field), "{field} not named: {err}");
    }
}

#[test]
fn syntax_error_and_unknown_field() {
    let (code, err) = check_with("speed: 1.0,", "speed: 1.0", "syntax");
    assert_eq!(code, 1, "{err}");
    // Line 5 (`beta_deg`) is where the missing comma is noticed.
    assert!(err.contains("tow.ron:5:"), "{err}");
    let (code, err) = check_with("speed: 1.0,", "speed: 1.0, colour: 3,", "unknown");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("colour"), "{err}");
}

/// A body that leaves the uniform box given by hand is refused when the grid is built.
#[test]
fn body_outside_the_uniform_box_is_refused() {
    let text = GOOD.replace(
        "far_field: 2.0,",
        "far_field: 2.0, uniform_half_size: Some((0.3, 0.2, 0.2)),",
    );
    let dir = tmp("outside");
    let out = Command::new(bin())
        .args(["tow", "--quiet", "--out"])
        .arg(dir.join("out"))
        .arg(write_case(&dir, &text))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("body") && err.contains("uniform box"), "{err}");
}

fn tow(dir: &Path, case: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(bin())
        .args([
            "tow",
            "--quiet",
            "--threads",
            "1",
            "--checkpoint-every",
            "0.1",
            "--out",
        ])
        .arg(out)
        .args(extra)
        .arg(case)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// A tow writes its whole folder; interrupted and resumed, it ends with the same
/// history and results, bit for bit, as one uninterrupted run.
#[test]
fn tow_runs_and_resumes_bit_for_bit() {
    let dir = tmp("resume");
    let case = write_case(&dir, GOOD);
    let whole = dir.join("whole");
    let out = tow(&dir, &case, &whole, &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "history.csv",
        "results.ron",
        "summary.txt",
        "sections.csv",
        "force_history.png",
    ] {
        assert!(whole.join(f).exists(), "{f} missing");
    }
    assert!(
        !whole.join("flow.ckp").exists(),
        "checkpoint left in the results"
    );
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(summary.contains("N'/v'"), "{summary}");

    // The same tow, stopped after 13 steps by the interrupt path SIGINT takes (checkpoint at
    // the step, exit 3; `--interrupt-after` makes the step deterministic), then resumed.
    let part = dir.join("part");
    let out = tow(&dir, &case, &part, &["--interrupt-after", "13"]);
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !part.exists(),
        "an interrupted run must not publish results"
    );
    let rows = std::fs::read_to_string(dir.join("part.unfinished").join("history.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(
        rows, 14,
        "header and 13 steps streamed before the interrupt"
    );
    let out = tow(&dir, &case, &part, &["--resume", "--field"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // --field adds the final field (and only then).
    assert!(
        !whole.join("field.vtr").exists(),
        "field.vtr without --field"
    );
    let field = std::fs::read_to_string(part.join("field.vtr")).unwrap();
    assert!(field.contains("Name=\"u\"") && field.contains("Name=\"p\""));
    assert!(!whole.join("wall.csv").exists(), "wall.csv without --field");
    // wall.csv: one row per wall column; its stresses times areas add up to the friction
    // that sections.csv bins (ρ = 1000, the z = 0 mirror doubles X and Y), component by
    // component, to round-off (the same τ_w, summed in another order).
    let wall = std::fs::read_to_string(part.join("wall.csv")).unwrap();
    let mut from_columns = [0.0f64; 3];
    let mut rows = 0;
    for line in wall.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v.len(), 9, "{line}");
        assert!(v[4] > 0.0, "matching height must be positive: {line}");
        from_columns[v[3] as usize] += 1000.0 * v[7] * v[5] * 2.0;
        rows += 1;
    }
    assert!(rows > 100, "{rows} wall columns");
    let mut from_sections = [0.0f64; 3];
    for line in std::fs::read_to_string(part.join("sections.csv"))
        .unwrap()
        .lines()
        .skip(1)
    {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        for j in 0..3 {
            from_sections[j] += v[5 + j];
        }
    }
    for j in 0..2 {
        assert!(
            (from_columns[j] - from_sections[j]).abs() <= 1e-9 * from_sections[0].abs(),
            "friction {j}: wall.csv {} vs sections.csv {}",
            from_columns[j],
            from_sections[j]
        );
    }
    assert!(from_sections[0] < 0.0, "the friction drags the body back");
    let a = std::fs::read_to_string(whole.join("history.csv")).unwrap();
    let b = std::fs::read_to_string(part.join("history.csv")).unwrap();
    assert_eq!(a, b, "resumed history differs");
    let strip = |t: String| -> String {
        t.lines()
            .filter(|l| !l.contains("wall_time_s"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let ra = strip(std::fs::read_to_string(whole.join("results.ron")).unwrap());
    let rb = strip(std::fs::read_to_string(part.join("results.ron")).unwrap());
    assert_eq!(ra, rb, "resumed results differ");
    let sa = std::fs::read_to_string(whole.join("sections.csv")).unwrap();
    let sb = std::fs::read_to_string(part.join("sections.csv")).unwrap();
    assert_eq!(sa, sb, "resumed sections differ");

    // The two runs' load along the hull, plotted side by side; a label count that does not
    // match the inputs is refused.
    let plot = |labels: &str| {
        Command::new(bin())
            .arg("sections")
            .arg(&whole)
            .arg(part.join("sections.csv"))
            .args(["--labels", labels, "--out"])
            .arg(dir.join("both"))
            .output()
            .unwrap()
    };
    let out = plot("whole,resumed");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("both.png").exists() && dir.join("both.svg").exists());
    let out = plot("only one");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--labels"));

    // The stretch table alone (no plot): one row per run and component, the two runs' the
    // same; edges out of order are refused.
    let table = |edges: &str| {
        Command::new(bin())
            .arg("sections")
            .arg(&whole)
            .arg(&part)
            .arg(format!("--stretches={edges}"))
            .output()
            .unwrap()
    };
    let out = table("-0.1,0.1");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<&str> = text.lines().filter(|l| l.contains(" | Y |")).collect();
    assert_eq!(rows.len(), 2, "{text}");
    assert_eq!(
        rows[0].split_once(" | Y |").unwrap().1,
        rows[1].split_once(" | Y |").unwrap().1,
        "{text}"
    );
    let out = table("0.1,-0.1");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--stretches"));
}

/// A refinement box whose slab crosses the body outside it (here the rear half of the
/// ellipsoid at a third of the cell size: the nose's cut cells are about 3 times as long along
/// x, its normal, as across) is warned of at the start of the tow and in its summary; the
/// same case without the box is not.
#[test]
fn tow_warns_of_cut_cells_long_across_the_wall() {
    let dir = tmp("elongated");
    let boxed = GOOD.replace(
        "symmetry: (false, false, true))",
        "symmetry: (false, false, true), refine: [(lo: (-0.6, -0.2, -0.2), hi: (0.0, 0.2, 0.2), h: 0.0167)])",
    );
    assert_ne!(boxed, GOOD);
    let warning = "cut cells are more than 2 times as long across the wall";
    let case = write_case(&dir, &boxed);
    let out = tow(&dir, &case, &dir.join("boxed"), &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains(warning), "{stderr}");
    let summary = std::fs::read_to_string(dir.join("boxed/summary.txt")).unwrap();
    assert!(summary.contains(warning), "{summary}");
    let plain = tmp("elongated-plain");
    let case = write_case(&plain, GOOD);
    let out = tow(&plain, &case, &plain.join("plain"), &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(!stderr.contains(warning), "{stderr}");
}

/// Every shipped tow case checks clean (grid, Re, no refusal).
#[test]
fn shipped_tow_cases_check() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/tow");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "ron") {
            let out = Command::new(bin()).arg("check").arg(&p).output().unwrap();
            assert!(
                out.status.success(),
                "{}: {}",
                p.display(),
                String::from_utf8_lossy(&out.stderr)
            );
            n += 1;
        }
    }
    assert!(n >= 1, "no tow cases in {}", dir.display());
}

/// `check --beta` checks the drift case a `tow --beta` would run: the y = 0 mirror goes (the
/// grid doubles), and an angle out of range is refused by name.
#[test]
fn check_takes_the_angles_of_tow() {
    let dir = tmp("check-beta");
    let case = GOOD.replace("beta_deg: 5.0", "beta_deg: 0.0").replace(
        "symmetry: (false, false, true)",
        "symmetry: (false, true, true)",
    );
    let p = write_case(&dir, &case);
    let cells = |args: &[&str]| {
        let out = Command::new(bin())
            .arg("check")
            .arg(&p)
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        let n: f64 = text
            .split(" cells")
            .next()
            .and_then(|s| s.rsplit("= ").next())
            .and_then(|s| s.trim().parse().ok())
            .unwrap_or_else(|| panic!("no cell count in {text}"));
        (n, text)
    };
    let (straight, _) = cells(&[]);
    let (drift, text) = cells(&["--beta", "6"]);
    assert!(text.contains("β = 6°"), "{text}");
    assert_eq!(drift, 2.0 * straight, "{text}");
    let out = Command::new(bin())
        .args(["check", "--beta", "60"])
        .arg(&p)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("beta"));
}
