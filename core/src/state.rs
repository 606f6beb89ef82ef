//! The simulation state: everything a checkpoint holds to continue a run bit for bit.

use crate::integrator::RunStats;
use crate::subsystem::{SnapshotStream, SubsystemSnapshot};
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
    /// The hash of the motion alone: the time, the coordinates and the velocities, bit for
    /// bit ([`crate::Simulation::motion_hash`]); a checkpoint's state can be matched against a
    /// summary with it without building a simulation.
    pub fn motion_hash(&self) -> u64 {
        fnv1a_of(|w| {
            w.write_all(&self.t.to_le_bytes())?;
            for x in self.q.iter().chain(&self.v) {
                w.write_all(&x.to_le_bytes())?;
            }
            Ok(())
        })
    }

    /// Serializes to bytes: magic, version, then postcard (f64 bits exactly).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        self.write_to(&mut out).expect("a vector takes every byte");
        out
    }

    /// Writes the bytes of [`State::to_bytes`] to `w` as they are produced, without holding
    /// them all in memory (a checkpoint of a large medium streams to its file).
    pub fn write_to<W: std::io::Write>(&self, mut w: W) -> std::io::Result<()> {
        w.write_all(STATE_MAGIC)?;
        w.write_all(&STATE_VERSION.to_le_bytes())?;
        write_postcard(self, &mut w)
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

    /// A 64-bit FNV-1a hash of the serialized state, for determinism checks. The bytes are
    /// hashed as they are produced and never held.
    pub fn hash(&self) -> u64 {
        fnv1a_of(|w| self.write_to(w))
    }

    /// Writes what [`State::write_to`] writes for this state with `count` snapshots in place
    /// of `self.subsystems`, which `snapshots` streams (so that no snapshot payload is held
    /// whole).
    pub(crate) fn write_with_snapshots(
        &self,
        w: &mut dyn std::io::Write,
        count: usize,
        snapshots: impl FnOnce(&mut SnapshotStream<'_>) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        // every field named, so that a field added to `State` fails to compile here rather
        // than make the streamed bytes differ
        let State {
            t,
            h,
            q,
            v,
            layout,
            history,
            stats,
            subsystems: _,
        } = self;
        let head = StateHead {
            t: *t,
            h: *h,
            q,
            v,
            layout,
            history,
            stats,
            snapshots: count as u64,
        };
        w.write_all(STATE_MAGIC)?;
        w.write_all(&STATE_VERSION.to_le_bytes())?;
        write_postcard(&head, &mut *w)?;
        snapshots(&mut SnapshotStream::new(w))
    }
}

// The fields of a `State` in its order, borrowed, with the number of snapshots where the
// snapshots' sequence starts (postcard writes a sequence as its length and then its items,
// so the snapshots can follow one by one).
#[derive(Serialize)]
struct StateHead<'a> {
    t: f64,
    h: f64,
    q: &'a [f64],
    v: &'a [f64],
    layout: &'a [usize],
    history: &'a History,
    stats: &'a RunStats,
    snapshots: u64,
}

/// Writes `value` in postcard form into `w`, failing with the writer's own error: postcard
/// reports any failed write as a full serialization buffer, which would turn "no space left on
/// device" into a message about buffers.
pub fn write_postcard<T: Serialize + ?Sized>(
    value: &T,
    w: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    // keeps the first error of the writer beneath
    struct Keeping<'a> {
        w: &'a mut dyn std::io::Write,
        error: Option<std::io::Error>,
    }
    impl std::io::Write for Keeping<'_> {
        fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
            self.w.write(bytes).map_err(|e| {
                if e.kind() == std::io::ErrorKind::Interrupted {
                    return e;
                }
                let told = std::io::Error::new(e.kind(), e.to_string());
                self.error.get_or_insert(e);
                told
            })
        }

        fn flush(&mut self) -> std::io::Result<()> {
            self.w.flush()
        }
    }
    let mut keeping = Keeping { w, error: None };
    match postcard::to_io(value, &mut keeping) {
        Ok(_) => Ok(()),
        Err(e) => Err(keeping.error.unwrap_or_else(|| std::io::Error::other(e))),
    }
}

/// The 64-bit FNV-1a hash of the bytes that `write` writes.
pub fn fnv1a_of(write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>) -> u64 {
    let mut h = Fnv1a(0xcbf2_9ce4_8422_2325);
    write(&mut h).expect("hashing takes every byte");
    h.0
}

// a 64-bit FNV-1a hash that bytes are written into
struct Fnv1a(u64);

impl std::io::Write for Fnv1a {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
