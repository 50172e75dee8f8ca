//! Slip-wall ghost values for the convective stencils (free slip and the wall model).
//!
//! The convection (convection.rs) forms QUICK face values and transport velocities from a
//! stencil two nodes wide. Next to the wall that stencil reaches faces inside the body, which
//! hold the rigid body velocity. For a no-slip wall that is the right wall value; for a slip
//! wall it is not: the fluid slides past the wall with a tangential velocity that differs from
//! the body's by O(V), so the stencil sees a jump of O(V) across one cell, and the limiter and
//! the fluxes turn it into an O(1) error of the convective acceleration in a layer one cell
//! thick. Its integral over the wall is an O(1) pressure force that does not converge with h:
//! an inviscid sphere towed at constant speed read a drag coefficient of 0.11 at 16, 24 and 32
//! cells per diameter instead of d'Alembert's 0 (docs/towing.md).
//!
//! Ghost values for a slip wall (the ghost-cell immersed boundary of Tseng & Ferziger 2003,
//! J. Comput. Phys. 192, with Majumdar, Iaccarino & Durbin's mirror-point reconstruction):
//! each body face within the stencil's reach takes the fluid velocity at its mirror image
//! across the wall, x_m = x − 2φ(x) n, with the wall-relative normal part reversed,
//!
//! ```text
//! u_ghost = u(x_m) − 2 ((u(x_m) − V_wall)·n) n,
//! ```
//!
//! so that the tangential velocity is continuous (zero normal gradient: free slip) and the
//! normal relative velocity vanishes at the wall. u(x_m) is the trilinear interpolation of
//! each staggered component from its fluid faces (weights renormalised over the fluid
//! corners). The ghost values are written into u before the predictor and overwritten by the
//! rigid values after the step, so nothing of them is state: a checkpoint restart is
//! unchanged.
//!
//! Under the turbulent wall model (`Wall::Model(MixingLength)`) the tangential part is not
//! continued flat but with the slope of the law of the wall at the mirror point
//! ([`Tangential::LawOfTheWall`]): a flat continuation tells the stencil that the velocity
//! profile has no gradient at the wall, so the upwind-biased face values next to it carry the
//! outer speed down to the wall, where the modelled layer has its steepest part (the wall
//! function's velocity reconstruction at the interface nodes of Cartesian immersed
//! boundaries: Capizzano 2011, AIAA J. 49; Péron et al. 2017, AIAA 2017-3623). The slope
//! is Spalding's law's, with u_τ from the mirror point's own tangential speed and distance
//! (the equilibrium layer; κ = 0.41 and B = 5.2, the log-law intercept of the columns'
//! mixing length): continuing linearly from the mirror point over the 2d to the ghost,
//!
//! ```text
//! u_ghost − V = λ (u_m − V)_t − ((u_m − V)·n) n,   λ = 1 − 2 d u′(d)/u(d) = 1 − 2 y⁺/(u⁺ dy⁺/du⁺),
//! ```
//!
//! λ = −1 (the no-slip reflection) in the viscous sublayer, 1 − 2/(κ u⁺) in the log layer
//! (0.8 at u⁺ = 24). The laminar wall model keeps the flat continuation: its Stokes layer
//! (0.45 mm in the oscillation cases) is far thinner than a cell, and the outer flow has no
//! slope at the wall.

use crate::grid::Grid;
use crate::mask::{rigid_velocity, Geometry, Mask};

/// Trilinear weights of one component at a mirror point: up to 8 (padded index, weight).
#[derive(Clone, Debug, Default)]
struct Interp {
    at: Vec<(u32, f64)>,
}

/// How the ghosts continue the tangential velocity into the body.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Tangential {
    #[default]
    /// Flat (zero normal gradient): the free-slip wall and the laminar wall model.
    Slip,
    /// With the slope of the turbulent law of the wall at the mirror point, for a fluid of
    /// kinematic viscosity `nu` [m²/s] (the `MixingLength` wall model).
    LawOfTheWall { nu: f64 },
}

/// One ghost face.
#[derive(Clone, Debug)]
struct Ghost {
    comp: u8,
    padded: u32,
    /// Unit wall normal (out of the body) and the wall point.
    n: [f64; 3],
    x_wall: [f64; 3],
    /// Depth below the wall, the mirror point's distance from it [m].
    depth: f64,
    /// Interpolation of u_0, u_1, u_2 at the mirror point.
    interp: [Interp; 3],
}

/// The ghost faces of a slip wall and how to fill them.
#[derive(Clone, Debug, Default)]
pub struct SlipGhosts {
    ghosts: Vec<Ghost>,
    tangential: Tangential,
}

/// Index i with nodes[i] ≤ x < nodes[i+1] (clamped to the table), and the fraction.
fn bracket(nodes: &[f64], x: f64) -> (usize, f64) {
    let n = nodes.len();
    let i = nodes.partition_point(|&v| v <= x).clamp(1, n - 1) - 1;
    let t = ((x - nodes[i]) / (nodes[i + 1] - nodes[i])).clamp(0.0, 1.0);
    (i, t)
}

impl SlipGhosts {
    /// The body faces of `mask` within two faces of a fluid face of the same component (the
    /// convective stencil's reach), with their mirror-point interpolations.
    pub fn new(grid: &Grid, mask: &Mask, body: &dyn Geometry, tangential: Tangential) -> Self {
        let mut rigid: [Vec<bool>; 3] = [0, 1, 2].map(|_| vec![false; grid.len]);
        for d in 0..3 {
            for r in &mask.rigid[d] {
                rigid[d][r.padded] = true;
            }
        }
        let h = grid.h_min();
        let mut ghosts = Vec::new();
        for d in 0..3 {
            for r in &mask.rigid[d] {
                let i = r.padded;
                let reach = (0..3).any(|t| {
                    let s = grid.stride[t];
                    [1usize, 2].iter().any(|&k| {
                        let lo = i.checked_sub(k * s);
                        let hi = i + k * s;
                        lo.is_some_and(|j| !rigid[d][j]) || (hi < grid.len && !rigid[d][hi])
                    })
                });
                if !reach {
                    continue;
                }
                let x = r.x;
                let phi = body.distance(x);
                // Normal from the signed distance's central differences.
                let eps = 1e-3 * h;
                let mut n = [0.0; 3];
                for t in 0..3 {
                    let (mut a, mut b) = (x, x);
                    a[t] += eps;
                    b[t] -= eps;
                    n[t] = (body.distance(a) - body.distance(b)) / (2.0 * eps);
                }
                let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                if norm.is_nan() || norm <= 0.0 || !phi.is_finite() {
                    continue;
                }
                n = n.map(|v| v / norm);
                let x_wall = [0, 1, 2].map(|t| x[t] - phi * n[t]);
                let x_m = [0, 1, 2].map(|t| x[t] - 2.0 * phi * n[t]);
                let interp = [0, 1, 2].map(|c| interpolation(grid, &rigid[c], c, x_m));
                ghosts.push(Ghost {
                    comp: d as u8,
                    padded: i as u32,
                    n,
                    x_wall,
                    depth: phi.abs(),
                    interp,
                });
            }
        }
        Self { ghosts, tangential }
    }

    /// Number of ghost faces.
    pub fn len(&self) -> usize {
        self.ghosts.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ghosts.is_empty()
    }

    /// Write the ghost values into u (from its fluid faces; the rigid values of the body
    /// velocity `v` at the wall points). Reads only fluid faces, so the order is immaterial.
    pub fn fill(&self, u: &mut [Vec<f64>; 3], v: &[f64; 6], pivot: [f64; 3]) {
        for g in &self.ghosts {
            let wall = [0, 1, 2].map(|c| rigid_velocity(v, g.x_wall, pivot, c));
            let mut um = [0.0; 3];
            for c in 0..3 {
                if g.interp[c].at.is_empty() {
                    // No fluid corner: the wall's own velocity (no relative motion).
                    um[c] = wall[c];
                }
                for &(j, w) in &g.interp[c].at {
                    um[c] += w * u[c][j as usize];
                }
            }
            let mut rel_n = 0.0;
            for c in 0..3 {
                rel_n += (um[c] - wall[c]) * g.n[c];
            }
            let d = g.comp as usize;
            u[d][g.padded as usize] = match self.tangential {
                Tangential::LawOfTheWall { nu } => {
                    let t = [0, 1, 2].map(|c| um[c] - wall[c] - rel_n * g.n[c]);
                    let speed = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
                    let lambda = law_of_the_wall_continuation(speed * g.depth / nu);
                    wall[d] + lambda * t[d] - rel_n * g.n[d]
                }
                Tangential::Slip => um[d] - 2.0 * rel_n * g.n[d],
            };
        }
    }
}

/// Log-law constants of Spalding's law (κ as the columns' mixing length; B its intercept).
const KAPPA: f64 = crate::wallmodel::KAPPA;
const B: f64 = 5.2;

/// Spalding's (1961) law of the wall, y⁺(u⁺), and its slope dy⁺/du⁺: one formula through the
/// viscous sublayer, the buffer layer and the log layer.
fn spalding(u_plus: f64) -> (f64, f64) {
    let k = KAPPA * u_plus;
    let e = (-KAPPA * B).exp();
    let ex = k.exp();
    let y_plus = u_plus + e * (ex - 1.0 - k - 0.5 * k * k - k * k * k / 6.0);
    let slope = 1.0 + e * KAPPA * (ex - 1.0 - k - 0.5 * k * k);
    (y_plus, slope)
}

/// λ of the module's formula for a point at distance d from the wall moving at speed u_t
/// relative to it, given Re_d = u_t d / ν: u⁺ from u⁺ y⁺(u⁺) = Re_d (Newton on its logarithm,
/// which is nearly linear in u⁺), then λ = 1 − 2 y⁺/(u⁺ dy⁺/du⁺), in [−1, 1].
pub fn law_of_the_wall_continuation(re_d: f64) -> f64 {
    if re_d.is_nan() || re_d <= 0.0 || re_d.is_infinite() {
        return 1.0;
    }
    let target = re_d.ln();
    // Start in the sublayer (y⁺ = u⁺), capped in the log layer's range: ln(u⁺ y⁺) is concave
    // enough in u⁺ that Newton from here converges in a few steps over 1e-6 < Re_d < 1e12.
    let mut u_plus = re_d.sqrt().min(30.0);
    for _ in 0..60 {
        let (y_plus, slope) = spalding(u_plus);
        let residual = (u_plus * y_plus).ln() - target;
        let derivative = 1.0 / u_plus + slope / y_plus;
        let next = u_plus - residual / derivative;
        let next = if next > 0.0 { next } else { 0.5 * u_plus };
        if (next - u_plus).abs() <= 1e-12 * u_plus {
            u_plus = next;
            break;
        }
        u_plus = next;
    }
    let (y_plus, slope) = spalding(u_plus);
    (1.0 - 2.0 * y_plus / (u_plus * slope)).clamp(-1.0, 1.0)
}

/// Trilinear interpolation of component c at x from its non-rigid faces (weights
/// renormalised); empty when no fluid face is among the 8 corners.
fn interpolation(grid: &Grid, rigid: &[bool], c: usize, x: [f64; 3]) -> Interp {
    let mut idx = [0usize; 3];
    let mut frac = [0.0; 3];
    for t in 0..3 {
        let nodes: &[f64] = if t == c {
            &grid.edge[t]
        } else {
            &grid.centre[t]
        };
        let (i, f) = bracket(nodes, x[t]);
        idx[t] = i;
        frac[t] = f;
    }
    let mut at = Vec::with_capacity(8);
    let mut total = 0.0;
    for corner in 0..8 {
        let o = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
        let p = [idx[0] + o[0], idx[1] + o[1], idx[2] + o[2]];
        if (0..3).any(|t| p[t] >= grid.dim[t]) {
            continue;
        }
        let j = grid.at(p[0], p[1], p[2]);
        if rigid[j] {
            continue;
        }
        let w: f64 = (0..3)
            .map(|t| if o[t] == 1 { frac[t] } else { 1.0 - frac[t] })
            .product();
        if w > 0.0 {
            at.push((j as u32, w));
            total += w;
        }
    }
    if total < 1e-6 {
        return Interp::default();
    }
    for a in at.iter_mut() {
        a.1 /= total;
    }
    Interp { at }
}

#[cfg(test)]
mod tests {
    use crate::{FlowConfig, Fluid, GridSpec, Shape, Simulation, Turbulence, Wall};

    /// A uniform stream past a body at rest: every ghost takes the stream reflected in the
    /// wall, U − 2(U·n)n (a constant field is interpolated exactly), so its tangential part
    /// is the stream's and its normal part reversed.
    /// The ellipsoid of both ghost tests, in a fluid of viscosity `nu` behind `wall`.
    fn ellipsoid_case(nu: f64, wall: Wall) -> FlowConfig {
        FlowConfig {
            grid: GridSpec {
                h: 0.1,
                uniform_half_size: [0.8; 3],
                far_field: 2.0,
                stretch: 1.1,
                symmetry: [false; 3],
                refine: Vec::new(),
            },
            fluid: Fluid { rho: 1000.0, nu },
            body: Shape::Ellipsoid {
                semi_axes: [0.6, 0.4, 0.3],
            },
            pivot: [0.0; 3],
            turbulence: Turbulence::Laminar,
            wall,
        }
    }

    #[test]
    fn ghosts_reflect_a_uniform_stream() {
        let cfg = ellipsoid_case(0.0, Wall::FreeSlip);
        let mut sim = Simulation::new(cfg).unwrap();
        let stream = [1.0, 0.5, -0.3];
        let gh = sim.slip_ghosts().unwrap().clone();
        let u = sim.velocity_mut();
        for d in 0..3 {
            u[d].iter_mut().for_each(|x| *x = stream[d]);
        }
        assert!(gh.len() > 100, "{} ghosts", gh.len());
        gh.fill(u, &[0.0; 6], [0.0; 3]);
        for g in &gh.ghosts {
            let d = g.comp as usize;
            let un: f64 = (0..3).map(|c| stream[c] * g.n[c]).sum();
            let want = stream[d] - 2.0 * un * g.n[d];
            let got = u[d][g.padded as usize];
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    /// The law-of-the-wall continuation: the no-slip reflection in the viscous sublayer, the
    /// log layer's 1 − 2/(κ u⁺) above it (Spalding's law differs from the pure log law by its
    /// polynomial terms, below 1 % of y⁺ at u⁺ ≥ 24, hence that tolerance), and in between a
    /// value that rises with the distance and stays within the two reflections.
    #[test]
    fn law_of_the_wall_continuation_spans_no_slip_to_the_log_layer() {
        use super::{law_of_the_wall_continuation as lambda, spalding, KAPPA};
        for re in [1e-4, 1e-2, 1.0] {
            assert!((lambda(re) + 1.0).abs() < 1e-3, "Re_d {re}: {}", lambda(re));
        }
        for u_plus in [24.0, 28.0, 32.0] {
            let (y_plus, slope) = spalding(u_plus);
            let re = u_plus * y_plus;
            // The inversion recovers u⁺: λ is the formula's at that u⁺ to round-off.
            let exact = 1.0 - 2.0 * y_plus / (u_plus * slope);
            assert!(
                (lambda(re) - exact).abs() < 1e-9,
                "{} vs {exact}",
                lambda(re)
            );
            let log_layer = 1.0 - 2.0 / (KAPPA * u_plus);
            assert!(
                (lambda(re) - log_layer).abs() < 0.01 * log_layer,
                "{}",
                lambda(re)
            );
        }
        let mut previous = -1.0;
        for k in -40..=120 {
            let l = lambda(10f64.powf(k as f64 / 10.0));
            assert!(
                l.is_finite() && (-1.0..=1.0).contains(&l),
                "Re_d 1e{}: {l}",
                k / 10
            );
            assert!(l >= previous - 1e-12, "not monotone at Re_d 1e{}", k / 10);
            previous = l;
        }
        assert_eq!(lambda(0.0), 1.0);
        assert_eq!(lambda(f64::NAN), 1.0);
    }

    /// Under the turbulent wall model a uniform stream's ghosts keep the reversed normal part
    /// and scale the tangential part by λ of the stream's tangential speed at the mirror
    /// point's distance (a constant field is interpolated exactly).
    #[test]
    fn turbulent_wall_model_ghosts_follow_the_law_of_the_wall() {
        use crate::WallLayer;
        let nu = 1e-6;
        let cfg = ellipsoid_case(nu, Wall::Model(WallLayer::MixingLength));
        let mut sim = Simulation::new(cfg).unwrap();
        let stream = [1.0, 0.5, -0.3];
        let gh = sim.slip_ghosts().unwrap().clone();
        let u = sim.velocity_mut();
        for d in 0..3 {
            u[d].iter_mut().for_each(|x| *x = stream[d]);
        }
        gh.fill(u, &[0.0; 6], [0.0; 3]);
        let mut scaled = 0;
        for g in &gh.ghosts {
            let d = g.comp as usize;
            let un: f64 = (0..3).map(|c| stream[c] * g.n[c]).sum();
            let t = [0, 1, 2].map(|c| stream[c] - un * g.n[c]);
            let speed = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
            let l = super::law_of_the_wall_continuation(speed * g.depth / nu);
            let want = l * t[d] - un * g.n[d];
            let got = u[d][g.padded as usize];
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
            scaled += usize::from(l < 0.9);
        }
        // Ghosts 1–20 cm deep in a 1 m/s stream have Re_d 1e5 and more: λ ≈ 0.8, not 1.
        assert!(scaled > gh.len() / 2, "{scaled} of {}", gh.len());
    }
}
