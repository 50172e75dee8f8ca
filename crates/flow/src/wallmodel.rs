//! Wall model for the immersed boundary (`Wall::Model`, issue 9; docs/numerics.md, "Wall
//! model"): the resolved flow keeps the free-slip cut-cell treatment (exact for potential
//! flow) and feels the wall through a modelled wall shear stress from a thin-boundary-layer
//! column solved in 1-D along the wall normal at every wall face (the non-equilibrium wall
//! model of wall-modelled LES, Kawai & Larsson 2012; Park & Moin 2014).
//!
//! One column per velocity face with a wall link (component `comp` of the face). With the
//! slip velocity of the resolved flow relative to the wall, U_e = u_f − w_f, and the deficit
//! v(y, t) = U_e(t) − u_rel(y, t), the thin-layer equation with the outer pressure gradient
//! taken from the outer flow's tangential acceleration (−(1/ρ)∂p/∂s − a_wall = dU_e/dt)
//!
//! ```text
//! ∂u_rel/∂t = dU_e/dt + ∂/∂y[(ν+ν_t) ∂u_rel/∂y]  ⇔  ∂v/∂t = ∂/∂y[(ν+ν_t) ∂v/∂y],
//! v(0) = U_e (no slip on the wall),   v(y_m) = 0 (the resolved flow at the matching height),
//! τ_w/ρ = (ν+ν_t) ∂u_rel/∂y|₀ = −ν ∂v/∂y|₀,
//! ```
//!
//! is Stokes' second problem exactly for a laminar oscillating wall, and at steady state the
//! constant-stress layer (equilibrium wall model). ν_t = κ y u_τ [1 − exp(−y⁺/A⁺)]² with
//! κ = 0.41, A⁺ = 17 (Cabot & Moin 2000; Kawai & Larsson 2012) in the `MixingLength` layer,
//! 0 in the `Laminar` one. The friction velocity of ν_t is that of the whole wall stress
//! vector, u_τ = |τ_w/ρ|^{1/2}, not of the column's own component: each column is one
//! Cartesian component of the layer, and an eddy viscosity formed from one component's stress
//! alone makes the layer's response nonlinear in the direction of the slip (a cross-flow of
//! a tenth of the stream, matched 30 mm off a towed hull, would feel a sixth of its stress).
//! The other two components of τ_w come from the columns of the other components at the four
//! faces around the column's face (their mean; the staggered neighbours), at t^n like the
//! column's own (Park & Moin 2014 solve the two wall-parallel components with one ν_t).
//! Time: BDF2 (variable step, L-stable: the near-wall nodes have
//! νΔt/Δy² ~ 10², where Crank–Nicolson rings), Euler on the first step; ν_t lagged one step.
//!
//! The stress enters the resolved momentum as −τ_w S_f/(ρ V_f) in the explicit right-hand
//! side (AB2 with the rest of R), S_f the wall area of the face's momentum cell, V_f that
//! cell's volume (the measure of the no-slip wall term), and the body receives exactly what
//! the fluid loses, Σ S_f τ_w (with the same AB2 weights). The column is advanced at the end of
//! each step from the projected velocity u^{n+1}.

use crate::mask::{rigid_velocity, Mask};
use crate::WallLayer;

/// Von Kármán constant of the mixing length.
pub const KAPPA: f64 = 0.41;
/// Van Driest damping constant of the wall-model eddy viscosity (17 with the squared damping
/// and ν_t ∝ u_τ y: Cabot & Moin 2000, Kawai & Larsson 2012, Park & Moin 2014). Its log-law
/// intercept is B = 5.14–5.20 (quadrature in the tests), Coles' 5.2 (κ = 0.41).
pub const A_PLUS: f64 = 17.0;
/// Intervals of a column.
pub const INTERVALS: usize = 40;
/// Geometric growth of the column spacing: the first spacing is (r − 1)/(r^N − 1) = 5.6e-4 of
/// the height, 11 µm under a 20 mm matching height (32 cells per sphere diameter at R = 0.31
/// m): 1/40 of the 0.45 mm Stokes layer, and y⁺ < 1 up to y_m⁺ ≈ 1800 in a turbulent layer.
/// 15 nodes lie inside the Stokes thickness δ = √(2ν/ω) at that height.
pub const GROWTH: f64 = 1.15;
/// Smallest matching height as a fraction of the link length: a face whose centre lies on or
/// inside the wall (partly wet faces) still represents the outer flow a fraction of a cell
/// away (the resolved flow is free-slip: it knows nothing of the layer).
pub const MIN_HEIGHT_FRACTION: f64 = 0.25;

const NODES: usize = INTERVALS + 1;

/// One wall column.
#[derive(Clone, Debug)]
pub struct Column {
    /// Velocity component and padded face index of the resolved node it is matched to.
    pub comp: usize,
    pub padded: usize,
    /// Face centre (where the wall-relative slip u_f − w is taken) [m].
    pub x_face: [f64; 3],
    /// Matching height y_m [m].
    pub height: f64,
    /// Σ S_l/V_l over the face's wall links [1/m]: the resolved acceleration per τ_w/ρ.
    pub area_over_volume: f64,
    /// Load on the body (force along `comp`, moment about the pivot) per unit wall stress,
    /// Σ S_l (e_comp, r_l × e_comp) [m², m³].
    pub unit_load: [f64; 6],
}

/// The wall columns of one flow: their set-up, built once from the mask (the profiles they
/// carry are the flow's state, [`Profiles`]).
#[derive(Clone, Debug)]
pub struct WallModel {
    pub columns: Vec<Column>,
    pub layer: WallLayer,
    nu: f64,
    /// Node positions as fractions of the height (0 at the wall, 1 at the matching height).
    eta: [f64; NODES],
    /// Per column, the columns of the other two components (in the order c + 1, c + 2) at the
    /// four faces around its face centre, `NONE` where that face has no column: where the
    /// rest of the wall stress vector is read for the eddy viscosity's u_τ.
    partners: Vec<[[u32; 4]; 2]>,
}

/// The columns' state: deficit profiles v = U_e − u_rel at t^n and t^{n−1}, `NODES` per
/// column in column order [m/s]. Part of the flow's checkpointed state (both levels: the
/// BDF2 step reads t^{n−1}).
///
/// Under `MixingLength`, also the effective viscosity of each column's first interval with
/// which the step to t^n (t^{n−1}) was taken, `nu_first` (`nu_first_prev`) [m²/s]: the wall
/// stress is that interval's flux (see [`WallModel::stress`]). Empty for `Laminar`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Profiles {
    pub v: Vec<f64>,
    pub v_prev: Vec<f64>,
    pub nu_first: Vec<f64>,
    pub nu_first_prev: Vec<f64>,
}

/// No partner column at that face.
const NONE: u32 = u32::MAX;

/// Node positions of a column, fractions of its height.
fn stretched_nodes() -> [f64; NODES] {
    let total = GROWTH.powi(INTERVALS as i32) - 1.0;
    std::array::from_fn(|k| (GROWTH.powi(k as i32) - 1.0) / total)
}

impl WallModel {
    /// One column per face that has wall links (the links of a face are consecutive in the
    /// mask). The wall area a link stands for is S_l = A_l |n_dir|, A_l the link's area and
    /// n_dir the wall normal's component along the link (from the signed distances at the
    /// link's ends): over a plane wall the links along `dir` number |n_dir| per cell area, so
    /// Σ S_l is the wall area for every component.
    /// `stride`: the padded layout's strides (grid.rs), to find each column's partners.
    pub fn new(
        mask: &Mask,
        stride: [usize; 3],
        pivot: [f64; 3],
        nu: f64,
        layer: WallLayer,
    ) -> Self {
        let mut columns: Vec<Column> = Vec::new();
        let links = mask.crossing_links();
        let mut i = 0;
        while i < links.len() {
            let (comp, face) = (links[i].comp, links[i].padded);
            let mut col = Column {
                comp,
                padded: face,
                x_face: links[i].x_face,
                height: links[i]
                    .wall_distance
                    .max(MIN_HEIGHT_FRACTION * links[i].dist),
                area_over_volume: 0.0,
                unit_load: [0.0; 6],
            };
            while i < links.len() && links[i].comp == comp && links[i].padded == face {
                let l = &links[i];
                let s = l.area * l.normal_cos;
                col.area_over_volume += l.area_over_volume * l.normal_cos;
                col.unit_load[comp] += s;
                let r = [0, 1, 2].map(|e| l.x_wall[e] - pivot[e]);
                // Moment r × e_comp: (r × e_c)_{c+1} = r_{c+2}, (r × e_c)_{c+2} = −r_{c+1}
                // (the moment conjugate to Ω in w = V + Ω × r, mask::rigid_velocity).
                let (a, b) = ((comp + 1) % 3, (comp + 2) % 3);
                col.unit_load[3 + a] += r[b] * s;
                col.unit_load[3 + b] -= r[a] * s;
                i += 1;
            }
            if col.area_over_volume > 0.0 {
                columns.push(col);
            }
        }
        let partners = partner_columns(&columns, stride);
        Self {
            partners,
            columns,
            layer,
            nu,
            eta: stretched_nodes(),
        }
    }

    /// The profiles at rest (zero deficit), sized for these columns: the initial state.
    pub fn initial_profiles(&self) -> Profiles {
        let n = self.columns.len() * NODES;
        let first = match self.layer {
            WallLayer::MixingLength => vec![self.nu; self.columns.len()],
            WallLayer::Laminar => Vec::new(),
        };
        Profiles {
            v: vec![0.0; n],
            v_prev: vec![0.0; n],
            nu_first: first.clone(),
            nu_first_prev: first,
        }
    }

    /// u_τ of column c from the profiles `v` (t^n): |τ_w/ρ|^{1/2} with the column's own
    /// component and, for each other component, the mean over its partner columns.
    fn friction_velocity(&self, c: usize, v: &[f64], nu_first: &[f64]) -> f64 {
        let own = self.stress_of(c, v, nu_first);
        let mut t2 = own * own;
        for group in &self.partners[c] {
            let (mut sum, mut count) = (0.0, 0usize);
            for &p in group.iter().filter(|&&p| p != NONE) {
                sum += self.stress_of(p as usize, v, nu_first);
                count += 1;
            }
            if count > 0 {
                let m = sum / count as f64;
                t2 += m * m;
            }
        }
        t2.sqrt().sqrt()
    }

    /// τ_w/ρ of column c at t^n [m²/s²] (along the column's component, on the body).
    ///
    /// `Laminar`: ν ∂v/∂y at the wall, second order one-sided (Stokes' layer: the curvature
    /// of the profile near the wall matters). `MixingLength`: the flux of the first interval,
    /// ν₁ (v₀ − v₁)/y₁, with ν₁ the interval's exact effective viscosity (`first_interval_nu`)
    /// of the step that gave the profile. At steady state every interval of the column carries
    /// the same flux, so this is the layer's stress whatever y⁺ the first node has; ν ∂v/∂y
    /// from the nodes reads low by the factor ν₁/ν once the first node leaves the viscous
    /// sublayer (a plate at Re 10⁸ on 50 mm cells, first node at y⁺ ≈ 30: −71 %).
    pub fn stress(&self, profiles: &Profiles, c: usize) -> f64 {
        self.stress_of(c, &profiles.v, &profiles.nu_first)
    }

    fn stress_of(&self, c: usize, v: &[f64], nu_first: &[f64]) -> f64 {
        // Only the first nodes: u_τ reads up to nine stresses per column and step.
        let h = self.columns[c].height;
        let v = &v[c * NODES..(c + 1) * NODES];
        match self.layer {
            WallLayer::Laminar => {
                let y = [self.eta[0] * h, self.eta[1] * h, self.eta[2] * h];
                -self.nu * wall_gradient(&y, v)
            }
            WallLayer::MixingLength => {
                nu_first[c] * (v[0] - v[1]) / ((self.eta[1] - self.eta[0]) * h)
            }
        }
    }

    /// R ← R − τ_w S/(ρV) at every column face (τ_w at t^n), and the load on the body of this
    /// step's wall term, c_new F(τ^n) − c_old F(τ^{n−1}) (the AB2 weights the predictor gives
    /// the same terms), times ρ (no symmetry factor).
    pub fn add_source(
        &self,
        profiles: &Profiles,
        rhs: &mut [Vec<f64>; 3],
        rho: f64,
        c_new: f64,
        c_old: f64,
    ) -> [f64; 6] {
        let mut load = [0.0; 6];
        for (c, col) in self.columns.iter().enumerate() {
            let tau = self.stress_of(c, &profiles.v, &profiles.nu_first);
            rhs[col.comp][col.padded] -= col.area_over_volume * tau;
            let tau_old = if c_old != 0.0 {
                self.stress_of(c, &profiles.v_prev, &profiles.nu_first_prev)
            } else {
                0.0
            };
            let w = rho * (c_new * tau - c_old * tau_old);
            for j in 0..6 {
                load[j] += w * col.unit_load[j];
            }
        }
        load
    }

    /// Advance every column to t^{n+1} with the wall value U_e = u^{n+1}_f − w_f(V^{n+1}).
    /// `dt_prev`: the previous step (None: first step, backward Euler).
    pub fn advance(
        &self,
        profiles: &mut Profiles,
        u: &[Vec<f64>; 3],
        v_body: &[f64; 6],
        pivot: [f64; 3],
        dt: f64,
        dt_prev: Option<f64>,
    ) {
        // The new profiles go into the t^{n−1} slots (each is read only by its own column's
        // step, before it is overwritten), so that `profiles.v` stays at t^n for the whole
        // pass: the partners' stresses in u_τ must not be the new ones. Then the two swap.
        for c in 0..self.columns.len() {
            let col = &self.columns[c];
            let u_e = u[col.comp][col.padded] - rigid_velocity(v_body, col.x_face, pivot, col.comp);
            let u_tau = match self.layer {
                WallLayer::MixingLength => {
                    self.friction_velocity(c, &profiles.v, &profiles.nu_first)
                }
                WallLayer::Laminar => 0.0,
            };
            let h = col.height;
            let y = self.eta.map(|e| e * h);
            let range = c * NODES..(c + 1) * NODES;
            let (new, nu_first) = step_column(
                &y,
                &profiles.v[range.clone()],
                &profiles.v_prev[range.clone()],
                u_e,
                self.nu,
                self.layer,
                u_tau,
                dt,
                dt_prev,
            );
            profiles.v_prev[range].copy_from_slice(&new);
            if let Some(slot) = profiles.nu_first_prev.get_mut(c) {
                *slot = nu_first;
            }
        }
        std::mem::swap(&mut profiles.v, &mut profiles.v_prev);
        std::mem::swap(&mut profiles.nu_first, &mut profiles.nu_first_prev);
    }
}

/// For each column of component c at padded face p, the columns of component c' ≠ c at the
/// four c'-faces nearest its centre: c'-face q sits at the centre of cell q along c and on
/// the edge q along c', the c-face at the edge p along c and the centre of cell p along c',
/// so q ∈ p + {0, −stride[c]} + {0, +stride[c']} (the usual staggered neighbours).
fn partner_columns(columns: &[Column], stride: [usize; 3]) -> Vec<[[u32; 4]; 2]> {
    let index: std::collections::HashMap<(usize, usize), u32> = columns
        .iter()
        .enumerate()
        .map(|(i, c)| ((c.comp, c.padded), i as u32))
        .collect();
    columns
        .iter()
        .map(|col| {
            let c = col.comp;
            std::array::from_fn(|g| {
                let other = (c + 1 + g) % 3;
                let mut found = [NONE; 4];
                for (slot, (back, up)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
                    let q = (col.padded + up * stride[other]).checked_sub(back * stride[c]);
                    if let Some(&i) = q.and_then(|q| index.get(&(other, q))) {
                        found[slot] = i;
                    }
                }
                found
            })
        })
        .collect()
}

/// ∂v/∂y at y = 0, second order one-sided on the first three (unequal) spacings.
fn wall_gradient(y: &[f64], v: &[f64]) -> f64 {
    let (h1, h2) = (y[1] - y[0], y[2] - y[1]);
    -(2.0 * h1 + h2) / (h1 * (h1 + h2)) * v[0] + (h1 + h2) / (h1 * h2) * v[1]
        - h1 / (h2 * (h1 + h2)) * v[2]
}

/// One implicit step of a column: BDF2 (Euler without `dt_prev`) of ∂v/∂t = ∂_y(ν_e ∂_y v) on
/// nodes `y`, v(0) = `u_wall`, v(y_N) = 0, ν_e = ν + ν_t with ν_t from the friction velocity
/// `u_tau` of the wall stress at t^n (unused by the laminar layer). Returns the new profile
/// and the effective viscosity of its first interval (ν for the laminar layer).
#[allow(clippy::too_many_arguments)]
fn step_column(
    y: &[f64; NODES],
    v: &[f64],
    v_prev: &[f64],
    u_wall: f64,
    nu: f64,
    layer: WallLayer,
    u_tau: f64,
    dt: f64,
    dt_prev: Option<f64>,
) -> ([f64; NODES], f64) {
    let (a0, a1, a2) = match dt_prev {
        Some(dp) => {
            let w = dt / dp;
            ((1.0 + 2.0 * w) / (1.0 + w), -(1.0 + w), w * w / (1.0 + w))
        }
        None => (1.0, -1.0, 0.0),
    };
    // Effective viscosity at the mid-points k+½, k = 0..N−1; the first interval's exact
    // (first_interval_nu): from the wall ν_e rises from ν by orders of magnitude once the
    // first node lies above the viscous sublayer, where the mid-point value is far off.
    let mut nu_mid = [nu; INTERVALS];
    if layer == WallLayer::MixingLength {
        for (k, nm) in nu_mid.iter_mut().enumerate().skip(1) {
            let ym = 0.5 * (y[k] + y[k + 1]);
            *nm = mixing_length_nu(ym, nu, u_tau);
        }
        nu_mid[0] = first_interval_nu(y[1] - y[0], nu, u_tau);
    }
    // Tridiagonal system for the interior nodes 1..N−1 (Thomas, no pivoting: diagonally
    // dominant since a0 > 0 and the off-diagonals are negative).
    let mut cp = [0.0; NODES];
    let mut dp = [0.0; NODES];
    let mut out = [0.0; NODES];
    out[0] = u_wall;
    for k in 1..INTERVALS {
        let m = 0.5 * (y[k + 1] - y[k - 1]);
        let lo = dt * nu_mid[k - 1] / ((y[k] - y[k - 1]) * m);
        let up = dt * nu_mid[k] / ((y[k + 1] - y[k]) * m);
        let diag = a0 + lo + up;
        let mut rhs = -a1 * v[k] - a2 * v_prev[k];
        let lower = if k == 1 {
            rhs += lo * u_wall;
            0.0
        } else {
            -lo
        };
        let upper = if k == INTERVALS - 1 { 0.0 } else { -up };
        let denom = diag - lower * cp[k - 1];
        cp[k] = upper / denom;
        dp[k] = (rhs - lower * dp[k - 1]) / denom;
    }
    for k in (1..INTERVALS).rev() {
        out[k] = dp[k] - cp[k] * out[k + 1];
    }
    (out, nu_mid[0])
}

/// ν_e = ν + κ y u_τ [1 − exp(−y⁺/A⁺)]², the mixing-length layer's effective viscosity.
fn mixing_length_nu(y: f64, nu: f64, u_tau: f64) -> f64 {
    let damping = 1.0 - (-y * u_tau / (nu * A_PLUS)).exp();
    nu + KAPPA * y * u_tau * damping * damping
}

/// The effective viscosity that carries a constant stress across [0, y₁] exactly: ν₁ with
/// ν₁/y₁ = 1/∫₀^{y₁} dy/ν_e(y) (the conductances of a constant-flux layer add in series).
/// Quadrature: 3-point Gauss–Legendre on 20 pieces that halve towards the wall, the smallest
/// y₁/2¹⁹ (ν_e − ν ∝ y³ there); on each piece [a, 2a] a 1/y integrand (the log layer) is
/// integrated to 4·10⁻⁵ relative, and the damped part is smoother.
fn first_interval_nu(y1: f64, nu: f64, u_tau: f64) -> f64 {
    const PIECES: i32 = 20;
    const X: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
    const W: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
    let mut resistance = 0.0;
    let mut lo = 0.0;
    for i in 0..PIECES {
        let hi = y1 * 0.5f64.powi(PIECES - 1 - i);
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        for (x, w) in X.iter().zip(W) {
            resistance += w * half / mixing_length_nu(mid + half * x, nu, u_tau);
        }
        lo = hi;
    }
    y1 / resistance
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A column of height `h`, its state and a step driver.
    struct Single {
        y: [f64; NODES],
        v: [f64; NODES],
        v_prev: [f64; NODES],
        dt_prev: Option<f64>,
        /// The first interval's effective viscosity of the last mixing-length step (the wall
        /// stress is that interval's flux, as `WallModel::stress`); None while laminar.
        nu_first: Option<f64>,
    }

    impl Single {
        fn new(h: f64) -> Self {
            Self {
                y: stretched_nodes().map(|e| e * h),
                v: [0.0; NODES],
                v_prev: [0.0; NODES],
                dt_prev: None,
                nu_first: None,
            }
        }
        fn step(&mut self, u_wall: f64, nu: f64, layer: WallLayer, dt: f64) {
            // A lone column: the whole wall stress is its own.
            let u_tau = self.stress(nu).abs().sqrt();
            let (new, nu_first) = step_column(
                &self.y,
                &self.v,
                &self.v_prev,
                u_wall,
                nu,
                layer,
                u_tau,
                dt,
                self.dt_prev,
            );
            self.v_prev = self.v;
            self.v = new;
            self.dt_prev = Some(dt);
            self.nu_first = (layer == WallLayer::MixingLength).then_some(nu_first);
        }
        fn stress(&self, nu: f64) -> f64 {
            match self.nu_first {
                Some(n1) => n1 * (self.v[0] - self.v[1]) / (self.y[1] - self.y[0]),
                None => -nu * wall_gradient(&self.y, &self.v),
            }
        }
    }

    /// A column of height `h` under a constant outer velocity `u_e`, driven to its steady
    /// state in pseudo-time (Δt from 10⁻⁴ s growing by 1.1 per step to 1 s; the lagged ν_t
    /// converges with it), `steps` steps and one more; returns it and its wall stress, which
    /// must not change in the last step.
    fn steady_column(h: f64, nu: f64, u_e: f64, steps: usize) -> (Single, f64) {
        let mut col = Single::new(h);
        let mut dt = 1e-4;
        for _ in 0..steps {
            col.step(u_e, nu, WallLayer::MixingLength, dt);
            dt = (dt * 1.1).min(1.0);
        }
        let last = col.stress(nu);
        col.step(u_e, nu, WallLayer::MixingLength, dt);
        let tau = col.stress(nu);
        assert!(
            ((tau - last) / tau).abs() < 1e-9,
            "not steady: {last} → {tau}"
        );
        (col, tau)
    }

    /// Stokes' second problem: outer slip U₀ sin ωt over a wall at rest. Exact wall stress
    /// τ_w/ρ = √2 ν U₀/δ sin(ωt + π/4), δ = √(2ν/ω). Thesis sphere: ν = 1e-6, T = 0.6455 s,
    /// Δt = T/56, matching height 20 mm (a 32-cells/D face), U₀ = 0.73 m/s (1.5 × e_i ω).
    #[test]
    fn laminar_column_reproduces_stokes_second_problem() {
        let (nu, period, u0, h) = (1.0e-6, 0.645_53, 0.73, 0.02);
        let omega = 2.0 * PI / period;
        let delta = (2.0 * nu / omega).sqrt();
        let steps_per_period = 56;
        let dt = period / steps_per_period as f64;
        let mut col = Single::new(h);
        // Eight periods, the last one fitted: the start-up transient from rest has decayed
        // (it is within the asserted bound at 8 periods; 4 gave the same to 0.1 %).
        let periods = 8;
        let (mut c_sin, mut c_cos) = (0.0, 0.0);
        for n in 1..=periods * steps_per_period {
            let t = n as f64 * dt;
            col.step(u0 * (omega * t).sin(), nu, WallLayer::Laminar, dt);
            if n > (periods - 1) * steps_per_period {
                // Fourier projection over the last period (rectangle rule: exact for the
                // first harmonic on equally spaced samples).
                let tau = col.stress(nu);
                c_sin += 2.0 / steps_per_period as f64 * tau * (omega * t).sin();
                c_cos += 2.0 / steps_per_period as f64 * tau * (omega * t).cos();
            }
        }
        let amp = (c_sin * c_sin + c_cos * c_cos).sqrt();
        let phase = c_cos.atan2(c_sin);
        let amp_exact = 2f64.sqrt() * nu * u0 / delta;
        // Time error: BDF2 replaces iω by s = (3 − 4z⁻¹ + z⁻²)/(2Δt), z = e^{iωΔt}; the
        // stress of the time-discrete layer is ∝ √s, so the expected deviation is
        // |√(s/iω)| − 1 in amplitude and arg √(s/iω) in phase (computed here, not guessed).
        let wdt = omega * dt;
        let (zr, zi) = (wdt.cos(), -wdt.sin()); // z⁻¹
        let (z2r, z2i) = ((2.0 * wdt).cos(), -(2.0 * wdt).sin()); // z⁻²
        let (sr, si) = (
            (3.0 - 4.0 * zr + z2r) / (2.0 * dt),
            (-4.0 * zi + z2i) / (2.0 * dt),
        );
        // s/(iω) = (si − i sr)/ω.
        let (qr, qi) = (si / omega, -sr / omega);
        let q_abs = (qr * qr + qi * qi).sqrt();
        let amp_time = q_abs.sqrt() - 1.0;
        let phase_time = 0.5 * qi.atan2(qr);
        // Space: 15 nodes in δ, first spacing δ/40; the three-point wall gradient and the
        // stretched three-point Laplacian are second order: (Δy/δ)² and (r − 1)² ≈ 2 %
        // relative on the layer's curvature; measured 0.16 % beyond the BDF2 symbol's
        // share; 1 % is allowed.
        let amp_err = amp / amp_exact - 1.0;
        let phase_err = phase - PI / 4.0;
        eprintln!(
            "Stokes column: amplitude {amp:.6e} vs {amp_exact:.6e} ({:+.3} %, BDF2 symbol {:+.3} %), phase {:.4} rad vs π/4 ({:+.4} rad, BDF2 symbol {:+.4} rad)",
            100.0 * amp_err,
            100.0 * amp_time,
            phase,
            phase_err,
            phase_time
        );
        assert!((amp_err - amp_time).abs() < 0.01, "{amp_err} vs {amp_time}");
        assert!(
            (phase_err - phase_time).abs() < 0.01,
            "{phase_err} vs {phase_time}"
        );
        // And the scheme's own error at this Δt is small in absolute terms.
        assert!(amp_err.abs() < 0.02 && phase_err.abs() < 0.02);
    }

    /// u⁺(y⁺) of the model's constant-stress layer, du⁺/dy⁺ = 1/(1 + κ y⁺ D(y⁺)), by the
    /// trapezoidal rule on 2·10⁵ log-spaced intervals (independent of the column).
    fn model_u_plus(y_plus: f64) -> f64 {
        let f = |y: f64| {
            let d = 1.0 - (-y / A_PLUS).exp();
            1.0 / (1.0 + KAPPA * y * d * d)
        };
        let n = 200_000;
        let (a, b) = (1e-4f64.ln(), y_plus.ln());
        let mut u = 1e-4;
        let mut y0 = 1e-4;
        for i in 1..=n {
            let y1 = (a + (b - a) * i as f64 / n as f64).exp();
            u += 0.5 * (f(y0) + f(y1)) * (y1 - y0);
            y0 = y1;
        }
        u
    }

    /// A steady turbulent layer: the column under a constant outer velocity settles to the
    /// constant-stress layer, whose log region is u⁺ = ln(y⁺)/κ + B.
    #[test]
    fn mixing_length_column_reproduces_the_log_law() {
        // Towing-like: U_e = 2 m/s matched 20 mm off the wall in water.
        let (nu, u_e, h) = (1.0e-6, 2.0, 0.02);
        let (col, tau) = steady_column(h, nu, u_e, 400);
        let u_tau = tau.sqrt();
        let y_top = h * u_tau / nu;
        eprintln!("log-law column: u_τ = {u_tau:.5} m/s, y_m⁺ = {y_top:.0}");
        // The matching point itself: U_e/u_τ against the model's own profile at y_m⁺. The
        // column has 40 stretched intervals (r = 1.15) over 5 decades of y⁺: second order,
        // its error on u⁺ is a few 0.1 %; 1 % is allowed.
        let up_top = u_e / u_tau;
        let up_model = model_u_plus(y_top);
        assert!(
            (up_top / up_model - 1.0).abs() < 0.01,
            "{up_top} vs {up_model}"
        );
        // The profile in the log region (y⁺ ≥ 50) against the log law with Coles' B = 5.2:
        // the model's own intercept is 5.14–5.20 there (quadrature, printed), the column adds
        // ≤ 1 % of u⁺ (≈ 0.2): 0.3 in u⁺ is allowed.
        let mut checked = 0;
        for k in 1..INTERVALS {
            let yp = col.y[k] * u_tau / nu;
            if yp < 50.0 {
                continue;
            }
            let up = (u_e - col.v[k]) / u_tau;
            let log_law = yp.ln() / KAPPA + 5.2;
            assert!(
                (up - log_law).abs() < 0.3,
                "y⁺ = {yp}: u⁺ = {up}, log law {log_law}"
            );
            checked += 1;
        }
        eprintln!(
            "model intercept B at y⁺ = 50, 100, 1000: {:.3} {:.3} {:.3}",
            model_u_plus(50.0) - 50f64.ln() / KAPPA,
            model_u_plus(100.0) - 100f64.ln() / KAPPA,
            model_u_plus(1000.0) - 1000f64.ln() / KAPPA
        );
        assert!(checked >= 8, "only {checked} nodes in the log region");
    }

    /// The same steady layer with the first node far above the viscous sublayer: a plate at
    /// Re 10⁸ on 50 mm cells (U_e = 1 m/s matched 37.5 mm off the wall, ν = 10⁻⁸), y_m⁺ ≈
    /// 10⁵, the first node at y⁺ ≈ 60. The wall stress is the first interval's flux with its
    /// exact effective viscosity, so U_e/u_τ still matches the model's own profile at y_m⁺
    /// (the quadrature above, independent of the column); the former ν ∂v/∂y from the nodes
    /// read u_τ² 3–4 times low here. 1 % as above (the column's second-order error, measured
    /// printed).
    #[test]
    fn mixing_length_column_holds_the_stress_above_the_sublayer() {
        let (nu, u_e, h) = (1.0e-8, 1.0, 0.0375);
        let (col, tau) = steady_column(h, nu, u_e, 600);
        let u_tau = tau.sqrt();
        let (y_top, y_first) = (h * u_tau / nu, col.y[1] * u_tau / nu);
        let (up_top, up_model) = (u_e / u_tau, model_u_plus(y_top));
        eprintln!(
            "first node y⁺ = {y_first:.1}, y_m⁺ = {y_top:.0}: U_e/u_τ = {up_top:.4}, model {up_model:.4}"
        );
        assert!(
            y_first > 30.0,
            "the case must put the first node above the sublayer"
        );
        assert!(
            (up_top / up_model - 1.0).abs() < 0.01,
            "{up_top} vs {up_model}"
        );
    }
}
