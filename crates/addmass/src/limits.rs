//! Resource limits, checked before anything is allocated: the grid's cell count and memory,
//! the number of steps (= history rows) and the work (cells × steps), each estimated from the
//! case alone and refused with the estimate and the limit when it is beyond what the machine
//! holds or would finish in reasonable time. Every limit can be raised from the command line.

use crate::case::Setup;
use flow::GridSpec;

/// Memory per cell of a running simulation [bytes]: 174 B measured as the resident-set growth
/// over `Simulation::new` (docs/performance.md), plus the unit pressure of the free DOF (8 B)
/// and the checkpoint being assembled in memory when it is written (≈ 80 B: ten f64 fields),
/// rounded up. Counted over the padded grid (2 ghost layers and one extra face per side).
pub const BYTES_PER_CELL: f64 = 300.0;

/// Bytes per history row held in memory (ten f64: t, q, v, the DOF's force and the six fluid
/// components) — the CSV on disk is about three times that.
pub const BYTES_PER_ROW: f64 = 80.0;

/// Default step limit: 10⁷ steps is 10⁷ history rows (≈ 1 GB of CSV); the longest shipped
/// case (the thesis cube at T/720) takes 4 652.
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;

/// Default work limit [cell-steps]: 10¹² is about a week at the 0.6 µs per cell and step the
/// thesis cube took on 2 cores (810 448 cells × 4 652 steps in 2 322 s, docs/validation.md).
pub const DEFAULT_MAX_CELL_STEPS: f64 = 1e12;

/// Fraction of the machine's physical memory a run may plan to use by default.
pub const MEMORY_FRACTION: f64 = 0.8;

/// What a run may use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub max_memory_bytes: f64,
    pub max_steps: u64,
    pub max_cell_steps: f64,
}

impl Default for Limits {
    /// 80 % of this machine's memory (16 GiB where it cannot be read), 10⁷ steps, 10¹²
    /// cell-steps.
    fn default() -> Self {
        Self {
            max_memory_bytes: MEMORY_FRACTION * physical_memory().unwrap_or(16.0 * GIB),
            max_steps: DEFAULT_MAX_STEPS,
            max_cell_steps: DEFAULT_MAX_CELL_STEPS,
        }
    }
}

const GIB: f64 = 1024.0 * 1024.0 * 1024.0;

/// Physical memory [bytes] from /proc/meminfo (Linux).
pub fn physical_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// What a case would use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Cells per direction and in all (as f64: an absurd case must not overflow).
    pub cells_per_axis: [f64; 3],
    pub cells: f64,
    pub memory_bytes: f64,
    pub steps: u64,
    pub rows: u64,
    pub cell_steps: f64,
}

/// Cells along one axis of flow's grid (`flow::grid::Grid::from_spec`): uniform cells h out to
/// the first multiple of h at or beyond the uniform half-size, then cells growing by `stretch`
/// until the far field is passed; both sides, or one beside a mirror plane. The stretched
/// count is the smallest m with h Σ_{k=1..m} rᵏ ≥ far − box, in closed form.
pub fn cells_along(h: f64, uniform_half: f64, far_field: f64, stretch: f64, mirrored: bool) -> f64 {
    let n_uniform = (uniform_half / h - 1e-9).ceil().max(1.0);
    let box_edge = n_uniform * h;
    let gap = far_field * (1.0 - 1e-12) - box_edge;
    let stretched = if gap > 0.0 {
        let r = stretch;
        ((1.0 + gap * (r - 1.0) / (h * r)).ln() / r.ln())
            .ceil()
            .max(1.0)
    } else {
        0.0
    };
    let half = n_uniform + stretched;
    if mirrored {
        half
    } else {
        2.0 * half
    }
}

/// The estimate of a grid centred on `pivot` (steps 0). With refinement boxes the cells per
/// axis are counted from flow's own 1-D edges (`Grid::edges`: a few kB, no grid arrays);
/// without, from the closed form above. A spec that flow would refuse counts as the plain
/// grid here; `Simulation::new` refuses it by field.
pub fn estimate_grid(g: &GridSpec, pivot: [f64; 3]) -> Estimate {
    let refined = if g.refine.is_empty() {
        None
    } else {
        flow::grid::Grid::edges(g, pivot).ok()
    };
    let cells_per_axis: [f64; 3] = std::array::from_fn(|d| match &refined {
        Some((edges, _)) => (edges[d].len() - 1) as f64,
        None => cells_along(
            g.h,
            g.uniform_half_size[d],
            g.far_field,
            g.stretch,
            g.symmetry[d],
        ),
    });
    let cells = cells_per_axis.iter().product::<f64>();
    // flow pads each direction by 2 ghost layers a side and one face.
    let padded = cells_per_axis.iter().map(|n| n + 5.0).product::<f64>();
    Estimate {
        cells_per_axis,
        cells,
        memory_bytes: padded * BYTES_PER_CELL,
        steps: 0,
        rows: 1,
        cell_steps: 0.0,
    }
}

/// The estimate of a whole run.
pub fn estimate(setup: &Setup) -> Estimate {
    let mut e = estimate_grid(&setup.grid, setup.pivot);
    e.steps = setup.steps;
    e.rows = setup.steps.saturating_add(1);
    e.memory_bytes += e.rows as f64 * BYTES_PER_ROW;
    e.cell_steps = e.cells * setup.steps as f64;
    e
}

/// A case beyond a limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what}: estimated {estimate}, the limit is {limit} ({flag} to change it)")]
pub struct LimitError {
    pub what: String,
    pub estimate: String,
    pub limit: String,
    pub flag: &'static str,
}

fn gib(b: f64) -> String {
    if b < 0.1 * GIB {
        format!("{:.1} MiB", b / 1024.0 / 1024.0)
    } else {
        format!("{:.3} GiB", b / GIB)
    }
}

/// Refuse a grid (and history) the memory cannot hold.
pub fn check_memory(e: &Estimate, limits: &Limits) -> Result<(), LimitError> {
    if e.memory_bytes.is_nan() || e.memory_bytes > limits.max_memory_bytes {
        return Err(LimitError {
            what: format!(
                "memory: the grid has {:.4e} cells ({:.0} × {:.0} × {:.0}){}",
                e.cells,
                e.cells_per_axis[0],
                e.cells_per_axis[1],
                e.cells_per_axis[2],
                if e.rows > 1 {
                    format!(", the history {} rows", e.rows)
                } else {
                    String::new()
                }
            ),
            estimate: if e.rows > 1 {
                format!(
                    "{} at {BYTES_PER_CELL} bytes per cell and {BYTES_PER_ROW} per row",
                    gib(e.memory_bytes)
                )
            } else {
                format!("{} at {BYTES_PER_CELL} bytes per cell", gib(e.memory_bytes))
            },
            limit: gib(limits.max_memory_bytes),
            flag: "--max-memory-gib",
        });
    }
    Ok(())
}

/// Refuse a run beyond any limit: steps, then memory, then work.
pub fn check(e: &Estimate, limits: &Limits) -> Result<(), LimitError> {
    if e.steps > limits.max_steps {
        return Err(LimitError {
            what: format!("time steps (and history rows): {} steps", e.steps),
            estimate: format!(
                "{} rows ({} of samples in memory, about three times that of CSV)",
                e.rows,
                gib(e.rows as f64 * BYTES_PER_ROW)
            ),
            limit: format!("{} steps", limits.max_steps),
            flag: "--max-steps",
        });
    }
    check_memory(e, limits)?;
    if e.cell_steps.is_nan() || e.cell_steps > limits.max_cell_steps {
        return Err(LimitError {
            what: format!("work: {:.4e} cells × {} steps", e.cells, e.steps),
            estimate: format!(
                "{:.3e} cell-steps, about {:.1} days at 0.6 µs per cell and step",
                e.cell_steps,
                e.cell_steps * 0.6e-6 / 86_400.0
            ),
            limit: format!("{:.3e} cell-steps", limits.max_cell_steps),
            flag: "--max-cell-steps",
        });
    }
    Ok(())
}

impl Limits {
    /// With the command line's overrides (None keeps the default).
    pub fn with(
        mut self,
        max_memory_gib: Option<f64>,
        max_steps: Option<u64>,
        max_cell_steps: Option<f64>,
    ) -> Self {
        if let Some(m) = max_memory_gib {
            self.max_memory_bytes = m * GIB;
        }
        if let Some(s) = max_steps {
            self.max_steps = s;
        }
        if let Some(w) = max_cell_steps {
            self.max_cell_steps = w;
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The estimate is the grid's own count, without boxes (closed form) and with them (the
    /// refined SUBOFF stern box of docs/towing.md: 2 323 368 cells).
    #[test]
    fn grid_estimate_counts_the_refined_grid() {
        let mut g = GridSpec {
            h: 4.356 / 96.0,
            uniform_half_size: [2.8, 0.69, 0.69],
            far_field: 12.0,
            stretch: 1.1,
            symmetry: [false, false, true],
            refine: Vec::new(),
        };
        let actual = |g: &GridSpec| flow::grid::Grid::from_spec(g, [0.0; 3]).unwrap().cells();
        assert_eq!(estimate_grid(&g, [0.0; 3]).cells, actual(&g) as f64);
        g.refine = vec![flow::Refinement {
            lo: [-2.45, -0.3, -0.3],
            hi: [-1.45, 0.3, 0.3],
            h: 0.015,
        }];
        assert_eq!(estimate_grid(&g, [0.0; 3]).cells, actual(&g) as f64);
        assert_eq!(actual(&g), 2_323_368);
    }
}
