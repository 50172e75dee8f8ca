//! Projection onto the cut-cell divergence constraint D_β u + q(V) = 0 (team brief):
//!
//! ```text
//! L p = (ρ/Δt)(D_β u* + q(V^{n+1})),   u^{n+1} = u* − (Δt/ρ) G p  on wet faces,
//! (D_β u)_c = Σ_f β_f area_f u_f·n_f,out,   (G p)_f = (p_nb − p_c)/δ_f   (δ_f: fluid-volume dual distance, mask.rs),
//! ```
//!
//! so that D_β G = L is exactly the Poisson operator of poisson/ (same β, areas, distances,
//! Dirichlet p = 0 half a cell beyond the far-field face).

use crate::grid::{Grid, PAD};
use crate::mask::Mask;
use crate::par;

/// out_c = scale · (D_β u)_c on the Poisson (unpadded) cell layout.
pub fn divergence(g: &Grid, mask: &Mask, u: &[Vec<f64>; 3], scale: f64, out: &mut [f64]) {
    let [nx, ny, _] = g.n;
    let s = g.stride;
    let plane = nx * ny;
    par::for_planes(out, plane, 0..g.n[2], |k, o| {
        let kp = k + PAD;
        for j in 0..ny {
            let jp = j + PAD;
            for i in 0..nx {
                let ip = i + PAD;
                let c = g.at(ip, jp, kp);
                let w = [g.width[0][ip], g.width[1][jp], g.width[2][kp]];
                let mut div = 0.0;
                for d in 0..3 {
                    let area = w[(d + 1) % 3] * w[(d + 2) % 3];
                    let (b, v) = (&mask.beta[d], &u[d]);
                    div += area * (b[c + s[d]] * v[c + s[d]] - b[c] * v[c]);
                }
                o[i + nx * j] = scale * div;
            }
        }
    });
}

/// out_c += scale · q_c(v), q_c = Σ_j v_j g_{c,j} (sparse over the cut cells).
pub fn add_body_flux(mask: &Mask, v: &[f64; 6], scale: f64, out: &mut [f64]) {
    for bc in &mask.body_cells {
        let q: f64 = (0..6).map(|j| v[j] * bc.g[j]).sum();
        out[bc.cell] += scale * q;
    }
}

/// u = u* − (Δt/ρ) G p on the faces with β > 0 (symmetry faces stay 0). `p` in the Poisson
/// (unpadded) cell layout, read where the solver wrote it; beyond a far-field face p = 0.
pub fn correct(
    g: &Grid,
    mask: &Mask,
    ustar: &[Vec<f64>; 3],
    p: &[f64],
    dt_over_rho: f64,
    u: &mut [Vec<f64>; 3],
) {
    let plane = g.stride[2];
    let [nx, ny, _] = g.n;
    // Pressure of padded cell (ip, jp, kp), 0 outside the domain (far-field ghosts; a
    // symmetry face never reads it).
    let p_at = |q: [usize; 3]| -> f64 {
        if (0..3).all(|e| q[e] >= PAD && q[e] < PAD + g.n[e]) {
            p[(q[0] - PAD) + nx * ((q[1] - PAD) + ny * (q[2] - PAD))]
        } else {
            0.0
        }
    };
    for d in 0..3 {
        let end = g.face_end(d);
        let (us, beta, inv_dist) = (&ustar[d], &mask.beta[d], &mask.inv_dist[d]);
        par::for_planes(&mut u[d], plane, PAD..end[2], |kp, o| {
            let base = kp * plane;
            for jp in PAD..end[1] {
                for ip in PAD..end[0] {
                    let idx = g.at(ip, jp, kp);
                    let pd = [ip, jp, kp][d];
                    o[idx - base] = if g.on_symmetry_face(d, pd) {
                        0.0
                    } else if beta[idx] > 0.0 {
                        let mut lo = [ip, jp, kp];
                        lo[d] -= 1;
                        us[idx] - dt_over_rho * (p_at([ip, jp, kp]) - p_at(lo)) * inv_dist[idx]
                    } else {
                        us[idx]
                    };
                }
            }
        });
    }
}
