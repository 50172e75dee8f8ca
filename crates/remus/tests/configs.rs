//! The shipped REMUS oscillation cases load and pass addmass's checks as written (so
//! `addmass oscillate configs/remus-<mode>.ron` runs), they are what `remus write-configs`
//! writes, and every level of the grid study resolves, in both physics.

use amfile::Dof;
use remus::modes::{self, Level, Physics, Variation};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

#[test]
fn every_remus_case_file_loads_and_validates() {
    for mode in Dof::ALL {
        for auto in [false, true] {
            let path = modes::config_path(root(), mode, auto);
            let (case, setup) = addmass::case::Case::load(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert_eq!(case.mode, mode, "{}", path.display());
            assert!(setup.steps > 0);
            // The file is the generator's output (a stale file would fail here).
            let written = modes::thesis_case(mode, auto);
            assert_eq!(
                casefile::to_ron(&case).unwrap(),
                casefile::to_ron(&written).unwrap(),
                "{} differs from `remus write-configs`",
                path.display()
            );
        }
    }
}

#[test]
fn every_level_resolves_in_both_physics() {
    for mode in Dof::ALL {
        let auto = mode == Dof::Roll;
        let path = modes::config_path(root(), mode, auto);
        for level in Level::ALL {
            for physics in [Physics::Viscous, Physics::Inviscid] {
                let (case, setup) = modes::load_case(
                    &path,
                    level.cells_per_length(),
                    physics,
                    Variation::default(),
                )
                .unwrap_or_else(|e| panic!("{mode:?} {level:?} {physics:?}: {e}"));
                // A finer grid may need a shorter step; never a longer one.
                assert!(setup.dt <= setup.t_vacuum / case_spp(mode) + 1e-15);
                if physics == Physics::Inviscid {
                    assert_eq!(case.fluid.nu, 0.0);
                    assert_eq!(case.wall, addmass::case::WallCase::FreeSlip);
                }
            }
        }
    }
}

fn case_spp(mode: Dof) -> f64 {
    modes::thesis_case(mode, mode == Dof::Roll)
        .time_step
        .steps_per_period
}
