//! Writing a recording: a header, then chunks appended one by one, each handed to the system as
//! soon as it is complete (a process killed afterwards leaves it whole on disk).

use super::frame::{Frame, RecordHeader, ShapeRecord, encode_shapes};
use super::reader::{Scan, scan};
use super::{FRAME_TAG, RECORD_MAGIC, RECORD_VERSION, SHAPES_TAG};
use crate::error::IoError;
use flate2::Compression;
use flate2::write::ZlibEncoder;
use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// An open recording that frames are appended to.
pub struct RecordWriter {
    file: File,
    path: PathBuf,
    described: HashSet<u64>,
    frames: usize,
    bytes: u64,
}

impl RecordWriter {
    /// A new recording at `path` (replacing any file there) with `header`.
    pub fn create(path: &Path, header: &RecordHeader) -> Result<Self, IoError> {
        let err = |e| IoError::file("writing", path, e);
        let mut file = File::create(path).map_err(err)?;
        let json = serde_json::to_vec(header).map_err(|e| IoError::Json {
            path: path.to_path_buf(),
            source: e,
        })?;
        let mut head = RECORD_MAGIC.to_vec();
        head.extend_from_slice(&RECORD_VERSION.to_le_bytes());
        head.extend_from_slice(&(json.len() as u32).to_le_bytes());
        head.extend_from_slice(&json);
        file.write_all(&head).map_err(err)?;
        Ok(Self {
            file,
            path: path.to_path_buf(),
            described: HashSet::new(),
            frames: 0,
            bytes: head.len() as u64,
        })
    }

    /// Continues the recording at `path` for a run resumed at model time `t` (s): keeps its
    /// complete frames up to `t` (and the shapes before them), drops a torn chunk and every
    /// frame after `t`, and appends from there. Without a file there, a new one. A recording
    /// of another model (another header) or of another format version is refused.
    pub fn resume(path: &Path, header: &RecordHeader, t: f64) -> Result<Self, IoError> {
        if !path.exists() {
            return Self::create(path, header);
        }
        let Scan {
            version,
            header: found,
            chunks,
            ..
        } = scan(path)?;
        if version != RECORD_VERSION {
            return Err(IoError::Record {
                path: path.to_path_buf(),
                message: format!(
                    "the recording is of format version {version}, this program writes {RECORD_VERSION}: not continued (start the stage afresh)"
                ),
            });
        }
        if &found != header {
            return Err(IoError::Record {
                path: path.to_path_buf(),
                message: format!(
                    "the recording is of {:?}, the run of {:?}: not continued",
                    found.model, header.model
                ),
            });
        }
        let mut keep = chunks.first().map_or(0, |c| c.offset);
        let mut described = HashSet::new();
        let mut frames = 0;
        let mut reader = super::RecordReader::open(path)?;
        for c in &chunks {
            if c.tag == *FRAME_TAG {
                if c.t > t {
                    break;
                }
                frames += 1;
            } else if c.tag == *SHAPES_TAG {
                described.extend(reader.shapes_at(c)?.into_iter().map(|(id, _)| id));
            }
            keep = c.offset + c.len;
        }
        let file = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| IoError::file("writing", path, e))?;
        file.set_len(keep)
            .map_err(|e| IoError::file("writing", path, e))?;
        let mut file = file;
        use std::io::Seek;
        file.seek(std::io::SeekFrom::End(0))
            .map_err(|e| IoError::file("writing", path, e))?;
        Ok(Self {
            file,
            path: path.to_path_buf(),
            described,
            frames,
            bytes: keep,
        })
    }

    /// Appends `frame`, first describing with `shape` the particles no earlier frame held.
    pub fn write(
        &mut self,
        frame: &Frame,
        shape: impl Fn(usize) -> ShapeRecord,
    ) -> Result<(), IoError> {
        let new: Vec<(u64, ShapeRecord)> = frame
            .id
            .iter()
            .enumerate()
            .filter(|(_, id)| !self.described.contains(id))
            .map(|(i, &id)| (id, shape(i)))
            .collect();
        if !new.is_empty() {
            self.chunk(SHAPES_TAG, &encode_shapes(&new), 0.0)?;
            self.described.extend(new.iter().map(|(id, _)| *id));
        }
        self.chunk(FRAME_TAG, &frame.encode(), frame.t)?;
        self.frames += 1;
        Ok(())
    }

    /// Frames in the file.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Bytes in the file.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Syncs the file to the disk (at the end of a run; a kill does not need it).
    pub fn finish(self) -> Result<(), IoError> {
        self.file
            .sync_all()
            .map_err(|e| IoError::file("writing", &self.path, e))
    }

    // one chunk, compressed, in a single write
    fn chunk(&mut self, tag: &[u8; 4], raw: &[u8], t: f64) -> Result<(), IoError> {
        let err = |e| IoError::file("writing", &self.path, e);
        let mut z = ZlibEncoder::new(Vec::with_capacity(raw.len() / 2), Compression::fast());
        z.write_all(raw).map_err(err)?;
        let packed = z.finish().map_err(err)?;
        let mut crc = flate2::Crc::new();
        crc.update(&packed);
        let mut out = Vec::with_capacity(super::CHUNK_HEADER + packed.len());
        out.extend_from_slice(tag);
        out.extend_from_slice(&(raw.len() as u32).to_le_bytes());
        out.extend_from_slice(&(packed.len() as u32).to_le_bytes());
        out.extend_from_slice(&crc.sum().to_le_bytes());
        out.extend_from_slice(&t.to_le_bytes());
        out.extend_from_slice(&packed);
        self.file.write_all(&out).map_err(err)?;
        self.bytes += out.len() as u64;
        Ok(())
    }
}
