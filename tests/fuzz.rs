//! Fuzzing, bounded for CI: random damage to the library's model files, to a geometry
//! statistics file and to real checkpoints, read by the model loader, the `.bst` reader and
//! the checkpoint reader (and a decoded state restored under its model). None may panic, and
//! every error must say where it is: the file, a line in it and the element, or the part of
//! the checkpoint.
//!
//! Each property runs `FUZZ_CASES` cases (default 1000) from a fixed seed (`FUZZ_SEED` picks
//! another), so that CI runs the same inputs in a few seconds; raise them to fuzz longer.

mod common;
use common::checkpoint::{encode, seal};
use common::{arg, library};
use mbs_models::{LoadOptions, ModelError};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::cell::Cell;
use std::path::{Path, PathBuf};

fn config() -> Config {
    let env = |k: &str, d: u64| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    Config {
        cases: env("FUZZ_CASES", 1000) as u32,
        rng_seed: RngSeed::Fixed(env("FUZZ_SEED", 16)),
        failure_persistence: None,
        max_shrink_iters: 200,
        ..Config::default()
    }
}

// ---- model files ----

/// Tokens inserted into a model file: syntax, keys, names and values that are out of range.
const TOKENS: &[&str] = &[
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    "\"",
    "'",
    "\n",
    "#",
    ".",
    "[[",
    "]]",
    "\"\"\"",
    "\\",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0.0",
    "1e300",
    "-1",
    "9223372036854775807",
    "18446744073709551616",
    "true",
    "\"x\"",
    "[1.0, 2.0, 3.0]",
    "[]",
    "{ tc = \"u\" }",
    "name = \"base\"",
    "\n[[bodies]]\n",
    "\n[ballast.box]\n",
    "\u{e9}",
    "\n[[joints]]\nname = \"j\"\nbody = \"x\"\nchain = []\n",
    "\ncount = 0\n",
];

/// Values a number of the file is replaced with.
const VALUES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0.0",
    "1e300",
    "-1",
    "1.5",
    "9223372036854775807",
    "\"3\"",
    "[1, 2, 3]",
    "{}",
    "true",
    "1e15",
    "-1e-9",
];

/// One damage to a text: where (a fraction of its length) and what.
#[derive(Clone, Debug)]
enum Edit {
    Delete(f64, usize),
    Insert(f64, usize),
    Number(usize, usize),
    DuplicateLine(f64),
    SwapLines(f64, f64),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (0.0..1.0, 1usize..24).prop_map(|(a, n)| Edit::Delete(a, n)),
        (0.0..1.0, 0..TOKENS.len()).prop_map(|(a, t)| Edit::Insert(a, t)),
        (0usize..400, 0..VALUES.len()).prop_map(|(k, v)| Edit::Number(k, v)),
        (0.0..1.0).prop_map(Edit::DuplicateLine),
        (0.0..1.0, 0.0..1.0).prop_map(|(a, b)| Edit::SwapLines(a, b)),
    ]
}

// the spans (in chars) of the numbers written in `text`
fn numbers(text: &[char]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let starts = text[i].is_ascii_digit() && (i == 0 || !text[i - 1].is_alphanumeric());
        if starts {
            let j = (i..text.len())
                .find(|&j| !(text[j].is_ascii_alphanumeric() || ".+-_".contains(text[j])))
                .unwrap_or(text.len());
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

fn damaged(text: &str, edits: &[Edit]) -> String {
    let mut t: Vec<char> = text.chars().collect();
    let at = |t: &Vec<char>, f: f64| ((t.len() as f64 * f) as usize).min(t.len());
    for e in edits {
        match *e {
            Edit::Delete(f, n) => {
                let a = at(&t, f);
                t.drain(a..(a + n).min(t.len()));
            }
            Edit::Insert(f, k) => {
                let a = at(&t, f);
                t.splice(a..a, TOKENS[k].chars());
            }
            Edit::Number(k, v) => {
                let spans = numbers(&t);
                if let Some(&(a, b)) = spans.get(k % spans.len().max(1)) {
                    t.splice(a..b, VALUES[v].chars());
                }
            }
            Edit::DuplicateLine(f) | Edit::SwapLines(f, _) => {
                let s: String = t.iter().collect();
                let mut lines: Vec<&str> = s.lines().collect();
                let i = ((lines.len() as f64 * f) as usize).min(lines.len().saturating_sub(1));
                if let Edit::SwapLines(_, g) = *e {
                    let j = ((lines.len() as f64 * g) as usize).min(lines.len().saturating_sub(1));
                    lines.swap(i, j);
                } else if let Some(&l) = lines.get(i) {
                    lines.insert(i, l);
                }
                t = lines.join("\n").chars().collect();
            }
        }
    }
    t.into_iter().collect()
}

// the library models fuzzed, each with its text (a geometry file named by its absolute path)
fn models() -> Vec<(PathBuf, String)> {
    let bst = format!("geometry_file = {:?}", arg(&library("test1.bst")));
    [
        "box-test1.toml",
        "box-test1-stages.toml",
        "pendulum.toml",
        "double-pendulum.toml",
        "sleeper-on-springs.toml",
        "tamping-tool.toml",
        "track-bed-container.toml",
    ]
    .iter()
    .map(|name| {
        let text = std::fs::read_to_string(library(name))
            .unwrap()
            .replace("geometry_file = \"test1.bst\"", &bst);
        (std::env::temp_dir().join(format!("fuzz-{name}")), text)
    })
    .collect()
}

// what is wrong with how a load error of the file `path` (of `lines` lines) says where it is
fn misplaced(e: &ModelError, path: &Path, lines: usize) -> Option<String> {
    let at = e.location();
    let shown = e.to_string();
    let prefix = format!("{}:{}:{}", path.display(), at.line, at.column);
    if &*at.file != path {
        return Some(format!("located in {} instead", at.file.display()));
    }
    if at.line == 0 || at.line > lines + 1 || at.column == 0 {
        return Some(format!(
            "line {} column {} is not in the file",
            at.line, at.column
        ));
    }
    if !shown.starts_with(&prefix) {
        return Some(format!("the message does not start with {prefix}"));
    }
    if at.path.is_empty() && !matches!(e, ModelError::Syntax { .. } | ModelError::Io { .. }) {
        return Some("no element".into());
    }
    None
}

#[test]
fn damaged_model_files_never_panic_and_every_error_names_its_file_line_and_element() {
    let models = models();
    let options = LoadOptions {
        sections: ballast_cli::commands::sections(),
        ..Default::default()
    };
    let start = std::time::Instant::now();
    let (refused, loaded) = (Cell::new(0usize), Cell::new(0usize));
    let strategy = (0..models.len(), prop::collection::vec(edit(), 1..5));
    TestRunner::new(config())
        .run(&strategy, |(m, edits)| {
            let (path, text) = &models[m];
            let text = damaged(text, &edits);
            match mbs_models::load_str(&text, path, &options) {
                Ok(_) => loaded.set(loaded.get() + 1),
                Err(e) => {
                    refused.set(refused.get() + 1);
                    if let Some(why) = misplaced(&e, path, text.lines().count()) {
                        return Err(TestCaseError::fail(format!("{why}: {e}\n---\n{text}")));
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    eprintln!(
        "fuzz models: {} refused, {} loaded in {:.2} s",
        refused.get(),
        loaded.get(),
        start.elapsed().as_secs_f64()
    );
}

// ---- geometry statistics ----

#[test]
fn damaged_geometry_statistics_never_panic_and_every_error_names_its_line_and_element() {
    let text = std::fs::read_to_string(library("test1.bst")).unwrap();
    let start = std::time::Instant::now();
    let strategy = prop::collection::vec(edit(), 1..5);
    TestRunner::new(config())
        .run(&strategy, |edits| {
            let text = damaged(&text, &edits);
            if let Err(e) = mbs_ballast::bst::GeometryStats::from_toml_str(&text) {
                let shown = e.to_string();
                // a syntax error before any table and key names its line alone
                let syntax = toml::de::DeTable::parse(&text).is_err();
                let line = e.position().map_or(0, |(l, _)| l);
                let lines = text.lines().count();
                if line == 0 || line > lines + 1 || (e.element().is_none() && !syntax) {
                    return Err(TestCaseError::fail(format!(
                        "no line or element: {shown}\n---\n{text}"
                    )));
                }
            }
            Ok(())
        })
        .unwrap();
    eprintln!("fuzz bst: {:.2} s", start.elapsed().as_secs_f64());
}

// ---- checkpoints ----

/// One damage to a checkpoint's bytes (positions as fractions of its length).
#[derive(Clone, Debug)]
enum Damage {
    Flip(f64, u8),
    Truncate(f64),
    Insert(f64, Vec<u8>),
    Overwrite(f64, Vec<u8>),
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        (0.0..1.0, 0u8..8).prop_map(|(a, b)| Damage::Flip(a, b)),
        (0.0..1.0).prop_map(Damage::Truncate),
        (0.0..1.0, prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(a, b)| Damage::Insert(a, b)),
        (0.0..1.0, prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(a, b)| Damage::Overwrite(a, b)),
    ]
}

fn apply(bytes: &mut Vec<u8>, d: &Damage) {
    let at = |b: &Vec<u8>, f: f64| ((b.len() as f64 * f) as usize).min(b.len().saturating_sub(1));
    match d {
        Damage::Flip(f, bit) => {
            let i = at(bytes, *f);
            if let Some(x) = bytes.get_mut(i) {
                *x ^= 1 << bit;
            }
        }
        Damage::Truncate(f) => {
            let n = (bytes.len() as f64 * f) as usize;
            bytes.truncate(n);
        }
        Damage::Insert(f, b) => {
            let i = at(bytes, *f);
            bytes.splice(i..i, b.iter().copied());
        }
        Damage::Overwrite(f, b) => {
            let i = at(bytes, *f);
            let n = b.len().min(bytes.len() - i);
            bytes[i..i + n].copy_from_slice(&b[..n]);
        }
    }
}

/// The parts of a checkpoint its reader names when it refuses one.
const PARTS: &[&str] = &[
    "magic",
    "version",
    "trailer",
    "truncated",
    "checksum",
    "model stamp",
    "stage record",
    "state",
    "time",
];

#[test]
fn damaged_checkpoints_never_panic_and_every_error_names_the_file_and_the_part() {
    // two real states: a pendulum's and six grains in a box, each under its model
    let options = LoadOptions {
        sections: ballast_cli::commands::sections(),
        ..Default::default()
    };
    let box_text = models()[0].1.replace("count = 100 ", "count = 6 ");
    let sources = [
        (
            std::fs::read_to_string(library("pendulum.toml")).unwrap(),
            library("pendulum.toml"),
        ),
        (box_text, std::env::temp_dir().join("fuzz-box-6.toml")),
    ];
    let seeds: Vec<(mbs_models::LoadedModel, Vec<u8>)> = sources
        .iter()
        .map(|(text, path)| {
            let loaded = mbs_models::load_str(text, path, &options).unwrap();
            let sim = loaded.simulation().unwrap();
            let c = mbs_io::checkpoint::Checkpoint {
                state: sim.snapshot(),
                stage: None,
                model: Some(mbs_stages::model_stamp(&loaded)),
            };
            let bytes = encode(&c);
            let back = mbs_io::checkpoint::from_bytes(&bytes).expect("the seed reads back");
            if let Err(e) = loaded.restore(back.state) {
                panic!("the seed of {} restores: {e:#}", path.display());
            }
            (loaded, bytes)
        })
        .collect();
    let file = std::env::temp_dir().join(format!("fuzz-checkpoint-{}.mbs", std::process::id()));
    let start = std::time::Instant::now();
    let (refused, restored) = (Cell::new(0usize), Cell::new(0usize));
    let strategy = (
        0..seeds.len(),
        prop::collection::vec(damage(), 1..4),
        any::<bool>(),
    );
    TestRunner::new(config())
        .run(&strategy, |(k, damages, reseal)| {
            let (loaded, seed) = &seeds[k];
            let mut bytes = seed.clone();
            for d in &damages {
                apply(&mut bytes, d);
            }
            // a fresh trailer, so that the damage reaches the decoders behind the checksum
            if reseal && bytes.len() > mbs_io::checkpoint::TRAILER_LEN {
                bytes.truncate(bytes.len() - mbs_io::checkpoint::TRAILER_LEN);
                seal(&mut bytes);
            }
            std::fs::write(&file, &bytes).unwrap();
            match mbs_io::checkpoint::read(&file) {
                Err(e) => {
                    refused.set(refused.get() + 1);
                    let shown = e.to_string();
                    let named = PARTS.iter().any(|p| shown.contains(p));
                    if !shown.starts_with(&file.display().to_string()) || !named {
                        return Err(TestCaseError::fail(format!(
                            "does not name the file and the part: {shown}"
                        )));
                    }
                }
                // a state that decodes must restore and take a step, or be refused, without a
                // panic: the main system's and the medium's (U1: a resealed medium with
                // unordered broad-phase boxes panicked in the broad phase)
                Ok(c) => {
                    if let Ok(mut sim) = loaded.restore(c.state) {
                        restored.set(restored.get() + 1);
                        let _ = sim.step();
                    }
                }
            }
            Ok(())
        })
        .unwrap();
    let _ = std::fs::remove_file(&file);
    eprintln!(
        "fuzz checkpoints: {} refused, {} restored in {:.2} s",
        refused.get(),
        restored.get(),
        start.elapsed().as_secs_f64()
    );
}
