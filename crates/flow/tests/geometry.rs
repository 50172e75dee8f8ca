//! Geometry of the immersed bodies: signed distances, fluid fractions, volumes, REMUS hull.

use flow::body::{
    cell_fluid_fraction, face_fluid_fraction, integrate_solid, remus, MyringHull, Shape,
};
use std::f64::consts::PI;

/// Deterministic pseudo-random numbers in [0, 1) (xorshift), so failures reproduce.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn sym(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
}

#[test]
fn closed_form_volumes_agree_with_octree_integration() {
    // The octree integrator (used for overlapping unions) is independent of the closed forms;
    // `tol` is its documented relative accuracy (measured: about tol/5 on these shapes).
    for s in [
        Shape::Sphere { radius: 0.7 },
        Shape::Cuboid {
            size: [1.0, 1.0, 1.0],
        },
        Shape::Ellipsoid {
            semi_axes: [1.0, 0.35, 0.2],
        },
    ] {
        let (v_exact, _) = s.volume_and_centroid(0.0);
        let shifted = Shape::Translated {
            offset: [0.1, -0.2, 0.3],
            shape: Box::new(s.clone()),
        };
        let (v_num, c_num) = integrate_solid(&shifted, 1e-4);
        assert!(
            (v_num / v_exact - 1.0).abs() < 1e-4,
            "{s:?}: {v_num} vs {v_exact}"
        );
        let c_err =
            ((c_num[0] - 0.1).powi(2) + (c_num[1] + 0.2).powi(2) + (c_num[2] - 0.3).powi(2)).sqrt();
        assert!(c_err < 1e-4, "{s:?}: centroid {c_num:?}");
    }
    assert!(
        (Shape::Sphere { radius: 2.0 }.volume_and_centroid(0.0).0 - 32.0 / 3.0 * PI).abs() < 1e-12
    );
    assert_eq!(
        Shape::Cuboid {
            size: [2.0, 2.0, 2.0]
        }
        .volume_and_centroid(0.0)
        .0,
        8.0
    );
}

#[test]
fn distance_sign_is_exact() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let ell = [1.0, 0.5, 0.25];
    for _ in 0..20000 {
        // Points within 1e-9 relative of the surface, on both sides.
        let dir = [rng.sym(), rng.sym(), rng.sym()];
        let n = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        let scale = 1.0 + 1e-9 * rng.sym();
        // Sphere: |x| − R.
        let p = dir.map(|v| v / n * 0.5 * scale);
        let sphere = Shape::Sphere { radius: 0.5 };
        let implicit = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 0.5;
        assert_eq!(sphere.distance(p) < 0.0, implicit < 0.0, "sphere at {p:?}");
        // Ellipsoid: point on the surface scaled by `scale`.
        let q = [0, 1, 2].map(|i| dir[i] / n * ell[i] * scale);
        let f: f64 = (0..3).map(|i| (q[i] / ell[i]).powi(2)).sum();
        let e = Shape::Ellipsoid { semi_axes: ell };
        assert_eq!(e.distance(q) < 0.0, f < 1.0, "ellipsoid at {q:?}");
        // Cube.
        let c = Shape::Cuboid { size: [1.0; 3] };
        let m = dir.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let r = dir.map(|v| v / m * 0.5 * scale);
        assert_eq!(c.distance(r) < 0.0, scale < 1.0, "cube at {r:?}");
    }
    // Myring: just inside/outside the profile, the flat ends included.
    let h = remus::hull();
    for k in 0..=1000 {
        let xi = h.length() * k as f64 / 1000.0;
        let r = h.radius(xi);
        let x = h.cb_aft_of_nose - xi;
        let phi = 0.37 * k as f64;
        for (scale, inside) in [(1.0 - 1e-9, true), (1.0 + 1e-9, false)] {
            let p = [x, r * scale * phi.cos(), r * scale * phi.sin()];
            let expect = inside && k > 0 && k < 1000;
            assert_eq!(
                h.distance(p) < 0.0,
                expect,
                "Myring at ξ = {xi}, scale {scale}"
            );
        }
    }
}

/// Brute-force distance to the ellipsoid: a grid search in spherical angles then repeated
/// local grids shrinking by 5 (pattern search), in two charts (poles along z and along x)
/// so that no closest point sits at a chart's degenerate pole.
fn brute_force_ellipsoid(a: [f64; 3], p: [f64; 3]) -> f64 {
    let z_pole = brute_force_chart(a, p, [0, 1, 2]);
    let x_pole = brute_force_chart(a, p, [1, 2, 0]);
    z_pole.min(x_pole)
}

fn brute_force_chart(a: [f64; 3], p: [f64; 3], axes: [usize; 3]) -> f64 {
    let point = |t: f64, f: f64| {
        let mut q = [0.0; 3];
        q[axes[0]] = a[axes[0]] * t.sin() * f.cos();
        q[axes[1]] = a[axes[1]] * t.sin() * f.sin();
        q[axes[2]] = a[axes[2]] * t.cos();
        q
    };
    let dist = |t: f64, f: f64| {
        let q = point(t, f);
        ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)).sqrt()
    };
    let (mut bt, mut bf, mut best) = (0.0, 0.0, f64::INFINITY);
    for i in 0..=200 {
        for j in 0..400 {
            let (t, f) = (PI * i as f64 / 200.0, 2.0 * PI * j as f64 / 400.0);
            let d = dist(t, f);
            if d < best {
                (bt, bf, best) = (t, f, d);
            }
        }
    }
    let mut step = PI / 200.0;
    for _ in 0..12 {
        let (ct, cf) = (bt, bf);
        for i in -10..=10 {
            for j in -10..=10 {
                let (t, f) = (ct + step * i as f64 / 10.0, cf + step * j as f64 / 10.0);
                let d = dist(t, f);
                if d < best {
                    (bt, bf, best) = (t, f, d);
                }
            }
        }
        step /= 5.0;
    }
    best
}

#[test]
fn ellipsoid_distance_matches_brute_force() {
    let a = [1.0, 0.5, 0.25];
    let e = Shape::Ellipsoid { semi_axes: a };
    let mut rng = Rng(12345);
    for _ in 0..25 {
        // Points in the band |d| ≲ 0.2 (inside and outside), including near-axis ones.
        let t = PI * rng.next();
        let f = 2.0 * PI * rng.next();
        let s = 0.6 + 0.8 * rng.next();
        let p = [
            a[0] * t.sin() * f.cos() * s,
            a[1] * t.sin() * f.sin() * s,
            a[2] * t.cos() * s,
        ];
        let d = e.distance(p);
        let b = brute_force_ellipsoid(a, p);
        assert!(
            (d.abs() - b).abs() < 1e-9,
            "at {p:?}: {d} vs brute force {b}"
        );
    }
    // Degenerate: the centre and points on the smallest axis' plane.
    assert!((e.distance([0.0; 3]) + 0.25).abs() < 1e-12);
    assert!((e.distance([0.0, 0.0, 0.2]) + 0.05).abs() < 1e-12);
}

#[test]
fn myring_distance_matches_brute_force_polyline() {
    let h = remus::hull();
    let hull = Shape::Myring(h.clone());
    // Dense profile samples (2·10⁵) plus the flat ends; spacing 7 μm → error ≲ 1e-7 m near it.
    let n = 200_000;
    let pts: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let xi = h.length() * k as f64 / n as f64;
            (xi, h.radius(xi))
        })
        .collect();
    let mut rng = Rng(777);
    for _ in 0..40 {
        let xi = -0.03 + (h.length() + 0.06) * rng.next();
        let rho = 0.13 * rng.next();
        let mut best = f64::INFINITY;
        for w in pts.windows(2) {
            best = best.min(seg_dist(xi, rho, w[0], w[1]));
        }
        best = best.min(seg_dist(xi, rho, (0.0, 0.0), (0.0, h.nose_end_radius())));
        best = best.min(seg_dist(
            xi,
            rho,
            (h.length(), 0.0),
            (h.length(), h.tail_end_radius()),
        ));
        let d = hull.distance([h.cb_aft_of_nose - xi, rho * 0.6, rho * 0.8]);
        if best < 0.04 {
            // In the band: the polyline's chord error is ≤ κ·spacing²/8 ≈ 1e-10 m.
            assert!(
                (d.abs() - best).abs() < 1e-8,
                "ξ = {xi}, ρ = {rho}: {d} vs {best}"
            );
        }
    }
}

fn seg_dist(x: f64, y: f64, a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let t = (((x - a.0) * dx + (y - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    ((a.0 + t * dx - x).powi(2) + (a.1 + t * dy - y).powi(2)).sqrt()
}

#[test]
fn face_fraction_of_plane_cut_is_exact() {
    // A big cube's face x = 0.5 cuts faces away from its edges along a straight line.
    let cube = Shape::Cuboid { size: [1.0; 3] };
    for (cx, hsize) in [(0.49, 0.04), (0.51, 0.03), (0.5, 0.01), (0.47, 0.1)] {
        let (frac, c) = face_fluid_fraction(&cube, [cx, 0.1, 0.05], 2, [2.0 * hsize, 1.5 * hsize]);
        let wet_lo = 0.5_f64.max(cx - hsize);
        let expect = ((cx + hsize - wet_lo) / (2.0 * hsize)).clamp(0.0, 1.0);
        assert!((frac - expect).abs() < 1e-12, "cx {cx}: {frac} vs {expect}");
        if expect > 0.0 {
            assert!((c[0] - 0.5 * (wet_lo + cx + hsize)).abs() < 1e-12);
            assert!((c[1] - 0.1).abs() < 1e-12 && (c[2] - 0.05).abs() < 1e-12);
        }
    }
    // An oblique straight cut: a sphere of radius 1e6 is a plane to 1.3e-9 m over a 0.1 face
    // (sagitta L²/8R), its SDF rounded to ~1e-10 m: fraction exact to ~1e-7.
    let r = 1e6;
    let n = [0.6f64, 0.8, 0.0];
    let big = Shape::Translated {
        offset: n.map(|v| -v * r),
        shape: Box::new(Shape::Sphere { radius: r }),
    };
    // Face normal z at the origin, sides 0.1 × 0.1: fluid where n·x > 0 (offset 0.01).
    let (frac, _) = face_fluid_fraction(&big, [0.01, 0.0, 0.0], 2, [0.1, 0.1]);
    // Half-plane 0.6 u + 0.8 v > −0.006 in [−0.05, 0.05]²: exact area by polygon clipping.
    let expect = half_plane_area(0.6, 0.8, 0.006, 0.05) / 0.01;
    assert!((frac - expect).abs() < 1e-7, "{frac} vs {expect}");
}

/// Area of {a u + b v + c > 0} ∩ [−h, h]², by fine 1-D integration of the exact chord.
fn half_plane_area(a: f64, b: f64, c: f64, h: f64) -> f64 {
    let n = 100_000;
    let du = 2.0 * h / n as f64;
    (0..n)
        .map(|k| {
            let u = -h + du * (k as f64 + 0.5);
            // v > −(a u + c)/b  (b > 0)
            let v0 = (-(a * u + c) / b).clamp(-h, h);
            (h - v0) * du
        })
        .sum()
}

#[test]
fn sphere_volume_from_cell_fractions() {
    // R = 8 cells (16 per diameter), grid offset by an irrational shift.
    let radius = 1.0;
    let h = radius / 8.0;
    let sphere = Shape::Sphere { radius };
    let shift = [0.0312, -0.0471, 0.0197];
    let n = 20;
    let mut solid = 0.0;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let c = [i, j, k].map(|m| (m as f64 - n as f64 / 2.0 + 0.5) * h);
                let c = [c[0] + shift[0], c[1] + shift[1], c[2] + shift[2]];
                solid += (1.0 - cell_fluid_fraction(&sphere, c, [h; 3])) * h * h * h;
            }
        }
    }
    let exact = 4.0 / 3.0 * PI * radius.powi(3);
    let rel = solid / exact - 1.0;
    println!("sphere R = 8h: Σ(1 − f)V / (4/3 πR³) − 1 = {rel:.2e}");
    // The fractions claim ~1e-4 of each cell's volume; errors of the cut cells are systematic.
    assert!(rel.abs() < 1e-4, "relative volume error {rel:e}");
}

#[test]
fn sphere_section_from_face_fractions() {
    // The solid faces in the plane z = z0 cover the disc of radius √(R² − z0²).
    let radius = 1.0;
    let h = radius / 8.0;
    let sphere = Shape::Sphere { radius };
    for z0 in [0.0, 0.3 * radius, 0.71 * radius] {
        let n = 18;
        let mut solid = 0.0;
        let mut moment = [0.0; 2];
        for i in 0..n {
            for j in 0..n {
                let c = [
                    (i as f64 - n as f64 / 2.0 + 0.53) * h,
                    (j as f64 - n as f64 / 2.0 + 0.41) * h,
                    z0,
                ];
                let (f, wc) = face_fluid_fraction(&sphere, c, 2, [h, h]);
                solid += (1.0 - f) * h * h;
                // Wet moment + solid moment = face moment → solid centroid of the disc.
                moment[0] += h * h * c[0] - f * h * h * wc[0];
                moment[1] += h * h * c[1] - f * h * h * wc[1];
            }
        }
        let exact = PI * (radius * radius - z0 * z0);
        let rel = solid / exact - 1.0;
        println!("z0 = {z0}: disc area relative error {rel:.2e}");
        // Accuracy claim: ~1e-4 of a face area per cut face; ~70 cut faces, errors systematic.
        assert!(
            (solid - exact).abs() < 1e-4 * h * h * 100.0,
            "z0 {z0}: {solid} vs {exact}"
        );
        // Centroids claimed to ~1e-4 h per cut face (moment 1e-4 h³ each, ~70 faces).
        let tol = 1e-3 * h * h * h;
        assert!(moment[0].abs() < tol && moment[1].abs() < tol, "{moment:?}");
    }
}

#[test]
fn myring_volume_centroid_and_end_radii() {
    let h: MyringHull = remus::hull();
    let rr = 0.5 * h.d;
    // Closed forms for n = 2: nose (ellipse segment), cylinder, polynomial tail.
    let xn = h.a - h.a_offset;
    let v_nose = PI * rr * rr * (xn - xn.powi(3) / (3.0 * h.a * h.a));
    let v_mid = PI * rr * rr * h.b;
    let t = h.theta.tan();
    let ca = 3.0 * h.d / (2.0 * h.c * h.c) - t / h.c;
    let cb = h.d / h.c.powi(3) - t / (h.c * h.c);
    let lt = h.c - h.c_offset;
    let v_tail = PI
        * (rr * rr * lt - 2.0 * rr * ca * lt.powi(3) / 3.0
            + rr * cb * lt.powi(4) / 2.0
            + ca * ca * lt.powi(5) / 5.0
            - ca * cb * lt.powi(6) / 3.0
            + cb * cb * lt.powi(7) / 7.0);
    let (v, xi_c) = h.volume_and_centroid_xi();
    assert!((v - (v_nose + v_mid + v_tail)).abs() < 1e-12 * v, "{v}");
    // Independent: octree integration of the same hull.
    let (v_num, c_num) = integrate_solid(&Shape::Myring(h.clone()), 1e-3);
    assert!((v_num / v - 1.0).abs() < 1e-3, "{v_num} vs {v}");
    assert!(
        (h.cb_aft_of_nose - c_num[0] - xi_c).abs() < 1e-4,
        "{c_num:?} vs ξ {xi_c}"
    );
    println!(
        "REMUS hull: V = {v:.6e} m³, mass {:.3} kg, centroid {xi_c:.4} m aft of nose (Prestero 0.611)",
        1030.0 * v
    );
    // Loose frame check (not a target): Prestero's CB is the hull's centroid to within a few cm.
    assert!((xi_c - 0.611).abs() < 0.03, "centroid {xi_c}");

    // End radii from the formulas of remus100.md.
    let r0 = rr * (1.0 - ((h.a_offset - h.a) / h.a).powi(2)).sqrt();
    let rl = rr - ca * lt * lt + cb * lt.powi(3);
    assert!((h.nose_end_radius() - r0).abs() < 1e-15);
    assert!((h.tail_end_radius() - rl).abs() < 1e-15);
    assert!(r0 > 0.0 && rl > 0.0 && r0 < rr && rl < rr);
    println!("nose flat radius {:.5} m, tail end radius {:.5} m", r0, rl);
    // Continuity of r at the joins (C¹ by construction: both slopes vanish there).
    for xj in [xn, h.forward_length()] {
        let (a, b) = (h.radius(xj - 1e-9), h.radius(xj + 1e-9));
        assert!((a - b).abs() < 1e-12, "jump at ξ = {xj}: {a} vs {b}");
        assert!((a - rr).abs() < 1e-12);
    }
    assert!((h.forward_length() - 0.8285).abs() < 1e-12);
}

#[test]
fn remus_fins_are_in_the_union() {
    let body = Shape::remus100(true);
    let Shape::Union(parts) = &body else {
        panic!("remus100(true) must be a union")
    };
    assert_eq!(
        parts.iter().filter(|s| matches!(s, Shape::Fin(_))).count(),
        4
    );
    let hull = Shape::remus100(false);
    let fin = remus::fin(0.0);
    assert!((fin.planform_area() - 6.65e-3).abs() < 1e-12);
    assert!((fin.tip_chord / fin.root_chord - 0.654).abs() < 1e-12);
    // Mid-span, mid-chord point of each fin: inside the union, outside the bare hull.
    let s = fin.root_radius + 0.5 * fin.span;
    let x = fin.x_post + (fin.post_chord_fraction - 0.5) * 0.5 * (fin.root_chord + fin.tip_chord);
    for angle in [0.0f64, 90.0, 180.0, 270.0] {
        let (sin, cos) = angle.to_radians().sin_cos();
        let p = [x, s * cos, s * sin];
        assert!(
            body.distance(p) < 0.0,
            "fin at {angle}°: point {p:?} not inside"
        );
        assert!(hull.distance(p) > 0.0);
        // 1 cm to the side of the fin (its half-thickness there is < 5 mm): fluid.
        let q = [x, p[1] - 0.01 * sin, p[2] + 0.01 * cos];
        assert!(body.distance(q) > 0.0, "beside fin at {angle}°");
    }
    // Beyond the tip: fluid.
    assert!(body.distance([x, fin.tip_radius() + 1e-3, 0.0]) > 0.0);
    body.validate().expect("REMUS shape valid");
    let (lo, hi) = body.bounding_box();
    assert!((hi[1] - fin.tip_radius()).abs() < 1e-3 && (lo[2] + fin.tip_radius()).abs() < 1e-3);
    // The union counts the buried fin roots once: 0 < V_union − V_hull < 4 V_fin.
    let (v_hull, _) = hull.volume_and_centroid(0.0);
    let (v_union, _) = body.volume_and_centroid(1e-3);
    let (v_fin, _) = fin.volume_and_centroid();
    let exposed = v_union - v_hull;
    println!("exposed fin volume {exposed:.4e} m³ of 4 × {v_fin:.4e} m³ whole fins");
    assert!(
        exposed > 0.5 * 4.0 * v_fin && exposed < 4.0 * v_fin,
        "{exposed} vs {v_fin}"
    );
}

#[test]
fn shapes_read_from_ron_and_validate() {
    let text = "Union([Sphere(radius: 0.5), Translated(offset: (1, 0, 0), shape: Cuboid(size: (1, 1, 1))), \
                Ellipsoid(semi_axes: (1, 0.2, 0.2))])";
    let s: Shape = ron::from_str(text).expect("parse");
    s.validate().expect("valid");
    let back: Shape = ron::from_str(&ron::to_string(&s).expect("ser")).expect("roundtrip");
    assert_eq!(s, back);
    let myring: Shape =
        ron::from_str(&ron::to_string(&Shape::remus100(true)).expect("ser")).expect("de");
    assert_eq!(myring, Shape::remus100(true));
    // Unknown field in a struct variant is rejected.
    assert!(ron::from_str::<Shape>("Sphere(radius: 1, colour: 2)").is_err());
    // cb_aft_of_nose defaults to 0.611.
    let h: Shape = ron::from_str(
        "Myring((a: 0.191, a_offset: 0.0165, b: 0.654, c: 0.541, c_offset: 0.0368, n: 2, theta: 0.436, d: 0.191))",
    )
    .expect("myring");
    assert_eq!(h, Shape::remus100(false));
    // Errors name the field.
    let bad: Shape = ron::from_str("Union([Sphere(radius: 1), Ellipsoid(semi_axes: (1, -1, 1))])")
        .expect("parse");
    assert_eq!(bad.validate().unwrap_err().field, "Union[1].semi_axes[1]");
    let mut hull = remus::hull();
    hull.c_offset = 0.6;
    assert_eq!(
        Shape::Myring(hull).validate().unwrap_err().field,
        "Myring.c_offset"
    );
    assert_eq!(
        Shape::Sphere { radius: 0.0 }.validate().unwrap_err().field,
        "radius"
    );
}

#[test]
fn remus_hull_section_from_face_fractions() {
    // Faces of a 5 mm grid in the plane z = z0 against the exact section of the body of
    // revolution, ∫ 2√(r(ξ)² − z0²) dξ (smooth: r > z0 on all of [0, l], both ends flat).
    let hull = remus::hull();
    let shape = Shape::Myring(hull.clone());
    let h = 0.005;
    let z0 = 0.0131;
    let n_parts = 4000;
    let l = hull.length();
    let exact: f64 = (0..n_parts)
        .map(|k| {
            // Composite 3-point Gauss–Legendre.
            let (a, b) = (
                l * k as f64 / n_parts as f64,
                l * (k + 1) as f64 / n_parts as f64,
            );
            let (m, r) = (0.5 * (a + b), 0.5 * (b - a));
            let w = [
                (0.0, 8.0 / 9.0),
                (0.6f64.sqrt(), 5.0 / 9.0),
                (-(0.6f64.sqrt()), 5.0 / 9.0),
            ];
            w.iter()
                .map(|(x, wt)| {
                    let rr = hull.radius(m + r * x);
                    wt * r * 2.0 * (rr * rr - z0 * z0).max(0.0).sqrt()
                })
                .sum::<f64>()
        })
        .sum();
    let (nx, ny) = ((l / h) as i64 + 4, (hull.d / h) as i64 + 4);
    let (mut solid, mut cut) = (0.0, 0usize);
    for i in -2..nx {
        for j in -ny / 2..=ny / 2 {
            let c = [
                hull.cb_aft_of_nose - (i as f64 + 0.37) * h,
                (j as f64 + 0.21) * h,
                z0,
            ];
            let (f, _) = face_fluid_fraction(&shape, c, 2, [h, h]);
            solid += (1.0 - f) * h * h;
            if f > 0.0 && f < 1.0 {
                cut += 1;
            }
        }
    }
    let err = solid - exact;
    println!("REMUS section z0 = {z0}: {solid:.8} vs {exact:.8} m², error {:.2e} of a face per cut face ({cut} cut)", err / (h * h * cut as f64));
    // Claim: ≤ 1e-4 of a face area per cut face (errors are systematic, so summed linearly).
    assert!(err.abs() < 1e-4 * h * h * cut as f64, "{solid} vs {exact}");
}

#[test]
fn fin_distance_is_a_tight_lower_bound() {
    // Dense samples of the fin's exposed surface (both faces, tip cap, blunt trailing edge):
    // the sampled distance d_b overestimates the true one by at most δ (half the sample
    // diagonal), so a lower bound must give d ≤ d_b and, within the lean factor
    // (documented ≈ 4 %), d ≥ 0.95·(d_b − δ).
    let fin = remus::fin(90.0);
    let shape = Shape::Fin(fin.clone());
    let naca = |x: f64| {
        5.0 * fin.thickness_ratio
            * (0.2969 * x.sqrt() - 0.1260 * x - 0.3516 * x * x + 0.2843 * x.powi(3)
                - 0.1015 * x.powi(4))
    };
    let (ns, nu) = (300, 300);
    let mut pts = Vec::new();
    for i in 0..=ns {
        let s = fin.root_radius + fin.span * i as f64 / ns as f64;
        let c =
            fin.root_chord + (fin.tip_chord - fin.root_chord) * (s - fin.root_radius) / fin.span;
        let x_le = fin.x_post + fin.post_chord_fraction * c;
        for k in 0..=nu {
            let u = k as f64 / nu as f64;
            let xc = u * u; // cluster at the round leading edge
            let t = c * naca(xc);
            for side in [-1.0, 1.0] {
                pts.push([x_le - c * xc, side * t, s]); // fin at 90°: span along +z, thickness along −y
            }
            if i == ns {
                for f in 1..10 {
                    pts.push([x_le - c * xc, t * (f as f64 / 5.0 - 1.0), s]);
                }
            }
        }
    }
    let spacing = (fin.span / ns as f64).max(fin.root_chord * 2.0 / nu as f64);
    let delta = 0.5 * spacing * 2f64.sqrt();
    let mut rng = Rng(4242);
    let mut checked = 0;
    for _ in 0..60 {
        let s = fin.root_radius + 0.01 + (fin.span + 0.01) * rng.next();
        let x = fin.x_post + 0.04 - 0.13 * rng.next();
        let y = 0.03 * rng.sym();
        let p = [x, y, s];
        let d = shape.distance(p);
        if d <= 2e-3 {
            continue; // inside or too close for the sampled reference
        }
        let db = pts
            .iter()
            .map(|q| ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)).sqrt())
            .fold(f64::INFINITY, f64::min);
        assert!(d <= db + 1e-12, "not a lower bound at {p:?}: {d} vs {db}");
        assert!(d >= 0.95 * (db - delta), "too loose at {p:?}: {d} vs {db}");
        checked += 1;
    }
    assert!(checked > 20);
}
