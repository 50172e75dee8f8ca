//! Pressure Poisson equation on a tensor-product stretched grid with face coefficients.
//!
//! The operator, for cell c with faces f and neighbours nb(f):
//!
//! ```text
//! (A p)_c = Σ_f β_f · (area_f / dist_f) · (p_nb(f) − p_c)
//! ```
//!
//! β_f ∈ [0, 1] is the face's fluid fraction (aperture) given by the caller; area_f the face
//! area; dist_f the distance between the two cell centres, or half the cell width at a
//! Dirichlet boundary face (where p_nb = 0). Neumann boundary faces (symmetry planes, walls)
//! contribute nothing. A is symmetric negative semi-definite. Cells whose faces all have
//! β = 0 (inside the body) are inactive: their p is set to 0.
//!
//! Solver: conjugate gradients on −A preconditioned by one geometric multigrid V-cycle
//! (`multigrid.rs`): 2:1 cell agglomeration that merges a pair only while the merged width
//! stays below 1.25·2^(l+1)·h_min (cell-wise semi-coarsening: the long stretched cells are
//! left alone until the coarse core cells catch up), coarse face conductances = Σ fine wet
//! areas / coarse centre distance, piecewise-constant prolongation with summed
//! restriction, 2+2 symmetric red-black Gauss–Seidel sweeps, dense Cholesky on the
//! coarsest level (≤ 512 cells). 7–10 iterations to 1e-8 from 32³ to 128³ on uniform,
//! stretched (aspect ratio up to 446) and sphere cases; see `tests.rs`
//! (`poisson_iteration_table`). Parallel over z-planes, deterministic for any thread count.
//!
//! Layout (no ghost cells): cell (i, j, k) at `i + nx·(j + ny·k)`; x-faces at
//! `i + (nx+1)·(j + ny·k)` with i in 0..=nx (face i lies between cells i−1 and i); y-faces at
//! `i + nx·(j + (ny+1)·k)`; z-faces at `i + nx·(j + ny·k)` with k in 0..=nz.

mod dense;
mod level;
mod multigrid;
mod pcg;
mod reduce;
mod smoother;
#[cfg(test)]
mod tests;
mod transfer;

pub use pcg::Poisson;

use serde::{Deserialize, Serialize};

/// Boundary condition on one side of the box, for the pressure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Boundary {
    /// Zero normal gradient (symmetry plane, wall).
    Neumann,
    /// p = 0 on the boundary face (far field).
    Dirichlet,
}

/// Shape of the Poisson problem.
#[derive(Clone, Debug, PartialEq)]
pub struct PoissonGrid {
    /// Cells per direction.
    pub n: [usize; 3],
    /// Cell widths per direction (`widths[d].len() == n[d]`).
    pub widths: [Vec<f64>; 3],
    /// `boundary[d][0]` at the low side of direction d, `[d][1]` at the high side.
    pub boundary: [[Boundary; 2]; 3],
}

impl PoissonGrid {
    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Number of faces normal to direction d.
    pub fn faces(&self, d: usize) -> usize {
        let mut m = self.n;
        m[d] += 1;
        m[0] * m[1] * m[2]
    }
}

/// Outcome of a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveStats {
    pub iterations: usize,
    /// ‖rhs − A p‖₂ / ‖rhs‖₂ at exit.
    pub rel_residual: f64,
}

/// A solve that did not converge.
#[derive(Debug, Clone, thiserror::Error)]
#[error("pressure solve did not converge: relative residual {rel_residual:.3e} after {iterations} iterations")]
pub struct PoissonError {
    pub iterations: usize,
    pub rel_residual: f64,
}
