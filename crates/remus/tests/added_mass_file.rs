//! The added-mass file round trip into sim6dof: a file written as `remus added-mass` writes
//! it, a vehicle that names it (configs/remus100-cfd.ron's form), and the M_A the simulator
//! then uses.

use amfile::{AddedMassFile, Dof, Entry};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

#[test]
fn computed_entries_replace_prestero_and_are_rescaled_to_sea_water() {
    let dir = std::env::temp_dir().join(format!("remus-amfile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut f = AddedMassFile::new("test", 1000.0, [0.0; 3]);
    let vals = [
        (Dof::Surge, Dof::Surge, 1.5),
        (Dof::Sway, Dof::Sway, 31.0),
        (Dof::Heave, Dof::Heave, 31.0),
        (Dof::Pitch, Dof::Pitch, 3.3),
        (Dof::Yaw, Dof::Yaw, 3.3),
        (Dof::Pitch, Dof::Heave, 1.4),
        (Dof::Heave, Dof::Pitch, 1.4),
        (Dof::Yaw, Dof::Sway, -1.4),
        (Dof::Sway, Dof::Yaw, -1.4),
    ];
    for (r, c, v) in vals {
        f.set(Entry {
            row: r,
            col: c,
            value: v,
            uncertainty: Some(0.01),
            method: "test".into(),
        });
    }
    let am_path = dir.join("remus100-added-mass.ron");
    f.save(&am_path).unwrap();
    // The vehicle file: configs/remus100-cfd.ron as committed, placed beside the test file.
    let text = std::fs::read_to_string(root().join("configs/remus100-cfd.ron")).unwrap();
    assert!(text.contains("path: \"remus100-added-mass.ron\""));
    std::fs::write(dir.join("remus100-cfd.ron"), text).unwrap();
    let cfd = sim6dof::load_vehicle(&dir.join("remus100-cfd.ron")).unwrap();
    let prestero = sim6dof::load_vehicle(&root().join("configs/remus100.ron")).unwrap();
    let scale = 1030.0 / 1000.0; // file at ρ = 1000, vehicle at ρ = 1030
    for (r, c, v) in vals {
        let got = cfd.added_mass[(r.index(), c.index())];
        assert!(
            (got - v * scale).abs() < 1e-12,
            "({r:?},{c:?}) {got} vs {}",
            v * scale
        );
    }
    // Roll is not in the file: Prestero's K_ṗ stays, as does every other entry.
    let (i, j) = (Dof::Roll.index(), Dof::Roll.index());
    assert_eq!(cfd.added_mass[(i, j)], prestero.added_mass[(i, j)]);
    assert!((prestero.added_mass[(i, j)] - 0.0704).abs() < 1e-12);
    assert_eq!(prestero.added_mass[(0, 0)], 0.93);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn the_committed_cfd_vehicle_loads() {
    // configs/remus100-cfd.ron names configs/remus100-added-mass.ron, written by a real run.
    let v = sim6dof::load_vehicle(&root().join("configs/remus100-cfd.ron")).unwrap();
    let f = AddedMassFile::load(&root().join("configs/remus100-added-mass.ron")).unwrap();
    let scale = 1030.0 / f.rho;
    for e in &f.entries {
        let got = v.added_mass[(e.row.index(), e.col.index())];
        assert!((got - e.value * scale).abs() < 1e-12);
    }
}
