//! Reading a recording: the header, an index of its chunks from their headers alone, and any
//! frame by its number.

use super::frame::{Frame, RecordHeader, ShapeRecord, decode_shapes};
use super::{
    CHUNK_HEADER, FRAME_TAG, RECORD_MAGIC, RECORD_VERSION, RECORD_VERSION_OLDEST, SHAPES_TAG,
};
use crate::error::IoError;
use flate2::read::ZlibDecoder;
use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// One chunk found by the scan.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Chunk {
    pub tag: [u8; 4],
    /// Byte offset of its header.
    pub offset: u64,
    /// Header and body (bytes).
    pub len: u64,
    raw_len: u32,
    crc: u32,
    /// The frame's time (s); 0 for a shapes chunk.
    pub t: f64,
}

/// What a scan found.
pub(crate) struct Scan {
    /// The format's version.
    pub version: u32,
    pub header: RecordHeader,
    pub chunks: Vec<Chunk>,
    /// Why the scan stopped before the end of the file, if it did.
    pub torn: Option<String>,
}

/// Scans `path`: its header, then the chunks' headers up to the first chunk cut short.
pub(crate) fn scan(path: &Path) -> Result<Scan, IoError> {
    let bad = |m: String| IoError::Record {
        path: path.to_path_buf(),
        message: m,
    };
    let io = |e| IoError::file("reading", path, e);
    let mut f = BufReader::new(File::open(path).map_err(io)?);
    let size = f.get_ref().metadata().map_err(io)?.len();
    let mut head = [0u8; 16];
    f.read_exact(&mut head)
        .map_err(|_| bad("not a recording (shorter than its header)".into()))?;
    if &head[..8] != RECORD_MAGIC {
        return Err(bad("not a recording (bad magic bytes)".into()));
    }
    let version = u32::from_le_bytes(head[8..12].try_into().unwrap_or_default());
    if !(RECORD_VERSION_OLDEST..=RECORD_VERSION).contains(&version) {
        return Err(bad(format!(
            "recording format version {version}; this program reads versions {RECORD_VERSION_OLDEST} to {RECORD_VERSION}"
        )));
    }
    let n = u32::from_le_bytes(head[12..16].try_into().unwrap_or_default()) as u64;
    if 16 + n > size {
        return Err(bad(format!(
            "the header says {n} bytes, the file has {size}"
        )));
    }
    let mut json = vec![0u8; n as usize];
    f.read_exact(&mut json).map_err(io)?;
    let header: RecordHeader = serde_json::from_slice(&json)
        .map_err(|e| bad(format!("the header is not a recording's: {e}")))?;
    let mut at = 16 + n;
    let mut chunks = Vec::new();
    let mut torn = None;
    while at < size {
        if at + CHUNK_HEADER as u64 > size {
            torn = Some(format!("a chunk header cut short at byte {at}"));
            break;
        }
        let mut h = [0u8; CHUNK_HEADER];
        f.read_exact(&mut h).map_err(io)?;
        let word = |k: usize| u32::from_le_bytes(h[k..k + 4].try_into().unwrap_or_default());
        let tag: [u8; 4] = h[..4].try_into().unwrap_or_default();
        let (raw_len, packed_len, crc) = (word(4), word(8), word(12));
        let t = f64::from_le_bytes(h[16..24].try_into().unwrap_or_default());
        let len = CHUNK_HEADER as u64 + packed_len as u64;
        if tag != *FRAME_TAG && tag != *SHAPES_TAG {
            torn = Some(format!("an unknown chunk {tag:?} at byte {at}"));
            break;
        }
        if at + len > size {
            torn = Some(format!("a chunk cut short at byte {at}"));
            break;
        }
        chunks.push(Chunk {
            tag,
            offset: at,
            len,
            raw_len,
            crc,
            t,
        });
        at += len;
        f.seek(SeekFrom::Start(at)).map_err(io)?;
    }
    Ok(Scan {
        version,
        header,
        chunks,
        torn,
    })
}

/// An open recording.
pub struct RecordReader {
    file: File,
    path: PathBuf,
    header: RecordHeader,
    frames: Vec<super::reader::Chunk>,
    shapes: HashMap<u64, ShapeRecord>,
    torn: Option<String>,
}

impl RecordReader {
    /// Opens `path`, indexes its frames and reads its shapes.
    pub fn open(path: &Path) -> Result<Self, IoError> {
        let s = scan(path)?;
        let file = File::open(path).map_err(|e| IoError::file("reading", path, e))?;
        let mut r = Self {
            file,
            path: path.to_path_buf(),
            header: s.header,
            frames: s
                .chunks
                .iter()
                .filter(|c| c.tag == *FRAME_TAG)
                .copied()
                .collect(),
            shapes: HashMap::new(),
            torn: s.torn,
        };
        for c in s.chunks.iter().filter(|c| c.tag == *SHAPES_TAG) {
            let shapes = r.shapes_at(c)?;
            r.shapes.extend(shapes);
        }
        Ok(r)
    }

    /// The header.
    pub fn header(&self) -> &RecordHeader {
        &self.header
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Complete frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// True without frames.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The time of frame `k` (s), from the index.
    pub fn time(&self, k: usize) -> Option<f64> {
        self.frames.get(k).map(|c| c.t)
    }

    /// Why the file ends before its last chunk (a run killed while writing), if it does.
    pub fn torn(&self) -> Option<&str> {
        self.torn.as_deref()
    }

    /// The shape of particle `id`.
    pub fn shape(&self, id: u64) -> Option<&ShapeRecord> {
        self.shapes.get(&id)
    }

    /// Frame `k` (0 first).
    pub fn frame(&mut self, k: usize) -> Result<Frame, IoError> {
        let c = *self.frames.get(k).ok_or_else(|| IoError::Record {
            path: self.path.clone(),
            message: format!("no frame {k}: the recording has {}", self.frames.len()),
        })?;
        let raw = self.body(&c)?;
        Frame::decode(&raw).map_err(|m| IoError::Record {
            path: self.path.clone(),
            message: format!("frame {k}: {m}"),
        })
    }

    pub(crate) fn shapes_at(&mut self, c: &Chunk) -> Result<Vec<(u64, ShapeRecord)>, IoError> {
        let raw = self.body(c)?;
        decode_shapes(&raw).map_err(|m| IoError::Record {
            path: self.path.clone(),
            message: format!("shapes at byte {}: {m}", c.offset),
        })
    }

    // a chunk's body, checked against its checksum and lengths
    fn body(&mut self, c: &Chunk) -> Result<Vec<u8>, IoError> {
        let io = |e| IoError::file("reading", &self.path, e);
        let bad = |m: String| IoError::Record {
            path: self.path.clone(),
            message: format!("the chunk at byte {}: {m}", c.offset),
        };
        self.file
            .seek(SeekFrom::Start(c.offset + CHUNK_HEADER as u64))
            .map_err(io)?;
        let mut packed = vec![0u8; (c.len - CHUNK_HEADER as u64) as usize];
        self.file.read_exact(&mut packed).map_err(io)?;
        let mut crc = flate2::Crc::new();
        crc.update(&packed);
        if crc.sum() != c.crc {
            return Err(bad(
                "its checksum does not match: the file is damaged".into()
            ));
        }
        let mut raw = Vec::with_capacity(c.raw_len as usize);
        ZlibDecoder::new(&packed[..])
            .take(c.raw_len as u64 + 1)
            .read_to_end(&mut raw)
            .map_err(|e| bad(format!("it does not decompress: {e}")))?;
        if raw.len() != c.raw_len as usize {
            return Err(bad(format!(
                "it decompresses to {} bytes, its header says {}",
                raw.len(),
                c.raw_len
            )));
        }
        Ok(raw)
    }
}
