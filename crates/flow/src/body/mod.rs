//! Bodies: signed-distance shapes and their face/cell fluid fractions.
//!
//! All coordinates are body-frame metres; distances are negative inside.
//! - [`Shape`]: the case-file shape enum (sphere, cuboid, ellipsoid, Myring hull, fin,
//!   union, translation) with `distance`, `validate`, `bounding_box`, `volume_and_centroid`.
//! - [`face_fluid_fraction`], [`cell_fluid_fraction`]: apertures and volume fractions.
//! - [`remus`]: the REMUS 100 numbers (hull, fins) in one place, `Shape::remus100`.

mod ellipsoid;
mod fin;
mod fraction;
mod myring;
pub mod remus;
mod shape;

pub use fin::FinPlanform;
pub use fraction::{cell_fluid_fraction, face_fluid_fraction, integrate_solid, FRACTION_TOL};
pub use myring::MyringHull;
pub use remus::remus100_facts;
pub use shape::Shape;
