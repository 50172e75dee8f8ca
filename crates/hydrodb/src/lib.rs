//! The static hydrodynamic database (thesis §4.1–4.2): steady tows of a hull in the flow
//! solver, the forces and moments made non-dimensional as captive-model tables are.
//!
//! Modules: [`case`] (the tow case file), [`run`] (one tow to its steady state, streamed and
//! resumable), [`drift`] (a sweep over β), [`coefficients`] (non-dimensional forces, friction lines, the wall report),
//! [`report`] (plot and summary text), [`sections`] (the load distribution along the hull).

// Force/moment arrays are indexed by component in several arrays at once.
#![allow(clippy::needless_range_loop)]

pub mod case;
pub mod coefficients;
pub mod drift;
pub mod report;
pub mod run;
pub mod sections;

pub use case::{TowCase, TowSetup};
pub use run::{run_tow, Stopped, TowResult, TowRun};
