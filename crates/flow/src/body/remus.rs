//! REMUS 100 geometry: every number in one place (Prestero 2001 Tables 2.1, 2.2, 2.4;
//! `shared/reference/remus100.md`).
//!
//! Fin planform chosen (the source's fin data disagree with each other: span × mean chord
//! = 6.40e-3 m² ≠ the listed area 6.65e-3 m², and the "maximum fin height above centreline"
//! 5.14 cm is below the hull radius at the post plus the span). We keep the span 8.57 cm
//! measured radially from the hull surface at the post, the taper 0.654 and the area
//! 6.65e-3 m², and derive the chords from them:
//! root = 2S / (span (1 + λ)) = 93.83 mm, tip = λ·root = 61.36 mm (mean 77.6 mm, not the
//! table's 74.7 mm). The post is put at the quarter chord (an assumption: Prestero's Fig. 2-3
//! is not legible), NACA 0012 section, cruciform at 0°, 90°, 180°, 270°.
//! l_f is the exact a + b − a_offset = 0.8285 m (the table's 0.828 is its rounding).

use super::fin::FinPlanform;
use super::myring::MyringHull;
use super::shape::Shape;

/// Centre of buoyancy aft of the nose tip (Prestero Table 2.4).
pub const CB_AFT_OF_NOSE: f64 = 0.611;
/// Sea-water density used by Prestero [kg/m³].
pub const RHO_SEA_WATER: f64 = 1030.0;

/// Myring hull, Prestero Table 2.1.
pub fn hull() -> MyringHull {
    MyringHull {
        a: 0.191,
        a_offset: 0.0165,
        b: 0.654,
        c: 0.541,
        c_offset: 0.0368,
        n: 2.0,
        theta: 0.436,
        d: 0.191,
        cb_aft_of_nose: CB_AFT_OF_NOSE,
        derived: Default::default(),
    }
}

/// Fin planform area [m²] (Prestero Table 2.2).
pub const FIN_AREA: f64 = 6.65e-3;
/// Fin span [m], here measured from the hull surface at the post.
pub const FIN_SPAN: f64 = 8.57e-2;
/// Fin taper ratio tip/root.
pub const FIN_TAPER: f64 = 0.654;
/// Fin post x, body frame [m] (−0.638 m from the CB).
pub const FIN_X_POST: f64 = -0.638;
/// Post position as a fraction of the chord aft of the leading edge (assumed quarter chord).
pub const FIN_POST_CHORD_FRACTION: f64 = 0.25;
/// NACA 0012.
pub const FIN_THICKNESS_RATIO: f64 = 0.12;
/// The buried part of the fin reaches down to this fraction of the hull radius at the post.
pub const FIN_INNER_RADIUS_FRACTION: f64 = 0.5;

/// Root chord from area, span and taper: S = span·root·(1 + λ)/2.
pub fn fin_root_chord() -> f64 {
    2.0 * FIN_AREA / (FIN_SPAN * (1.0 + FIN_TAPER))
}

/// One REMUS fin at orientation `angle_deg` about body x.
pub fn fin(angle_deg: f64) -> FinPlanform {
    let h = hull();
    let root_radius = h.radius(h.xi_of_x(FIN_X_POST));
    let root = fin_root_chord();
    FinPlanform {
        root_chord: root,
        tip_chord: FIN_TAPER * root,
        span: FIN_SPAN,
        root_radius,
        inner_radius: FIN_INNER_RADIUS_FRACTION * root_radius,
        x_post: FIN_X_POST,
        post_chord_fraction: FIN_POST_CHORD_FRACTION,
        thickness_ratio: FIN_THICKNESS_RATIO,
        angle_deg,
        derived: Default::default(),
    }
}

impl Shape {
    /// The REMUS 100 hull, optionally with its four cruciform fins (see the module doc of
    /// `body::remus` for the fin planform chosen and why). Body frame, origin at the CB.
    pub fn remus100(with_fins: bool) -> Shape {
        let hull = Shape::Myring(hull());
        if !with_fins {
            return hull;
        }
        let mut parts = vec![hull];
        parts.extend([0.0, 90.0, 180.0, 270.0].map(|a| Shape::Fin(fin(a))));
        Shape::Union(parts)
    }
}

/// Lines for the docs: hull volume, displaced mass, centroid, end radii, fin planform.
pub fn remus100_facts() -> Vec<String> {
    let h = hull();
    let (v_hull, xi_c) = h.volume_and_centroid_xi();
    let f = fin(0.0);
    let (v_fin, _) = f.volume_and_centroid();
    let with_fins = Shape::remus100(true);
    let (v_all, c_all) = with_fins.volume_and_centroid(1e-4);
    vec![
        format!(
            "REMUS 100 Myring hull (Prestero Table 2.1), l_f = a + b − a_offset = {:.4} m (exact; the table rounds to 0.828), length l = {:.4} m",
            h.forward_length(),
            h.length()
        ),
        format!(
            "hull volume {:.6e} m³, displaced mass {:.3} kg at ρ = {} kg/m³ (buoyancy {:.1} N at g = 9.81)",
            v_hull,
            RHO_SEA_WATER * v_hull,
            RHO_SEA_WATER,
            RHO_SEA_WATER * v_hull * 9.81
        ),
        format!(
            "hull volume centroid {:.4} m aft of the nose (Prestero's CB: {:.3} m; difference {:+.1} mm)",
            xi_c,
            CB_AFT_OF_NOSE,
            (xi_c - CB_AFT_OF_NOSE) * 1e3
        ),
        format!(
            "end radii: nose flat {:.2} mm, tail end {:.2} mm; hull radius at the fin post {:.2} mm",
            h.nose_end_radius() * 1e3,
            h.tail_end_radius() * 1e3,
            f.root_radius * 1e3
        ),
        format!(
            "fins: 4 × NACA 0012, span {:.2} cm from the hull surface, taper {}, area {:.3e} m² → root chord {:.2} mm, tip chord {:.2} mm, post at x = {} m at the quarter chord; fin tip radius {:.2} mm",
            f.span * 100.0,
            FIN_TAPER,
            f.planform_area(),
            f.root_chord * 1e3,
            f.tip_chord * 1e3,
            FIN_X_POST,
            f.tip_radius() * 1e3
        ),
        format!(
            "hull + 4 fins: volume {:.6e} m³ (one whole fin incl. buried part {:.3e} m³), displaced mass {:.3} kg, centroid x = {:+.4} m (body frame, {:.4} m aft of the nose)",
            v_all,
            v_fin,
            RHO_SEA_WATER * v_all,
            c_all[0],
            CB_AFT_OF_NOSE - c_all[0]
        ),
    ]
}
