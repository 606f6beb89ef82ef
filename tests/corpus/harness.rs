//! The corpus's manifests (`tests/corpus/*.toml`, see the README beside this file): their
//! cases, merged with their class's defaults, laid out in scratch folders, and the damage
//! done to checkpoints.

use crate::common::checkpoint::{encode, seal};
use crate::common::root;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A manifest: one class of cases (`tests/corpus/*.toml`).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The class's name.
    pub class: String,
    /// Whether every message of the class must name a line of its file.
    #[serde(default)]
    pub located: bool,
    /// What every case of the file has unless it says otherwise.
    #[serde(default)]
    pub defaults: Case,
    /// Checkpoints made once, before the cases, for the cases to damage.
    #[serde(default)]
    pub seeds: BTreeMap<String, Seed>,
    /// The cases.
    #[serde(rename = "case")]
    pub cases: Vec<Case>,
}

/// How a seed checkpoint is made: the files of a case, a command, the checkpoint it writes.
#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct Seed {
    #[serde(flatten)]
    pub files: Files,
    pub run: String,
    pub checkpoint: String,
}

/// The files of a case's folder.
#[derive(Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct Files {
    /// A file of `models/library`, copied into the folder: the model (`{model}`).
    pub base: Option<String>,
    /// More files of `models/library` copied beside it.
    pub also: Option<Vec<String>>,
    /// The file the mutation applies to (default: `base`).
    #[serde(rename = "in")]
    pub target: Option<String>,
    /// Textual edits of that file, each of a text found exactly once.
    pub edit: Option<Vec<Edit>>,
    /// The whole text of that file instead.
    pub text: Option<String>,
    /// More files written as given (name to text).
    pub write: Option<BTreeMap<String, String>>,
}

/// One edit: `[from, to]`, or `{ from, to, times }` for `to` repeated.
#[derive(Deserialize, Clone)]
#[serde(untagged)]
pub enum Edit {
    Pair(String, String),
    Repeat {
        from: String,
        to: String,
        times: usize,
    },
}

/// A damage done to a checkpoint, in order: `{ truncate = 100 }`, or a bare word (`"reseal"`).
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum Damage {
    /// Cut this many bytes off the end.
    Truncate(usize),
    /// Keep only this many bytes.
    Keep(usize),
    /// Append this many zero bytes.
    Pad(usize),
    /// Append this text.
    Append(String),
    /// Flip bit 2 of the byte at this offset (negative: from the end).
    Flip(i64),
    /// Overwrite bytes at an offset (negative: from the end) with these, in hex.
    Poke { at: i64, hex: String },
    /// Write a fresh trailer (length and CRC-32) over the body, so that only the edit remains.
    Reseal,
    /// Decode, set the state's time (s, a number as Rust reads it: `nan`, `-inf`), encode
    /// again.
    Time(String),
    /// Decode, set the state's step (s), encode again.
    Step(String),
    /// Decode, set coordinate `[index, value]`, encode again.
    Q((usize, String)),
    /// Decode, set velocity `[index, value]`, encode again.
    V((usize, String)),
    /// Decode, drop the last coordinate and velocity, encode again.
    DropDof,
    /// Decode, set the model stamp's fingerprint, encode again.
    Fingerprint(u64),
    /// Decode, remove the model stamp, encode again.
    NoStamp,
    /// Replace the file by a directory.
    Directory,
}

/// A case, or the defaults of a class (every key optional).
#[derive(Deserialize, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub id: Option<String>,
    #[serde(flatten)]
    pub files: Files,
    /// A seed checkpoint copied into the folder, at `checkpoint`.
    pub seed: Option<String>,
    pub checkpoint: Option<String>,
    pub damage: Option<Vec<Damage>>,
    /// The command line after `ballast`, split at spaces; `{model}` is `base`.
    pub run: Option<String>,
    /// The expected exit code.
    pub exit: Option<i32>,
    /// What the message must name: the file, the line in it, the element, and what is wrong.
    pub file: Option<String>,
    pub line: Option<usize>,
    pub element: Option<String>,
    pub says: Option<String>,
    /// One case per value, `{v}` replaced by it everywhere.
    pub each: Option<Vec<String>>,
}

/// A case ready to run, its fields merged with its class's defaults and `{v}` replaced.
#[derive(Clone)]
pub struct Ready {
    pub class: String,
    pub located: bool,
    pub id: String,
    pub case: Case,
}

macro_rules! merge {
    ($case:expr, $def:expr, $($f:ident).+) => {
        if $case.$($f).+.is_none() {
            $case.$($f).+ = $def.$($f).+.clone();
        }
    };
}

pub fn merged(mut c: Case, d: &Case) -> Case {
    merge!(c, d, files.base);
    merge!(c, d, files.also);
    merge!(c, d, files.target);
    merge!(c, d, files.edit);
    merge!(c, d, files.text);
    merge!(c, d, files.write);
    merge!(c, d, seed);
    merge!(c, d, checkpoint);
    merge!(c, d, damage);
    merge!(c, d, run);
    merge!(c, d, exit);
    merge!(c, d, file);
    merge!(c, d, line);
    merge!(c, d, element);
    merge!(c, d, says);
    c
}

// `{v}` replaced by `v` in every string of a case
pub fn with_value(c: &Case, v: &str) -> Case {
    let s = |x: &Option<String>| x.as_ref().map(|t| t.replace("{v}", v));
    let mut c = c.clone();
    c.files.edit = c.files.edit.map(|es| {
        es.into_iter()
            .map(|e| match e {
                Edit::Pair(a, b) => Edit::Pair(a.replace("{v}", v), b.replace("{v}", v)),
                Edit::Repeat { from, to, times } => Edit::Repeat {
                    from: from.replace("{v}", v),
                    to: to.replace("{v}", v),
                    times,
                },
            })
            .collect()
    });
    c.files.text = s(&c.files.text);
    c.run = s(&c.run);
    c.file = s(&c.file);
    c.element = s(&c.element);
    c.says = s(&c.says);
    c.damage = c.damage.map(|ds| {
        ds.into_iter()
            .map(|d| match d {
                Damage::Time(t) => Damage::Time(t.replace("{v}", v)),
                Damage::Step(t) => Damage::Step(t.replace("{v}", v)),
                Damage::Q((i, t)) => Damage::Q((i, t.replace("{v}", v))),
                Damage::V((i, t)) => Damage::V((i, t.replace("{v}", v))),
                other => other,
            })
            .collect()
    });
    c.each = None;
    c
}

pub fn corpus_dir() -> PathBuf {
    root().join("tests/corpus")
}

// every case of every manifest, and the seeds by name
pub fn read_corpus() -> (Vec<Ready>, BTreeMap<String, Seed>) {
    let mut cases = Vec::new();
    let mut seeds = BTreeMap::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus_dir())
        .expect("tests/corpus exists")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let m: Manifest = toml::from_str(&text)
            .unwrap_or_else(|e| panic!("{}: not a corpus manifest: {e}", path.display()));
        for (name, s) in m.seeds {
            assert!(seeds.insert(name.clone(), s).is_none(), "seed {name} twice");
        }
        for c in m.cases {
            let c = merged(c, &m.defaults);
            let id =
                c.id.clone()
                    .unwrap_or_else(|| panic!("{}: a case without an id", path.display()));
            let id = format!("{}/{id}", m.class);
            match &c.each {
                Some(values) => {
                    for v in values {
                        cases.push(Ready {
                            class: m.class.clone(),
                            located: m.located,
                            id: format!("{id}[{v}]"),
                            case: with_value(&c, v),
                        });
                    }
                }
                None => cases.push(Ready {
                    class: m.class.clone(),
                    located: m.located,
                    id,
                    case: c,
                }),
            }
        }
    }
    (cases, seeds)
}

// lays out the files of a case (or seed) in `dir`; the model's name
pub fn lay_out(f: &Files, dir: &Path) -> Result<Option<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let library = root().join("models/library");
    for name in f.base.iter().chain(f.also.iter().flatten()) {
        std::fs::copy(library.join(name), dir.join(name))
            .map_err(|e| format!("copying {name}: {e}"))?;
    }
    if let Some(target) = f.target.as_ref().or(f.base.as_ref()) {
        let path = dir.join(target);
        let mut text = match (&f.text, &f.edit) {
            (Some(t), _) => t.clone(),
            (None, Some(_)) => {
                std::fs::read_to_string(&path).map_err(|e| format!("{target} to edit: {e}"))?
            }
            (None, None) => String::new(),
        };
        for e in f.edit.iter().flatten() {
            let (from, to) = match e {
                Edit::Pair(a, b) => (a.clone(), b.clone()),
                Edit::Repeat { from, to, times } => (from.clone(), to.repeat(*times)),
            };
            match text.matches(from.as_str()).count() {
                1 => text = text.replacen(from.as_str(), &to, 1),
                n => return Err(format!("{target}: {from:?} found {n} times, not once")),
            }
        }
        if f.text.is_some() || f.edit.is_some() {
            if let Some(parent) = path.parent() {
                std::fs::create_dir_all(parent).map_err(|e| e.to_string())?;
            }
            std::fs::write(&path, text).map_err(|e| e.to_string())?;
        }
    }
    for (name, text) in f.write.iter().flatten() {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| e.to_string())?;
        }
        std::fs::write(path, text).map_err(|e| e.to_string())?;
    }
    Ok(f.base.clone())
}

// the command line of a case: split at spaces, `{model}` replaced
pub fn command_line(run: &str, model: Option<&str>) -> Vec<String> {
    run.split_whitespace()
        .map(|a| match model {
            Some(m) => a.replace("{model}", m),
            None => a.to_string(),
        })
        .collect()
}

// ---- checkpoints ----

pub fn offset(len: usize, at: i64) -> usize {
    if at < 0 {
        len - at.unsigned_abs() as usize
    } else {
        at as usize
    }
}

pub fn hex(s: &str) -> Result<Vec<u8>, String> {
    if !s.len().is_multiple_of(2) {
        return Err(format!("{s:?}: not whole bytes of hex"));
    }
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).map_err(|e| format!("{s:?}: {e}")))
        .collect()
}

pub fn number(s: &str) -> Result<f64, String> {
    s.parse().map_err(|e| format!("{s:?} is not a number: {e}"))
}

// the checkpoint at `path` damaged as `damage` says
pub fn damaged(path: &Path, damage: &[Damage]) -> Result<(), String> {
    let mut b = std::fs::read(path).map_err(|e| e.to_string())?;
    let decoded = |b: &[u8]| mbs_io::checkpoint::from_bytes(b).map_err(|e| format!("seed: {e}"));
    for d in damage {
        match d {
            Damage::Truncate(n) => b.truncate(b.len() - n),
            Damage::Keep(n) => b.truncate(*n),
            Damage::Pad(n) => b.extend(std::iter::repeat_n(0u8, *n)),
            Damage::Append(t) => b.extend_from_slice(t.as_bytes()),
            Damage::Flip(at) => {
                let i = offset(b.len(), *at);
                b[i] ^= 0x04;
            }
            Damage::Poke { at, hex: h } => {
                let i = offset(b.len(), *at);
                let new = hex(h)?;
                b[i..i + new.len()].copy_from_slice(&new);
            }
            Damage::Reseal => {
                b.truncate(b.len() - mbs_io::checkpoint::TRAILER_LEN);
                seal(&mut b);
            }
            Damage::Time(t) => {
                let mut c = decoded(&b)?;
                c.state.t = number(t)?;
                b = encode(&c);
            }
            Damage::Step(h) => {
                let mut c = decoded(&b)?;
                c.state.h = number(h)?;
                b = encode(&c);
            }
            Damage::Q((i, x)) => {
                let mut c = decoded(&b)?;
                *c.state.q.get_mut(*i).ok_or("no such coordinate")? = number(x)?;
                b = encode(&c);
            }
            Damage::V((i, x)) => {
                let mut c = decoded(&b)?;
                *c.state.v.get_mut(*i).ok_or("no such velocity")? = number(x)?;
                b = encode(&c);
            }
            Damage::DropDof => {
                let mut c = decoded(&b)?;
                c.state.q.pop();
                c.state.v.pop();
                b = encode(&c);
            }
            Damage::Fingerprint(f) => {
                let mut c = decoded(&b)?;
                c.model.as_mut().ok_or("seed: no model stamp")?.fingerprint = *f;
                b = encode(&c);
            }
            Damage::NoStamp => {
                let mut c = decoded(&b)?;
                c.model = None;
                b = encode(&c);
            }
            Damage::Directory => {
                std::fs::remove_file(path).map_err(|e| e.to_string())?;
                return std::fs::create_dir(path).map_err(|e| e.to_string());
            }
        }
    }
    std::fs::write(path, b).map_err(|e| e.to_string())
}
