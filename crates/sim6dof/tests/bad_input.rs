//! Every bad-input class is refused with a message naming the file and the field (or
//! line and column); a run that goes non-finite stops, keeps its history and exits ≠ 0.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A scratch folder holding copies of the shipped vehicle and case-1 scenario.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Self {
        let d = std::env::temp_dir().join(format!("sim6dof-bad-{tag}-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        std::fs::create_dir_all(&d).unwrap();
        for f in ["remus100.ron", "remus100-case1.ron"] {
            std::fs::copy(configs().join(f), d.join(f)).unwrap();
        }
        Scratch(d)
    }
    fn edit(&self, file: &str, from: &str, to: &str) -> PathBuf {
        let p = self.0.join(file);
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains(from), "{from} not in {file}");
        std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
        p
    }
    fn scenario(&self) -> PathBuf {
        self.0.join("remus100-case1.ron")
    }
    fn error(&self) -> String {
        sim6dof::load_scenario(&self.scenario())
            .expect_err("must be refused")
            .to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

fn sim6dof_bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sim6dof"))
}

#[test]
fn syntax_error_names_file_line_column_and_expectation() {
    let s = Scratch::new("syntax");
    // drop the comma after `end_s: 4.0`
    s.edit(
        "remus100-case1.ron",
        "    end_s: 4.0,\n",
        "    end_s: 4.0\n",
    );
    let msg = s.error();
    let line = std::fs::read_to_string(s.scenario())
        .unwrap()
        .lines()
        .position(|l| l.starts_with("    initial:"))
        .unwrap()
        + 1;
    // the parser notices at the next field (after a comment line), column 5
    assert!(
        msg.contains(&format!("remus100-case1.ron:{line}:5: Expected comma")),
        "{msg}"
    );
}

#[test]
fn unknown_field_is_refused() {
    let s = Scratch::new("unknown");
    s.edit(
        "remus100.ron",
        "    gravity_m_s2: 9.81,",
        "    gravity_m_s2: 9.81,\n    colour: 3.0,",
    );
    let msg = s.error();
    assert!(
        msg.contains("remus100.ron:") && msg.contains("colour"),
        "{msg}"
    );
}

#[test]
fn non_positive_definite_mass_matrix_is_refused() {
    let s = Scratch::new("pd");
    // X_u̇ = +40 kg: M_A[0][0] = −40, total surge mass 30.5 − 40 < 0
    s.edit("remus100.ron", "x_udot: -0.93", "x_udot: 40.0");
    let msg = s.error();
    assert!(
        msg.contains("remus100.ron")
            && msg.contains("`added_mass`")
            && msg.contains("not positive definite"),
        "{msg}"
    );
}

#[test]
fn nan_is_refused_with_its_field() {
    let s = Scratch::new("nan");
    s.edit("remus100.ron", "weight_n: 299.0", "weight_n: NaN");
    let msg = s.error();
    assert!(
        msg.contains("`weight_n`") && msg.contains("finite"),
        "{msg}"
    );
    let s = Scratch::new("nan2");
    s.edit("remus100.ron", "m_qq: -188.0", "m_qq: NaN");
    let msg = s.error();
    assert!(msg.contains("`force_model.Prestero.m_qq`"), "{msg}");
}

#[test]
fn non_positive_time_step_is_refused() {
    for dt in ["0.0", "-0.001"] {
        let s = Scratch::new("dt");
        s.edit(
            "remus100-case1.ron",
            "Rk4(dt_s: 0.001)",
            &format!("Rk4(dt_s: {dt})"),
        );
        let msg = s.error();
        assert!(
            msg.contains("remus100-case1.ron")
                && msg.contains("`integrator.Rk4.dt_s`")
                && msg.contains("> 0"),
            "{msg}"
        );
    }
}

#[test]
fn end_before_start_is_refused() {
    let s = Scratch::new("end");
    s.edit("remus100-case1.ron", "end_s: 4.0", "end_s: -1.0");
    let msg = s.error();
    assert!(
        msg.contains("`end_s`") && msg.contains("after it starts"),
        "{msg}"
    );
}

#[test]
fn schedule_outside_the_run_is_refused() {
    let s = Scratch::new("sched");
    s.edit(
        "remus100-case1.ron",
        "(at_s: 2.0, elevator_deg: 4.0)",
        "(at_s: 5.0, elevator_deg: 4.0)",
    );
    let msg = s.error();
    assert!(
        msg.contains("`schedule[0].at_s`") && msg.contains("outside the run"),
        "{msg}"
    );
    let s = Scratch::new("sched2");
    s.edit(
        "remus100-case1.ron",
        "(at_s: 2.0, elevator_deg: 4.0)",
        "(at_s: 2.0, elevator_deg: 20.0)",
    );
    let msg = s.error();
    assert!(
        msg.contains("`schedule[0].elevator_deg`") && msg.contains("fin limit"),
        "{msg}"
    );
}

#[test]
fn bad_table_csv_names_file_and_line() {
    let d = std::env::temp_dir().join(format!("sim6dof-badcsv-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join("t.csv");
    let head = "speed_m_s,alpha_deg,beta_deg,elevator_deg,rudder_deg,cx,cy,cz,cl,cm,cn\n";
    std::fs::write(
        &p,
        format!("{head}1,0,0,0,0,1,2,3,4,5,6\n1,1,0,0,0,1,2,x,4,5,6\n"),
    )
    .unwrap();
    let msg = sim6dof::models::Table::load(&p).unwrap_err();
    assert!(msg.contains("t.csv:3") && msg.contains("`cz`"), "{msg}");
    std::fs::write(
        &p,
        format!("{head}1,0,0,0,0,1,2,3,4,5,6\n2,1,0,0,0,1,2,3,4,5,6\n"),
    )
    .unwrap();
    let msg = sim6dof::models::Table::load(&p).unwrap_err();
    assert!(msg.contains("grid of 4 points"), "{msg}");
    std::fs::remove_dir_all(d).ok();
}

fn run_cli(s: &Scratch, out: &Path) -> std::process::Output {
    sim6dof_bin()
        .args([
            "fly",
            s.scenario().to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap()
}

/// A refused input: exit code ≠ 0, the message on stderr, and nothing written.
#[test]
fn cli_refuses_bad_input_without_writing_anything() {
    let s = Scratch::new("cli");
    s.edit("remus100-case1.ron", "end_s: 4.0", "end_s: 0.0");
    let out = s.0.join("out");
    let o = run_cli(&s, &out);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("`end_s`"), "{err}");
    assert!(!out.exists(), "nothing may be written for a refused input");
}

/// A state that becomes non-finite stops the run with a clear message; the history so far
/// stays on disk, the summary says why it stopped, and the exit code is ≠ 0.
#[test]
fn non_finite_state_stops_and_keeps_the_history() {
    let s = Scratch::new("blowup");
    // X_u|u| > 0: u̇ ∝ +u², which runs to infinity in finite time (≈ 0.02 s from 1.54 m/s)
    s.edit("remus100.ron", "x_uu: -1.62", "x_uu: 1000.0");
    let out = s.0.join("out");
    let o = run_cli(&s, &out);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("non-finite") && err.contains("history"),
        "{err}"
    );
    let csv = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert!(
        rows.len() >= 3,
        "header and the rows up to the blow-up: {}",
        rows.len()
    );
    assert!(rows[0].starts_with("t_s,x_m"));
    assert!(rows[1..]
        .iter()
        .all(|r| !r.contains("NaN") && !r.contains("inf")));
    let summary = std::fs::read_to_string(out.join("summary.ron")).unwrap();
    assert!(summary.contains("stopped"), "{summary}");
    assert!(!out.join("summary.ron.partial").exists());
    // the library reports the same
    let (sc, v) = sim6dof::load_scenario(&s.scenario()).unwrap();
    let f = sim6dof::fly(&v, &sc, &mut sim6dof::Quiet).unwrap();
    assert!(matches!(
        f.failure,
        Some(sim6dof::SimError::NonFinite { .. })
    ));
    assert!(f.samples.last().unwrap().t < 0.1);
}

/// `sim6dof fly` with no argument flies the built-in case 1 and writes all outputs.
#[test]
fn cli_flies_builtin_case1() {
    let d = std::env::temp_dir().join(format!("sim6dof-builtin-{}", std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    let o = sim6dof_bin()
        .args(["fly", "--out", d.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("remus100-case1") && text.contains("completed"),
        "{text}"
    );
    for f in ["history.csv", "summary.ron", "plots.png", "plots.svg"] {
        assert!(d.join(f).exists(), "{f}");
    }
    // the built-in case equals the shipped files
    let (sc, _) = load("case1");
    let (bsc, _) = sim6dof::builtin_case1().unwrap();
    assert_eq!(sc, bsc);
    std::fs::remove_dir_all(d).ok();
}
