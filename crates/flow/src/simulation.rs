//! The public driver: one flow case, stepped with a prescribed or a free body.

use crate::convection::Frame;
use crate::flow::{self, Setup, State, Workspace};
use crate::grid::{Grid, PAD};
use crate::mask::{face_centre, Geometry, Mask};
use crate::poisson::{Poisson, SolveStats};
use crate::simd::avx2_or_baseline;
use crate::{
    coupling, projection, BodyState, FlowConfig, FlowError, FreeBody, Shape, StepInfo, Wall,
};
use casefile::FieldError;

/// Relative residual of the unit-velocity solves L⁻¹g_j (once per run; they give the grid's
/// added mass and the free body's coupling matrix).
const POISSON_TOL: f64 = 1e-9;
/// The step's pressure solve stops when the velocity correction (Δt/ρ)Gp is right to this
/// fraction in kinetic energy, ‖e‖_M ≤ ε‖p‖_M (`Poisson::solve_to_energy`). By Cauchy–Schwarz
/// in the M⁻¹ inner product the pressure force's error is |g_j·e| ≤ ‖g_j‖_{M⁻¹}‖e‖_M, and
/// the added-mass part of the force is g_j·p = ‖g_j‖_{M⁻¹}‖p‖_M, so ε bounds its relative
/// error per step; the warm start keeps it from accumulating (the divergence the step leaves,
/// (Δt/ρ)·residual, is in the next step's right-hand side). 1e-5 is 20× below the 2e-4 to
/// which an oscillation reproduces the grid's own added mass; measured on the accelerating
/// sphere (16 cells/D) the force moved by 6e-8 against 1e-12, in 3–4 iterations instead of
/// 8 at the former fixed relative residual of 1e-9 (docs/numerics.md).
const PRESSURE_ENERGY_TOL: f64 = 1e-5;
const POISSON_MAX_ITER: usize = 20_000;
/// Local Courant number |u − w| Δt / Δx above which the explicit step is declared diverged.
const DIVERGED_CFL: f64 = 5.0;

struct ShapeGeometry<'a>(&'a Shape);

impl Geometry for ShapeGeometry<'_> {
    fn distance(&self, x: [f64; 3]) -> f64 {
        self.0.distance(x)
    }
    fn face_fraction(&self, centre: [f64; 3], axis: usize, size: [f64; 2]) -> (f64, [f64; 3]) {
        crate::body::face_fluid_fraction(self.0, centre, axis, size)
    }
    fn cell_fraction(&self, centre: [f64; 3], size: [f64; 3]) -> f64 {
        crate::body::cell_fluid_fraction(self.0, centre, size)
    }
}

/// A running flow case: its set-up (built once), its state (advanced by each step and
/// checkpointed) and the step's scratch (flow.rs).
pub struct Simulation {
    cfg: FlowConfig,
    setup: Setup,
    state: State,
    work: Workspace,
}

impl Simulation {
    /// Build the case; bad input names the field.
    pub fn new(cfg: FlowConfig) -> Result<Self, FlowError> {
        cfg.fluid.validate()?;
        for (d, x) in cfg.pivot.iter().enumerate() {
            casefile::require_finite(&format!("pivot[{d}]"), *x)?;
        }
        cfg.turbulence.check(&cfg.fluid)?;
        let cs = cfg.turbulence.smagorinsky_cs()?;
        cfg.body.validate()?;
        let grid = Grid::from_spec(&cfg.grid, cfg.pivot)?;
        // The body must lie in the uniform box (mirrored about the symmetry planes).
        let bb = cfg.body.bounding_box();
        for d in 0..3 {
            let n_uniform = (cfg.grid.uniform_half_size[d] / cfg.grid.h - 1e-9)
                .ceil()
                .max(1.0);
            let half = n_uniform * cfg.grid.h;
            if bb.0[d] < cfg.pivot[d] - half || bb.1[d] > cfg.pivot[d] + half {
                return Err(FieldError::new(
                    "body",
                    format!("bounding box [{}, {}] in direction {d} leaves the uniform box [{}, {}] (grid.uniform_half_size)", bb.0[d], bb.1[d], cfg.pivot[d] - half, cfg.pivot[d] + half),
                )
                .into());
            }
        }
        let mask = Mask::new(&grid, &cfg.body, cfg.pivot, cfg.wall == Wall::NoSlip)?;
        if matches!(cfg.wall, Wall::Model(_)) && cfg.fluid.nu <= 0.0 {
            return Err(FieldError::new(
                "wall",
                "Model needs a viscous fluid (fluid.nu > 0); use FreeSlip for inviscid flow",
            )
            .into());
        }
        let mut sim = Self::from_parts(cfg.clone(), grid, mask, cs);
        if cfg.wall != Wall::NoSlip {
            // The turbulent wall model's ghosts follow the law of the wall (ghost.rs); free
            // slip and the laminar layer continue flat.
            let tangential = match cfg.wall {
                Wall::Model(crate::WallLayer::MixingLength) => {
                    crate::ghost::Tangential::LawOfTheWall { nu: cfg.fluid.nu }
                }
                _ => crate::ghost::Tangential::Slip,
            };
            sim.setup.slip_ghosts = Some(crate::ghost::SlipGhosts::new(
                &sim.setup.grid,
                &sim.setup.mask,
                &ShapeGeometry(&cfg.body),
                tangential,
            ));
        }
        Ok(sim)
    }

    /// Assemble from a grid and mask (also used by the verification tests without a body).
    pub(crate) fn from_parts(cfg: FlowConfig, grid: Grid, mask: Mask, cs: Option<f64>) -> Self {
        // Poisson coefficients β·link/δ, so that its operator is exactly D_β G.
        let beta_cells: [Vec<f64>; 3] = [0, 1, 2].map(|d| {
            let mut coef = mask.beta[d].clone();
            let sd = grid.stride[d];
            for (f, c) in coef.iter_mut().enumerate() {
                let pd = (f / sd) % grid.dim[d];
                *c *= grid.link[d][pd] * mask.inv_dist[d][f];
            }
            to_poisson_faces(&grid, &coef, d)
        });
        let poisson = Poisson::new(
            grid.poisson_grid(),
            [&beta_cells[0], &beta_cells[1], &beta_cells[2]],
        );
        let mut sym_factor = [1.0; 6];
        for d in 0..3 {
            let mirrored = grid.side[d]
                .iter()
                .filter(|s| **s == crate::grid::Side::Symmetry)
                .count();
            for (j, f) in sym_factor.iter_mut().enumerate() {
                let survives = if j < 3 { j != d } else { j - 3 == d };
                *f *= if survives {
                    2f64.powi(mirrored as i32)
                } else if mirrored > 0 {
                    0.0
                } else {
                    1.0
                };
            }
        }
        let wall_model = match cfg.wall {
            Wall::Model(layer) => Some(crate::wallmodel::WallModel::new(
                &mask,
                grid.stride,
                cfg.pivot,
                cfg.fluid.nu,
                layer,
            )),
            _ => None,
        };
        let sa = (cfg.turbulence == crate::Turbulence::SpalartAllmaras).then(|| {
            let mut sa = crate::spalart_allmaras::SpalartAllmaras::new(
                &grid,
                &ShapeGeometry(&cfg.body),
                cfg.fluid.nu,
            );
            if let Some(wm) = &wall_model {
                sa.attach_wall_model(&grid, &mask, wm);
            }
            sa
        });
        let setup = Setup {
            grid,
            mask,
            pivot: cfg.pivot,
            rho: cfg.fluid.rho,
            nu: cfg.fluid.nu,
            cs,
            no_slip: cfg.wall == Wall::NoSlip,
            slip_ghosts: None,
            wall_model,
            sa,
            poisson,
            unit_p: Default::default(),
            sym_factor,
        };
        let state = State::new(&setup);
        let work = Workspace::new(&setup, &state);
        Self {
            cfg,
            setup,
            state,
            work,
        }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.setup.grid.cells()
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.state.steps
    }

    /// The case.
    pub fn config(&self) -> &FlowConfig {
        &self.cfg
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.setup.grid
    }

    /// The cut-cell mask (apertures, wall links, body cells).
    pub fn mask(&self) -> &Mask {
        &self.setup.mask
    }

    /// Face velocity u^n per component, padded layout (`Grid::at`), body axes [m/s].
    pub fn velocity(&self) -> &[Vec<f64>; 3] {
        &self.state.u
    }

    /// Mutable u^n (initial conditions of verification cases).
    #[cfg(test)]
    pub(crate) fn velocity_mut(&mut self) -> &mut [Vec<f64>; 3] {
        &mut self.state.u
    }

    /// Pressure at the cells from the last step, Poisson layout (cells, x fastest, no
    /// ghosts) [Pa].
    pub fn pressure(&self) -> &[f64] {
        &self.state.p
    }

    /// Eddy viscosity ν_t at the cells (padded; empty when laminar) [m²/s]: under
    /// Smagorinsky from the last predictor's u^n, under Spalart–Allmaras ν̃ f_v1 of the
    /// current ν̃.
    pub fn eddy_viscosity(&self) -> &[f64] {
        flow::eddy_viscosity(&self.state.nu_t_les, &self.work.nu_t).unwrap_or(&[])
    }

    /// The wall-model columns (`Wall::Model`), None otherwise.
    pub fn wall_model(&self) -> Option<&crate::wallmodel::WallModel> {
        self.setup.wall_model.as_ref()
    }

    /// The wall-model column profiles at t^n and t^{n−1} (`Wall::Model`), None otherwise.
    pub fn wall_profiles(&self) -> Option<&crate::wallmodel::Profiles> {
        self.state.wall.as_ref()
    }

    /// The Spalart–Allmaras set-up (wall distance, wall cells), None without it.
    pub fn spalart_allmaras(&self) -> Option<&crate::spalart_allmaras::SpalartAllmaras> {
        self.setup.sa.as_ref()
    }

    /// Spalart–Allmaras ν̃ at the cells (padded, ghosts filled) [m²/s], None without it.
    pub fn nu_tilde(&self) -> Option<&[f64]> {
        self.state.nu_tilde.as_deref()
    }

    /// The slip-wall ghost stencils (free slip and the wall model), None under no-slip.
    #[cfg(test)]
    pub(crate) fn slip_ghosts(&self) -> Option<&crate::ghost::SlipGhosts> {
        self.setup.slip_ghosts.as_ref()
    }

    /// Set the body's displacement and velocity (rate reset to 0); the rigid faces follow.
    pub fn set_body_state(&mut self, q: [f64; 6], v: [f64; 6]) {
        self.state.body = BodyState { q, v, a: [0.0; 6] };
        flow::set_rigid(&self.setup.mask, self.cfg.pivot, &v, &mut self.state.u);
    }

    /// Body state.
    pub fn state(&self) -> &BodyState {
        &self.state.body
    }

    /// Fluid force and moment about the pivot, body axes, from the last step (whole body).
    pub fn force(&self) -> [f64; 6] {
        self.state.force
    }

    /// Pressure part of [`Simulation::force`] (the rest is the wall shear).
    pub fn pressure_force(&self) -> [f64; 6] {
        self.state.force_pressure
    }

    /// Whole-body factor per force component under the mirror planes (0 where the component
    /// cancels by symmetry).
    pub fn symmetry_factor(&self) -> [f64; 6] {
        self.setup.sym_factor
    }

    /// Time step at Courant number `cfl` for the current flow (convective, relative velocity
    /// |u − w|/Δx per face) capped by the explicit viscous limit of AB2, Δx²/(12 ν_max), and
    /// under Spalart–Allmaras by the explicit Euler limit of the ν̃ diffusion
    /// (`SpalartAllmaras::diffusion_dt`); infinite for fluid and body at rest. Use `cfl` ≤
    /// 0.25: AB2 with the limited QUICK diverged at a local Courant number 0.375 (sphere, 24 cells/D, U = 1, 1.5 U at the
    /// equator) and ran at 0.27 (docs/numerics.md).
    pub fn cfl_dt(&self, cfl: f64) -> f64 {
        let (rate, _) = self.max_rate();
        let conv = if rate > 0.0 {
            cfl / rate
        } else {
            f64::INFINITY
        };
        let nu_max = self.setup.nu + self.eddy_viscosity().iter().cloned().fold(0.0, f64::max);
        let h = self.setup.grid.h_min();
        let visc = if nu_max > 0.0 {
            h * h / (12.0 * nu_max)
        } else {
            f64::INFINITY
        };
        let sa = match (&self.setup.sa, &self.state.nu_tilde) {
            (Some(sa), Some(nt)) => sa.diffusion_dt(nt, h),
            _ => f64::INFINITY,
        };
        conv.min(visc).min(sa)
    }

    /// Largest |u − w|/Δx over the faces, with the padded index×3+component where it is.
    fn max_rate(&self) -> (f64, usize) {
        let g = &self.setup.grid;
        let u = &self.state.u;
        let frame = Frame {
            v: self.state.body.v,
            pivot: self.cfg.pivot,
        };
        let mut partials = vec![(0.0, 0); g.dim[2]];
        crate::par::max_planes(&mut partials, PAD..PAD + g.n[2] + 1, |kp| {
            plane_max_rate(g, u, &frame, kp)
        })
    }

    /// Advance with the body velocity prescribed at t^{n+1}.
    pub fn step_prescribed(&mut self, dt: f64, v_new: [f64; 6]) -> Result<StepInfo, FlowError> {
        self.check_dt(dt)?;
        self.check_symmetric_velocity("v_new", &v_new)?;
        let v_n = self.state.body.v;
        let frame = Frame {
            v: v_n,
            pivot: self.cfg.pivot,
        };
        flow::predict(
            &self.setup,
            &mut self.state,
            &mut self.work,
            dt,
            &frame,
            &v_new,
        );
        let f_visc = self.viscous_force(&v_new);
        flow::set_rigid(
            &self.setup.mask,
            self.cfg.pivot,
            &v_new,
            &mut self.work.ustar,
        );
        let stats = self.solve_pressure(dt, &v_new, true)?;
        let f_p = self.pressure_force_of(&self.state.p);
        self.state.force_pressure = f_p;
        self.finish_step(dt, v_new, add6(&f_p, &f_visc), stats.iterations)
    }

    /// Solve L p = (ρ/Δt)(D_β u* + q(v_body)) into the full pressure (`full`) or into
    /// `p_solve`, warm-started from what that array holds.
    fn solve_pressure(
        &mut self,
        dt: f64,
        v_body: &[f64; 6],
        full: bool,
    ) -> Result<SolveStats, FlowError> {
        let scale = self.setup.rho / dt;
        projection::divergence(
            &self.setup.grid,
            &self.setup.mask,
            &self.work.ustar,
            scale,
            &mut self.work.rhs_p,
        );
        projection::add_body_flux(&self.setup.mask, v_body, scale, &mut self.work.rhs_p);
        let p = if full {
            &mut self.state.p
        } else {
            &mut self.state.p_solve
        };
        Ok(self.setup.poisson.solve_to_energy(
            &self.work.rhs_p,
            p,
            PRESSURE_ENERGY_TOL,
            POISSON_MAX_ITER,
        )?)
    }

    /// Advance with the DOFs marked free moving under fluid force, springs and external load;
    /// the other DOFs keep their current velocity.
    pub fn step_free(&mut self, dt: f64, body: &FreeBody) -> Result<StepInfo, FlowError> {
        self.check_dt(dt)?;
        coupling::validate(body)?;
        for j in 0..6 {
            if body.free[j] && self.setup.sym_factor[j] == 0.0 {
                return Err(FieldError::new(
                    format!("free_body.free[{j}]"),
                    "this DOF breaks a symmetry plane of the grid",
                )
                .into());
            }
        }
        self.check_symmetric_velocity("state.v", &self.state.body.v.clone())?;
        for j in 0..6 {
            if body.free[j] && self.setup.unit_p[j].is_none() {
                self.setup.unit_p[j] = Some(self.unit_pressure(j)?);
            }
        }
        let v_n = self.state.body.v;
        let mut v_fixed = v_n;
        for j in 0..6 {
            if body.free[j] {
                v_fixed[j] = 0.0;
            }
        }
        let frame = Frame {
            v: v_n,
            pivot: self.cfg.pivot,
        };
        // Rigid (and no-slip wall) velocities explicit at V^n for the free DOFs; exact for the
        // solid faces, which do not enter D_β.
        flow::predict(
            &self.setup,
            &mut self.state,
            &mut self.work,
            dt,
            &frame,
            &v_n,
        );
        let f_visc = self.viscous_force(&v_n);
        flow::set_rigid(&self.setup.mask, self.cfg.pivot, &v_n, &mut self.work.ustar);
        let scale = self.setup.rho / dt;
        let stats = self.solve_pressure(dt, &v_fixed, false)?;
        let f0 = add6(&self.pressure_force_of(&self.state.p_solve), &f_visc);
        // K_ij = (ρ/Δt) · S_i Σ_c g_{c,i} (L⁻¹ g_j)_c.
        let mut k_fluid = [[0.0; 6]; 6];
        for j in 0..6 {
            if let Some(x) = &self.setup.unit_p[j] {
                let fj = self.pressure_force_of(x);
                for i in 0..6 {
                    k_fluid[i][j] = scale * fj[i];
                }
            }
        }
        let v_new = coupling::solve(body, dt, &v_n, &self.state.body.q, &v_fixed, &f0, &k_fluid);
        // p = p_0 + Σ_j (ρ/Δt) V_j L⁻¹g_j, in one pass.
        let c: [f64; 6] = std::array::from_fn(|j| scale * v_new[j]);
        let units: [Option<(f64, &[f64])>; 6] =
            std::array::from_fn(|j| self.setup.unit_p[j].as_deref().map(|x| (c[j], x)));
        let p0 = &self.state.p_solve;
        crate::par::for_chunks(&mut self.state.p, |start, out| {
            for (i, p) in out.iter_mut().enumerate() {
                let mut v = p0[start + i];
                for (cj, x) in units.iter().flatten() {
                    v += cj * x[start + i];
                }
                *p = v;
            }
        });
        let mut force = f0;
        for (i, f) in force.iter_mut().enumerate() {
            for j in 0..6 {
                *f += k_fluid[i][j] * v_new[j];
            }
        }
        self.state.force_pressure = [0, 1, 2, 3, 4, 5].map(|i| force[i] - f_visc[i]);
        self.finish_step(dt, v_new, force, stats.iterations)
    }

    /// Projection, body update, divergence check.
    fn finish_step(
        &mut self,
        dt: f64,
        v_new: [f64; 6],
        force: [f64; 6],
        iterations: usize,
    ) -> Result<StepInfo, FlowError> {
        let dt_over_rho = dt / self.setup.rho;
        projection::correct(
            &self.setup.grid,
            &self.setup.mask,
            &self.work.ustar,
            &self.state.p,
            dt_over_rho,
            &mut self.state.u,
        );
        flow::set_rigid(&self.setup.mask, self.cfg.pivot, &v_new, &mut self.state.u);
        if let (Some(wm), Some(profiles)) = (&self.setup.wall_model, &mut self.state.wall) {
            wm.advance(
                profiles,
                &self.state.u,
                &v_new,
                self.cfg.pivot,
                dt,
                self.state.dt_prev,
            );
        }
        if let (Some(sa), Some(nu_tilde)) = (&self.setup.sa, &mut self.state.nu_tilde) {
            // ν̃ after the momentum, from u^{n+1} in the frame at t^{n+1} (spalart_allmaras.rs).
            flow::fill_ghosts(&self.setup.grid, &mut self.state.u);
            let frame = Frame {
                v: v_new,
                pivot: self.cfg.pivot,
            };
            sa.advance(
                &self.setup.grid,
                &self.setup.mask,
                &self.state.u,
                &frame,
                dt,
                self.setup.wall_model.as_ref().zip(self.state.wall.as_ref()),
                nu_tilde,
                &mut self.work.nu_tilde_next,
            );
            sa.eddy_viscosity(nu_tilde, &mut self.work.nu_t);
        }
        let v_n = self.state.body.v;
        for j in 0..6 {
            self.state.body.a[j] = (v_new[j] - v_n[j]) / dt;
            self.state.body.q[j] += 0.5 * dt * (v_n[j] + v_new[j]);
        }
        self.state.body.v = v_new;
        self.state.time += dt;
        self.state.steps += 1;
        self.state.dt_prev = Some(dt);
        self.state.force = force;
        let (max_velocity, location) = self.max_velocity();
        let (rate, at) = {
            let g = &self.setup.grid;
            let u = &self.state.u;
            let frame = Frame {
                v: v_new,
                pivot: self.cfg.pivot,
            };
            crate::par::max_planes(&mut self.work.partials, PAD..PAD + g.n[2] + 1, |kp| {
                plane_max_rate(g, u, &frame, kp)
            })
        };
        if !max_velocity.is_finite()
            || rate.is_nan()
            || rate * dt > DIVERGED_CFL
            || force.iter().any(|f| !f.is_finite())
        {
            let location = if max_velocity.is_finite() {
                self.face_position(at)
            } else {
                location
            };
            return Err(FlowError::Diverged {
                step: self.state.steps,
                time: self.state.time,
                location,
                max_velocity,
            });
        }
        Ok(StepInfo {
            dt,
            poisson_iterations: iterations,
            max_velocity,
            force,
        })
    }

    /// Largest |u| over the faces (NaN wins) and where.
    fn max_velocity(&mut self) -> (f64, [f64; 3]) {
        let g = &self.setup.grid;
        let u = &self.state.u;
        let (m, at) =
            crate::par::max_planes(&mut self.work.partials, PAD..PAD + g.n[2] + 1, |kp| {
                let mut best = (f64::NEG_INFINITY, 0);
                for d in 0..3 {
                    // Row loops (in the step: see `flow::predict`'s u* loop).
                    let hi = g.face_end(d);
                    if kp >= hi[2] {
                        continue;
                    }
                    for (_, row) in g.face_rows(d, kp) {
                        let ur = &u[d][row..][..hi[0] - PAD];
                        // A branch-free scan of the row first (it vectorises); the row is
                        // searched face by face only when it holds a NaN or beats the best,
                        // which gives the first face the face-by-face rule picks.
                        let (mut top, mut nan) = (f64::NEG_INFINITY, false);
                        for v in ur {
                            let a = v.abs();
                            top = if a > top { a } else { top };
                            nan |= a.is_nan();
                        }
                        if !(nan && !best.0.is_nan() || top > best.0) {
                            continue;
                        }
                        for (i, v) in ur.iter().enumerate() {
                            let a = v.abs();
                            if a.is_nan() && !best.0.is_nan() || a > best.0 {
                                best = (a, (row + i) * 3 + d);
                            }
                        }
                    }
                }
                best
            });
        (m, self.face_position(at))
    }

    fn face_position(&self, code: usize) -> [f64; 3] {
        let g = &self.setup.grid;
        let (idx, d) = (code / 3, code % 3);
        face_centre(g, d, g.position(idx))
    }

    fn check_dt(&self, dt: f64) -> Result<(), FlowError> {
        casefile::require_positive("dt", dt).map_err(FlowError::from)
    }

    fn check_symmetric_velocity(&self, field: &str, v: &[f64; 6]) -> Result<(), FlowError> {
        for j in 0..6 {
            if !v[j].is_finite() {
                return Err(FieldError::new(format!("{field}[{j}]"), "must be finite").into());
            }
            if self.setup.sym_factor[j] == 0.0 && v[j] != 0.0 {
                return Err(FieldError::new(
                    format!("{field}[{j}]"),
                    "must be 0: it breaks a symmetry plane of the grid",
                )
                .into());
            }
        }
        Ok(())
    }

    /// F_j = S_j Σ_c p_c g_{c,j} (serial over the cut cells: deterministic).
    fn pressure_force_of(&self, p: &[f64]) -> [f64; 6] {
        let mut f = [0.0; 6];
        for bc in &self.setup.mask.body_cells {
            let pc = p[bc.cell];
            for j in 0..6 {
                f[j] += pc * bc.g[j];
            }
        }
        for j in 0..6 {
            f[j] *= self.setup.sym_factor[j];
        }
        f
    }

    /// Wall shear taken from the momentum the wall term removed from the fluid: per link
    /// ρ ν A (u*_f − u_wall)/(θ dist) on the body under no-slip; under the wall model the
    /// predictor's own load (Σ S τ_w with its AB2 weights); zero under free slip.
    fn viscous_force(&self, v_wall: &[f64; 6]) -> [f64; 6] {
        let mut f = [0.0; 6];
        if self.setup.wall_model.is_some() {
            for j in 0..6 {
                f[j] = self.work.wall_load[j] * self.setup.sym_factor[j];
            }
            return f;
        }
        if !self.setup.no_slip {
            return f;
        }
        let (s, ustar) = (&self.setup, &self.work.ustar);
        let nu_t = flow::eddy_viscosity(&self.state.nu_t_les, &self.work.nu_t);
        for l in &s.mask.wall_links {
            let nu_l = s.nu + nu_t.map_or(0.0, |nt| nt[l.padded]);
            let ub = crate::mask::rigid_velocity(v_wall, l.x_wall, s.pivot, l.comp);
            let fc = s.rho * nu_l * l.area * (ustar[l.comp][l.padded] - ub) / (l.theta * l.dist);
            f[l.comp] += fc;
            let r = [0, 1, 2].map(|e| l.x_wall[e] - s.pivot[e]);
            // Moment r × (fc e_comp): (r × e_c)_{c+1} = r_{c+2}, (r × e_c)_{c+2} = −r_{c+1}.
            let (a, b) = ((l.comp + 1) % 3, (l.comp + 2) % 3);
            f[3 + a] += r[b] * fc;
            f[3 + b] -= r[a] * fc;
        }
        for j in 0..6 {
            f[j] *= self.setup.sym_factor[j];
        }
        f
    }

    /// L⁻¹ g_j: the pressure of a unit velocity change of DOF j, times Δt/ρ.
    fn unit_pressure(&mut self, j: usize) -> Result<Vec<f64>, FlowError> {
        let mut rhs = vec![0.0; self.cells()];
        let mut e = [0.0; 6];
        e[j] = 1.0;
        projection::add_body_flux(&self.setup.mask, &e, 1.0, &mut rhs);
        let mut x = vec![0.0; self.cells()];
        self.setup
            .poisson
            .solve(&rhs, &mut x, POISSON_TOL * 0.1, POISSON_MAX_ITER)?;
        Ok(x)
    }

    /// Discrete added-mass matrix of this grid, M_A = −ρ S_i g_i · L⁻¹ g_j over the DOFs the
    /// symmetry planes allow (whole body). Costs one Poisson solve per DOF.
    pub fn added_mass(&mut self) -> Result<[[f64; 6]; 6], FlowError> {
        let mut m = [[0.0; 6]; 6];
        for j in 0..6 {
            if self.setup.sym_factor[j] == 0.0 {
                continue;
            }
            if self.setup.unit_p[j].is_none() {
                self.setup.unit_p[j] = Some(self.unit_pressure(j)?);
            }
            if let Some(x) = &self.setup.unit_p[j] {
                let f = self.pressure_force_of(x);
                for i in 0..6 {
                    m[i][j] = -self.setup.rho * f[i];
                }
            }
        }
        Ok(m)
    }

    /// Column j of [`Simulation::added_mass`] alone (one Poisson solve, none when DOF j was
    /// free in a step: its unit pressure is kept); zero when a mirror plane cancels DOF j.
    pub fn added_mass_column(&mut self, j: usize) -> Result<[f64; 6], FlowError> {
        if self.setup.sym_factor[j] == 0.0 {
            return Ok([0.0; 6]);
        }
        if self.setup.unit_p[j].is_none() {
            self.setup.unit_p[j] = Some(self.unit_pressure(j)?);
        }
        let f = self.setup.unit_p[j]
            .as_ref()
            .map_or([0.0; 6], |x| self.pressure_force_of(x));
        Ok(f.map(|fi| -self.setup.rho * fi))
    }

    /// Benchmark hook: solve the last step's pressure system again from a zero guess (the
    /// step itself warm-starts) and return the iteration count. Allocates; not for the loop.
    #[doc(hidden)]
    pub fn bench_pressure_solve(&mut self) -> Result<usize, FlowError> {
        let mut p = vec![0.0; self.cells()];
        Ok(self
            .setup
            .poisson
            .solve_to_energy(
                &self.work.rhs_p,
                &mut p,
                PRESSURE_ENERGY_TOL,
                POISSON_MAX_ITER,
            )?
            .iterations)
    }

    /// Write the checkpoint (all state needed to continue bit for bit).
    pub fn save_checkpoint(&self, path: &std::path::Path) -> std::io::Result<()> {
        crate::checkpoint::save(self, path)
    }

    /// Rebuild the case from `cfg` and continue from the checkpoint at `path`.
    pub fn load_checkpoint(cfg: FlowConfig, path: &std::path::Path) -> Result<Self, FlowError> {
        let mut sim = Self::new(cfg)?;
        crate::checkpoint::load(&mut sim, path)?;
        Ok(sim)
    }

    /// Write u, p, β and, where the case has one, the eddy viscosity ν_t as a VTK rectilinear
    /// grid (vtk.rs).
    pub fn write_vtk(&self, path: &std::path::Path) -> Result<(), FlowError> {
        let eddy = flow::eddy_viscosity(&self.state.nu_t_les, &self.work.nu_t);
        crate::vtk::write(&self.setup, &self.state, eddy, path)
    }

    /// The state, for the checkpoint writer.
    pub(crate) fn checkpoint_state(&self) -> &State {
        &self.state
    }

    /// The state, for the checkpoint reader; then [`Simulation::after_load`].
    pub(crate) fn checkpoint_state_mut(&mut self) -> &mut State {
        &mut self.state
    }

    /// After a checkpoint load: ν_t = ν̃ f_v1 from the loaded ν̃ (ν_t is derived, not saved).
    pub(crate) fn after_load(&mut self) {
        self.work.refresh_eddy_viscosity(&self.setup, &self.state);
    }
}

fn add6(a: &[f64; 6], b: &[f64; 6]) -> [f64; 6] {
    [0, 1, 2, 3, 4, 5].map(|i| a[i] + b[i])
}

/// Largest |u_d − w_d|/Δx_d over the faces of padded plane kp.
fn plane_max_rate(g: &Grid, u: &[Vec<f64>; 3], frame: &Frame, kp: usize) -> (f64, usize) {
    let mut best = (0.0, 0);
    if plane_max_rate_d::<0>(g, &u[0], frame, kp, &mut best)
        || plane_max_rate_d::<1>(g, &u[1], frame, kp, &mut best)
    {
        return best;
    }
    plane_max_rate_d::<2>(g, &u[2], frame, kp, &mut best);
    best
}

avx2_or_baseline! {
    /// [`plane_max_rate`] over the faces normal to `D`, folded into `best` in the per-face scan
    /// order (x fastest); true when it met a NaN (then `best` holds it and the scan stops).
    ///
    /// Each x-row is first reduced without a branch per face: the rates are ≥ 0 or NaN, so their
    /// bit patterns order as the values do (a NaN above +∞) and an integer maximum of the bits
    /// vectorises. Only a row that holds a new maximum or a NaN is scanned again face by face,
    /// so `best` (value and first location) is exactly what the face-by-face scan gives.
    ///
    /// Compiled for AVX2 where the CPU has it (the same operations on 4 lanes: the same bits).
    fn plane_max_rate_d<const D: usize>(
        g: &Grid,
        ud: &[f64],
        frame: &Frame,
        kp: usize,
        best: &mut (f64, usize),
    ) -> bool => max_rate_rows
}

/// The body of [`plane_max_rate_d`].
#[inline(always)]
fn max_rate_rows<const D: usize>(
    g: &Grid,
    ud: &[f64],
    frame: &Frame,
    kp: usize,
    best: &mut (f64, usize),
) -> bool {
    let hi = g.face_end(D);
    if kp >= hi[2] {
        return false;
    }
    let n = hi[0] - PAD;
    let centre_x = &g.centre[0][PAD..][..n];
    let width_x = &g.width[0][PAD..][..n];
    // Faces whose width is width_x[i]; along x the last face takes the last cell's width.
    let n_direct = if D == 0 { n - 1 } else { n };
    let cz = g.centre[2][kp];
    for (jp, row) in g.face_rows(D, kp) {
        let ur = &ud[row..][..n];
        let cy = g.centre[1][jp];
        let w_row = g.width[D][[PAD, jp, kp][D].min(PAD + g.n[D] - 1)];
        // |u_d − w_d|/Δx_d at face i of the row; w_d does not depend on x_d, which is left 0.
        let rate = |i: usize, w_x: f64| -> f64 {
            let mut x = [0.0; 3];
            if D != 0 {
                x[0] = centre_x[i];
            }
            if D != 1 {
                x[1] = cy;
            }
            if D != 2 {
                x[2] = cz;
            }
            let w = if D == 0 { w_x } else { w_row };
            (ur[i] - frame.w(D, x)).abs() / w
        };
        let mut m_bits = 0u64;
        for i in 0..n_direct {
            m_bits = m_bits.max(rate(i, width_x[i]).to_bits());
        }
        for i in n_direct..n {
            m_bits = m_bits.max(rate(i, width_x[n - 2]).to_bits());
        }
        let m = f64::from_bits(m_bits);
        if m.is_nan() || m > best.0 {
            for i in 0..n {
                let w_x = if D == 0 { width_x[i.min(n - 2)] } else { 0.0 };
                let r = rate(i, w_x);
                if r.is_nan() || r > best.0 {
                    *best = (r, (row + i) * 3 + D);
                    if r.is_nan() {
                        return true;
                    }
                }
            }
        }
    }
    false
}

/// A padded face field in the Poisson face layout of direction d.
fn to_poisson_faces(g: &Grid, src: &[f64], d: usize) -> Vec<f64> {
    let mut m = g.n;
    m[d] += 1;
    // The faces in storage order are the Poisson layout's order (x fastest).
    let out: Vec<f64> = g.face_points(d).map(|(_, idx)| src[idx]).collect();
    debug_assert_eq!(out.len(), m[0] * m[1] * m[2]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Side;

    /// R's entries off the faces (ghost rows, columns and planes) are never written by a
    /// step: `flow::predict` zeroes only the face rows before the kernels add to them and
    /// relies on this. Checked after steps of a coarse quarter-domain sphere under no-slip,
    /// the wall model with Smagorinsky (the eddy form of diffusion) and Spalart–Allmaras with
    /// the wall model: every off-face entry of R^n and R^{n−1} still the +0.0 it was
    /// allocated with.
    #[test]
    fn the_step_writes_no_ghost_entry_of_r() {
        use crate::{Fluid, GridSpec, Shape, Turbulence, Wall, WallLayer};
        let cases = [
            (Turbulence::Laminar, Wall::NoSlip),
            (
                Turbulence::Smagorinsky { cs: 0.17 },
                Wall::Model(WallLayer::MixingLength),
            ),
            (
                Turbulence::SpalartAllmaras,
                Wall::Model(WallLayer::MixingLength),
            ),
        ];
        for (turbulence, wall) in cases {
            let (r, h) = (0.5, 0.25);
            let cfg = FlowConfig {
                grid: GridSpec {
                    h,
                    uniform_half_size: [r + 2.0 * h; 3],
                    far_field: 4.0 * r,
                    stretch: 1.1,
                    symmetry: [false, true, true],
                    refine: Vec::new(),
                },
                fluid: Fluid {
                    rho: 1000.0,
                    nu: 1e-4,
                },
                body: Shape::Sphere { radius: r },
                pivot: [0.0; 3],
                turbulence: turbulence.clone(),
                wall,
            };
            let mut sim = Simulation::new(cfg).expect("case");
            let v = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            sim.set_body_state([0.0; 6], v);
            for _ in 0..3 {
                sim.step_prescribed(0.05, v).expect("step");
            }
            let g = &sim.setup.grid;
            for d in 0..3 {
                let mut on_face = vec![false; g.len];
                g.face_points(d).for_each(|(_, idx)| on_face[idx] = true);
                for r in [&sim.state.rhs_prev[d], &sim.work.rhs[d]] {
                    assert!(r.iter().any(|x| *x != 0.0), "{turbulence:?}: R is all zero");
                    for (idx, x) in r.iter().enumerate() {
                        assert!(
                            on_face[idx] || x.to_bits() == 0,
                            "{turbulence:?}, {wall:?}: R_{d} = {x} at ghost {:?}",
                            g.position(idx)
                        );
                    }
                }
            }
        }
    }

    /// The face-by-face scan the row reduction replaced.
    fn plane_max_rate_per_face(
        g: &Grid,
        u: &[Vec<f64>; 3],
        frame: &Frame,
        kp: usize,
    ) -> (f64, usize) {
        let mut best = (0.0, 0);
        for d in 0..3 {
            for (p, idx) in g.face_points_in_plane(d, kp) {
                let x = face_centre(g, d, p);
                let w = g.width[d][p[d].min(PAD + g.n[d] - 1)];
                let r = (u[d][idx] - frame.w(d, x)).abs() / w;
                if r.is_nan() || r > best.0 {
                    best = (r, idx * 3 + d);
                    if r.is_nan() {
                        return best;
                    }
                }
            }
        }
        best
    }

    /// Row reduction = per-face scan (value bits and first location), on a stretched grid in
    /// a rotating frame, with repeated values (ties: the first face must win) and with a NaN
    /// (it must be found and reported where the per-face scan stops).
    #[test]
    fn row_max_rate_matches_per_face_scan() {
        let edges = crate::test_support::stretched_edges;
        let g = Grid::from_edges(
            [
                edges(8, -0.4, 1.07),
                edges(5, -0.3, 1.0),
                edges(6, 0.0, 1.12),
            ],
            [[Side::FarField; 2]; 3],
        );
        let mut seed = 777u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            // Coarse values so that equal rates (ties) occur.
            ((seed >> 60) as f64 - 8.0) * 0.25
        };
        let mut u: [Vec<f64>; 3] = [
            (0..g.len).map(|_| rnd()).collect(),
            (0..g.len).map(|_| rnd()).collect(),
            (0..g.len).map(|_| rnd()).collect(),
        ];
        let frame = Frame {
            v: [0.2, 0.0, -0.1, 0.3, -0.2, 0.5],
            pivot: [0.05, 0.0, 0.1],
        };
        let planes = PAD..PAD + g.n[2] + 1;
        for kp in planes.clone() {
            let (a, b) = (
                plane_max_rate(&g, &u, &frame, kp),
                plane_max_rate_per_face(&g, &u, &frame, kp),
            );
            assert_eq!((a.0.to_bits(), a.1), (b.0.to_bits(), b.1), "plane {kp}");
        }
        u[1][g.at(PAD + 3, PAD + 2, PAD + 4)] = f64::NAN;
        let (a, b) = (
            plane_max_rate(&g, &u, &frame, PAD + 4),
            plane_max_rate_per_face(&g, &u, &frame, PAD + 4),
        );
        assert!(a.0.is_nan());
        assert_eq!(a.1, b.1);
    }
}
