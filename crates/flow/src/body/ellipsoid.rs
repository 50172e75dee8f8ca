//! Signed distance to an ellipsoid Σ (x_i/a_i)² = 1.
//!
//! The closest point is x_i = a_i² y_i / (t + a_i²) with t the root of
//! F(t) = Σ (a_i y_i / (t + a_i²))² − 1 (t > −a_min²). With s = t + a_min² (no cancellation
//! in the denominators) it is solved by Newton's method on the concave (F + 1)^(−1/2) − 1,
//! started at a lower bound of the root, so the iterates rise monotonically to it.

/// Signed distance (negative inside) of `p` to the ellipsoid with semi-axes `semi`.
/// Sign exact (from Σ (p_i/a_i)² < 1); magnitude converged to ~1e-14 relative.
pub fn ellipsoid_distance(semi: [f64; 3], p: [f64; 3]) -> f64 {
    let implicit: f64 = (0..3).map(|i| (p[i] / semi[i]).powi(2)).sum();
    let inside = implicit < 1.0;
    // Sort axes ascending so that index 0 is the smallest.
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| semi[i].total_cmp(&semi[j]));
    let a = order.map(|i| semi[i]);
    // |y_0| = 0 makes the pole at s = 0 vanish (a degenerate case); a tiny floor keeps the
    // root inside (0, ∞) and moves the closest point by ~1e-13 a.
    let mut y = order.map(|i| p[i].abs());
    y[0] = y[0].max(1e-13 * a[0]);
    let shift = [0.0, a[1] * a[1] - a[0] * a[0], a[2] * a[2] - a[0] * a[0]];
    // Newton on H(s) = Φ(s)^(−1/2) − 1, Φ = F + 1 = Σ q_i². Φ^(−1/2) is the power mean of
    // order −2 of the (affine in s) values (s + shift_i)/(a_i y_i), hence concave: Newton
    // started left of the root (H < 0) climbs monotonically to it; for one dominant term H
    // is linear and one step suffices.
    let h_and_dh = |s: f64| {
        let (mut phi, mut dphi) = (0.0, 0.0);
        for i in 0..3 {
            let q = a[i] * y[i] / (s + shift[i]);
            phi += q * q;
            dphi -= 2.0 * q * q / (s + shift[i]);
        }
        let inv_sqrt = 1.0 / phi.sqrt();
        (inv_sqrt - 1.0, -0.5 * inv_sqrt / phi * dphi)
    };
    // Lower bound: each q_i ≤ 1 at the root gives s ≥ a_i y_i − shift_i (> 0 for i = 0).
    let mut s = (0..3)
        .map(|i| a[i] * y[i] - shift[i])
        .fold(0.0f64, f64::max);
    for _ in 0..100 {
        let (hv, dh) = h_and_dh(s);
        if hv >= 0.0 || dh <= 0.0 {
            break;
        }
        let next = s - hv / dh;
        // Quadratic convergence: a step of 1e-12·s leaves an error ~1e-24·s.
        let done = next - s <= 1e-12 * s;
        s = next;
        if done {
            break;
        }
    }
    let mut d2 = 0.0;
    for i in 0..3 {
        let x = a[i] * a[i] * y[i] / (s + shift[i]);
        d2 += (x - y[i]).powi(2);
    }
    let d = d2.sqrt();
    if inside {
        -d
    } else {
        d
    }
}
