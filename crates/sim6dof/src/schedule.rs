//! The control schedule: time switches per actuator (the thesis's Control_Block).

use casefile::FieldError;
use serde::{Deserialize, Serialize};

/// At `at_s`, set each named actuator command; the others keep their value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Switch {
    pub at_s: f64,
    #[serde(default)]
    pub elevator_deg: Option<f64>,
    #[serde(default)]
    pub rudder_deg: Option<f64>,
    #[serde(default)]
    pub thrust_n: Option<f64>,
    #[serde(default)]
    pub torque_nm: Option<f64>,
}

/// Check the switches: finite, inside [start, end), in increasing time, fins within
/// ±`max_deflection_deg`. Errors name `schedule[i].<field>`.
pub fn validate(
    switches: &[Switch],
    start_s: f64,
    end_s: f64,
    max_deflection_deg: f64,
) -> Result<(), FieldError> {
    for (i, s) in switches.iter().enumerate() {
        let field = |f: &str| format!("schedule[{i}].{f}");
        casefile::require_finite(&field("at_s"), s.at_s)?;
        if s.at_s < start_s || s.at_s >= end_s {
            return Err(FieldError::new(
                field("at_s"),
                format!(
                    "switch at {} s is outside the run [{start_s}, {end_s}) s",
                    s.at_s
                ),
            ));
        }
        if i > 0 && s.at_s <= switches[i - 1].at_s {
            return Err(FieldError::new(
                field("at_s"),
                format!(
                    "switches must be in increasing time; {} s follows {} s",
                    s.at_s,
                    switches[i - 1].at_s
                ),
            ));
        }
        for (name, v) in [
            ("elevator_deg", s.elevator_deg),
            ("rudder_deg", s.rudder_deg),
        ] {
            if let Some(v) = v {
                casefile::require_finite(&field(name), v)?;
                if v.abs() > max_deflection_deg {
                    return Err(FieldError::new(
                        field(name),
                        format!("{v}° exceeds the fin limit ±{max_deflection_deg}° (vehicle fins.max_deflection_deg)"),
                    ));
                }
            }
        }
        for (name, v) in [("thrust_n", s.thrust_n), ("torque_nm", s.torque_nm)] {
            if let Some(v) = v {
                casefile::require_finite(&field(name), v)?;
            }
        }
    }
    Ok(())
}

/// The commands of one channel as (time, value) pairs, converted by `scale`.
pub fn channel(
    switches: &[Switch],
    pick: impl Fn(&Switch) -> Option<f64>,
    scale: f64,
) -> Vec<(f64, f64)> {
    switches
        .iter()
        .filter_map(|s| pick(s).map(|v| (s.at_s, v * scale)))
        .collect()
}
