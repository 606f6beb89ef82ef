//! Writing a recording: a header, then chunks appended one by one, each handed to the system as
//! soon as it is complete (a process killed afterwards leaves it whole on disk).
//!
//! A frame is encoded where the run is; its compression and its write are a worker thread's,
//! in the order the frames came, so that the run goes on meanwhile. At most two chunks wait
//! for the worker (memory does not grow with the frames). [`RecordWriter::flush`] waits until
//! every chunk handed over is in the file, as a checkpoint needs before it is written.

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
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

/// An open recording that frames are appended to.
pub struct RecordWriter {
    path: PathBuf,
    described: HashSet<u64>,
    frames: usize,
    worker: Option<Worker>,
}

// what the worker is asked
enum Job {
    Chunk([u8; 4], Vec<u8>, f64),
    // answer when everything before is in the file: the file's length, or the first error
    Flush(SyncSender<Result<u64, String>>),
}

// the thread that compresses and writes the chunks, in order
struct Worker {
    jobs: SyncSender<Job>,
    thread: JoinHandle<(File, Result<u64, String>)>,
}

impl Worker {
    fn start(file: File, bytes: u64) -> std::io::Result<Worker> {
        let (jobs, inbox) = sync_channel(2);
        let thread = std::thread::Builder::new()
            .name("record-writer".into())
            .spawn(move || work(file, bytes, inbox))?;
        Ok(Worker { jobs, thread })
    }
}

// the worker's loop: after the first error it only answers, with that error
fn work(mut file: File, mut bytes: u64, inbox: Receiver<Job>) -> (File, Result<u64, String>) {
    let mut state: Result<u64, String> = Ok(bytes);
    for job in inbox {
        match job {
            Job::Chunk(tag, raw, t) => {
                if state.is_ok() {
                    state = packed_chunk(&tag, &raw, t)
                        .and_then(|out| file.write_all(&out).map(|()| out.len() as u64))
                        .map(|n| {
                            bytes += n;
                            bytes
                        })
                        .map_err(|e| e.to_string());
                }
            }
            Job::Flush(answer) => {
                let _ = answer.send(state.clone());
            }
        }
    }
    (file, state)
}

// a chunk's bytes: its header and its body compressed
fn packed_chunk(tag: &[u8; 4], raw: &[u8], t: f64) -> std::io::Result<Vec<u8>> {
    let mut z = ZlibEncoder::new(Vec::with_capacity(raw.len() / 2), Compression::fast());
    z.write_all(raw)?;
    let packed = z.finish()?;
    let mut crc = flate2::Crc::new();
    crc.update(&packed);
    let mut out = Vec::with_capacity(super::CHUNK_HEADER + packed.len());
    out.extend_from_slice(tag);
    out.extend_from_slice(&(raw.len() as u32).to_le_bytes());
    out.extend_from_slice(&(packed.len() as u32).to_le_bytes());
    out.extend_from_slice(&crc.sum().to_le_bytes());
    out.extend_from_slice(&t.to_le_bytes());
    out.extend_from_slice(&packed);
    Ok(out)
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
            path: path.to_path_buf(),
            described: HashSet::new(),
            frames: 0,
            worker: Some(Worker::start(file, head.len() as u64).map_err(err)?),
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
            path: path.to_path_buf(),
            described,
            frames,
            worker: Some(Worker::start(file, keep).map_err(|e| IoError::file("writing", path, e))?),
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
            self.chunk(SHAPES_TAG, encode_shapes(&new), 0.0)?;
            self.described.extend(new.iter().map(|(id, _)| *id));
        }
        self.chunk(FRAME_TAG, frame.encode(), frame.t)?;
        self.frames += 1;
        Ok(())
    }

    /// Frames in the file.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Bytes in the file once every frame handed over is written ([`RecordWriter::flush`]).
    pub fn bytes(&mut self) -> Result<u64, IoError> {
        self.flush()
    }

    /// Waits until every frame handed over is in the file (before a checkpoint, say); the
    /// file's length, or the error of a write that failed.
    pub fn flush(&mut self) -> Result<u64, IoError> {
        let failed = |m: String| IoError::Record {
            path: self.path.clone(),
            message: format!("writing: {m}"),
        };
        let worker = self
            .worker
            .as_ref()
            .ok_or_else(|| failed("the writer has ended".into()))?;
        let (answer, reply) = sync_channel(1);
        worker
            .jobs
            .send(Job::Flush(answer))
            .map_err(|_| failed("the writer's thread has ended".into()))?;
        reply
            .recv()
            .map_err(|_| failed("the writer's thread has ended".into()))?
            .map_err(failed)
    }

    /// Writes what is left, ends the worker and syncs the file to the disk (at the end of a
    /// run; a kill does not need it).
    pub fn finish(mut self) -> Result<(), IoError> {
        let failed = |m: String| IoError::Record {
            path: self.path.clone(),
            message: format!("writing: {m}"),
        };
        let Some(Worker { jobs, thread }) = self.worker.take() else {
            return Ok(());
        };
        drop(jobs);
        let (file, state) = thread
            .join()
            .map_err(|_| failed("the writer's thread panicked".into()))?;
        state.map_err(failed)?;
        file.sync_all()
            .map_err(|e| IoError::file("writing", &self.path, e))
    }

    // one chunk, handed to the worker
    fn chunk(&mut self, tag: &[u8; 4], raw: Vec<u8>, t: f64) -> Result<(), IoError> {
        let sent = self
            .worker
            .as_ref()
            .is_some_and(|w| w.jobs.send(Job::Chunk(*tag, raw, t)).is_ok());
        match sent {
            true => Ok(()),
            false => Err(IoError::Record {
                path: self.path.clone(),
                message: "writing: the writer's thread has ended".into(),
            }),
        }
    }
}

impl Drop for RecordWriter {
    // what was handed over is written before the writer goes (a failing run's frames too)
    fn drop(&mut self) {
        if let Some(Worker { jobs, thread }) = self.worker.take() {
            drop(jobs);
            let _ = thread.join();
        }
    }
}
