//! Bit-exact restart: every array the next step reads (velocity, AB2 history, pressure warm
//! start) and the body state, time, step count and last Δt, as raw little-endian f64.
//! The grid, mask and unit pressures are rebuilt from the case (deterministic). Format 4 adds
//! the wall-model column profiles (t^n and t^{n−1}) after the eight flow fields when the case
//! has `Wall::Model`. Format 5 adds a flags word after the grid size (bit 0: wall-model
//! columns, bit 1: the Spalart–Allmaras ν̃, which follows the other fields), so that a file
//! of another closure or wall is refused by name. Formats 3 and 4 (no ν̃) are still read for
//! cases without Spalart–Allmaras. Under Spalart–Allmaras ν_t is derived from ν̃ after the
//! load (not saved); flag bit 2 (2026-12-24) marks Smagorinsky's ν_t of the last predictor,
//! saved after ν̃, which `cfl_dt` reads before the next step (a format-5 file of a
//! Smagorinsky case written before then lacks it and is refused by its flags). Under the
//! `MixingLength` wall layer the profiles are followed by each column's first-interval
//! viscosity at t^n and t^{n−1} (57dcf21: the wall stress is that interval's flux); a
//! format-5 file of such a case written before then has two arrays fewer and is refused
//! ("field count differs").
//!
//! Writer and reader take the flow's [`State`] as a whole: its scalars (`State::scalars`)
//! and its arrays in one fixed order (`State::arrays`, `State::arrays_mut`, one list), so a
//! field added to the state is saved and loaded alike. Layout (format 5): magic, grid size
//! (3 × u64), flags (u64), steps (u64), 32 scalars (f64), the array count (u64), then per
//! array its length (u64) and values (f64).

use crate::flow::{State, STATE_SCALARS};
use crate::simulation::Simulation;
use crate::FlowError;
use std::path::Path;

const MAGIC: &[u8; 8] = b"FLOWCKP5";
/// The format before Spalart–Allmaras: no flags word, no ν̃.
const MAGIC_4: &[u8; 8] = b"FLOWCKP4";
/// The format before the wall model: the same layout without column profiles.
const MAGIC_3: &[u8; 8] = b"FLOWCKP3";

/// What the flags of a checkpoint say it holds, for the error message.
fn describe(flags: u64) -> String {
    format!(
        "{}, {}, {}",
        if flags & 1 != 0 {
            "wall model columns"
        } else {
            "no wall model"
        },
        if flags & 2 != 0 {
            "Spalart–Allmaras ν̃"
        } else {
            "no Spalart–Allmaras"
        },
        if flags & 4 != 0 {
            "Smagorinsky ν_t"
        } else {
            "no Smagorinsky"
        }
    )
}

pub fn save(sim: &Simulation, path: &Path) -> std::io::Result<()> {
    casefile::write_atomic(path, &encode(sim.grid().n, sim.checkpoint_state()))
}

/// The bytes of a format-5 checkpoint of `state` on a grid of `n` cells.
fn encode(n: [usize; 3], state: &State) -> Vec<u8> {
    let mut out: Vec<u8> = Vec::new();
    out.extend_from_slice(MAGIC);
    for n in n {
        out.extend_from_slice(&(n as u64).to_le_bytes());
    }
    out.extend_from_slice(&state.flags().to_le_bytes());
    out.extend_from_slice(&state.steps.to_le_bytes());
    for x in state.scalars() {
        out.extend_from_slice(&x.to_le_bytes());
    }
    let fields = state.arrays();
    out.extend_from_slice(&(fields.len() as u64).to_le_bytes());
    for f in fields {
        out.extend_from_slice(&(f.len() as u64).to_le_bytes());
        for x in f {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    out
}

fn bad(msg: &str) -> FlowError {
    FlowError::Io(std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        msg.to_string(),
    ))
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take8(&mut self) -> Result<[u8; 8], FlowError> {
        let s = self
            .bytes
            .get(self.pos..self.pos + 8)
            .ok_or_else(|| bad("checkpoint truncated"))?;
        self.pos += 8;
        let mut b = [0u8; 8];
        b.copy_from_slice(s);
        Ok(b)
    }
    fn u64(&mut self) -> Result<u64, FlowError> {
        Ok(u64::from_le_bytes(self.take8()?))
    }
    fn f64(&mut self) -> Result<f64, FlowError> {
        Ok(f64::from_le_bytes(self.take8()?))
    }
}

pub fn load(sim: &mut Simulation, path: &Path) -> Result<(), FlowError> {
    let bytes = std::fs::read(path)?;
    let n = sim.grid().n;
    decode(&bytes, n, sim.checkpoint_state_mut())?;
    sim.after_load();
    Ok(())
}

/// Read a checkpoint of formats 3–5 into `state` (sized for the case: its arrays give the
/// count and lengths the file must have). On an error `state` may be partly overwritten.
fn decode(bytes: &[u8], n: [usize; 3], state: &mut State) -> Result<(), FlowError> {
    let mut r = Reader { bytes, pos: 0 };
    let magic = r.take8()?;
    if &magic != MAGIC && &magic != MAGIC_4 && &magic != MAGIC_3 {
        return Err(bad("not a flow checkpoint"));
    }
    for n in n {
        if r.u64()? as usize != n {
            return Err(bad("checkpoint grid differs from the case's grid"));
        }
    }
    let want = state.flags();
    if &magic == MAGIC {
        let have = r.u64()?;
        if have != want {
            return Err(bad(&format!(
                "checkpoint holds {} but the case has {} (turbulence / wall differ)",
                describe(have),
                describe(want)
            )));
        }
    } else if want & 2 != 0 {
        return Err(bad(
            "checkpoint format 3/4 predates Spalart–Allmaras (it holds no ν̃): a SpalartAllmaras case cannot continue from it",
        ));
    } else if want & 4 != 0 {
        return Err(bad(
            "checkpoint format 3/4 holds no Smagorinsky ν_t: a Smagorinsky case cannot continue from it",
        ));
    }
    let steps = r.u64()?;
    let mut scalars = [0.0; STATE_SCALARS];
    for s in scalars.iter_mut() {
        *s = r.f64()?;
    }
    let nfields = r.u64()? as usize;
    let fields = state.arrays_mut();
    if nfields != fields.len() {
        return Err(bad("checkpoint field count differs"));
    }
    for f in fields {
        if r.u64()? as usize != f.len() {
            return Err(bad("checkpoint field length differs"));
        }
        for x in f.iter_mut() {
            *x = r.f64()?;
        }
    }
    state.steps = steps;
    state.set_scalars(&scalars);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wallmodel::Profiles;
    use crate::BodyState;

    /// A state of the given shape filled from a pseudo-random stream (finite values, so that
    /// `==` compares bits but for the sign of zero, which the stream does not produce).
    fn state(len: usize, cells: usize, wall: usize, sa: bool, seed: u64) -> State {
        state_les(len, cells, wall, sa, false, seed)
    }

    /// [`state`] with Smagorinsky's ν_t when `les`.
    fn state_les(len: usize, cells: usize, wall: usize, sa: bool, les: bool, seed: u64) -> State {
        let mut seed = seed;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 + 0.5
        };
        let mut v = |n: usize| (0..n).map(|_| rnd()).collect::<Vec<f64>>();
        State {
            u: [v(len), v(len), v(len)],
            rhs_prev: [v(len), v(len), v(len)],
            p: v(cells),
            p_solve: v(cells),
            wall: (wall > 0).then(|| Profiles {
                v: v(wall),
                v_prev: v(wall),
                nu_first: v(wall / 41),
                nu_first_prev: v(wall / 41),
            }),
            nu_tilde: sa.then(|| v(len)),
            nu_t_les: les.then(|| v(len)),
            body: BodyState {
                q: std::array::from_fn(|i| i as f64 + 0.25),
                v: std::array::from_fn(|i| i as f64 - 0.75),
                a: std::array::from_fn(|i| 2.0 * i as f64 + 0.125),
            },
            time: 1.375,
            steps: 17,
            dt_prev: Some(0.0625),
            force: std::array::from_fn(|i| 10.0 * i as f64 + 0.5),
            force_pressure: std::array::from_fn(|i| -(i as f64) - 0.5),
        }
    }

    /// Every part of the state comes back from its checkpoint bytes, for each combination of
    /// the optional arrays; a state of another closure or wall is refused.
    #[test]
    fn the_state_round_trips_whole() {
        let n = [3, 2, 2];
        for (wall, sa) in [(0, false), (41 * 3, false), (0, true), (41 * 2, true)] {
            let a = state(300, 12, wall, sa, 5);
            let bytes = encode(n, &a);
            let mut b = state(300, 12, wall, sa, 6);
            b.dt_prev = None;
            assert_ne!(a, b);
            decode(&bytes, n, &mut b).unwrap();
            assert_eq!(a, b, "wall {wall}, sa {sa}");
            let mut other = state(300, 12, if wall > 0 { 0 } else { 41 }, sa, 7);
            assert!(decode(&bytes, n, &mut other).is_err());
        }
        // Smagorinsky's ν_t (bit 2): round trip, and refused by a case without it.
        let a = state_les(300, 12, 0, false, true, 10);
        let mut b = state_les(300, 12, 0, false, true, 11);
        decode(&encode(n, &a), n, &mut b).unwrap();
        assert_eq!(a, b);
        let mut laminar = state(300, 12, 0, false, 12);
        assert!(decode(&encode(n, &a), n, &mut laminar).is_err());
        // No Δt yet (before the first step) is written as NaN and read back as None.
        let mut a = state(300, 12, 0, false, 8);
        a.dt_prev = None;
        let mut b = state(300, 12, 0, false, 9);
        decode(&encode(n, &a), n, &mut b).unwrap();
        assert_eq!(a, b);
    }
}
