//! Every shipped scenario loads and flies to its end with finite states.

mod common;
use common::*;

#[test]
fn every_shipped_scenario_flies() {
    let mut names: Vec<String> = std::fs::read_dir(configs())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("remus100-") && n.ends_with(".ron") && n != "remus100-table.ron")
        .collect();
    names.sort();
    for required in [
        "case1",
        "case2",
        "pitchup",
        "pitchdown",
        "rudder",
        "straight",
    ] {
        assert!(
            names.contains(&format!("remus100-{required}.ron")),
            "{required}"
        );
    }
    for n in &names {
        let (sc, v) =
            sim6dof::load_scenario(&configs().join(n)).unwrap_or_else(|e| panic!("{n}: {e}"));
        let f = fly(&v, &sc);
        let last = f.samples.last().unwrap();
        assert_eq!(last.t, sc.end_s, "{n}");
        assert!(last.nu.iter().all(|x| x.is_finite()), "{n}");
    }
}
