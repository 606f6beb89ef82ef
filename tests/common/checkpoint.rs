//! Checkpoints made and damaged by tests: the layout of `mbs_io::checkpoint::write`, so that a
//! test can change a checkpoint's parts and give it a fresh trailer.

use mbs_io::checkpoint::{CHECKPOINT_MAGIC, CHECKPOINT_VERSION, Checkpoint, TRAILER_MAGIC};

/// CRC-32 (IEEE), as the checkpoint trailer's.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = (crc >> 1) ^ (0xEDB8_8320 & (crc & 1).wrapping_neg());
        }
    }
    !crc
}

/// A version-3 checkpoint of these parts.
pub fn encode(c: &Checkpoint) -> Vec<u8> {
    let mut b = CHECKPOINT_MAGIC.to_vec();
    b.extend_from_slice(&CHECKPOINT_VERSION.to_le_bytes());
    mbs_core::state::write_postcard(&c.model, &mut b).expect("a vector takes every byte");
    mbs_core::state::write_postcard(&c.stage, &mut b).expect("a vector takes every byte");
    b.extend(c.state.to_bytes());
    seal(&mut b);
    b
}

/// Appends the trailer over `b`: its length and CRC-32.
pub fn seal(b: &mut Vec<u8>) {
    let (len, crc) = (b.len() as u64, crc32(b));
    b.extend_from_slice(TRAILER_MAGIC);
    b.extend_from_slice(&len.to_le_bytes());
    b.extend_from_slice(&crc.to_le_bytes());
}
