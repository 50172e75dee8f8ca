//! REMUS 100 end to end, the thesis's chapter 4 as one workflow (issue 5):
//! the hull's added mass from free oscillations on the flow solver ([`modes`]), the coupling
//! terms from the cross-forces of those runs ([`coupling`]), one added-mass file in the schema
//! `sim6dof` reads ([`matrix`]), the trajectory cases flown with Prestero's and the computed
//! added mass ([`trajectories`]) and the report tables ([`report`]).
//!
//! Geometry numbers live in `flow::body::remus`; this crate only reads them ([`geometry`]).

pub mod coupling;
pub mod geometry;
pub mod matrix;
pub mod modes;
pub mod report;
pub mod trajectories;
