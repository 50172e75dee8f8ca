//! Every oscillation case shipped in configs/ loads and passes the case checks as written, so
//! `addmass oscillate configs/<case>.ron` starts (the sim6dof vehicle files, remus100*.ron, are
//! another schema and are tested in sim6dof).

use std::path::Path;

#[test]
fn every_shipped_oscillation_case_validates() {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs"));
    let mut checked = 0;
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("configs/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    entries.sort();
    for path in entries {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let is_case = name.ends_with(".ron")
            && ["cube", "sphere", "ellipsoid", "remus-"]
                .iter()
                .any(|p| name.starts_with(p));
        if !is_case {
            continue;
        }
        if let Err(e) = addmass::case::Case::load(&path) {
            panic!("{name}: {e}");
        }
        checked += 1;
    }
    // 14 cube/sphere/ellipsoid cases and 12 REMUS cases at the time of writing.
    assert!(checked >= 26, "only {checked} case files found");
}
