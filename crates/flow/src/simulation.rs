//! The public driver: one flow case, stepped with a prescribed or a free body.

use crate::convection::Frame;
use crate::flow::Flow;
use crate::grid::{Grid, PAD};
use crate::mask::{face_centre, Geometry, Mask};
use crate::poisson::{Poisson, SolveStats};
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

/// A running flow case.
pub struct Simulation {
    cfg: FlowConfig,
    flow: Flow,
    poisson: Poisson,
    /// Poisson right-hand side, and p_0 of the last free step (the pressure with the free
    /// velocities set to zero: the warm start of the next free step's solve). A prescribed
    /// step solves into the flow's full pressure directly (no copy between layouts: the
    /// projection reads the pressure in the Poisson layout).
    rhs_p: Vec<f64>,
    p_solve: Vec<f64>,
    /// L⁻¹ g_j per DOF, computed when first needed (free DOFs only).
    unit_p: [Option<Vec<f64>>; 6],
    state: BodyState,
    time: f64,
    steps: u64,
    dt_prev: Option<f64>,
    force: [f64; 6],
    /// Pressure part of `force`.
    force_pressure: [f64; 6],
    /// Whole-body factor per force component under the mirror planes (0: cancels).
    sym_factor: [f64; 6],
    partials: Vec<(f64, usize)>,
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
            sim.flow.slip_ghosts = Some(crate::ghost::SlipGhosts::new(
                &sim.flow.grid,
                &sim.flow.mask,
                &ShapeGeometry(&cfg.body),
            ));
        }
        Ok(sim)
    }

    /// Assemble from a grid and mask (also used by the verification tests without a body).
    pub(crate) fn from_parts(cfg: FlowConfig, grid: Grid, mask: Mask, cs: Option<f64>) -> Self {
        let nc = grid.cells();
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
        let partials = vec![(0.0, 0); grid.dim[2]];
        let mut flow = Flow::new(
            grid,
            mask,
            cfg.pivot,
            cfg.fluid.rho,
            cfg.fluid.nu,
            cs,
            cfg.wall == Wall::NoSlip,
        );
        if let Wall::Model(layer) = cfg.wall {
            flow.wall_model = Some(crate::wallmodel::WallModel::new(
                &flow.mask,
                cfg.pivot,
                cfg.fluid.nu,
                layer,
            ));
        }
        if cfg.turbulence == crate::Turbulence::SpalartAllmaras {
            let mut sa = crate::spalart_allmaras::SpalartAllmaras::new(
                &flow.grid,
                &flow.mask,
                &ShapeGeometry(&cfg.body),
                cfg.fluid.nu,
            );
            if let Some(wm) = &flow.wall_model {
                sa.attach_wall_model(&flow.grid, &flow.mask, wm);
            }
            flow.nu_t = vec![0.0; flow.grid.len];
            sa.eddy_viscosity(&mut flow.nu_t);
            flow.sa = Some(sa);
        }
        Self {
            cfg,
            flow,
            poisson,
            rhs_p: vec![0.0; nc],
            p_solve: vec![0.0; nc],
            unit_p: Default::default(),
            state: BodyState::default(),
            time: 0.0,
            steps: 0,
            dt_prev: None,
            force: [0.0; 6],
            force_pressure: [0.0; 6],
            sym_factor,
            partials,
        }
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.flow.grid.cells()
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.steps
    }

    /// The case.
    pub fn config(&self) -> &FlowConfig {
        &self.cfg
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.flow.grid
    }

    /// The flow fields (velocity, pressure) for diagnostics.
    pub fn flow(&self) -> &Flow {
        &self.flow
    }

    /// Mutable flow fields (initial conditions of verification cases).
    pub fn flow_mut(&mut self) -> &mut Flow {
        &mut self.flow
    }

    /// Set the body's displacement and velocity (rate reset to 0); the rigid faces follow.
    pub fn set_body_state(&mut self, q: [f64; 6], v: [f64; 6]) {
        self.state = BodyState { q, v, a: [0.0; 6] };
        Flow::set_rigid(&self.flow.mask, self.cfg.pivot, &v, &mut self.flow.u);
    }

    /// Body state.
    pub fn state(&self) -> &BodyState {
        &self.state
    }

    /// Fluid force and moment about the pivot, body axes, from the last step (whole body).
    pub fn force(&self) -> [f64; 6] {
        self.force
    }

    /// Pressure part of [`Simulation::force`] (the rest is the wall shear).
    pub fn pressure_force(&self) -> [f64; 6] {
        self.force_pressure
    }

    /// Whole-body factor per force component under the mirror planes (0 where the component
    /// cancels by symmetry).
    pub fn symmetry_factor(&self) -> [f64; 6] {
        self.sym_factor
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
        let nu_max = self.flow.nu + self.flow.nu_t.iter().cloned().fold(0.0, f64::max);
        let h = self.flow.grid.h_min();
        let visc = if nu_max > 0.0 {
            h * h / (12.0 * nu_max)
        } else {
            f64::INFINITY
        };
        let sa = self
            .flow
            .sa
            .as_ref()
            .map_or(f64::INFINITY, |sa| sa.diffusion_dt(h));
        conv.min(visc).min(sa)
    }

    /// Largest |u − w|/Δx over the faces, with the padded index×3+component where it is.
    fn max_rate(&self) -> (f64, usize) {
        let g = &self.flow.grid;
        let u = &self.flow.u;
        let frame = Frame {
            v: self.state.v,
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
        let v_n = self.state.v;
        let frame = Frame {
            v: v_n,
            pivot: self.cfg.pivot,
        };
        self.flow.predict(dt, self.dt_prev, &frame, &v_new);
        let f_visc = self.viscous_force(&v_new);
        Flow::set_rigid(
            &self.flow.mask,
            self.cfg.pivot,
            &v_new,
            &mut self.flow.ustar,
        );
        let stats = self.solve_pressure(dt, &v_new, true)?;
        let f_p = self.pressure_force_of(&self.flow.p);
        self.force_pressure = f_p;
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
        let scale = self.flow.rho / dt;
        projection::divergence(
            &self.flow.grid,
            &self.flow.mask,
            &self.flow.ustar,
            scale,
            &mut self.rhs_p,
        );
        projection::add_body_flux(&self.flow.mask, v_body, scale, &mut self.rhs_p);
        let p = if full {
            &mut self.flow.p
        } else {
            &mut self.p_solve
        };
        Ok(self
            .poisson
            .solve_to_energy(&self.rhs_p, p, PRESSURE_ENERGY_TOL, POISSON_MAX_ITER)?)
    }

    /// Advance with the DOFs marked free moving under fluid force, springs and external load;
    /// the other DOFs keep their current velocity.
    pub fn step_free(&mut self, dt: f64, body: &FreeBody) -> Result<StepInfo, FlowError> {
        self.check_dt(dt)?;
        coupling::validate(body)?;
        for j in 0..6 {
            if body.free[j] && self.sym_factor[j] == 0.0 {
                return Err(FieldError::new(
                    format!("free_body.free[{j}]"),
                    "this DOF breaks a symmetry plane of the grid",
                )
                .into());
            }
        }
        self.check_symmetric_velocity("state.v", &self.state.v.clone())?;
        for j in 0..6 {
            if body.free[j] && self.unit_p[j].is_none() {
                self.unit_p[j] = Some(self.unit_pressure(j)?);
            }
        }
        let v_n = self.state.v;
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
        self.flow.predict(dt, self.dt_prev, &frame, &v_n);
        let f_visc = self.viscous_force(&v_n);
        Flow::set_rigid(&self.flow.mask, self.cfg.pivot, &v_n, &mut self.flow.ustar);
        let scale = self.flow.rho / dt;
        let stats = self.solve_pressure(dt, &v_fixed, false)?;
        let f0 = add6(&self.pressure_force_of(&self.p_solve), &f_visc);
        // K_ij = (ρ/Δt) · S_i Σ_c g_{c,i} (L⁻¹ g_j)_c.
        let mut k_fluid = [[0.0; 6]; 6];
        for j in 0..6 {
            if let Some(x) = &self.unit_p[j] {
                let fj = self.pressure_force_of(x);
                for i in 0..6 {
                    k_fluid[i][j] = scale * fj[i];
                }
            }
        }
        let v_new = coupling::solve(body, dt, &v_n, &self.state.q, &v_fixed, &f0, &k_fluid);
        // p = p_0 + Σ_j (ρ/Δt) V_j L⁻¹g_j, in one pass.
        let c: [f64; 6] = std::array::from_fn(|j| scale * v_new[j]);
        let units: [Option<(f64, &[f64])>; 6] =
            std::array::from_fn(|j| self.unit_p[j].as_deref().map(|x| (c[j], x)));
        let p0 = &self.p_solve;
        crate::par::for_chunks(&mut self.flow.p, |start, out| {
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
        self.force_pressure = [0, 1, 2, 3, 4, 5].map(|i| force[i] - f_visc[i]);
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
        let dt_over_rho = dt / self.flow.rho;
        projection::correct(
            &self.flow.grid,
            &self.flow.mask,
            &self.flow.ustar,
            &self.flow.p,
            dt_over_rho,
            &mut self.flow.u,
        );
        Flow::set_rigid(&self.flow.mask, self.cfg.pivot, &v_new, &mut self.flow.u);
        if let Some(wm) = &mut self.flow.wall_model {
            wm.advance(&self.flow.u, &v_new, self.cfg.pivot, dt, self.dt_prev);
        }
        if let Some(sa) = &mut self.flow.sa {
            // ν̃ after the momentum, from u^{n+1} in the frame at t^{n+1} (spalart_allmaras.rs).
            Flow::fill_ghosts(&self.flow.grid, &mut self.flow.u);
            let frame = Frame {
                v: v_new,
                pivot: self.cfg.pivot,
            };
            sa.advance(
                &self.flow.grid,
                &self.flow.mask,
                &self.flow.u,
                &frame,
                dt,
                self.flow.wall_model.as_ref(),
            );
            sa.eddy_viscosity(&mut self.flow.nu_t);
        }
        let v_n = self.state.v;
        for j in 0..6 {
            self.state.a[j] = (v_new[j] - v_n[j]) / dt;
            self.state.q[j] += 0.5 * dt * (v_n[j] + v_new[j]);
        }
        self.state.v = v_new;
        self.time += dt;
        self.steps += 1;
        self.dt_prev = Some(dt);
        self.force = force;
        let (max_velocity, location) = self.max_velocity();
        let (rate, at) = {
            let g = &self.flow.grid;
            let u = &self.flow.u;
            let frame = Frame {
                v: v_new,
                pivot: self.cfg.pivot,
            };
            crate::par::max_planes(&mut self.partials, PAD..PAD + g.n[2] + 1, |kp| {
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
                step: self.steps,
                time: self.time,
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
        let g = &self.flow.grid;
        let u = &self.flow.u;
        let (m, at) = crate::par::max_planes(&mut self.partials, PAD..PAD + g.n[2] + 1, |kp| {
            let mut best = (f64::NEG_INFINITY, 0);
            for d in 0..3 {
                let hi = g.face_end(d);
                if kp >= hi[2] {
                    continue;
                }
                for jp in PAD..hi[1] {
                    for ip in PAD..hi[0] {
                        let idx = g.at(ip, jp, kp);
                        let a = u[d][idx].abs();
                        if a.is_nan() && !best.0.is_nan() || a > best.0 {
                            best = (a, idx * 3 + d);
                        }
                    }
                }
            }
            best
        });
        (m, self.face_position(at))
    }

    fn face_position(&self, code: usize) -> [f64; 3] {
        let g = &self.flow.grid;
        let (idx, d) = (code / 3, code % 3);
        let kp = idx / g.stride[2];
        let jp = (idx % g.stride[2]) / g.stride[1];
        let ip = idx % g.stride[1];
        face_centre(g, d, [ip, jp, kp])
    }

    fn check_dt(&self, dt: f64) -> Result<(), FlowError> {
        casefile::require_positive("dt", dt).map_err(FlowError::from)
    }

    fn check_symmetric_velocity(&self, field: &str, v: &[f64; 6]) -> Result<(), FlowError> {
        for j in 0..6 {
            if !v[j].is_finite() {
                return Err(FieldError::new(format!("{field}[{j}]"), "must be finite").into());
            }
            if self.sym_factor[j] == 0.0 && v[j] != 0.0 {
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
        for bc in &self.flow.mask.body_cells {
            let pc = p[bc.cell];
            for j in 0..6 {
                f[j] += pc * bc.g[j];
            }
        }
        for j in 0..6 {
            f[j] *= self.sym_factor[j];
        }
        f
    }

    /// Wall shear taken from the momentum the wall term removed from the fluid: per link
    /// ρ ν A (u*_f − u_wall)/(θ dist) on the body under no-slip; under the wall model the
    /// predictor's own load (Σ S τ_w with its AB2 weights); zero under free slip.
    fn viscous_force(&self, v_wall: &[f64; 6]) -> [f64; 6] {
        let mut f = [0.0; 6];
        if self.flow.wall_model.is_some() {
            for j in 0..6 {
                f[j] = self.flow.wall_load[j] * self.sym_factor[j];
            }
            return f;
        }
        if !self.flow.no_slip {
            return f;
        }
        let fl = &self.flow;
        for l in &fl.mask.wall_links {
            let nu_l = fl.nu
                + if fl.nu_t.is_empty() {
                    0.0
                } else {
                    fl.nu_t[l.padded]
                };
            let ub = crate::mask::rigid_velocity(v_wall, l.x_wall, fl.pivot, l.comp);
            let fc =
                fl.rho * nu_l * l.area * (fl.ustar[l.comp][l.padded] - ub) / (l.theta * l.dist);
            f[l.comp] += fc;
            let r = [0, 1, 2].map(|e| l.x_wall[e] - fl.pivot[e]);
            // Moment r × (fc e_comp): (r × e_c)_{c+1} = r_{c+2}, (r × e_c)_{c+2} = −r_{c+1}.
            let (a, b) = ((l.comp + 1) % 3, (l.comp + 2) % 3);
            f[3 + a] += r[b] * fc;
            f[3 + b] -= r[a] * fc;
        }
        for j in 0..6 {
            f[j] *= self.sym_factor[j];
        }
        f
    }

    /// L⁻¹ g_j: the pressure of a unit velocity change of DOF j, times Δt/ρ.
    fn unit_pressure(&mut self, j: usize) -> Result<Vec<f64>, FlowError> {
        let mut rhs = vec![0.0; self.cells()];
        let mut e = [0.0; 6];
        e[j] = 1.0;
        projection::add_body_flux(&self.flow.mask, &e, 1.0, &mut rhs);
        let mut x = vec![0.0; self.cells()];
        self.poisson
            .solve(&rhs, &mut x, POISSON_TOL * 0.1, POISSON_MAX_ITER)?;
        Ok(x)
    }

    /// Discrete added-mass matrix of this grid, M_A = −ρ S_i g_i · L⁻¹ g_j over the DOFs the
    /// symmetry planes allow (whole body). Costs one Poisson solve per DOF.
    pub fn added_mass(&mut self) -> Result<[[f64; 6]; 6], FlowError> {
        let mut m = [[0.0; 6]; 6];
        for j in 0..6 {
            if self.sym_factor[j] == 0.0 {
                continue;
            }
            if self.unit_p[j].is_none() {
                self.unit_p[j] = Some(self.unit_pressure(j)?);
            }
            if let Some(x) = &self.unit_p[j] {
                let f = self.pressure_force_of(x);
                for i in 0..6 {
                    m[i][j] = -self.flow.rho * f[i];
                }
            }
        }
        Ok(m)
    }

    /// Column j of [`Simulation::added_mass`] alone (one Poisson solve, none when DOF j was
    /// free in a step: its unit pressure is kept); zero when a mirror plane cancels DOF j.
    pub fn added_mass_column(&mut self, j: usize) -> Result<[f64; 6], FlowError> {
        if self.sym_factor[j] == 0.0 {
            return Ok([0.0; 6]);
        }
        if self.unit_p[j].is_none() {
            self.unit_p[j] = Some(self.unit_pressure(j)?);
        }
        let f = self.unit_p[j]
            .as_ref()
            .map_or([0.0; 6], |x| self.pressure_force_of(x));
        Ok(f.map(|fi| -self.flow.rho * fi))
    }

    /// Benchmark hook: solve the last step's pressure system again from a zero guess (the
    /// step itself warm-starts) and return the iteration count. Allocates; not for the loop.
    #[doc(hidden)]
    pub fn bench_pressure_solve(&mut self) -> Result<usize, FlowError> {
        let mut p = vec![0.0; self.cells()];
        Ok(self
            .poisson
            .solve_to_energy(&self.rhs_p, &mut p, PRESSURE_ENERGY_TOL, POISSON_MAX_ITER)?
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

    /// Write u, p and β as a VTK rectilinear grid.
    pub fn write_vtk(&self, path: &std::path::Path) -> Result<(), FlowError> {
        crate::vtk::write(&self.flow, path)
    }

    /// Which optional state the checkpoint holds: bit 0 the wall-model columns, bit 1 ν̃.
    pub(crate) fn checkpoint_flags(&self) -> u64 {
        u64::from(self.flow.wall_model.is_some()) | (u64::from(self.flow.sa.is_some()) << 1)
    }

    /// After a checkpoint load: ν_t = ν̃ f_v1 from the loaded ν̃ (ν_t is derived, not saved).
    pub(crate) fn after_load(&mut self) {
        if let Some(sa) = &self.flow.sa {
            sa.eddy_viscosity(&mut self.flow.nu_t);
        }
    }

    pub(crate) fn checkpoint_parts(&mut self) -> CheckpointParts<'_> {
        let [u0, u1, u2] = &mut self.flow.u;
        let [r0, r1, r2] = &mut self.flow.rhs_prev;
        let mut fields = vec![u0, u1, u2, r0, r1, r2, &mut self.flow.p, &mut self.p_solve];
        if let Some(wm) = &mut self.flow.wall_model {
            fields.push(&mut wm.v);
            fields.push(&mut wm.v_prev);
        }
        if let Some(sa) = &mut self.flow.sa {
            fields.push(&mut sa.nu_tilde);
        }
        CheckpointParts {
            state: &mut self.state,
            time: &mut self.time,
            steps: &mut self.steps,
            dt_prev: &mut self.dt_prev,
            force: &mut self.force,
            force_pressure: &mut self.force_pressure,
            fields,
        }
    }

    pub(crate) fn checkpoint_view(&self) -> CheckpointView<'_> {
        let mut forces = [0.0; 12];
        forces[..6].copy_from_slice(&self.force);
        forces[6..].copy_from_slice(&self.force_pressure);
        let mut fields: Vec<&[f64]> = vec![
            &self.flow.u[0],
            &self.flow.u[1],
            &self.flow.u[2],
            &self.flow.rhs_prev[0],
            &self.flow.rhs_prev[1],
            &self.flow.rhs_prev[2],
            &self.flow.p,
            &self.p_solve,
        ];
        if let Some(wm) = &self.flow.wall_model {
            fields.push(&wm.v);
            fields.push(&wm.v_prev);
        }
        if let Some(sa) = &self.flow.sa {
            fields.push(&sa.nu_tilde);
        }
        (
            self.state,
            self.time,
            self.steps,
            self.dt_prev,
            forces,
            fields,
        )
    }
}

/// Body state, time, steps, last Δt, forces (total, pressure) and the field arrays.
pub(crate) type CheckpointView<'a> = (BodyState, f64, u64, Option<f64>, [f64; 12], Vec<&'a [f64]>);

pub(crate) struct CheckpointParts<'a> {
    pub state: &'a mut BodyState,
    pub time: &'a mut f64,
    pub steps: &'a mut u64,
    pub dt_prev: &'a mut Option<f64>,
    pub force: &'a mut [f64; 6],
    pub force_pressure: &'a mut [f64; 6],
    pub fields: Vec<&'a mut Vec<f64>>,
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
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (checked just above).
        return unsafe { max_rate_rows_avx2::<D>(g, ud, frame, kp, best) };
    }
    max_rate_rows::<D>(g, ud, frame, kp, best)
}

/// [`max_rate_rows`] with AVX2 enabled.
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn max_rate_rows_avx2<const D: usize>(
    g: &Grid,
    ud: &[f64],
    frame: &Frame,
    kp: usize,
    best: &mut (f64, usize),
) -> bool {
    max_rate_rows::<D>(g, ud, frame, kp, best)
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
    for jp in PAD..hi[1] {
        let row = g.at(PAD, jp, kp);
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
    let mut out = vec![0.0; m[0] * m[1] * m[2]];
    for k in 0..m[2] {
        for j in 0..m[1] {
            for i in 0..m[0] {
                out[i + m[0] * (j + m[1] * k)] = src[g.at(i + PAD, j + PAD, k + PAD)];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Side;

    /// The face-by-face scan the row reduction replaced.
    fn plane_max_rate_per_face(
        g: &Grid,
        u: &[Vec<f64>; 3],
        frame: &Frame,
        kp: usize,
    ) -> (f64, usize) {
        let mut best = (0.0, 0);
        for d in 0..3 {
            let hi = g.face_end(d);
            if kp >= hi[2] {
                continue;
            }
            for jp in PAD..hi[1] {
                for ip in PAD..hi[0] {
                    let idx = g.at(ip, jp, kp);
                    let x = face_centre(g, d, [ip, jp, kp]);
                    let pd = [ip, jp, kp][d];
                    let w = g.width[d][pd.min(PAD + g.n[d] - 1)];
                    let r = (u[d][idx] - frame.w(d, x)).abs() / w;
                    if r.is_nan() || r > best.0 {
                        best = (r, idx * 3 + d);
                        if r.is_nan() {
                            return best;
                        }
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
