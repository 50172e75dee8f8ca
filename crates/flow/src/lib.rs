//! Cartesian-grid incompressible Navier–Stokes with an immersed moving body.
pub mod body;
pub mod poisson;
