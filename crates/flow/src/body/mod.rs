//! Bodies: signed-distance shapes and their face/cell fluid fractions.
//!
//! All coordinates are body-frame metres; distances are negative inside.
//! - [`Shape`]: the case-file shape enum (sphere, cuboid, ellipsoid, Myring hull, SUBOFF hull, fin,
//!   union, translation) with `distance`, `validate`, `bounding_box`, `volume_and_centroid`.
//! - [`face_fluid_fraction`], [`cell_fluid_fraction`]: apertures and volume fractions.
//! - [`mesh`] (STL/OBJ, checks, exact volume), [`bvh`] (distance and sign of a closed
//!   shell), [`placement`] (scale, ZYX rotation, translation, origin), [`tessellate`] (any
//!   shape as a closed triangle mesh, for STL export).
//! - [`remus`]: the REMUS 100 numbers (hull, fins) in one place, `Shape::remus100`.

pub mod bvh;
mod ellipsoid;
mod fin;
mod fraction;
pub mod mesh;
mod myring;
pub mod placement;
pub mod remus;
mod revolution;
mod shape;
pub mod suboff;
pub mod surface;
pub mod tessellate;

pub use fin::FinPlanform;
#[cfg(test)]
pub(crate) use fraction::cell_fluid_fraction_unmemoised;
pub use fraction::{cell_fluid_fraction, face_fluid_fraction, integrate_solid, FRACTION_TOL};
pub use mesh::{LengthUnit, MeshBody, MeshError, TriMesh};
pub use myring::MyringHull;
pub use placement::{Origin, Placement};
pub use remus::remus100_facts;
pub use shape::Shape;
pub use suboff::SuboffHull;
