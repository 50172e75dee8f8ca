//! REMUS geometry against independent numbers: the Myring formulas of Prestero Table 2.1
//! (shared/reference/remus100.md), written out again here and integrated with composite
//! Simpson, not through flow's own profile code.

use flow::body::remus;
use flow::Shape;

// Prestero Table 2.1 (the test's own copy, so a slip in flow::body::remus shows).
const A: f64 = 0.191;
const A_OFF: f64 = 0.0165;
const B: f64 = 0.654;
const C: f64 = 0.541;
const C_OFF: f64 = 0.0368;
const N: f64 = 2.0;
const THETA: f64 = 0.436;
const D: f64 = 0.191;

fn lf() -> f64 {
    A + B - A_OFF
}
fn length() -> f64 {
    A + B + C - A_OFF - C_OFF
}

/// Myring radius at ξ aft of the truncated nose tip (remus100.md).
fn radius(xi: f64) -> f64 {
    if xi <= A - A_OFF {
        0.5 * D * (1.0 - ((xi + A_OFF - A) / A).powi(2)).powf(1.0 / N)
    } else if xi <= lf() {
        0.5 * D
    } else {
        let s = xi - lf();
        0.5 * D - (3.0 * D / (2.0 * C * C) - THETA.tan() / C) * s * s
            + (D / C.powi(3) - THETA.tan() / (C * C)) * s.powi(3)
    }
}

/// Composite Simpson of f over [a, b] piecewise on the profile's three pieces (so the kinks
/// at the joints fall on panel ends and the rule keeps its O(h⁴) accuracy).
fn integrate(f: impl Fn(f64) -> f64) -> f64 {
    let pieces = [(0.0, A - A_OFF), (A - A_OFF, lf()), (lf(), length())];
    let mut total = 0.0;
    for (a, b) in pieces {
        let n = 4000;
        let h = (b - a) / n as f64;
        let mut s = f(a) + f(b);
        for k in 1..n {
            s += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        total += s * h / 3.0;
    }
    total
}

#[test]
fn hull_volume_and_centroid_match_the_myring_formulas() {
    let pi = std::f64::consts::PI;
    let vol = integrate(|x| pi * radius(x).powi(2));
    let moment = integrate(|x| x * pi * radius(x).powi(2));
    let centroid = moment / vol;
    let (v_flow, xi_flow) = remus::hull().volume_and_centroid_xi();
    // The nose piece has an infinite slope only at ξ = −a_offset + a − a (outside [0, l]);
    // inside, r² is smooth on each piece, so Simpson with 4000 panels is exact to ~1e-12;
    // 1e-9 leaves room for flow's own quadrature.
    assert!(
        (v_flow / vol - 1.0).abs() < 1e-9,
        "volume {v_flow} vs {vol}"
    );
    assert!(
        (xi_flow - centroid).abs() < 1e-9,
        "centroid {xi_flow} vs {centroid}"
    );
    // The numbers the docs quote: 3.1655e-2 m³, centroid 0.6058 m aft of the nose (5.2 mm
    // ahead of Prestero's CB at 0.611 m), 4.5 % more than B = 306 N at ρ = 1030 implies.
    assert!((vol - 3.1655e-2).abs() < 1e-6, "{vol}");
    assert!((centroid - 0.6058).abs() < 1e-4, "{centroid}");
    let v_buoyancy = 306.0 / (1030.0 * 9.81);
    assert!((vol / v_buoyancy - 1.0453).abs() < 5e-4);
}

#[test]
fn end_radii_and_length() {
    let h = remus::hull();
    // Exact values from the formulas at ξ = 0 and ξ = l; 1e-12 m is round-off.
    assert!((h.nose_end_radius() - radius(0.0)).abs() < 1e-12);
    assert!((h.tail_end_radius() - radius(length())).abs() < 1e-12);
    assert!((h.length() - length()).abs() < 1e-12);
    assert!((h.forward_length() - 0.8285).abs() < 1e-12);
    // Both ends flat, as the source says: nose 38.8 mm, tail 16.2 mm.
    assert!((radius(0.0) - 0.03883).abs() < 1e-5, "{}", radius(0.0));
    assert!(
        (radius(length()) - 0.01616).abs() < 1e-5,
        "{}",
        radius(length())
    );
}

#[test]
fn the_shape_surface_lies_on_the_profile() {
    // Points on r = r(ξ) must have signed distance ≈ 0. Body frame: x forward, origin at the
    // CB 0.611 m aft of the nose, so x = 0.611 − ξ.
    let hull = Shape::remus100(false);
    for k in 1..50 {
        let xi = length() * k as f64 / 50.0;
        let x = remus::CB_AFT_OF_NOSE - xi;
        let r = radius(xi);
        for phi in [0.0_f64, 0.7, 2.0] {
            let d = hull.distance([x, r * phi.cos(), r * phi.sin()]);
            // Root-finding tolerance of the Myring distance (flow::body::myring): ≤ 1e-9 m.
            assert!(d.abs() < 1e-8, "ξ = {xi}: distance {d}");
        }
    }
}

#[test]
fn fins_are_symmetric_under_the_mirror_planes_used() {
    // surge uses y=0 and z=0 mirrors, heave/pitch y=0, sway/yaw z=0: the body with its + fins
    // must map onto itself under y → −y and z → −z. What the solver sees of the shape is the
    // inside/outside sign and the cut-cell fluid fractions, so those are tested. (The fin's
    // distance magnitude is a lower bound away from the surface and is not mirror-exact
    // there: up to 1 mm at 12 cm from the fins; it does not enter the mask.)
    let body = Shape::remus100(true);
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut cut = 0;
    for _ in 0..3000 {
        // Concentrate on the fin region, where an asymmetry would be.
        let p = [
            -0.76 + 0.2 * rnd(),
            -0.15 + 0.3 * rnd(),
            -0.15 + 0.3 * rnd(),
        ];
        let d = body.distance(p);
        let dy = body.distance([p[0], -p[1], p[2]]);
        let dz = body.distance([p[0], p[1], -p[2]]);
        assert_eq!(d < 0.0, dy < 0.0, "{p:?}");
        assert_eq!(d < 0.0, dz < 0.0, "{p:?}");
        let size = [0.01; 3];
        let f = flow::body::cell_fluid_fraction(&body, p, size);
        let fy = flow::body::cell_fluid_fraction(&body, [p[0], -p[1], p[2]], size);
        let fz = flow::body::cell_fluid_fraction(&body, [p[0], p[1], -p[2]], size);
        if f > 0.0 && f < 1.0 {
            cut += 1;
        }
        // Fractions come from the same sub-cell sampling of a mirrored sign: equal to
        // round-off.
        assert!(
            (f - fy).abs() < 1e-9 && (f - fz).abs() < 1e-9,
            "{p:?}: {f} {fy} {fz}"
        );
    }
    assert!(cut > 20, "only {cut} cut cells sampled");
}
