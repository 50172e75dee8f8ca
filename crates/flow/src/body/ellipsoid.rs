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

/// [`ellipsoid_distance`] of N points at once: the same operations in the same order for each
/// point (so the same bits), the N Newton iterations interleaved so that their divisions and
/// square roots overlap instead of waiting on each other; a point whose iteration has stopped
/// keeps its value while the others go on.
pub fn ellipsoid_distance_lanes<const N: usize>(semi: [f64; 3], ps: &[[f64; 3]; N]) -> [f64; N] {
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| semi[i].total_cmp(&semi[j]));
    let a = order.map(|i| semi[i]);
    let shift = [0.0, a[1] * a[1] - a[0] * a[0], a[2] * a[2] - a[0] * a[0]];
    let mut inside = [false; N];
    let mut y = [[0.0; 3]; N];
    let mut s = [0.0; N];
    for l in 0..N {
        let p = ps[l];
        let implicit: f64 = (0..3).map(|i| (p[i] / semi[i]).powi(2)).sum();
        inside[l] = implicit < 1.0;
        y[l] = order.map(|i| p[i].abs());
        y[l][0] = y[l][0].max(1e-13 * a[0]);
        let yl = y[l];
        s[l] = (0..3)
            .map(|i| a[i] * yl[i] - shift[i])
            .fold(0.0f64, f64::max);
    }
    let mut active = [true; N];
    for _ in 0..100 {
        if !active.iter().any(|&x| x) {
            break;
        }
        let mut hv = [0.0; N];
        let mut dh = [0.0; N];
        for l in 0..N {
            let (mut phi, mut dphi) = (0.0, 0.0);
            for i in 0..3 {
                let q = a[i] * y[l][i] / (s[l] + shift[i]);
                phi += q * q;
                dphi -= 2.0 * q * q / (s[l] + shift[i]);
            }
            let inv_sqrt = 1.0 / phi.sqrt();
            hv[l] = inv_sqrt - 1.0;
            dh[l] = -0.5 * inv_sqrt / phi * dphi;
        }
        for l in 0..N {
            if !active[l] {
                continue;
            }
            if hv[l] >= 0.0 || dh[l] <= 0.0 {
                active[l] = false;
                continue;
            }
            let next = s[l] - hv[l] / dh[l];
            let done = next - s[l] <= 1e-12 * s[l];
            s[l] = next;
            if done {
                active[l] = false;
            }
        }
    }
    let mut out = [0.0; N];
    for l in 0..N {
        let mut d2 = 0.0;
        for i in 0..3 {
            let x = a[i] * a[i] * y[l][i] / (s[l] + shift[i]);
            d2 += (x - y[l][i]).powi(2);
        }
        let d = d2.sqrt();
        out[l] = if inside[l] { -d } else { d };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaved_distances_are_the_scalar_ones_bit_for_bit() {
        // Points inside, on and outside, near the poles and the degenerate axis, far away:
        // iteration counts differ between the lanes.
        let semi = [0.665, 0.0955, 0.0955];
        let mut pts = Vec::new();
        for k in 0..400 {
            let t = k as f64 / 400.0;
            let r = 0.02 + 0.3 * (13.0 * t).sin().abs();
            pts.push([-0.9 + 1.8 * t, r * (29.0 * t).cos(), r * (29.0 * t).sin()]);
        }
        pts.extend([
            [0.0; 3],
            [0.665, 0.0, 0.0],
            [0.0, 0.0955, 0.0],
            [5.0, -3.0, 2.0],
        ]);
        for chunk in pts.chunks_exact(4) {
            let batch = [chunk[0], chunk[1], chunk[2], chunk[3]];
            let got = ellipsoid_distance_lanes(semi, &batch);
            for l in 0..4 {
                let want = ellipsoid_distance(semi, batch[l]);
                assert_eq!(got[l].to_bits(), want.to_bits(), "{:?}", batch[l]);
            }
        }
    }
}
