//! Fins and propeller.
//!
//! Sign of the fin deflections (Prestero's convention, which his coefficients carry):
//! a positive deflection is a right-handed rotation of the fin about the body axis it
//! turns on. **Elevator (stern plane) δe > 0** turns about +y: leading edge up, trailing
//! edge down; the lift on the tail is upward (Z_uuδs < 0), the pitching moment negative
//! (M_uuδs < 0): **nose down, the vehicle dives**. **Rudder δr > 0** turns about +z:
//! trailing edge to port; the side force on the tail is to starboard (Y_uuδr > 0) and
//! the yaw moment negative (N_uuδr < 0): the nose turns to port (r < 0).
//!
//! A fin follows its commanded deflection at once, or at a bounded rate when the vehicle
//! file gives `rate_limit_deg_s`. Because the commands are piecewise constant in time,
//! the rate-limited response is a known piecewise-linear function of time ([`Profile`]);
//! the integrator lands on each of its corners, so no step straddles a kink.

use nalgebra::Vector6;

/// Fin deflection limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FinLimits {
    /// Largest |deflection| a command may ask for [rad].
    pub max_rad: f64,
    /// Largest deflection rate [rad/s]; `None` = instantaneous.
    pub rate_rad_s: Option<f64>,
}

/// Propeller thrust X_prop [N] (along +x) and torque K_prop [N·m] (about +x).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Propeller {
    pub thrust_n: f64,
    pub torque_nm: f64,
}

/// Actuator values at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inputs {
    pub elevator_rad: f64,
    pub rudder_rad: f64,
    pub thrust_n: f64,
    pub torque_nm: f64,
}

impl Inputs {
    /// Propeller force and moment, body axes.
    #[inline]
    pub fn propulsion(&self) -> Vector6<f64> {
        Vector6::new(self.thrust_n, 0.0, 0.0, self.torque_nm, 0.0, 0.0)
    }
}

/// v(t) = v0 + slope (t − t0), valid inside one integration interval.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Affine {
    pub t0: f64,
    pub v0: f64,
    pub slope: f64,
}

impl Affine {
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        self.v0 + self.slope * (t - self.t0)
    }
}

/// The four actuator channels as affine functions of time within one interval.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Laws {
    pub elevator: Affine,
    pub rudder: Affine,
    pub thrust: Affine,
    pub torque: Affine,
}

impl Laws {
    #[inline]
    pub fn at(&self, t: f64) -> Inputs {
        Inputs {
            elevator_rad: self.elevator.at(t),
            rudder_rad: self.rudder.at(t),
            thrust_n: self.thrust.at(t),
            torque_nm: self.torque.at(t),
        }
    }
}

/// A piecewise-linear function of time; two knots at one time are a jump.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    knots: Vec<(f64, f64)>,
}

impl Profile {
    /// Response to piecewise-constant `commands` (time, value), sorted by time, starting
    /// from `initial` at `t_start`, with an optional rate limit.
    pub fn respond(t_start: f64, initial: f64, commands: &[(f64, f64)], rate: Option<f64>) -> Self {
        let mut p = Profile {
            knots: vec![(t_start, initial)],
        };
        for &(t, cmd) in commands {
            let now = p.value(t);
            p.knots.retain(|k| k.0 <= t);
            p.knots.push((t, now));
            match rate {
                None => p.knots.push((t, cmd)),
                Some(r) => {
                    let dt = (cmd - now).abs() / r;
                    if dt > 0.0 {
                        p.knots.push((t + dt, cmd));
                    }
                }
            }
        }
        p
    }

    /// Value at t (right-continuous at jumps).
    pub fn value(&self, t: f64) -> f64 {
        let i = self.knots.partition_point(|k| k.0 <= t);
        if i == 0 {
            return self.knots[0].1;
        }
        if i == self.knots.len() {
            return self.knots[i - 1].1;
        }
        let (a, b) = (self.knots[i - 1], self.knots[i]);
        a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
    }

    /// The affine piece that holds around `t_mid` (a time strictly inside an interval
    /// between consecutive corners).
    pub fn piece(&self, t_mid: f64) -> Affine {
        let i = self.knots.partition_point(|k| k.0 <= t_mid);
        if i == 0 || i == self.knots.len() {
            let v = if i == 0 {
                self.knots[0].1
            } else {
                self.knots[i - 1].1
            };
            return Affine {
                t0: t_mid,
                v0: v,
                slope: 0.0,
            };
        }
        let (a, b) = (self.knots[i - 1], self.knots[i]);
        Affine {
            t0: a.0,
            v0: a.1,
            slope: (b.1 - a.1) / (b.0 - a.0),
        }
    }

    /// Times of the corners (switches and the ends of rate-limited ramps).
    pub fn corners(&self) -> impl Iterator<Item = f64> + '_ {
        self.knots.iter().map(|k| k.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_limited_ramp_and_jump() {
        let p = Profile::respond(0.0, 0.0, &[(1.0, 2.0), (1.5, -1.0)], Some(2.0));
        // ramps 0 → 2 from t=1 at 2/s, interrupted at 1.5 (value 1), then 1 → −1 by t=2.5
        assert!((p.value(1.25) - 0.5).abs() < 1e-15);
        assert!((p.value(1.5) - 1.0).abs() < 1e-15);
        assert!((p.value(2.0) - 0.0).abs() < 1e-15);
        assert!((p.value(3.0) + 1.0).abs() < 1e-15);
        let corners: Vec<f64> = p.corners().collect();
        assert_eq!(corners, vec![0.0, 1.0, 1.5, 2.5]);
        let q = Profile::respond(0.0, -4.0, &[(2.0, 4.0)], None);
        assert_eq!(q.piece(1.0).at(1.9), -4.0);
        assert_eq!(q.piece(3.0).at(2.0), 4.0);
    }
}
