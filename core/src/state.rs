//! The simulation state: everything a checkpoint holds to continue a run bit for bit.

use crate::integrate::RunStats;
use crate::subsystem::SubsystemSnapshot;
use serde::{Deserialize, Serialize};

/// Magic bytes at the start of a serialized [`State`].
pub const STATE_MAGIC: &[u8; 8] = b"MBSSTATE";
/// Version of the serialized layout.
pub const STATE_VERSION: u32 = 1;

/// One accepted past state.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PastPoint {
    /// Time (s).
    pub t: f64,
    /// Positions (global size).
    pub q: Vec<f64>,
    /// Velocities (global size).
    pub v: Vec<f64>,
    /// Accelerations, when known (global size).
    pub a: Option<Vec<f64>>,
}

/// Past values the multistep methods need.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct History {
    /// Accepted states before the current one, most recent first (at most a few).
    pub past: Vec<PastPoint>,
    /// Acceleration at the current time (global size): the predictor of the next step and
    /// the first kick of velocity Verlet.
    pub accel: Option<Vec<f64>>,
    /// Accepted steps since the step was last halved.
    pub good_steps: u32,
}

impl History {
    /// Forgets the past (after a change of topology).
    pub fn clear(&mut self) {
        self.past.clear();
        self.accel = None;
    }
}

/// Everything needed to continue a run: time, coordinates, integrator history, and the
/// snapshots of the subsystems (main system first).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Time (s).
    pub t: f64,
    /// Current step size (s).
    pub h: f64,
    /// Global positions: main-system dofs first, then each subsystem's (m, rad) (n).
    pub q: Vec<f64>,
    /// Global velocities (m/s, rad/s) (n).
    pub v: Vec<f64>,
    /// Number of dofs of each subsystem, main system first.
    pub layout: Vec<usize>,
    /// Integrator history.
    pub history: History,
    /// Totals of the run so far.
    pub stats: RunStats,
    /// Subsystem snapshots (filled by [`crate::Simulation::snapshot`]), main system first.
    pub subsystems: Vec<SubsystemSnapshot>,
}

/// Why bytes are not a state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StateDecodeError {
    /// Not a state file.
    #[error("not a simulation state (bad magic bytes)")]
    BadMagic,
    /// Made by a newer version.
    #[error("state format version {found} is newer than this program's {supported}")]
    TooNew {
        /// Version in the file.
        found: u32,
        /// Version this program writes.
        supported: u32,
    },
    /// Truncated or corrupt.
    #[error("corrupt state: {0}")]
    Corrupt(String),
}

impl State {
    /// Serializes to bytes: magic, version, then postcard (f64 bits exactly).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(16 + 16 * self.q.len());
        out.extend_from_slice(STATE_MAGIC);
        out.extend_from_slice(&STATE_VERSION.to_le_bytes());
        out.extend(postcard::to_stdvec(self).expect("states serialize"));
        out
    }

    /// Reads bytes written by [`State::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, StateDecodeError> {
        if bytes.len() < 12 || &bytes[..8] != STATE_MAGIC {
            return Err(StateDecodeError::BadMagic);
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
        if version > STATE_VERSION {
            return Err(StateDecodeError::TooNew {
                found: version,
                supported: STATE_VERSION,
            });
        }
        postcard::from_bytes(&bytes[12..]).map_err(|e| StateDecodeError::Corrupt(e.to_string()))
    }

    /// A 64-bit FNV-1a hash of the serialized state, for determinism checks.
    pub fn hash(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in self.to_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        h
    }
}
