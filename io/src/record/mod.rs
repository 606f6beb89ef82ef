//! Recordings (the manual's XVA files): the motion of every particle and main-system body, frame
//! by frame, in a chunked, compressed, append-only file that a run killed at any moment leaves
//! readable up to its last complete frame.
//!
//! # The format (version 2; `docs/recording.md` has a Python reader)
//!
//! All numbers are little-endian.
//!
//! ```text
//! file    := "MBSXVA\r\n"  u32 version  u32 n  header (n bytes of JSON)  chunk*
//! chunk   := tag (4 bytes)  u32 raw_len  u32 packed_len  u32 crc32(packed)  f64 t  packed
//! packed  := zlib (RFC 1950) of the raw_len bytes of the chunk's body
//! "SHAP"  := u32 k, then k times: u64 id, u8 kind (0 disk, 1 polygon), f64 radius,
//!            u16 m, f64[2 m] vertices (body frame, counter-clockwise; m = 0 for a disk)
//! "FRAM"  := f64 t, u64 step, u32 n, u32 nb, u32 nc, u16 s, s bytes stage name (UTF-8),
//!            u64[n] id, u16[n] fraction, u16[n] vertex count,
//!            f64[3 n] pose (u, w, phi), f64[3 n] velocity, f64[3 n] acceleration,
//!            f64[n] force factor, f64[3 nb] body pose (u, w, phi),
//!            u32[nc] a, u32[nc] b, f64[nc] normal force,
//!            [areas]
//! areas   := u16 k, then k times: u8 kind (0 occupied, 1 window), u16 s, s bytes name,
//!            u32 m, f64[2 m] outline (world, counter-clockwise)
//! ```
//!
//! Version 2 added the optional `areas` at the end of a frame: the area the medium occupies
//! and the porosity windows, where they were at the frame's time. A frame without areas has
//! the bytes of version 1, which is read as well.
//!
//! The header names the model, its plane and thickness and the main-system bodies in the order
//! of their poses. A `SHAP` chunk describes the particles a frame is the first to hold, before
//! that frame: a reader keeps the shapes by id. In a contact, `a` and `b` index the frame's
//! particles; `u32::MAX - k` is main-system body `k`. Units: m, rad, s, N (per unit thickness
//! where the model's forces are).
//!
//! A writer only ever appends. Reopened to continue a run ([`RecordWriter::resume`]), it
//! drops a torn chunk at the end (a kill during a write) and any frame after the resumed time,
//! then appends. A reader stops at the first chunk that is cut short, so every complete frame of
//! a killed run reads. Frames are found by index through the chunk
//! headers alone, which also hold each frame's time `t` (0 for a shapes chunk):
//! [`RecordReader::open`] seeks from header to header, and [`RecordReader::frame`] reads one
//! body, checking its checksum.

pub mod colour;
mod frame;
mod pick;
mod play;
mod reader;
mod render;
mod writer;

pub use frame::{AreaKind, AreaRecord, ContactRecord, Frame, RecordHeader, ShapeRecord};
pub use pick::FramePick;
pub use play::{PlayOptions, PlayReport, areas_caption, play, still};
pub use reader::RecordReader;
pub use render::{Window, render};
pub use writer::RecordWriter;

/// Magic bytes at the start of a recording.
pub const RECORD_MAGIC: &[u8; 8] = b"MBSXVA\r\n";
/// Version of the format the writer writes.
pub const RECORD_VERSION: u32 = 2;
/// The oldest version the reader reads.
pub const RECORD_VERSION_OLDEST: u32 = 1;
/// Tag of a frame chunk.
pub const FRAME_TAG: &[u8; 4] = b"FRAM";
/// Tag of a shapes chunk.
pub const SHAPES_TAG: &[u8; 4] = b"SHAP";
/// Size of a chunk's header: tag, raw length, packed length, checksum, time.
pub const CHUNK_HEADER: usize = 24;
