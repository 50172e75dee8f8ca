//! Fixtures the unit tests share.

/// Cell edges of a geometrically stretched 1-D grid: `n` cells from `x0`, the first 0.1 × `r`
/// wide, each next one `r` times the last (a stretched grid exercises every non-uniform
/// weight of the row kernels).
pub(crate) fn stretched_edges(n: usize, x0: f64, r: f64) -> Vec<f64> {
    let mut e = vec![x0];
    let mut w = 0.1;
    for _ in 0..n {
        w *= r;
        let last = e[e.len() - 1];
        e.push(last + w);
    }
    e
}

/// A stretched grid with a sphere (radius 0.2 at the origin, no-slip mask) and, with
/// `mirrors`, symmetry planes at x = 0 (low side, through the body), at the high end of y
/// and at z = 0 (low side, through the body); without, far field on every side. Between
/// them the two cover every end case of the face loops: a mirror face at either end of an
/// axis, a far-field face with no cell below or above, wet, cut and dry faces.
pub(crate) fn body_case(mirrors: bool) -> (crate::grid::Grid, crate::mask::Mask) {
    use crate::grid::{Grid, Side};
    let (far, sym) = (Side::FarField, Side::Symmetry);
    let (side, x0) = if mirrors {
        ([[sym, far], [far, sym], [sym, far]], 0.0)
    } else {
        ([[far; 2]; 3], -0.4)
    };
    let g = Grid::from_edges(
        [
            stretched_edges(9, x0, 1.08),
            stretched_edges(8, -0.4, 1.1),
            stretched_edges(7, x0, 1.05),
        ],
        side,
    );
    let body = crate::Shape::Sphere { radius: 0.2 };
    let mask = crate::mask::Mask::new(&g, &body, [0.0; 3], true).expect("test mask");
    (g, mask)
}

/// `len` pseudo-random values in [−0.5, 0.5) from `seed`, every 7th an exact −0.0 or +0.0
/// (the signed zeros of rigid and mirror faces, which a reordered sum would turn over).
pub(crate) fn random_field(len: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..len)
        .map(|i| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            match i % 14 {
                3 => -0.0,
                10 => 0.0,
                _ => (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5,
            }
        })
        .collect()
}
