//! Signed distance to an ellipsoid Σ (x_i/a_i)² = 1.
//!
//! The closest point is x_i = a_i² y_i / (t + a_i²) with t the root of
//! F(t) = Σ (a_i y_i / (t + a_i²))² − 1 (t > −a_min²). With s = t + a_min² (no cancellation
//! in the denominators) F is convex and decreasing on s > 0; it is solved by Newton's method
//! safeguarded with bisection on the bracket [s_lo, s_hi] where F(s_lo) ≥ 0 ≥ F(s_hi).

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
    let f_and_df = |s: f64| {
        let (mut f, mut df) = (-1.0, 0.0);
        for i in 0..3 {
            let q = a[i] * y[i] / (s + shift[i]);
            f += q * q;
            df -= 2.0 * q * q / (s + shift[i]);
        }
        (f, df)
    };
    // Bracket: each term ≤ 1 at the root gives s ≥ a_i y_i − shift_i; F(|a∘y|) ≤ 0.
    let mut s_lo = (0..3)
        .map(|i| a[i] * y[i] - shift[i])
        .fold(0.0f64, f64::max);
    let mut s_hi = (0..3).map(|i| (a[i] * y[i]).powi(2)).sum::<f64>().sqrt();
    let mut s = 0.5 * (s_lo + s_hi);
    for _ in 0..200 {
        let (f, df) = f_and_df(s);
        if f > 0.0 {
            s_lo = s;
        } else {
            s_hi = s;
        }
        let newton = s - f / df;
        let next = if newton > s_lo && newton < s_hi {
            newton
        } else {
            0.5 * (s_lo + s_hi)
        };
        if (next - s).abs() <= 1e-15 * s.max(a[0] * a[0] * 1e-30) || s_hi - s_lo <= 1e-16 * s_hi {
            s = next;
            break;
        }
        s = next;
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
