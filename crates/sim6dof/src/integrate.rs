//! Time integrators: fixed-step classical RK4 and adaptive Dormand–Prince 5(4) with
//! Hairer's 4th-order dense output (`contd5` of DOPRI5). Both work on fixed-size vectors
//! and allocate nothing. The caller splits the run at every schedule switch, so a step
//! never straddles a discontinuity of the right-hand side.

use nalgebra::SVector;

/// One classical RK4 step of size `h` from (t, x).
#[inline]
pub fn rk4_step<const N: usize>(
    f: &mut impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &(x + k1 * (0.5 * h)));
    let k3 = f(t + 0.5 * h, &(x + k2 * (0.5 * h)));
    let k4 = f(t + h, &(x + k3 * h));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

/// Tolerances and step bounds of the adaptive integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    pub rtol: f64,
    pub atol: f64,
    pub max_step: f64,
    pub initial_step: f64,
}

/// Dense output of one accepted Dormand–Prince step: y(t0 + θh), 0 ≤ θ ≤ 1.
#[derive(Clone, Copy, Debug)]
pub struct Dense<const N: usize> {
    pub t0: f64,
    pub h: f64,
    r: [SVector<f64, N>; 5],
}

impl<const N: usize> Dense<N> {
    /// Interpolated state at time t inside the step.
    #[inline]
    pub fn at(&self, t: f64) -> SVector<f64, N> {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let r = &self.r;
        r[0] + (r[1] + (r[2] + (r[3] + r[4] * th1) * th) * th1) * th
    }
}

/// The result of an accepted adaptive step.
pub struct Accepted<const N: usize> {
    pub t: f64,
    pub x: SVector<f64, N>,
    pub dense: Dense<N>,
}

/// Why an adaptive step failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepFailure {
    /// The step size fell below the round-off floor (stiff or non-finite right-hand side).
    StepTooSmall { t: f64, h: f64 },
}

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, Table II.5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// dense output (Hairer's contd5)
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Adaptive Dormand–Prince 5(4) integrator with FSAL and a standard step controller.
pub struct DormandPrince<const N: usize> {
    pub tol: Tolerances,
    /// Next step size to try.
    pub h: f64,
    k1: Option<SVector<f64, N>>,
    pub accepted: u64,
    pub rejected: u64,
}

impl<const N: usize> DormandPrince<N> {
    pub fn new(tol: Tolerances) -> Self {
        Self {
            tol,
            h: tol.initial_step.min(tol.max_step),
            k1: None,
            accepted: 0,
            rejected: 0,
        }
    }

    /// Forget the stored first stage (the right-hand side changed, e.g. at a switch).
    pub fn reset(&mut self) {
        self.k1 = None;
    }

    /// Take one accepted step from (t, x), not going past `t_stop` (landing on it exactly).
    pub fn step(
        &mut self,
        f: &mut impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
        t: f64,
        x: &SVector<f64, N>,
        t_stop: f64,
    ) -> Result<Accepted<N>, StepFailure> {
        let k1 = match self.k1 {
            Some(k) => k,
            None => f(t, x),
        };
        loop {
            let mut h = self.h.min(self.tol.max_step);
            let remaining = t_stop - t;
            // land exactly on t_stop; avoid leaving a sliver shorter than 1e-3 h behind
            let last = h >= remaining * (1.0 - 1e-9) || remaining - h < 1e-3 * h;
            if last {
                h = remaining;
            }
            if h <= 1e-14 * t.abs().max(1.0) {
                return Err(StepFailure::StepTooSmall { t, h });
            }
            let k2 = f(t + C2 * h, &(x + k1 * (A21 * h)));
            let k3 = f(t + C3 * h, &(x + (k1 * A31 + k2 * A32) * h));
            let k4 = f(t + C4 * h, &(x + (k1 * A41 + k2 * A42 + k3 * A43) * h));
            let k5 = f(
                t + C5 * h,
                &(x + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
            );
            let k6 = f(
                t + h,
                &(x + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
            );
            let x1 = x + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * h;
            let k7 = f(t + h, &x1);
            let err_vec = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
            let mut sum = 0.0;
            for i in 0..N {
                let sc = self.tol.atol + self.tol.rtol * x[i].abs().max(x1[i].abs());
                let e = err_vec[i] / sc;
                sum += e * e;
            }
            let err = (sum / N as f64).sqrt();
            if err.is_finite() && err <= 1.0 {
                let fac = if err == 0.0 {
                    5.0
                } else {
                    (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                };
                let t1 = if last { t_stop } else { t + h };
                let r2 = x1 - x;
                let r3 = k1 * h - r2;
                let r4 = r2 - k7 * h - r3;
                let r5 = (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * h;
                self.k1 = Some(k7);
                self.accepted += 1;
                // after a shortened landing step keep the controller's size, not the sliver
                self.h = if last { self.h.max(h * fac) } else { h * fac };
                return Ok(Accepted {
                    t: t1,
                    x: x1,
                    dense: Dense {
                        t0: t,
                        h,
                        r: [*x, r2, r3, r4, r5],
                    },
                });
            }
            self.rejected += 1;
            let fac = if err.is_finite() {
                (0.9 * err.powf(-0.2)).clamp(0.2, 1.0)
            } else {
                0.2
            };
            self.h = h * fac;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn rk4_is_fourth_order_and_dp5_dense_output_is_accurate() {
        // harmonic oscillator x'' = −x, x(0) = 1: x = cos t
        let mut f = |_t: f64, x: &Vector2<f64>| Vector2::new(x[1], -x[0]);
        let err = |h: f64, f: &mut dyn FnMut(f64, &Vector2<f64>) -> Vector2<f64>| {
            let mut ff = |t: f64, x: &Vector2<f64>| f(t, x);
            let n = (1.0 / h).round() as usize;
            let mut x = Vector2::new(1.0, 0.0);
            for i in 0..n {
                x = rk4_step(&mut ff, i as f64 * h, &x, h);
            }
            (x[0] - 1f64.cos()).abs()
        };
        let (e1, e2) = (err(0.1, &mut f), err(0.05, &mut f));
        let order = (e1 / e2).log2();
        assert!((order - 4.0).abs() < 0.15, "order {order}");

        let mut dp = DormandPrince::<2>::new(Tolerances {
            rtol: 1e-10,
            atol: 1e-12,
            max_step: 0.5,
            initial_step: 0.01,
        });
        let (mut t, mut x) = (0.0, Vector2::new(1.0, 0.0));
        let mut worst: f64 = 0.0;
        while t < 10.0 {
            let a = dp.step(&mut f, t, &x, 10.0).unwrap();
            for k in 1..10 {
                let ti = a.dense.t0 + a.dense.h * k as f64 / 10.0;
                worst = worst.max((a.dense.at(ti)[0] - ti.cos()).abs());
            }
            t = a.t;
            x = a.x;
        }
        assert_eq!(t, 10.0);
        assert!((x[0] - 10f64.cos()).abs() < 1e-8);
        // the 4th-order interpolant is a little less accurate than the steps themselves
        assert!(worst < 1e-7, "dense output error {worst}");
    }
}
