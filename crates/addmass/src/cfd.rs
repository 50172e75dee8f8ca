//! The CFD adapter (pending: crate `flow`'s `Simulation` has not landed yet). Until it does,
//! every CFD run is refused with this message; the analytic body runs the whole pipeline.

use crate::case::{Case, Setup};
use crate::oscillate::{OscillatingBody, Sample, StepError};
use std::path::Path;

/// A body on its spring in the flow solver.
pub struct CfdBody;

impl CfdBody {
    pub fn new(_case: &Case, _setup: &Setup) -> anyhow::Result<Self> {
        anyhow::bail!("the flow solver (crate flow, issue 3) is not available in this build yet")
    }
    pub fn resume(_case: &Case, _setup: &Setup, _path: &Path) -> anyhow::Result<(Self, f64)> {
        anyhow::bail!("the flow solver (crate flow, issue 3) is not available in this build yet")
    }
}

impl OscillatingBody for CfdBody {
    fn step(&mut self, _dt: f64) -> Result<Sample, StepError> {
        Err(StepError::Solver("flow solver not available".into()))
    }
    fn cells(&self) -> usize {
        0
    }
}
