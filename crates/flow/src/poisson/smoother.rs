//! Red-black Gauss–Seidel on one level, parallel over z-planes.
//!
//! Colour of cell (i, j, k) = (i + j + k) mod 2. The 7-point operator couples only cells of
//! opposite colour, so during a half-sweep every updated cell reads values that no other
//! thread writes: the sweep is race-free and gives the same bits for any thread count.
//! Pre-smoothing runs red then black, post-smoothing black then red, so the V-cycle is a
//! symmetric operator (post-smoother = adjoint of the pre-smoother), as CG requires.

use super::level::{Level, PAR_MIN_CELLS};
use rayon::prelude::*;

/// Raw pointer that may be shared across the threads of one half-sweep (see module docs).
#[derive(Clone, Copy)]
struct SharedMut(*mut f64);
// SAFETY: used only inside a half-sweep, where threads write disjoint cells of one colour
// and read only cells of the other colour.
unsafe impl Send for SharedMut {}
unsafe impl Sync for SharedMut {}
impl SharedMut {
    fn get(self) -> *mut f64 {
        self.0
    }
}

/// Update all cells of `colour` (0 red, 1 black): x_c = (b_c + Σ cond·x_nb) / diag_c.
pub(super) fn half_sweep(level: &Level, x: &mut [f64], b: &[f64], colour: usize) {
    let [nx, ny, nz] = level.n;
    assert!(x.len() == level.cells() && b.len() == level.cells());
    let xp = SharedMut(x.as_mut_ptr());
    let plane = |k: usize| {
        let x = xp.get();
        for j in 0..ny {
            let mut i = (colour + j + k) & 1;
            while i < nx {
                let c = i + nx * (j + ny * k);
                // SAFETY: c < cells; neighbours read are of the other colour, written by no
                // thread during this half-sweep; each cell of this colour is written once.
                unsafe {
                    let s = level.offdiag_sum(x, i, j, k, c);
                    *x.add(c) = (b[c] + s) * level.inv_diag[c];
                }
                i += 2;
            }
        }
    };
    if level.cells() >= PAR_MIN_CELLS {
        (0..nz).into_par_iter().for_each(plane);
    } else {
        (0..nz).for_each(plane);
    }
}

/// `sweeps` symmetric-order passes: pre-smoothing (red, black) or post-smoothing (black, red).
pub(super) fn smooth(level: &Level, x: &mut [f64], b: &[f64], sweeps: usize, pre: bool) {
    let order = if pre { [0, 1] } else { [1, 0] };
    for _ in 0..sweeps {
        for colour in order {
            half_sweep(level, x, b, colour);
        }
    }
}
