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

/// Stretched grids with a sphere (radius 0.2 at the origin, no-slip mask: wet, cut and dry
/// faces): far field on every side; mirror planes at the low ends of x and z (through the
/// body, at 0) and the high end of y; and the other way round. Between them they hold every
/// end case of the face loops: a mirror face at either end of each axis, a far-field face
/// with no cell below or above.
pub(crate) fn body_cases() -> Vec<(crate::grid::Grid, crate::mask::Mask)> {
    use crate::grid::{Grid, Side};
    let (far, sym) = (Side::FarField, Side::Symmetry);
    let sides = [
        [[far; 2]; 3],
        [[sym, far], [far, sym], [sym, far]],
        [[far, sym], [sym, far], [far, sym]],
    ];
    let body = crate::Shape::Sphere { radius: 0.2 };
    sides
        .into_iter()
        .map(|side| {
            // A low-side mirror plane through the body's centre, else room below it.
            let x0 = |d: usize| if side[d][0] == sym { 0.0 } else { -0.4 };
            let g = Grid::from_edges(
                [
                    stretched_edges(9, x0(0), 1.08),
                    stretched_edges(8, x0(1), 1.1),
                    stretched_edges(7, x0(2), 1.05),
                ],
                side,
            );
            let mask = crate::mask::Mask::new(&g, &body, [0.0; 3], true).expect("test mask");
            (g, mask)
        })
        .collect()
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
