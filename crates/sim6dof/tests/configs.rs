//! Every scenario this crate ships loads and flies to its end with finite states.

mod common;
use common::*;

#[test]
fn every_shipped_scenario_flies() {
    // the list is explicit: other crates put their own remus100-*.ron files in configs/
    for name in [
        "case1",
        "case2",
        "pitchup",
        "pitchdown",
        "rudder",
        "straight",
        "case1-table",
        "case1-dp5",
    ] {
        let (sc, v) = load(name);
        let f = fly(&v, &sc);
        let last = f.samples.last().unwrap();
        assert_eq!(last.t, sc.end_s, "{name}");
        assert!(last.nu.iter().all(|x| x.is_finite()), "{name}");
    }
}
