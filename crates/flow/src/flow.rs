//! The solver's data and the momentum predictor.
//!
//! Unknowns: the absolute fluid velocity in body-frame components on the faces (u_d on the
//! d-faces), the pressure on the cells. One step (team brief):
//!
//! ```text
//! u* = u^n + Δt·[(1 + r/2) R^n − (r/2) R^{n−1}],  r = Δt/Δt_prev   (AB2; Euler on the first step)
//! R  = −∇·((u−w)u) − Ω×u + ∇·(2(ν+ν_t)S(u))
//! ```
//!
//! followed by the projection (projection.rs). Under no-slip the stencil links that reach into
//! the body are replaced by the wall at its true distance (wall links of mask.rs), treated
//! point-implicitly so that a wall close to a node costs no stability.
//!
//! The data fall in three parts, by lifetime: [`Setup`] is built once from the case and never
//! changed by a step; [`State`] is what a step advances, all of it and nothing else is
//! checkpointed; [`Workspace`] holds arrays a step overwrites before it reads them.

use crate::convection::{self, Frame};
use crate::diffusion;
use crate::ghost::SlipGhosts;
use crate::grid::{Grid, Side, PAD};
use crate::mask::{rigid_velocity, Mask};
use crate::par;
use crate::poisson::Poisson;
use crate::simd::avx2_or_baseline;
use crate::spalart_allmaras::SpalartAllmaras;
use crate::wallmodel::{Profiles, WallModel};
use crate::BodyState;

/// What is built once from the case: the grid, the mask, the constants, the Poisson operator
/// and its multigrid hierarchy, the slip-wall ghost stencils, the wall-model columns and the
/// Spalart–Allmaras wall distance. A step reads it and never changes it (the Poisson solver's
/// own scratch vectors and the unit pressures, built on first use, aside), so it is not
/// checkpointed: a resumed run rebuilds it from the case, deterministically, to the bit.
pub(crate) struct Setup {
    pub grid: Grid,
    pub mask: Mask,
    pub pivot: [f64; 3],
    pub rho: f64,
    pub nu: f64,
    /// Smagorinsky constant, `None` for laminar flow and Spalart–Allmaras.
    pub cs: Option<f64>,
    /// No-slip (wall links carry the wall stress) or free-slip (they carry none).
    pub no_slip: bool,
    /// Slip-wall ghost values for the convective stencils (free slip and the wall model;
    /// ghost.rs), None under no-slip.
    pub slip_ghosts: Option<SlipGhosts>,
    /// Wall-model columns (`Wall::Model`), None otherwise; their profiles are in the state.
    pub wall_model: Option<WallModel>,
    /// Spalart–Allmaras set-up (`Turbulence::SpalartAllmaras`), None otherwise; ν̃ is in the
    /// state.
    pub sa: Option<SpalartAllmaras>,
    /// The pressure Poisson operator D_β G and its multigrid hierarchy.
    pub poisson: Poisson,
    /// L⁻¹ g_j per DOF, computed when first needed (free DOFs and added mass only): derived
    /// from the grid and mask alone.
    pub unit_p: [Option<Vec<f64>>; 6],
    /// Whole-body factor per force component under the mirror planes (0: cancels).
    pub sym_factor: [f64; 6],
}

/// What a step advances: everything the next step reads that the set-up does not give, and
/// nothing it could rebuild. The checkpoint writes and reads this struct as a whole
/// (checkpoint.rs), so a run resumed from it continues bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct State {
    /// Velocity u^n per component, padded layout.
    pub u: [Vec<f64>; 3],
    /// R^{n−1}, the AB2 history.
    pub rhs_prev: [Vec<f64>; 3],
    /// Pressure at the cells, Poisson (unpadded) layout: the solver writes it, warm-started
    /// from the last step's, and the projection reads it in place.
    pub p: Vec<f64>,
    /// p_0 of the last free step (the pressure with the free velocities set to zero): the
    /// warm start of the next free step's solve.
    pub p_solve: Vec<f64>,
    /// Wall-model column profiles at t^n and t^{n−1} (`Wall::Model`), None otherwise.
    pub wall: Option<Profiles>,
    /// Spalart–Allmaras ν̃ at the cells (padded, ghosts filled), None without it.
    pub nu_tilde: Option<Vec<f64>>,
    /// Smagorinsky's ν_t at the cells (padded, ghosts filled), formed from u^n by the last
    /// predictor; None without Smagorinsky. The next step forms its own, but `cfl_dt`'s
    /// viscous limit reads this one between steps, so a resumed run needs it to choose the
    /// same Δt (under Spalart–Allmaras ν_t is derived from ν̃ and is not state).
    pub nu_t_les: Option<Vec<f64>>,
    pub body: BodyState,
    /// Simulated time [s].
    pub time: f64,
    pub steps: u64,
    /// The last step's Δt (None before the first: it takes Euler).
    pub dt_prev: Option<f64>,
    /// Fluid force and moment of the last step (whole body), and its pressure part.
    pub force: [f64; 6],
    pub force_pressure: [f64; 6],
}

/// The checkpointed arrays of a [`State`] in their file order, as shared (`&`) or mutable
/// (`&mut`) references: one list for the writer and the reader, so that an array cannot be
/// saved and not loaded, or the other way round. The order is format 5's (checkpoint.rs):
/// u, R^{n−1}, p, p_0, then the wall-model profiles (t^n, t^{n−1}; under `MixingLength`
/// followed by the first intervals' viscosities at t^n, t^{n−1}), then ν̃, then
/// Smagorinsky's ν_t.
macro_rules! state_arrays {
    ($state:expr, $($r:tt)+) => {{
        let s = $state;
        let [u0, u1, u2] = $($r)+ s.u;
        let [r0, r1, r2] = $($r)+ s.rhs_prev;
        let mut v = vec![u0, u1, u2, r0, r1, r2, $($r)+ s.p, $($r)+ s.p_solve];
        if let Some(w) = $($r)+ s.wall {
            v.push($($r)+ w.v);
            v.push($($r)+ w.v_prev);
            if !w.nu_first.is_empty() {
                v.push($($r)+ w.nu_first);
                v.push($($r)+ w.nu_first_prev);
            }
        }
        if let Some(nt) = $($r)+ s.nu_tilde {
            v.push(nt);
        }
        if let Some(nt) = $($r)+ s.nu_t_les {
            v.push(nt);
        }
        v
    }};
}

/// Number of scalars of [`State::scalars`].
pub(crate) const STATE_SCALARS: usize = 32;

impl State {
    /// The state at rest before the first step, sized for `setup`.
    pub fn new(setup: &Setup) -> Self {
        let z = || vec![0.0; setup.grid.len];
        let nc = setup.grid.cells();
        Self {
            u: [z(), z(), z()],
            rhs_prev: [z(), z(), z()],
            p: vec![0.0; nc],
            p_solve: vec![0.0; nc],
            wall: setup.wall_model.as_ref().map(WallModel::initial_profiles),
            nu_tilde: setup
                .sa
                .as_ref()
                .map(|sa| sa.initial_nu_tilde(&setup.grid, &setup.mask)),
            nu_t_les: setup.cs.map(|_| z()),
            body: BodyState::default(),
            time: 0.0,
            steps: 0,
            dt_prev: None,
            force: [0.0; 6],
            force_pressure: [0.0; 6],
        }
    }

    /// The arrays, in checkpoint order.
    pub fn arrays(&self) -> Vec<&Vec<f64>> {
        state_arrays!(self, &)
    }

    /// The arrays, in checkpoint order, to be filled.
    pub fn arrays_mut(&mut self) -> Vec<&mut Vec<f64>> {
        state_arrays!(self, &mut)
    }

    /// Which optional arrays the state holds: bit 0 the wall-model profiles, bit 1 ν̃, bit 2
    /// Smagorinsky's ν_t.
    pub fn flags(&self) -> u64 {
        u64::from(self.wall.is_some())
            | (u64::from(self.nu_tilde.is_some()) << 1)
            | (u64::from(self.nu_t_les.is_some()) << 2)
    }

    /// The scalars in checkpoint order: t, Δt_prev (NaN: none), q, v, a, force, pressure
    /// force. [`State::set_scalars`] is its inverse.
    pub fn scalars(&self) -> [f64; STATE_SCALARS] {
        let mut s = [0.0; STATE_SCALARS];
        s[0] = self.time;
        s[1] = self.dt_prev.unwrap_or(f64::NAN);
        s[2..8].copy_from_slice(&self.body.q);
        s[8..14].copy_from_slice(&self.body.v);
        s[14..20].copy_from_slice(&self.body.a);
        s[20..26].copy_from_slice(&self.force);
        s[26..32].copy_from_slice(&self.force_pressure);
        s
    }

    /// Set the scalars from [`State::scalars`]'s list.
    pub fn set_scalars(&mut self, s: &[f64; STATE_SCALARS]) {
        self.time = s[0];
        self.dt_prev = if s[1].is_nan() { None } else { Some(s[1]) };
        self.body.q.copy_from_slice(&s[2..8]);
        self.body.v.copy_from_slice(&s[8..14]);
        self.body.a.copy_from_slice(&s[14..20]);
        self.force.copy_from_slice(&s[20..26]);
        self.force_pressure.copy_from_slice(&s[26..32]);
    }
}

/// Scratch of a step: arrays it overwrites before it reads them, so that the step allocates
/// nothing; neither set-up nor state (not checkpointed, no meaning between steps). ν_t is
/// derived: from u^n in each predictor (Smagorinsky) or from ν̃ whenever ν̃ changes
/// (Spalart–Allmaras, also after a checkpoint load).
pub(crate) struct Workspace {
    /// Predicted velocity u*.
    pub ustar: [Vec<f64>; 3],
    /// R^n being formed (then swapped into the state's R^{n−1}).
    pub rhs: [Vec<f64>; 3],
    /// Spalart–Allmaras' eddy viscosity ν̃ f_v1 at the cells (padded; empty otherwise:
    /// Smagorinsky's is `State::nu_t_les`).
    pub nu_t: Vec<f64>,
    /// ν̃ⁿ⁺¹ being formed (Spalart–Allmaras; empty otherwise).
    pub nu_tilde_next: Vec<f64>,
    /// Load on the body of the last predictor's wall-model term (force, moment about the
    /// pivot; body axes; this grid's part, no symmetry factor).
    pub wall_load: [f64; 6],
    /// Poisson right-hand side.
    pub rhs_p: Vec<f64>,
    /// Per-plane partial maxima of the step's scans (`par::max_planes`).
    pub partials: Vec<(f64, usize)>,
}

impl Workspace {
    /// Sized for `setup`; ν_t = ν̃ f_v1 of `state` under Spalart–Allmaras.
    pub fn new(setup: &Setup, state: &State) -> Self {
        let g = &setup.grid;
        let z = || vec![0.0; g.len];
        let mut work = Self {
            ustar: [z(), z(), z()],
            rhs: [z(), z(), z()],
            nu_t: if setup.sa.is_some() { z() } else { Vec::new() },
            nu_tilde_next: state.nu_tilde.clone().unwrap_or_default(),
            wall_load: [0.0; 6],
            rhs_p: vec![0.0; g.cells()],
            partials: vec![(0.0, 0); g.dim[2]],
        };
        work.refresh_eddy_viscosity(setup, state);
        work
    }

    /// Under Spalart–Allmaras ν_t = ν̃ f_v1 from the state's ν̃ (nothing otherwise).
    pub fn refresh_eddy_viscosity(&mut self, setup: &Setup, state: &State) {
        if let (Some(sa), Some(nt)) = (&setup.sa, &state.nu_tilde) {
            sa.eddy_viscosity(nt, &mut self.nu_t);
        }
    }
}

/// Set the rigid faces of `field` to the rigid velocity v.
pub fn set_rigid(mask: &Mask, pivot: [f64; 3], v: &[f64; 6], field: &mut [Vec<f64>; 3]) {
    for d in 0..3 {
        for r in &mask.rigid[d] {
            field[d][r.padded] = rigid_velocity(v, r.x, pivot, d);
        }
    }
}

/// Fill the ghost layers of u (symmetry: mirror; far field: still fluid). Each grid line
/// along a direction is filled on its own: the order of the lines does not matter.
pub fn fill_ghosts(grid: &Grid, u: &mut [Vec<f64>; 3]) {
    for dir in 0..3 {
        let n = grid.n[dir];
        let sdir = grid.stride[dir];
        for comp in 0..3 {
            let field = &mut u[comp];
            let normal = comp == dir;
            grid.line_starts(dir).for_each(|base| {
                let at = |i: usize| base + i * sdir;
                for (s, side) in grid.side[dir].iter().enumerate() {
                    match (side, normal) {
                        (Side::Symmetry, true) => {
                            let f0 = if s == 0 { PAD } else { PAD + n };
                            field[at(f0)] = 0.0;
                            for g in 1..=PAD {
                                let (gi, ii) = if s == 0 {
                                    (f0 - g, f0 + g)
                                } else {
                                    (f0 + g, f0 - g)
                                };
                                field[at(gi)] = -field[at(ii)];
                            }
                        }
                        (Side::Symmetry, false) => {
                            if s == 0 {
                                for g in 1..=PAD {
                                    field[at(PAD - g)] = field[at((PAD + g - 1).min(PAD + n - 1))];
                                }
                            } else {
                                // Ghost cells n, n+1 and the spare slot n+2.
                                for g in 1..=PAD + 1 {
                                    let ii = (PAD + n).saturating_sub(g).max(PAD);
                                    field[at(PAD + n - 1 + g)] = field[at(ii)];
                                }
                            }
                        }
                        (Side::FarField, true) => {
                            for g in 1..=PAD {
                                let gi = if s == 0 { PAD - g } else { PAD + n + g };
                                field[at(gi)] = 0.0;
                            }
                        }
                        (Side::FarField, false) => {
                            if s == 0 {
                                for g in 1..=PAD {
                                    field[at(PAD - g)] = 0.0;
                                }
                            } else {
                                for gi in PAD + n..grid.dim[dir] {
                                    field[at(gi)] = 0.0;
                                }
                            }
                        }
                    }
                }
            });
        }
    }
}

/// Fill ghost cells of a cell field by copying the adjacent cell (eddy viscosity).
fn fill_cell_ghosts(grid: &Grid, c: &mut [f64]) {
    for dir in 0..3 {
        let n = grid.n[dir];
        let sdir = grid.stride[dir];
        grid.line_starts(dir).for_each(|base| {
            for g in 0..PAD {
                c[base + g * sdir] = c[base + PAD * sdir];
            }
            for gi in PAD + n..grid.dim[dir] {
                c[base + gi * sdir] = c[base + (PAD + n - 1) * sdir];
            }
        });
    }
}

/// Momentum predictor: u* (in `work.ustar`) from the state's u^n with AB2 (Euler on the
/// first step, `state.dt_prev = None`); R^n becomes the state's history. `frame` is the
/// grid's rigid motion at t^n; `v_wall` the body velocity the no-slip wall takes in the
/// implicit wall term. Writes the ghosts of u^n (and ν_t under Smagorinsky).
pub(crate) fn predict(
    setup: &Setup,
    state: &mut State,
    work: &mut Workspace,
    dt: f64,
    frame: &Frame,
    v_wall: &[f64; 6],
) {
    fill_ghosts(&setup.grid, &mut state.u);
    if let Some(gh) = &setup.slip_ghosts {
        gh.fill(&mut state.u, &frame.v, setup.pivot);
    }
    let g = &setup.grid;
    let plane = g.stride[2];
    if let (Some(cs), Some(nt)) = (setup.cs, &mut state.nu_t_les) {
        let u = &state.u;
        par::for_planes(nt, plane, PAD..PAD + g.n[2], |kp, out| {
            diffusion::smagorinsky(g, u, cs, kp, out)
        });
        fill_cell_ghosts(g, nt);
    }
    let nu_t = eddy_viscosity(&state.nu_t_les, &work.nu_t);
    let (c_new, c_old) = match state.dt_prev {
        Some(dtp) => {
            let r = dt / dtp;
            (1.0 + 0.5 * r, 0.5 * r)
        }
        None => (1.0, 0.0),
    };
    for d in 0..3 {
        let u = &state.u;
        let nu = setup.nu;
        par::for_planes(&mut work.rhs[d], plane, PAD..g.face_end(d)[2], |kp, out| {
            zero_face_rows(g, d, kp, out);
            convection::add(g, u, d, frame, kp, out);
            if nu > 0.0 || nu_t.is_some() {
                diffusion::add(g, u, d, nu, nu_t, kp, out);
            }
        });
    }
    // No-slip: take the explicit links into the body out of R (they go implicit below).
    // With an eddy viscosity the link is taken out with the coefficient the eddy form of
    // diffusion.rs gave it (`eddy_link_viscosity`): the cell-centred ν + ν_t[face] would
    // leave half of a normal link and most of a tangential one in R, a spurious wall
    // stress under free slip and the wall model (with Spalart–Allmaras ν_t ~ 10³ ν there).
    for l in &setup.mask.wall_links {
        let un = &state.u[l.comp];
        let nu_l = match nu_t {
            Some(nt) => eddy_link_viscosity(g, setup.nu, nt, l),
            None => setup.nu,
        };
        let inner = un[(l.padded as isize + l.offset) as usize];
        work.rhs[l.comp][l.padded] -= nu_l * l.area_over_volume * (inner - un[l.padded]) / l.dist;
    }
    // Wall model: the modelled wall stress at t^n, explicit in R (AB2 like the rest).
    if let (Some(wm), Some(profiles)) = (&setup.wall_model, &state.wall) {
        work.wall_load = wm.add_source(profiles, &mut work.rhs, setup.rho, c_new, c_old);
    }
    for d in 0..3 {
        let ab2 = Ab2 {
            u: &state.u[d],
            rhs: &work.rhs[d],
            prev: &state.rhs_prev[d],
            dt,
            c_new,
            c_old,
        };
        par::for_planes(
            &mut work.ustar[d],
            plane,
            PAD..g.face_end(d)[2],
            |kp, out| match d {
                0 => ustar_plane::<0>(g, &ab2, kp, out),
                1 => ustar_plane::<1>(g, &ab2, kp, out),
                _ => ustar_plane::<2>(g, &ab2, kp, out),
            },
        );
    }
    // Point-implicit wall term: u*_f ← (u*_f + Δt Σ c_l u_wall) / (1 + Δt Σ c_l).
    let links = if setup.no_slip {
        &setup.mask.wall_links[..]
    } else {
        &[]
    };
    let mut i = 0;
    while i < links.len() {
        let (comp, face) = (links[i].comp, links[i].padded);
        let (mut num, mut den) = (0.0, 0.0);
        while i < links.len() && links[i].comp == comp && links[i].padded == face {
            let l = &links[i];
            let nu_l = setup.nu + nu_t.map_or(0.0, |nt| nt[l.padded]);
            let c = nu_l * l.area_over_volume / (l.theta * l.dist);
            num += c * rigid_velocity(v_wall, l.x_wall, setup.pivot, comp);
            den += c;
            i += 1;
        }
        let us = &mut work.ustar[comp][face];
        *us = (*us + dt * num) / (1.0 + dt * den);
    }
    std::mem::swap(&mut work.rhs, &mut state.rhs_prev);
}

/// The eddy viscosity at the cells the step uses (padded): Smagorinsky's from the state,
/// Spalart–Allmaras' from the workspace; None when laminar.
/// (`les`: `State::nu_t_les`, `sa`: `Workspace::nu_t`.)
pub(crate) fn eddy_viscosity<'a>(les: &'a Option<Vec<f64>>, sa: &'a [f64]) -> Option<&'a [f64]> {
    match les {
        Some(nt) => Some(nt),
        None if !sa.is_empty() => Some(sa),
        None => None,
    }
}

/// Zero the d-faces of padded plane `kp` (`out`: that plane of R), row by row: the entries
/// the convection and diffusion rows then add to. R's ghost entries are never written (the
/// kernels, the wall links and the wall model write faces only), so they keep the zeros
/// they were allocated with (`State::new`, `Workspace::new`, a checkpoint's R^{n−1}) and
/// need no clearing, as the planes outside the face range never had. Row by row the
/// clearing skips the ghost rows and columns (13 % of the plane on the bench grid) and is
/// plain vector stores; the whole plane went to one `rep stosb`, which callgrind counts
/// per byte (28 of the step's 3 097 instructions per cell, 2 now, issue 11).
fn zero_face_rows(g: &Grid, d: usize, kp: usize, out: &mut [f64]) {
    let end = g.face_end(d);
    let base = kp * g.stride[2];
    for (_, row) in g.face_rows(d, kp) {
        let row = row - base;
        out[row..][..end[0] - PAD].fill(0.0);
    }
}

/// What the AB2 update of one component reads: u^n, R^n, R^{n−1} (padded layout) and
/// u* = u^n + Δt (c_new R^n − c_old R^{n−1}).
struct Ab2<'a> {
    u: &'a [f64],
    rhs: &'a [f64],
    prev: &'a [f64],
    dt: f64,
    c_new: f64,
    c_old: f64,
}

avx2_or_baseline! {
    /// [`ustar_rows`], compiled for AVX2 where the CPU has it (the same IEEE operations on 4
    /// lanes, no FMA: the same bits).
    fn ustar_plane<const D: usize>(g: &Grid, ab2: &Ab2, kp: usize, out: &mut [f64]) => ustar_rows
}

/// u* on the D-faces of padded plane `kp` (`out`: that plane), row by row (x-rows): u^n,
/// R^n and R^{n−1} as slices of the row's length, so the loop has no index arithmetic and
/// no branch and vectorises (9 instructions per cell under callgrind; see projection.rs
/// for the per-face forms' cost). A mirror-plane face is 0: a whole row for D = 1, 2, the
/// end faces of every row for D = 0 (set after the row).
#[inline(always)]
fn ustar_rows<const D: usize>(g: &Grid, ab2: &Ab2, kp: usize, out: &mut [f64]) {
    let end = g.face_end(D);
    let n = end[0] - PAD;
    let base = kp * g.stride[2];
    let (dt, c_new, c_old) = (ab2.dt, ab2.c_new, ab2.c_old);
    let sym = |pd: usize| g.on_symmetry_face(D, pd);
    for (jp, row) in g.face_rows(D, kp) {
        let o = &mut out[row - base..][..n];
        if D != 0 && sym(if D == 1 { jp } else { kp }) {
            o.fill(0.0);
            continue;
        }
        let (u, rhs, prev) = (
            &ab2.u[row..][..n],
            &ab2.rhs[row..][..n],
            &ab2.prev[row..][..n],
        );
        for i in 0..n {
            o[i] = u[i] + dt * (c_new * rhs[i] - c_old * prev[i]);
        }
        if D == 0 {
            if sym(PAD) {
                o[0] = 0.0;
            }
            if sym(end[0] - 1) {
                o[n - 1] = 0.0;
            }
        }
    }
}

/// The viscosity the eddy form of `diffusion::add` gives the stencil link `l` (the factor of
/// (u_nb − u_f)·S/V/dist in its τ terms): 2(ν + ν_t) of the cell between the two nodes for a
/// link along the component (τ_dd), the mean of the four cells around the edge between them
/// for a tangential link (τ_de). The transpose part ∂_d u_e of τ_de is not a link of u_d and
/// stays in R.
fn eddy_link_viscosity(g: &Grid, nu: f64, nt: &[f64], l: &crate::mask::WallLink) -> f64 {
    let nc = |i: isize| nu + nt[(l.padded as isize + i) as usize];
    let sd = g.stride[l.comp] as isize;
    if l.dir == l.comp {
        // Cell between face f and f + offset: f itself above, f − s_d below.
        2.0 * if l.offset > 0 { nc(0) } else { nc(-sd) }
    } else {
        let st = l.offset;
        0.25 * (nc(0) + nc(-sd) + nc(st) + nc(st - sd))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mask::WallLink;

    /// The per-face u* update the row loops replaced (a mirror test per face): the
    /// reference they must reproduce.
    fn ustar_per_face(g: &Grid, d: usize, ab2: &Ab2, ustar: &mut [f64]) {
        for ([ip, jp, kp], idx) in g.face_points(d) {
            let pd = [ip, jp, kp][d];
            ustar[idx] = if g.on_symmetry_face(d, pd) {
                0.0
            } else {
                ab2.u[idx] + ab2.dt * (ab2.c_new * ab2.rhs[idx] - ab2.c_old * ab2.prev[idx])
            };
        }
    }

    /// Plane `kp` of u* by the dispatched build (AVX2 where present) into `o` and by the
    /// baseline-target build into `b`.
    fn both_builds<const D: usize>(g: &Grid, ab2: &Ab2, kp: usize, o: &mut [f64], b: &mut [f64]) {
        ustar_plane::<D>(g, ab2, kp, o);
        ustar_rows::<D>(g, ab2, kp, b);
    }

    /// The row form of u* = the per-face form, bit for bit, in the dispatched (AVX2 where
    /// present) and the baseline-target builds, with and without mirror planes
    /// (`body_cases`: a mirror face at either end of each axis), for random fields and for
    /// signed zeros alone, AB2 with a changed step and Euler.
    #[test]
    fn ustar_rows_are_bit_identical_to_per_face_form() {
        use crate::test_support::{body_cases, random_field};
        let zeros = |v: Vec<f64>| -> Vec<f64> {
            v.iter()
                .map(|x| if *x < 0.0 { -0.0 } else { 0.0 })
                .collect()
        };
        for (g, _) in body_cases() {
            let plane = g.stride[2];
            for signed_zeros in [false, true] {
                let field = |seed| {
                    let v = random_field(g.len, seed);
                    if signed_zeros {
                        zeros(v)
                    } else {
                        v
                    }
                };
                let (u, rhs, prev) = (field(1), field(2), field(3));
                // AB2 after a step 1.3 times as long (r = 1/1.3), and Euler.
                let r = 1.0 / 1.3;
                for (c_new, c_old) in [(1.0 + 0.5 * r, 0.5 * r), (1.0, 0.0)] {
                    let ab2 = Ab2 {
                        u: &u,
                        rhs: &rhs,
                        prev: &prev,
                        dt: 2.1e-3,
                        c_new,
                        c_old,
                    };
                    for d in 0..3 {
                        // NaN where a loop should write: a face it missed shows.
                        let mut want = vec![f64::NAN; g.len];
                        ustar_per_face(&g, d, &ab2, &mut want);
                        let (mut got, mut base) = (vec![f64::NAN; g.len], vec![f64::NAN; g.len]);
                        let planes = PAD..g.face_end(d)[2];
                        for (kp, (o, b)) in got
                            .chunks_exact_mut(plane)
                            .zip(base.chunks_exact_mut(plane))
                            .enumerate()
                            .filter(|(kp, _)| planes.contains(kp))
                        {
                            match d {
                                0 => both_builds::<0>(&g, &ab2, kp, o, b),
                                1 => both_builds::<1>(&g, &ab2, kp, o, b),
                                _ => both_builds::<2>(&g, &ab2, kp, o, b),
                            }
                        }
                        for (i, w) in want.iter().enumerate() {
                            let what = format!("component {d}, index {i}");
                            assert_eq!(got[i].to_bits(), w.to_bits(), "{what}");
                            assert_eq!(base[i].to_bits(), w.to_bits(), "baseline build, {what}");
                        }
                    }
                }
            }
        }
    }

    /// `eddy_link_viscosity` is the exact coefficient of the link in the eddy form: moving the
    /// far node of a link by δ moves `diffusion::add` at the face by ν_l δ/(S-to-V · dist)
    /// (to round-off), for a normal and a tangential link either way, on a stretched grid with
    /// a random ν_t; so taking the link out removes it whole.
    #[test]
    fn eddy_link_viscosity_is_the_eddy_forms_coefficient() {
        let edges = crate::test_support::stretched_edges;
        let g = Grid::from_edges(
            [
                edges(6, -0.4, 1.07),
                edges(5, -0.3, 1.1),
                edges(5, 0.0, 1.12),
            ],
            [[Side::FarField; 2]; 3],
        );
        let mut seed = 99u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let u: [Vec<f64>; 3] = std::array::from_fn(|_| (0..g.len).map(|_| rnd()).collect());
        let nt: Vec<f64> = (0..g.len).map(|_| 1e-2 * rnd()).collect();
        let nu = 1e-3;
        let p = [PAD + 3, PAD + 2, PAD + 2];
        let idx = g.at(p[0], p[1], p[2]);
        let plane = g.stride[2];
        for comp in 0..3 {
            for dir in 0..3 {
                for sign in [1isize, -1] {
                    let offset = sign * g.stride[dir] as isize;
                    // 1/(S/V · dist): the momentum cell spans w_d along d and the link the
                    // centre distance; a tangential link the reverse.
                    let pd = p[dir] as isize + if sign > 0 { 1 } else { 0 };
                    let metric = if dir == comp {
                        let w = g.width[dir][(p[dir] as isize + sign.min(0)) as usize];
                        1.0 / (w * g.link[dir][p[dir]])
                    } else {
                        1.0 / (g.link[dir][pd as usize] * g.width[dir][p[dir]])
                    };
                    let l = WallLink {
                        comp,
                        padded: idx,
                        offset,
                        dir,
                        dist: 1.0,
                        theta: 1.0,
                        area_over_volume: 1.0,
                        area: 1.0,
                        x_wall: [0.0; 3],
                        x_face: [0.0; 3],
                        wall_distance: 1.0,
                        normal_cos: 1.0,
                    };
                    let eval = |u: &[Vec<f64>; 3]| {
                        let mut out = vec![0.0; plane];
                        crate::diffusion::add(&g, u, comp, nu, Some(&nt), p[2], &mut out);
                        out[idx - p[2] * plane]
                    };
                    let delta = 1e-3;
                    let mut v = u.clone();
                    v[comp][(idx as isize + offset) as usize] += delta;
                    let measured = (eval(&v) - eval(&u)) / delta;
                    let want = eddy_link_viscosity(&g, nu, &nt, &l) * metric;
                    // Linear in the node: only the rounding of the two sums, ~1e-13 of the
                    // value's terms (O(1/h²) ~ 10³ times ν_t ~ 10⁻²).
                    assert!(
                        (measured - want).abs() < 1e-8 * want.abs().max(1.0),
                        "comp {comp} dir {dir} sign {sign}: {measured} vs {want}"
                    );
                }
            }
        }
    }
}
