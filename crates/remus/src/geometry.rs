//! `remus geometry`: the hull's volume, displaced mass, centroid, end radii and fin planform,
//! all from `flow::body::remus` (the one place the REMUS numbers live).

use flow::body::remus;

/// Lines to print: the flow crate's facts plus the hull's volume and centroid against the
/// buoyancy Prestero's mass table implies (B = 306 N at ρ = 1030, g = 9.81).
pub fn report_lines() -> Vec<String> {
    let mut lines = remus::remus100_facts();
    let hull = remus::hull();
    let (volume_m3, _) = hull.volume_and_centroid_xi();
    // Prestero Table 2.3: B = 306 N (Appendix A: 308 N).
    let v_from_buoyancy = 306.0 / (remus::RHO_SEA_WATER * 9.81);
    lines.push(format!(
        "Prestero's buoyancy B = 306 N implies {:.6e} m³; the Myring hull is {:+.2} % larger",
        v_from_buoyancy,
        100.0 * (volume_m3 / v_from_buoyancy - 1.0)
    ));
    lines
}
