//! Subsystem snapshots: what each subsystem saves into a checkpoint, and the stream that
//! writes a large one without holding its payload whole.

use serde::{Deserialize, Serialize};

/// A subsystem's saved state: kind, schema version and an opaque payload it alone reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubsystemSnapshot {
    /// Kind of subsystem, e.g. `"main"` or `"ballast"`.
    pub kind: String,
    /// Version of the payload's schema.
    pub version: u32,
    /// The payload.
    pub payload: Vec<u8>,
}

/// Where [`Subsystem::stream_snapshot`] writes: the serialized form of a
/// [`SubsystemSnapshot`] (postcard: kind, version, payload length, payload bytes), with the
/// payload produced by a writer function that is called twice, once to count its bytes and
/// once to write them.
pub struct SnapshotStream<'a> {
    w: &'a mut dyn std::io::Write,
}

/// A function that writes a snapshot payload into a writer (called more than once, it must
/// write the same bytes each time).
pub type PayloadWriter<'a> = dyn Fn(&mut dyn std::io::Write) -> std::io::Result<()> + 'a;

impl<'a> SnapshotStream<'a> {
    /// A stream into `w`.
    pub fn new(w: &'a mut dyn std::io::Write) -> Self {
        Self { w }
    }

    /// Writes one snapshot of `kind` and `version` whose payload `payload` writes.
    pub fn write(
        &mut self,
        kind: &str,
        version: u32,
        payload: &PayloadWriter<'_>,
    ) -> std::io::Result<()> {
        let mut counted = ByteCount(0);
        payload(&mut counted)?;
        let header = (kind, version, counted.0 as u64);
        crate::state::write_postcard(&header, &mut *self.w)?;
        let mut checked = ByteCount(0);
        payload(&mut Tee(&mut *self.w, &mut checked))?;
        if checked.0 != counted.0 {
            return Err(std::io::Error::other(format!(
                "the {kind} snapshot wrote {} bytes after counting {}",
                checked.0, counted.0
            )));
        }
        Ok(())
    }
}

// counts the bytes written into it
struct ByteCount(usize);

impl std::io::Write for ByteCount {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.0 += bytes.len();
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

// writes into a writer and counts
struct Tee<'a>(&'a mut dyn std::io::Write, &'a mut ByteCount);

impl std::io::Write for Tee<'_> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        let n = self.0.write(bytes)?;
        self.1.0 += n;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.0.flush()
    }
}
