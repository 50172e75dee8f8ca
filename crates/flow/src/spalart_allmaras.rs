//! Spalart–Allmaras one-equation RANS closure (`Turbulence::SpalartAllmaras`; issue 9, item
//! 2; docs/numerics.md, "Spalart–Allmaras").
//!
//! The SA-noft2 form (Spalart & Allmaras 1994, Rech. Aérosp. 1, 5–21, without the f_t1 and
//! f_t2 trip terms) as written by Allmaras, Johnson & Spalart 2012 (ICCFD7-1902, "the standard
//! SA model" without f_t2), with their limiter of the modified vorticity S̃ (c_v2, c_v3):
//!
//! ```text
//! ∂ν̃/∂t + (u − w)·∇ν̃ = c_b1 S̃ ν̃ − c_w1 f_w (ν̃/d)² + (1/σ)[∇·((ν + ν̃)∇ν̃) + c_b2 |∇ν̃|²],
//! ν_t = ν̃ f_v1,  f_v1 = χ³/(χ³ + c_v1³),  χ = ν̃/ν,
//! ```
//!
//! in the body frame with the wall-relative transport velocity u − w (w the grid's rigid
//! velocity, convection.rs). S = |∇×u| is the vorticity of the absolute (inertial) velocity,
//! which is the unknown: that is the inertial-frame vorticity the model was calibrated on.
//!
//! Discretisation (cell centres, padded layout like ν_t, `Workspace::nu_t`):
//! - convection: first-order upwind in advective form, Σ_in |a_f| β_f (ν̃_nb − ν̃_c)/Δx. First
//!   order because ν̃ has a sharp edge at the boundary-layer and wake edge, where higher-order
//!   upwinding without a limiter undershoots below 0 and SA is ill-posed for ν̃ < 0; with
//!   explicit Euler under the flow's Courant limit this scheme is monotone (the update is a
//!   convex combination of the neighbours). The advective form keeps a uniform ν̃ uniform to
//!   the bit whatever the discrete divergence of u − w (cut cells, rotating frame);
//! - diffusion: conservative fluxes β_f (ν + ν̃_f)(ν̃_nb − ν̃_c)/δ_f on the stretched grid, ν̃_f
//!   the mean of the two cells, and c_b2 |∇ν̃|² as the mean of the squared face gradients
//!   either side (≥ 0, second order on smooth fields);
//! - S from the face velocities: each vorticity component the mean of its four cell edges
//!   around the centre (the edge derivatives of the Smagorinsky strain, diffusion.rs);
//! - time: explicit Euler with the flow's Δt, the destruction point-implicit (linearised,
//!   c_w1 f_w ν̃ⁿ ν̃ⁿ⁺¹/d²) so that the stiff near-wall sink (rate ~ ν̃/d², large in the first
//!   cells) costs no stability and cannot drive ν̃ below 0. Euler, not the momentum's AB2:
//!   AB2 is not positivity-preserving (its history term overshoots below 0 behind a sharp
//!   front), and the target runs are steady tows, where the order in time of ν̃ does not
//!   matter; a URANS run gets first order in time for ν̃ (documented).
//!
//! The step is taken after the projection, from u^{n+1} (the segregated order of RANS
//! solvers: the turbulence equation follows the momentum); ν_t = ν̃ f_v1 is refreshed at once,
//! so the next predictor and the Courant check see the ν_t of the ν̃ they follow.
//!
//! Boundaries: far-field ghosts ν̃_∞ = 3ν (Spalart & Rumsey 2007, AIAA J. 45, "fully
//! turbulent" free stream); mirror planes mirror. Faces with β = 0, or to a cell with no fluid,
//! carry no flux; cells with no fluid hold ν̃ = 0. The wall acts through d in the destruction
//! term: under no-slip that drives ν̃ → 0 as d → 0 (the model's own wall condition), so for
//! first cells in the viscous sublayer; on coarser cells the floor of d leaves the cut cells at
//! the model's value for a quarter cell.
//! Under `Wall::Model` the resolved flow is free-slip and the first cells cannot resolve the
//! layer; there the cells that own a wall-model face take the SA log-layer solution
//! ν̃ = κ u_τ d, u_τ from those columns' τ_w. SA's ν̃ is linear, κ u_τ y, through the whole
//! inner layer including the viscous sublayer (Spalart & Allmaras 1994: the purpose of
//! f_v1), so the value holds at any y⁺ of the first cell; this is the usual SA wall function
//! (e.g. Kalitzin, Medic, Iaccarino & Durbin 2005, J. Comput. Phys. 204, 265). Under free slip
//! nothing is imposed: no wall stress, so no wall layer, and ν̃ evolves with d alone.

use crate::convection::Frame;
use crate::diffusion::edge_stencil;
use crate::grid::{along_row, Grid, Side, PAD};
use crate::mask::{Geometry, Mask};
use crate::par;
use crate::simd::avx2_or_baseline;
use crate::wallmodel::{Profiles, WallModel};

pub const C_B1: f64 = 0.1355;
pub const SIGMA: f64 = 2.0 / 3.0;
pub const C_B2: f64 = 0.622;
pub const KAPPA: f64 = 0.41;
pub const C_W2: f64 = 0.3;
pub const C_W3: f64 = 2.0;
pub const C_V1: f64 = 7.1;
/// c_w1 = c_b1/κ² + (1 + c_b2)/σ (Spalart & Allmaras 1994: the log-layer balance).
pub const C_W1: f64 = C_B1 / (KAPPA * KAPPA) + (1.0 + C_B2) / SIGMA;
/// S̃ limiter constants (Allmaras, Johnson & Spalart 2012).
const C_V2: f64 = 0.7;
const C_V3: f64 = 0.9;
/// Upper bound of r (SA 1994: "r is truncated to a value of the order of 10").
const R_MAX: f64 = 10.0;
/// Free-stream ν̃_∞/ν (Spalart & Rumsey 2007: 3 to 5 for a fully turbulent run).
pub const FREESTREAM_RATIO: f64 = 3.0;
/// Smallest wall distance as a fraction of the cell's smallest width: a cut cell whose centre
/// lies on or inside the wall still holds fluid a fraction of a cell out (the wall model's
/// matching height takes the same floor, `wallmodel::MIN_HEIGHT_FRACTION`).
pub const MIN_DISTANCE_FRACTION: f64 = crate::wallmodel::MIN_HEIGHT_FRACTION;

/// f_v1(χ) = χ³/(χ³ + c_v1³).
#[inline(always)]
pub fn f_v1(chi: f64) -> f64 {
    let c3 = chi * chi * chi;
    c3 / (c3 + C_V1 * C_V1 * C_V1)
}

/// f_w(r) = g [(1 + c_w3⁶)/(g⁶ + c_w3⁶)]^{1/6}, g = r + c_w2 (r⁶ − r); f_w(1) = 1.
#[inline(always)]
pub fn f_w(r: f64) -> f64 {
    let (g, q) = f_w_parts(r);
    g * q.powf(1.0 / 6.0)
}

/// f_w's g and the ratio (1 + c_w3⁶)/(g⁶ + c_w3⁶) under its sixth root: [`f_w`] but for its
/// one libm call, so that the row loop can form them branch-free for a whole run.
#[inline(always)]
fn f_w_parts(r: f64) -> (f64, f64) {
    let g = r + C_W2 * (r.powi(6) - r);
    let c6 = C_W3.powi(6);
    (g, (1.0 + c6) / (g.powi(6) + c6))
}

/// Production c_b1 S̃ ν̃ and the destruction coefficient c_w1 f_w ν̃/d² (destruction = that
/// times ν̃) at one cell, from ν̃, the vorticity magnitude S and the wall distance d.
#[inline(always)]
pub fn sources(nu: f64, nt: f64, vorticity: f64, d: f64) -> (f64, f64) {
    let (s_tilde, g, q) = sources_before_root(nu, nt, vorticity, d);
    sources_after_root(nt, d, s_tilde, g, q.powf(1.0 / 6.0))
}

/// [`sources`] up to f_w's sixth root: S̃, and f_w's g and the ratio under the root
/// ([`f_w_parts`]).
#[inline(always)]
fn sources_before_root(nu: f64, nt: f64, vorticity: f64, d: f64) -> (f64, f64, f64) {
    let chi = nt / nu;
    let fv2 = 1.0 - chi / (1.0 + chi * f_v1(chi));
    let kd2 = KAPPA * KAPPA * d * d;
    let s_bar = nt * fv2 / kd2;
    let s = vorticity;
    // Allmaras, Johnson & Spalart 2012: S̃ stays in [0.1 S, 0.3 S] below S̄ = −c_v2 S (> 0
    // wherever S > 0), continuous with S + S̄ there, also where f_v2 < 0.
    let s_tilde = if s_bar >= -C_V2 * s {
        s + s_bar
    } else {
        s + s * (C_V2 * C_V2 * s + C_V3 * s_bar) / ((C_V3 - 2.0 * C_V2) * s - s_bar)
    };
    let r = nt / (s_tilde * kd2);
    // r ≥ 0; 0/0 (ν̃ = 0 and S̃ = 0, or d = ∞) and ∞ take the cap.
    let r = if r < R_MAX { r } else { R_MAX };
    let (g, q) = f_w_parts(r);
    (s_tilde, g, q)
}

/// [`sources`] from S̃, f_w's g and its sixth root `root`: f_w = g·root.
#[inline(always)]
fn sources_after_root(nt: f64, d: f64, s_tilde: f64, g: f64, root: f64) -> (f64, f64) {
    (C_B1 * s_tilde * nt, C_W1 * (g * root) * nt / (d * d))
}

/// |∇×u| at the centre of cell `idx` (padded coordinates `p`): each component the mean of the
/// four cell edges around the centre.
#[inline(always)]
pub fn vorticity(g: &Grid, u: &[Vec<f64>; 3], idx: usize, p: [usize; 3]) -> f64 {
    let s = g.stride;
    let mut w2 = 0.0;
    for d in 0..3 {
        let e = (d + 1) % 3;
        let mut om = 0.0;
        for (od, oe) in [(0usize, 0usize), (1, 0), (0, 1), (1, 1)] {
            let c = idx + od * s[d] + oe * s[e];
            let dud_de = (u[d][c] - u[d][c - s[e]]) / g.link[e][p[e] + oe];
            let due_dd = (u[e][c] - u[e][c - s[d]]) / g.link[d][p[d] + od];
            om += 0.25 * (due_dd - dud_de);
        }
        w2 += om * om;
    }
    w2.sqrt()
}

/// A cell next to the wall under `Wall::Model`: it takes ν̃ = κ u_τ d from its columns.
#[derive(Clone, Debug)]
struct WallCell {
    cell: usize,
    /// Its columns (indices into `WallModel::columns`) in `columns[first..first + count]`.
    first: usize,
    count: usize,
}

/// The SA set-up data (wall distance, wall cells), built once. The state it advances, ν̃
/// at the cells (padded layout, ghosts filled [m²/s]), is the flow's checkpointed state and
/// is passed in (`initial_nu_tilde` gives its starting value); ν̃ⁿ⁺¹ is formed in a scratch
/// array of the same size.
#[derive(Clone, Debug)]
pub struct SpalartAllmaras {
    /// Wall distance at the cell centres (padded; ∞ without a body), floored at
    /// `MIN_DISTANCE_FRACTION` of the cell's smallest width [m]. Set-up data.
    pub distance: Vec<f64>,
    nu: f64,
    /// ν̃_∞ = 3ν, the far-field ghost value [m²/s].
    pub nu_inf: f64,
    wall_cells: Vec<WallCell>,
    columns: Vec<usize>,
}

impl SpalartAllmaras {
    /// The wall distance from `body`; ν̃ starts from [`SpalartAllmaras::initial_nu_tilde`].
    /// `nu` must be > 0 (checked by the caller, `Turbulence::check`).
    pub fn new(g: &Grid, body: &dyn Geometry, nu: f64) -> Self {
        let plane = g.stride[2];
        let rows = par::map_planes(0..g.dim[2], |kp| {
            let mut out = vec![f64::INFINITY; plane];
            for ([ip, jp, _], idx) in g.cell_points_in_plane(kp) {
                let x = [g.centre[0][ip], g.centre[1][jp], g.centre[2][kp]];
                let w_min = g.width[0][ip].min(g.width[1][jp]).min(g.width[2][kp]);
                out[idx - kp * plane] = body.distance(x).max(MIN_DISTANCE_FRACTION * w_min);
            }
            out
        });
        let distance: Vec<f64> = rows.into_iter().flatten().collect();
        Self {
            distance,
            nu,
            nu_inf: FREESTREAM_RATIO * nu,
            wall_cells: Vec::new(),
            columns: Vec::new(),
        }
    }

    /// The starting ν̃: ν̃_∞ in every cell with fluid, 0 in the others, ghosts filled.
    pub fn initial_nu_tilde(&self, g: &Grid, mask: &Mask) -> Vec<f64> {
        let mut nu_tilde: Vec<f64> = mask
            .volume_fraction
            .iter()
            .map(|&vf| if vf > 0.0 { self.nu_inf } else { 0.0 })
            .collect();
        self.fill_ghosts(g, &mut nu_tilde);
        nu_tilde
    }

    /// Under `Wall::Model`: the cells either side of each column's face that hold fluid take
    /// the log-layer value from that cell's columns (sorted by cell: a fixed order).
    pub fn attach_wall_model(&mut self, g: &Grid, mask: &Mask, wm: &WallModel) {
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for (c, col) in wm.columns.iter().enumerate() {
            for cell in [col.padded, col.padded - g.stride[col.comp]] {
                if mask.volume_fraction[cell] > 0.0 {
                    pairs.push((cell, c));
                }
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        self.wall_cells.clear();
        self.columns = pairs.iter().map(|p| p.1).collect();
        let mut i = 0;
        while i < pairs.len() {
            let first = i;
            while i < pairs.len() && pairs[i].0 == pairs[first].0 {
                i += 1;
            }
            self.wall_cells.push(WallCell {
                cell: pairs[first].0,
                first,
                count: i - first,
            });
        }
    }

    /// Number of cells that take the wall-model value.
    pub fn wall_cell_count(&self) -> usize {
        self.wall_cells.len()
    }

    /// Largest ν̃ of `nu_tilde` (serial fold: deterministic).
    pub fn max_nu_tilde(nu_tilde: &[f64]) -> f64 {
        nu_tilde.iter().cloned().fold(0.0, f64::max)
    }

    /// Explicit Euler stability (and monotonicity) limit of the ν̃ diffusion: the diffusion's
    /// share of the monotone bound Δt Σ_d(|a_d|/Δx_d + 2K/Δx_d²) ≤ 1 is what convection at the
    /// flow's per-face Courant number ≤ 0.25 leaves over three directions, 0.25, so
    /// Δt ≤ 0.25 Δx²/(6K), K = (ν + ν̃_max)/σ.
    pub fn diffusion_dt(&self, nu_tilde: &[f64], h_min: f64) -> f64 {
        let k = (self.nu + Self::max_nu_tilde(nu_tilde)) / SIGMA;
        0.25 * h_min * h_min / (6.0 * k)
    }

    /// ν_t = ν̃ f_v1(ν̃/ν) over the whole padded array (ghosts included: ν̃'s are filled).
    pub fn eddy_viscosity(&self, nu_tilde: &[f64], nu_t: &mut [f64]) {
        let (nt, nu) = (nu_tilde, self.nu);
        par::for_chunks(nu_t, |start, out| {
            for (i, o) in out.iter_mut().enumerate() {
                let v = nt[start + i];
                *o = v * f_v1(v / nu);
            }
        });
    }

    /// Fill the ghost cells: ν̃_∞ at the far field, mirror at a symmetry plane.
    /// (Each grid line along a direction is filled on its own: the order of the lines does
    /// not matter.)
    pub fn fill_ghosts(&self, g: &Grid, nu_tilde: &mut [f64]) {
        let c = nu_tilde;
        for dir in 0..3 {
            let n = g.n[dir];
            let sdir = g.stride[dir];
            g.line_starts(dir).for_each(|base| {
                for gh in 1..=PAD {
                    c[base + (PAD - gh) * sdir] = match g.side[dir][0] {
                        Side::Symmetry => c[base + (PAD + gh - 1).min(PAD + n - 1) * sdir],
                        Side::FarField => self.nu_inf,
                    };
                }
                for gi in PAD + n..g.dim[dir] {
                    let mirror = (2 * (PAD + n) - 1).saturating_sub(gi).max(PAD);
                    c[base + gi * sdir] = match g.side[dir][1] {
                        Side::Symmetry => c[base + mirror * sdir],
                        Side::FarField => self.nu_inf,
                    };
                }
            });
        }
    }

    /// One step Δt of `nu_tilde` from the velocity `u` (ghosts filled) in the frame `frame`;
    /// the wall cells then take κ u_τ d from the wall model's current τ_w (its columns and
    /// their profiles); ghosts refilled. `next` (the size of `nu_tilde`) is scratch: ν̃ⁿ⁺¹ is
    /// formed there and the two are swapped.
    #[allow(clippy::too_many_arguments)]
    pub fn advance(
        &self,
        g: &Grid,
        mask: &Mask,
        u: &[Vec<f64>; 3],
        frame: &Frame,
        dt: f64,
        wall_model: Option<(&WallModel, &Profiles)>,
        nu_tilde: &mut Vec<f64>,
        next: &mut Vec<f64>,
    ) {
        let plane = g.stride[2];
        {
            let c = RateInputs {
                g,
                mask,
                u,
                nt: nu_tilde,
                dist: &self.distance,
                nu: self.nu,
                frame,
            };
            par::for_planes(next, plane, g.cell_range(2), |kp, out| {
                advance_plane(&c, dt, kp, out)
            });
        }
        std::mem::swap(nu_tilde, next);
        if let Some((wm, profiles)) = wall_model {
            for wc in &self.wall_cells {
                // τ_w vector: per component the mean of this cell's columns of it.
                let (mut tau, mut count) = ([0.0; 3], [0usize; 3]);
                for &c in &self.columns[wc.first..wc.first + wc.count] {
                    let comp = wm.columns[c].comp;
                    tau[comp] += wm.stress(profiles, c);
                    count[comp] += 1;
                }
                let mut t2 = 0.0;
                for d in 0..3 {
                    if count[d] > 0 {
                        let m = tau[d] / count[d] as f64;
                        t2 += m * m;
                    }
                }
                let u_tau = t2.sqrt().sqrt();
                nu_tilde[wc.cell] = KAPPA * u_tau * self.distance[wc.cell];
            }
        }
        self.fill_ghosts(g, nu_tilde);
    }
}

/// What the explicit rate of a cell reads: the grid, the mask, the velocity, ν̃ⁿ, the wall
/// distance, ν and the frame.
struct RateInputs<'a> {
    g: &'a Grid,
    mask: &'a Mask,
    u: &'a [Vec<f64>; 3],
    nt: &'a [f64],
    dist: &'a [f64],
    nu: f64,
    frame: &'a Frame,
}

/// Cells per run of the row loops: an x-row is taken in runs of at most this many cells,
/// whose partial sums live in stack buffers (8 × 1 KiB, in L1), so that the step allocates
/// nothing whatever the row length.
const RUN: usize = 128;

avx2_or_baseline! {
    /// ν̃ⁿ⁺¹ of padded plane `kp` into `out` (that plane of `next`), compiled for AVX2 where the
    /// CPU has it (the same IEEE operations on 4 lanes instead of SSE2's 2, no FMA: the same
    /// bits), else for the baseline target.
    fn advance_plane(c: &RateInputs, dt: f64, kp: usize, out: &mut [f64]) => advance_rows
}

/// One x-row run: `m` cells from padded index `start`, the first at padded `p`.
#[derive(Clone, Copy)]
struct Run {
    start: usize,
    p: [usize; 3],
    m: usize,
}

impl Run {
    /// The run's values of `v` shifted by `o` (a stencil neighbour), as one slice: the loops
    /// over it need no bounds checks.
    #[inline(always)]
    fn of<'a>(&self, v: &'a [f64], o: isize) -> &'a [f64] {
        crate::grid::row_slice(v, self.start, o, self.m)
    }

    /// The 1-D table `tab` of direction `t` at padded index p_t + `off` for cell i of the
    /// run ([`along_row`]).
    #[inline(always)]
    fn table<'a>(
        &self,
        tab: &'a [Vec<f64>; 3],
        t: usize,
        off: isize,
    ) -> impl Fn(usize) -> f64 + 'a {
        along_row(tab, t, self.p, off, self.m)
    }
}

/// The partial sums of one run, per cell: convection, diffusion, the c_b2 sum of squared
/// face gradients, and |∇×u|².
struct Sums {
    conv: [f64; RUN],
    diff: [f64; RUN],
    grad2: [f64; RUN],
    w2: [f64; RUN],
}

/// The source terms' parts of one run, per cell: the transport rate, S̃, f_w's g and the
/// ratio under its sixth root (then the root itself).
struct Parts {
    transport: [f64; RUN],
    s_tilde: [f64; RUN],
    g: [f64; RUN],
    root: [f64; RUN],
}

/// The cell loop of [`SpalartAllmaras::advance`] over plane `kp`, row by row (x-rows, in runs
/// of at most [`RUN`] cells).
///
/// Row-wise so that it vectorises: every stencil neighbour is a slice of the run, the
/// metric comes from the 1-D tables (only x varies along a row), and the face terms the
/// per-cell form skips (β = 0, a neighbour without fluid, outflow) are formed and then
/// replaced by +0.0 with a select instead of a branch. That is exactly equivalent: each sum
/// starts at +0.0 and so is never −0.0 (x + y is −0.0 only when both are), and s + (+0.0) = s
/// for every other s, inf and NaN included; a select (not a multiply by 0) also keeps the
/// discarded term's own inf or NaN out. Every other value is formed by the same IEEE
/// operations in the same order as in the per-cell form, so ν̃ⁿ⁺¹ is bit-identical to it
/// (unit test). Cells without fluid are formed too and then set to 0 as before; the one call
/// that does not vectorise, libm's pow in f_w, is made only at the cells with fluid, as
/// before.
#[inline(always)]
fn advance_rows(c: &RateInputs, dt: f64, kp: usize, out: &mut [f64]) {
    let g = c.g;
    let base = kp * g.stride[2];
    let (lo, hi) = (PAD, PAD + g.n[0]);
    let mut sums = Sums {
        conv: [0.0; RUN],
        diff: [0.0; RUN],
        grad2: [0.0; RUN],
        w2: [0.0; RUN],
    };
    let mut parts = Parts {
        transport: [0.0; RUN],
        s_tilde: [0.0; RUN],
        g: [0.0; RUN],
        root: [0.0; RUN],
    };
    for (jp, row) in g.cell_rows(kp) {
        let mut ip = lo;
        while ip < hi {
            let run = Run {
                start: row + (ip - lo),
                p: [ip, jp, kp],
                m: (hi - ip).min(RUN),
            };
            run_sums(c, &run, &mut sums);
            run_parts(c, &run, &sums, &mut parts);
            let vf = run.of(&c.mask.volume_fraction, 0);
            // f_w's sixth root only where the cell has fluid (the others are set to 0 below).
            for (r, &v) in parts.root[..run.m].iter_mut().zip(vf) {
                if v > 0.0 {
                    *r = r.powf(1.0 / 6.0);
                }
            }
            run_update(c, &run, dt, &parts, &mut out[run.start - base..][..run.m]);
            ip += run.m;
        }
    }
}

/// The face sums and |∇×u|² of the run's cells.
#[inline(always)]
fn run_sums(c: &RateInputs, run: &Run, s: &mut Sums) {
    let m = run.m;
    let (conv, diff, grad2) = (&mut s.conv[..m], &mut s.diff[..m], &mut s.grad2[..m]);
    conv.fill(0.0);
    diff.fill(0.0);
    grad2.fill(0.0);
    face_sums::<0>(c, run, conv, diff, grad2);
    face_sums::<1>(c, run, conv, diff, grad2);
    face_sums::<2>(c, run, conv, diff, grad2);
    let w2 = &mut s.w2[..m];
    w2.fill(0.0);
    vorticity_squared::<0>(c.g, c.u, run, w2);
    vorticity_squared::<1>(c.g, c.u, run, w2);
    vorticity_squared::<2>(c.g, c.u, run, w2);
}

/// Adds the two faces along `D` of each cell of the run to the convection, diffusion and
/// c_b2 sums (low face first, as in the per-cell form).
#[inline(always)]
fn face_sums<const D: usize>(
    c: &RateInputs,
    run: &Run,
    conv: &mut [f64],
    diff: &mut [f64],
    grad2: &mut [f64],
) {
    let (g, m, nu) = (c.g, run.m, c.nu);
    let s = g.stride[D] as isize;
    let n0 = run.of(c.nt, 0);
    let (nt_lo, nt_hi) = (run.of(c.nt, -s), run.of(c.nt, s));
    let vf = &c.mask.volume_fraction;
    let (vf_lo, vf_hi) = (run.of(vf, -s), run.of(vf, s));
    let beta = &c.mask.beta[D];
    let (beta_lo, beta_hi) = (run.of(beta, 0), run.of(beta, s));
    let (u_lo, u_hi) = (run.of(&c.u[D], 0), run.of(&c.u[D], s));
    let width = run.table(&g.width, D, 0);
    let (link_lo, link_hi) = (run.table(&g.link, D, 0), run.table(&g.link, D, 1));
    // w_D at the low face's centre (x_D on the edge, the others at the centre). w_D does not
    // depend on x_D, so it is also the high face's, to the bit.
    let at_face = |t: usize| if t == D { &g.edge } else { &g.centre };
    let x = run.table(at_face(0), 0, 0);
    let (y, z) = (at_face(1)[1][run.p[1]], at_face(2)[2][run.p[2]]);
    let terms = |i: usize, beta: f64, vf_nb: f64, a: f64, n_nb: f64, link: f64| {
        face_terms(nu, n0[i], width(i), beta, vf_nb, a, n_nb, link)
    };
    for i in 0..m {
        let w = c.frame.w(D, [x(i), y, z]);
        // Inflow velocities: a > 0 into the cell through the low face, a < 0 through the high
        // one (the per-cell form's ±1.0 · (u − w): the same bits but for a NaN's sign, and a
        // NaN only meets `a > 0`, false either way).
        let (a_lo, a_hi) = (u_lo[i] - w, -(u_hi[i] - w));
        let lo = terms(i, beta_lo[i], vf_lo[i], a_lo, nt_lo[i], link_lo(i));
        let hi = terms(i, beta_hi[i], vf_hi[i], a_hi, nt_hi[i], link_hi(i));
        conv[i] += lo.0;
        diff[i] += lo.1;
        grad2[i] += lo.2;
        conv[i] += hi.0;
        diff[i] += hi.1;
        grad2[i] += hi.2;
    }
}

/// One face's convection, diffusion and c_b2 terms for a cell with ν̃ `n0` and width `w`
/// along the face normal: neighbour ν̃ `n_nb` across the link of length `link`, aperture
/// `beta`, neighbour fluid fraction `vf_nb`, inflow transport velocity `a` (> 0 into the
/// cell). +0.0 for a face without flux (β = 0 or no fluid beyond it) and the convection of an
/// outflow face ([`advance_rows`]: the per-cell form skips them).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn face_terms(
    nu: f64,
    n0: f64,
    w: f64,
    beta: f64,
    vf_nb: f64,
    a: f64,
    n_nb: f64,
    link: f64,
) -> (f64, f64, f64) {
    // `&`, not `&&`: both sides are formed, no branch.
    let open = (vf_nb > 0.0) & (beta != 0.0);
    let dn = n_nb - n0;
    let conv = beta * a * dn / w;
    let grad = dn / link;
    let diff = beta * (nu + 0.5 * (n0 + n_nb)) * grad / w;
    let grad2 = 0.5 * beta * grad * grad;
    (
        if open & (a > 0.0) { conv } else { 0.0 },
        if open { diff } else { 0.0 },
        if open { grad2 } else { 0.0 },
    )
}

/// Adds (ω_D)² at the run's cell centres to `w2`, ω_D the mean of the four D-e edges
/// around the centre, e = D + 1 (the per-cell form's [`vorticity`], one component).
#[inline(always)]
fn vorticity_squared<const D: usize>(g: &Grid, u: &[Vec<f64>; 3], run: &Run, w2: &mut [f64]) {
    let (start, p, m) = (run.start, run.p, run.m);
    let e00 = edge_stencil::<D>(g, u, start, p, m, 0, 0);
    let e10 = edge_stencil::<D>(g, u, start, p, m, 1, 0);
    let e01 = edge_stencil::<D>(g, u, start, p, m, 0, 1);
    let e11 = edge_stencil::<D>(g, u, start, p, m, 1, 1);
    for i in 0..m {
        let mut om = 0.0;
        for (dud_de, due_dd) in [e00.at(i), e10.at(i), e01.at(i), e11.at(i)] {
            om += 0.25 * (due_dd - dud_de);
        }
        w2[i] += om * om;
    }
}

/// The transport rate conv + (diff + c_b2 grad2)/σ, and S̃, g and the ratio under f_w's root
/// ([`sources_before_root`]; the ratio goes to `root`, taken there in place) of the run's
/// cells.
#[inline(always)]
fn run_parts(c: &RateInputs, run: &Run, s: &Sums, p: &mut Parts) {
    let m = run.m;
    let (n0, dist) = (run.of(c.nt, 0), run.of(c.dist, 0));
    let (conv, diff, grad2, w2) = (&s.conv[..m], &s.diff[..m], &s.grad2[..m], &s.w2[..m]);
    let (transport, s_tilde) = (&mut p.transport[..m], &mut p.s_tilde[..m]);
    let (g, root) = (&mut p.g[..m], &mut p.root[..m]);
    for i in 0..m {
        transport[i] = conv[i] + (diff[i] + C_B2 * grad2[i]) / SIGMA;
        (s_tilde[i], g[i], root[i]) = sources_before_root(c.nu, n0[i], w2[i].sqrt(), dist[i]);
    }
}

/// ν̃ⁿ⁺¹ = max(ν̃ⁿ + Δt (transport + production), 0)/(1 + Δt·destruction coefficient) at the
/// run's cells with fluid, 0 at the others.
#[inline(always)]
fn run_update(c: &RateInputs, run: &Run, dt: f64, p: &Parts, out: &mut [f64]) {
    let m = run.m;
    let (n0, dist) = (run.of(c.nt, 0), run.of(c.dist, 0));
    let vf = run.of(&c.mask.volume_fraction, 0);
    let (transport, s_tilde) = (&p.transport[..m], &p.s_tilde[..m]);
    let (g, root) = (&p.g[..m], &p.root[..m]);
    for i in 0..m {
        let (prod, dcoef) = sources_after_root(n0[i], dist[i], s_tilde[i], g[i], root[i]);
        let explicit = transport[i] + prod;
        let next = (n0[i] + dt * explicit).max(0.0) / (1.0 + dt * dcoef);
        out[i] = if vf[i] > 0.0 { next } else { 0.0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::{face_centre, NoBody};

    /// The per-cell form the row loops replaced (the reference they must reproduce bit for
    /// bit): the explicit rate (convection + diffusion + c_b2 term + production) and the
    /// destruction coefficient c_w1 f_w ν̃/d² of cell `idx` (padded `p`, with fluid), each face
    /// skipped by a branch where it carries nothing.
    #[allow(clippy::too_many_arguments)]
    fn rate(
        g: &Grid,
        mask: &Mask,
        u: &[Vec<f64>; 3],
        nt: &[f64],
        dist: &[f64],
        nu: f64,
        frame: &Frame,
        idx: usize,
        p: [usize; 3],
    ) -> (f64, f64) {
        let n0 = nt[idx];
        let (mut conv, mut diff, mut grad2) = (0.0, 0.0, 0.0);
        for d in 0..3 {
            let s = g.stride[d];
            let w = g.width[d][p[d]];
            // Low face (index idx, inflow for a > 0) and high face (idx + s, inflow for a < 0).
            for (face, nb, link, inflow_sign) in [
                (idx, idx - s, g.link[d][p[d]], 1.0),
                (idx + s, idx + s, g.link[d][p[d] + 1], -1.0),
            ] {
                let beta = if mask.volume_fraction[nb] > 0.0 {
                    mask.beta[d][face]
                } else {
                    0.0
                };
                if beta == 0.0 {
                    continue;
                }
                let mut pf = p;
                pf[d] = if face == idx { p[d] } else { p[d] + 1 };
                let a = inflow_sign * (u[d][face] - frame.w(d, face_centre(g, d, pf)));
                let dn = nt[nb] - n0;
                if a > 0.0 {
                    conv += beta * a * dn / w;
                }
                let grad = dn / link;
                diff += beta * (nu + 0.5 * (n0 + nt[nb])) * grad / w;
                grad2 += 0.5 * beta * grad * grad;
            }
        }
        let (prod, dcoef) = sources_per_cell(nu, n0, vorticity(g, u, idx, p), dist[idx]);
        (conv + (diff + C_B2 * grad2) / SIGMA + prod, dcoef)
    }

    /// [`sources`] as it was written before its split around f_w's root (the reference of
    /// [`rate`]).
    fn sources_per_cell(nu: f64, nt: f64, vorticity: f64, d: f64) -> (f64, f64) {
        let chi = nt / nu;
        let fv2 = 1.0 - chi / (1.0 + chi * f_v1(chi));
        let kd2 = KAPPA * KAPPA * d * d;
        let s_bar = nt * fv2 / kd2;
        let s = vorticity;
        let s_tilde = if s_bar >= -C_V2 * s {
            s + s_bar
        } else {
            s + s * (C_V2 * C_V2 * s + C_V3 * s_bar) / ((C_V3 - 2.0 * C_V2) * s - s_bar)
        };
        let r = nt / (s_tilde * kd2);
        let r = if r < R_MAX { r } else { R_MAX };
        let f_w = |r: f64| {
            let g = r + C_W2 * (r.powi(6) - r);
            let c6 = C_W3.powi(6);
            g * ((1.0 + c6) / (g.powi(6) + c6)).powf(1.0 / 6.0)
        };
        (C_B1 * s_tilde * nt, C_W1 * f_w(r) * nt / (d * d))
    }

    /// The per-cell loop of [`SpalartAllmaras::advance`] that the row loops replaced, over
    /// plane `kp` of `next` (reference).
    #[allow(clippy::too_many_arguments)]
    fn advance_plane_per_cell(
        g: &Grid,
        mask: &Mask,
        u: &[Vec<f64>; 3],
        nt: &[f64],
        dist: &[f64],
        nu: f64,
        frame: &Frame,
        dt: f64,
        kp: usize,
        out: &mut [f64],
    ) {
        let base = kp * g.stride[2];
        for jp in g.cell_range(1) {
            for ip in g.cell_range(0) {
                let idx = g.at(ip, jp, kp);
                out[idx - base] = if mask.volume_fraction[idx] > 0.0 {
                    let (explicit, dcoef) =
                        rate(g, mask, u, nt, dist, nu, frame, idx, [ip, jp, kp]);
                    (nt[idx] + dt * explicit).max(0.0) / (1.0 + dt * dcoef)
                } else {
                    0.0
                };
            }
        }
    }

    #[test]
    fn model_functions_take_their_defining_values() {
        // f_w(1) = 1 exactly in exact arithmetic (the log-layer calibration).
        assert!((f_w(1.0) - 1.0).abs() < 1e-15);
        // f_v1(c_v1) = 1/2 by construction.
        assert!((f_v1(C_V1) - 0.5).abs() < 1e-15);
        // The S̃ limiter is continuous at S̄ = −c_v2 S (value 0.3 S either side).
        let (nu, s, d) = (1e-6, 0.2, 0.01);
        // ν̃ with S̄ = ν̃ f_v2/(κ²d²) just either side of −0.7 S: f_v2 < 0 for χ ≈ 1–10
        // (S̄ = +1.7e-4 at χ = 1, −0.26 at χ = 3).
        let mut lo = 1e-6;
        let mut hi = 3e-6;
        let sbar = |nt: f64| {
            let chi = nt / nu;
            nt * (1.0 - chi / (1.0 + chi * f_v1(chi))) / (KAPPA * KAPPA * d * d)
        };
        // Bisect for S̄(ν̃) = −0.7 S on a branch where S̄ decreases.
        assert!(sbar(lo) > -C_V2 * s && sbar(hi) < -C_V2 * s);
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if sbar(m) > -C_V2 * s {
                lo = m;
            } else {
                hi = m;
            }
        }
        let (pl, _) = sources(nu, lo, s, d);
        let (ph, _) = sources(nu, hi, s, d);
        assert!((pl / (C_B1 * lo) - 0.3 * s).abs() < 1e-9);
        assert!((ph / (C_B1 * hi) - 0.3 * s).abs() < 1e-9);
    }

    /// A plane wall y = 0 for the wall distance.
    struct PlaneWall;
    impl Geometry for PlaneWall {
        fn distance(&self, x: [f64; 3]) -> f64 {
            x[1]
        }
        fn face_fraction(&self, c: [f64; 3], _: usize, _: [f64; 2]) -> (f64, [f64; 3]) {
            (1.0, c)
        }
        fn cell_fraction(&self, _: [f64; 3], _: [f64; 3]) -> f64 {
            1.0
        }
    }

    fn uniform_edges(n: usize, lo: f64, h: f64) -> Vec<f64> {
        (0..=n).map(|i| lo + i as f64 * h).collect()
    }

    /// Residual of the discrete SA operator (transport + production − destruction) over the
    /// production at height y_c, on the log-layer profile u = (u_τ/κ) ln(y/y0), ν̃ = κ u_τ y,
    /// cells of size h.
    fn log_layer_residual(h: f64, y_c: f64) -> f64 {
        let (u_tau, y0, nu) = (0.05, 1e-5, 1e-10);
        // Three cells along x and z, enough along y to hold the stencil around y_c.
        let ny = 7;
        let j_c = 3;
        let y_lo = y_c - (j_c as f64 + 0.5) * h;
        let g = Grid::from_edges(
            [
                uniform_edges(3, 0.0, h),
                uniform_edges(ny, y_lo, h),
                uniform_edges(3, 0.0, h),
            ],
            [[Side::FarField; 2]; 3],
        );
        let mask = Mask::new(&g, &NoBody, [0.0; 3], false).unwrap();
        let sa = SpalartAllmaras::new(&g, &PlaneWall, nu);
        // u_x on the x-faces at the cell-centre heights (ghost rows included).
        let mut u: [Vec<f64>; 3] = [vec![0.0; g.len], vec![0.0; g.len], vec![0.0; g.len]];
        let mut nt = vec![0.0; g.len];
        for ([_, jp, _], idx) in g.points([0; 3], g.dim) {
            let y = g.centre[1][jp];
            u[0][idx] = u_tau / KAPPA * (y / y0).ln();
            nt[idx] = KAPPA * u_tau * y;
        }
        let frame = Frame {
            v: [0.0; 6],
            pivot: [0.0; 3],
        };
        let p = [PAD + 1, PAD + j_c, PAD + 1];
        let idx = g.at(p[0], p[1], p[2]);
        let (explicit, dcoef) = rate(&g, &mask, &u, &nt, &sa.distance, nu, &frame, idx, p);
        let (prod, _) = sources(nu, nt[idx], vorticity(&g, &u, idx, p), sa.distance[idx]);
        (explicit - dcoef * nt[idx]) / prod
    }

    /// (a) The log layer is an exact steady solution of SA (1994: c_w1 is defined so that
    /// production + diffusion + c_b2 term = destruction at f_w(r = 1) = 1; here χ ≈ 10⁶, so
    /// f_v2 ≈ 1/χ and r = 1/(1 + f_v2) depart from the ideal by 10⁻⁶). The discrete diffusion
    /// is exact on a linear ν̃ (face fluxes of a linear function with its face mean, and the
    /// squared face gradients), so the whole residual comes from the vorticity: the mean of
    /// the two edge differences of ln y is (1/y)(1 + ε), ε = h²/(3y²) + O(h⁴). A relative error
    /// ε in S moves production by ε P and, through r = ν̃/(S̃κ²d²), destruction by
    /// −ε c_w1 κ² u_τ² f_w'(1), f_w'(1) = (1 + 5c_w2)(1 − 1/(1 + c_w3⁶)), so
    /// residual/P = ε (1 + c_w1 κ² f_w'(1)/c_b1) ≈ 10.9 ε: 5.7 % at h/y = 1/8. The test asks
    /// for that leading term within 5 % at h/y = 1/8 and 1/16 (the O(h⁴) remainder is
    /// (h/y)²-small against it: 4 % at h/y = 1/4) and for order 2 ± 0.1 between them.
    #[test]
    fn log_layer_balances_at_second_order() {
        let y_c = 0.1;
        let r: Vec<f64> = [4.0, 8.0, 16.0]
            .iter()
            .map(|m| log_layer_residual(y_c / m, y_c))
            .collect();
        eprintln!("log-layer residual / production at h/y = 1/4, 1/8, 1/16: {r:?}");
        let fw1 = (1.0 + 5.0 * C_W2) * (1.0 - 1.0 / (1.0 + C_W3.powi(6)));
        let k = 1.0 + C_W1 * KAPPA * KAPPA * fw1 / C_B1;
        for (m, ri) in [(8.0, r[1]), (16.0, r[2])] {
            let predicted = k / (3.0 * m * m);
            assert!(
                (ri / predicted - 1.0).abs() < 0.05,
                "h/y = 1/{m}: {ri} vs {predicted}"
            );
        }
        let order = (r[1] / r[2]).abs().log2();
        assert!((order - 2.0).abs() < 0.1, "order {order}, {r:?}");
    }

    /// (b) Free-stream preservation: a uniform ν̃ = ν̃_∞ in a uniform absolute stream, seen
    /// from a translating and rotating frame (u − w varies from face to face, and the far
    /// field is at once inflow and outflow) on a stretched grid with a mirror plane, stays
    /// ν̃_∞ to the bit. S = 0 (uniform u), d = ∞ (no body), every neighbour difference is 0.
    #[test]
    fn uniform_free_stream_stays_uniform() {
        let edges = crate::test_support::stretched_edges;
        let mut side = [[Side::FarField; 2]; 3];
        side[1][0] = Side::Symmetry;
        let g = Grid::from_edges(
            [
                edges(9, -0.4, 1.07),
                edges(7, 0.0, 1.1),
                edges(6, -0.3, 1.0),
            ],
            side,
        );
        let mask = Mask::new(&g, &NoBody, [0.0; 3], false).unwrap();
        let nu = 1e-6;
        let sa = SpalartAllmaras::new(&g, &NoBody, nu);
        let mut nu_tilde = sa.initial_nu_tilde(&g, &mask);
        let mut next = nu_tilde.clone();
        let u: [Vec<f64>; 3] = [vec![0.8; g.len], vec![0.0; g.len], vec![-0.3; g.len]];
        let frame = Frame {
            v: [1.0, 0.0, 0.2, 0.0, 0.3, 0.0],
            pivot: [0.05, 0.0, 0.0],
        };
        for _ in 0..5 {
            sa.advance(&g, &mask, &u, &frame, 0.01, None, &mut nu_tilde, &mut next);
        }
        for (p, idx) in g.cell_points() {
            let v = nu_tilde[idx];
            assert_eq!(v.to_bits(), (3.0 * nu).to_bits(), "{p:?}");
        }
    }

    /// Row loops of `advance` = per-cell form, bit for bit, in the AVX2 build that `advance`
    /// takes where the CPU has it and in the baseline build: a stretched grid (x-rows of 140
    /// cells, longer than one run) cut by a sphere (cut cells, 0 < β < 1, cells without
    /// fluid), a mirror plane, random ν̃ ≥ 0 with exact zeros, a random velocity at two scales
    /// (S̃'s limiter and r's cap both taken), a translating and rotating frame.
    #[test]
    fn row_loops_are_bit_identical_to_per_cell_form() {
        let edges = crate::test_support::stretched_edges;
        let mut side = [[Side::FarField; 2]; 3];
        side[1][0] = Side::Symmetry;
        let g = Grid::from_edges(
            [
                edges(140, -0.4, 1.01),
                edges(7, 0.0, 1.1),
                edges(6, -0.3, 1.0),
            ],
            side,
        );
        let body = crate::Shape::Sphere { radius: 0.25 };
        let pivot = [0.02, 0.0, -0.01];
        let mask = Mask::new(&g, &body, pivot, false).unwrap();
        let cells: Vec<usize> = g.cell_points().map(|(_, idx)| idx).collect();
        let vf = |idx: &&usize| mask.volume_fraction[**idx];
        assert!(
            cells.iter().filter(|i| vf(i) == 0.0).count() > 0,
            "no solid cell"
        );
        assert!(cells.iter().filter(|i| vf(i) > 0.0 && vf(i) < 1.0).count() > 0);
        let cut_face = |b: &f64| *b > 0.0 && *b < 1.0;
        assert!(
            (0..3).all(|d| mask.beta[d].iter().any(cut_face)),
            "no cut face"
        );
        let nu = 1e-5;
        let sa = SpalartAllmaras::new(&g, &body, nu);
        let mut seed = 2024u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        // ν̃ up to χ = 30 (f_v2 < 0 for χ ≈ 1–10: S̄ < 0), a tenth of the cells exactly 0.
        let nt: Vec<f64> = (0..g.len)
            .map(|_| if rnd() < 0.1 { 0.0 } else { 30.0 * nu * rnd() })
            .collect();
        let frame = Frame {
            v: [0.3, -0.1, 0.05, 0.2, -0.7, 0.4],
            pivot,
        };
        let (dt, plane) = (0.01, g.stride[2]);
        let (mut limited, mut capped) = (0, 0);
        for scale in [1.0, 1e-3] {
            let u: [Vec<f64>; 3] =
                [0, 1, 2].map(|_| (0..g.len).map(|_| scale * (rnd() - 0.5)).collect());
            for (p, idx) in g.cell_points() {
                if mask.volume_fraction[idx] > 0.0 {
                    let (s, d) = (vorticity(&g, &u, idx, p), sa.distance[idx]);
                    let (s_tilde, _, _) = sources_before_root(nu, nt[idx], s, d);
                    let chi = nt[idx] / nu;
                    let kd2 = KAPPA * KAPPA * d * d;
                    let s_bar = nt[idx] * (1.0 - chi / (1.0 + chi * f_v1(chi))) / kd2;
                    limited += usize::from(s_bar < -C_V2 * s);
                    capped += usize::from(nt[idx] / (s_tilde * kd2) >= R_MAX);
                }
            }
            let c = RateInputs {
                g: &g,
                mask: &mask,
                u: &u,
                nt: &nt,
                dist: &sa.distance,
                nu,
                frame: &frame,
            };
            for kp in g.cell_range(2) {
                let start: Vec<f64> = (0..plane).map(|_| rnd()).collect();
                let (mut row, mut base_row, mut cell) = (start.clone(), start.clone(), start);
                advance_plane(&c, dt, kp, &mut row);
                advance_rows(&c, dt, kp, &mut base_row);
                advance_plane_per_cell(
                    &g,
                    &mask,
                    &u,
                    &nt,
                    &sa.distance,
                    nu,
                    &frame,
                    dt,
                    kp,
                    &mut cell,
                );
                for (i, ((a, b), r)) in row.iter().zip(&base_row).zip(&cell).enumerate() {
                    assert_eq!(
                        a.to_bits(),
                        r.to_bits(),
                        "plane {kp}, cell {i}, scale {scale}"
                    );
                    assert_eq!(
                        b.to_bits(),
                        r.to_bits(),
                        "plane {kp}, cell {i}, scale {scale}"
                    );
                }
            }
        }
        assert!(limited > 0 && capped > 0, "limiter {limited}, cap {capped}");
    }
}
