//! Placeholder for `flow::Shape` until the geometry module lands (same serde names).
use serde::{Deserialize, Serialize};

/// Body shape in body-frame coordinates [m], centred on the origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shape {
    Sphere { radius: f64 },
    Cuboid { size: [f64; 3] },
    Ellipsoid { semi_axes: [f64; 3] },
}
