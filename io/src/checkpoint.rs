//! Checkpoints: the complete simulation state together with the record of the stage that was
//! running (its start, its end criterion's progress), so that a stage resumed from its last
//! checkpoint continues to the bits of an uninterrupted run.
//!
//! The file is `MBSCHKPT`, a little-endian `u32` format version, the stamp of the model it
//! belongs to and the stage record in postcard form (each an `Option`: absent when unknown,
//! and for a plain state), then the state as [`mbs_core::State::to_bytes`] writes it, then (from
//! version 3) a trailer: `MBSCKEND`, the `u64` length of everything before it and the CRC-32
//! of those bytes, so that a truncated, padded or corrupted file is refused, naming what
//! failed. Versions 1 (no stamp) and 2 (no trailer) are still read. The state streams from the
//! simulation: a checkpoint of a large medium is never held in memory whole.

use crate::atomic::write_atomic_with;
use crate::error::IoError;
use mbs_core::{Simulation, State};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// Magic bytes at the start of a checkpoint file.
pub const CHECKPOINT_MAGIC: &[u8; 8] = b"MBSCHKPT";
/// Version of the checkpoint layout.
pub const CHECKPOINT_VERSION: u32 = 3;
/// Magic bytes of the trailer (version 3 on).
pub const TRAILER_MAGIC: &[u8; 8] = b"MBSCKEND";
/// Length of the trailer: its magic, the length before it and the CRC-32 (bytes).
pub const TRAILER_LEN: usize = 8 + 8 + 4;

// a writer that counts and checksums what passes through it
struct Summing<'a> {
    inner: &'a mut dyn std::io::Write,
    crc: flate2::Crc,
    len: u64,
}

impl std::io::Write for Summing<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.crc.update(&buf[..n]);
        self.len += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Which model a checkpoint belongs to: its name and the fingerprint of its content
/// (`mbs_models::LoadedModel::fingerprint`), so that a state is never read under another
/// model unnoticed.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModelStamp {
    /// The model's name.
    pub name: String,
    /// The fingerprint of its content.
    pub fingerprint: u64,
}

/// What a stage keeps in a checkpoint besides the simulation state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageRecord {
    /// Kind of stage, e.g. `fill`.
    pub kind: String,
    /// Name of the stage (unique in a chain of stages).
    pub name: String,
    /// Model time at which the stage started (s): its times count from here.
    pub started_at: f64,
    /// What the stage alone reads back (the fill's rest timer), in its own format.
    pub payload: Vec<u8>,
}

/// A checkpoint read back.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// The simulation state, with every subsystem's snapshot.
    pub state: State,
    /// The record of the stage that was running, if any.
    pub stage: Option<StageRecord>,
    /// The model it belongs to, when the writer knew it (version 2 on).
    pub model: Option<ModelStamp>,
}

/// Writes a checkpoint of `sim` (and of the running stage's record, and the stamp of its
/// model) to `path`, atomically.
pub fn write(
    path: &Path,
    sim: &Simulation,
    stage: Option<&StageRecord>,
    model: Option<&ModelStamp>,
) -> Result<(), IoError> {
    write_atomic_with(path, |w| {
        let mut body = Summing {
            inner: w,
            crc: flate2::Crc::new(),
            len: 0,
        };
        body.write_all(CHECKPOINT_MAGIC)?;
        body.write_all(&CHECKPOINT_VERSION.to_le_bytes())?;
        mbs_core::state::write_postcard(&model, &mut body)?;
        mbs_core::state::write_postcard(&stage, &mut body)?;
        sim.write_state(&mut body)?;
        let (len, crc) = (body.len, body.crc.sum());
        w.write_all(TRAILER_MAGIC)?;
        w.write_all(&len.to_le_bytes())?;
        w.write_all(&crc.to_le_bytes())
    })
    .map_err(|e| IoError::file("writing", path, e))
}

/// Reads a checkpoint written by [`write`].
pub fn read(path: &Path) -> Result<Checkpoint, IoError> {
    let bytes = std::fs::read(path).map_err(|e| IoError::file("reading", path, e))?;
    from_bytes(&bytes).map_err(|message| IoError::Checkpoint {
        path: path.to_path_buf(),
        message,
    })
}

/// Reads the checkpoint at `path` if there is one.
pub fn read_if_present(path: &Path) -> Result<Option<Checkpoint>, IoError> {
    if path.exists() {
        read(path).map(Some)
    } else {
        Ok(None)
    }
}

/// Decodes the bytes of a checkpoint; the error says what is wrong with them.
pub fn from_bytes(bytes: &[u8]) -> Result<Checkpoint, String> {
    if bytes.starts_with(mbs_core::state::STATE_MAGIC) {
        return Err(
            "a checkpoint of an earlier version of this program (a bare state, without the \
             running stage's record): run the stage again"
                .into(),
        );
    }
    if bytes.len() < 12 || &bytes[..8] != CHECKPOINT_MAGIC {
        return Err("not a checkpoint (bad magic bytes)".into());
    }
    let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
    let body = match version {
        // a version-3 trailer behind an earlier version's number: the number was damaged,
        // and reading it as version 2 would skip the checksum
        1 | 2
            if bytes.len() >= 12 + TRAILER_LEN
                && &bytes[bytes.len() - TRAILER_LEN..][..8] == TRAILER_MAGIC =>
        {
            return Err(format!(
                "its format version reads {version}, but it ends with the trailer of version \
                 {CHECKPOINT_VERSION}: the version number is damaged"
            ));
        }
        1 | 2 => bytes,
        CHECKPOINT_VERSION => checked_body(bytes)?,
        _ => {
            return Err(format!(
                "checkpoint format version {version}; this program reads versions 1 to {CHECKPOINT_VERSION}"
            ));
        }
    };
    let (model, rest) = match version {
        1 => (None, &body[12..]),
        _ => postcard::take_from_bytes::<Option<ModelStamp>>(&body[12..])
            .map_err(|e| format!("corrupt model stamp: {e}"))?,
    };
    let (stage, rest) = postcard::take_from_bytes::<Option<StageRecord>>(rest)
        .map_err(|e| format!("corrupt stage record: {e}"))?;
    let state = State::from_bytes(rest).map_err(|e| e.to_string())?;
    if !(state.t.is_finite() && state.t >= 0.0) {
        return Err(format!(
            "the state's time is {} s: not a time a run can continue from",
            state.t
        ));
    }
    Ok(Checkpoint {
        state,
        stage,
        model,
    })
}

// the bytes before a version-3 trailer, once the trailer says they are whole and intact
fn checked_body(bytes: &[u8]) -> Result<&[u8], String> {
    let Some(at) = bytes.len().checked_sub(TRAILER_LEN) else {
        return Err("truncated: shorter than its trailer".into());
    };
    let (body, trailer) = bytes.split_at(at);
    if &trailer[..8] != TRAILER_MAGIC {
        return Err(format!(
            "no trailer at its end ({} bytes): truncated, padded, or cut while written",
            bytes.len()
        ));
    }
    let len = u64::from_le_bytes(trailer[8..16].try_into().expect("8 bytes"));
    if len != body.len() as u64 {
        return Err(format!(
            "the trailer says {len} bytes before it, the file has {}: truncated or padded",
            body.len()
        ));
    }
    let crc = u32::from_le_bytes(trailer[16..20].try_into().expect("4 bytes"));
    let mut sum = flate2::Crc::new();
    sum.update(body);
    if sum.sum() != crc {
        return Err(format!(
            "checksum mismatch (CRC-32 {:08x}, the trailer says {crc:08x}): the file is corrupt",
            sum.sum()
        ));
    }
    Ok(body)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bare_state_of_an_earlier_version_is_refused_saying_so() {
        let mut old = mbs_core::state::STATE_MAGIC.to_vec();
        old.extend_from_slice(&1u32.to_le_bytes());
        let e = from_bytes(&old).unwrap_err();
        assert!(e.contains("earlier version of this program"), "{e}");
        assert_eq!(
            from_bytes(b"not a file at all").unwrap_err(),
            "not a checkpoint (bad magic bytes)"
        );
    }

    // a version-3 checkpoint of `state` without a model or stage, as `write` lays it out
    fn v3(state: &State) -> Vec<u8> {
        let mut b = CHECKPOINT_MAGIC.to_vec();
        b.extend_from_slice(&CHECKPOINT_VERSION.to_le_bytes());
        b.extend(postcard::to_stdvec(&None::<ModelStamp>).unwrap());
        b.extend(postcard::to_stdvec(&None::<StageRecord>).unwrap());
        b.extend(state.to_bytes());
        let mut crc = flate2::Crc::new();
        crc.update(&b);
        let (len, sum) = (b.len() as u64, crc.sum());
        b.extend_from_slice(TRAILER_MAGIC);
        b.extend_from_slice(&len.to_le_bytes());
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    fn state(t: f64) -> State {
        State {
            t,
            h: 1e-3,
            q: vec![0.25, -1.5],
            v: vec![0.0, 2.0],
            layout: vec![2],
            history: Default::default(),
            stats: Default::default(),
            subsystems: Vec::new(),
        }
    }

    #[test]
    fn an_intact_checkpoint_reads_and_every_damage_is_named() {
        let good = v3(&state(0.5));
        assert_eq!(from_bytes(&good).unwrap().state, state(0.5));
        let e = from_bytes(&good[..good.len() - 1]).unwrap_err();
        assert!(e.contains("no trailer at its end"), "{e}");
        let mut padded = good.clone();
        padded.extend_from_slice(b"garbage");
        let e = from_bytes(&padded).unwrap_err();
        assert!(e.contains("no trailer at its end"), "{e}");
        // a bit of a coordinate's exponent flipped
        let mut flipped = good.clone();
        let at = good.len() - TRAILER_LEN - 3;
        flipped[at] ^= 0x10;
        let e = from_bytes(&flipped).unwrap_err();
        assert!(e.contains("checksum mismatch"), "{e}");
        // a cut inside the body with a trailer moved to the new end
        let mut cut = good[..good.len() - TRAILER_LEN - 8].to_vec();
        cut.extend_from_slice(&good[good.len() - TRAILER_LEN..]);
        let e = from_bytes(&cut).unwrap_err();
        assert!(e.contains("truncated or padded"), "{e}");
        // the version number lowered to 2, which has no checksum
        let mut lowered = good.clone();
        lowered[8..12].copy_from_slice(&2u32.to_le_bytes());
        let e = from_bytes(&lowered).unwrap_err();
        assert!(e.contains("the version number is damaged"), "{e}");
        let mut zero = good.clone();
        zero[8..12].copy_from_slice(&0u32.to_le_bytes());
        let e = from_bytes(&zero).unwrap_err();
        assert!(e.contains("checkpoint format version 0"), "{e}");
    }

    #[test]
    fn a_checkpoint_whose_time_is_not_finite_is_refused() {
        for t in [f64::NAN, f64::INFINITY, -1.0] {
            let e = from_bytes(&v3(&state(t))).unwrap_err();
            assert!(e.contains("not a time a run can continue from"), "{t}: {e}");
        }
    }
}
