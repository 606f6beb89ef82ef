//! load -> to_toml_string -> load gives the same core model.

use mbs_core::{ForceInput, Model, Port};
use mbs_models::{LoadOptions, ModelFile};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn library() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("library")
}

// the forces of an element at a sample configuration: elements are compared by what they do
fn sample_forces(m: &Model) -> Vec<(String, String, Vec<Port>, Vec<f64>)> {
    m.forces
        .iter()
        .map(|slot| {
            let n: usize = slot.ports.iter().map(Port::size).sum();
            let x: Vec<f64> = (0..n).map(|i| 0.1 + 0.37 * i as f64).collect();
            let xd: Vec<f64> = (0..n).map(|i| -0.2 + 0.11 * i as f64).collect();
            let state = vec![0.0; slot.element.n_state()];
            let mut f = vec![0.0; n];
            slot.element
                .eval(
                    &ForceInput {
                        t: 0.3,
                        x: &x,
                        xd: &xd,
                        state: &state,
                    },
                    &mut f,
                )
                .unwrap();
            (
                slot.name.clone(),
                slot.element.kind().to_string(),
                slot.ports.clone(),
                f,
            )
        })
        .collect()
}

fn assert_same_model(a: &Model, b: &Model, what: &str) {
    assert_eq!(a.name, b.name, "{what}: name");
    assert_eq!(a.plane, b.plane, "{what}: plane");
    assert_eq!(a.gravity, b.gravity, "{what}: gravity");
    assert_eq!(a.bodies, b.bodies, "{what}: bodies");
    assert_eq!(a.joints, b.joints, "{what}: joints");
    assert_eq!(a.dofs, b.dofs, "{what}: dofs");
    assert_eq!(a.drives, b.drives, "{what}: drives");
    assert_eq!(sample_forces(a), sample_forces(b), "{what}: forces");
}

fn roundtrip(file: &ModelFile, path: &Path) -> mbs_models::LoadedModel {
    let text = file.to_toml_string().expect("the file serializes");
    mbs_models::load_str(&text, path, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{e}\n--- written:\n{text}"))
}

#[test]
fn library_models_survive_write_and_reload() {
    for entry in std::fs::read_dir(library()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml")
            || path
                .file_name()
                .is_some_and(|n| n == "hysteretic-plugin.toml")
        {
            continue;
        }
        let first = mbs_models::load(&path).unwrap();
        // as written (URDF includes kept: the same directory resolves them)
        let second = roundtrip(&first.file, &path);
        assert_same_model(&first.model, &second.model, &path.display().to_string());
        assert_eq!(first.options, second.options, "{}: options", path.display());
        assert_eq!(first.file, second.file);
        assert_eq!(first.output, second.output);
        // expanded: self-contained, loads from anywhere
        let elsewhere = std::env::temp_dir().join("mbs-models-roundtrip.toml");
        let third = roundtrip(&first.expanded_file(), &elsewhere);
        assert_same_model(&first.model, &third.model, &path.display().to_string());
        assert_eq!(first.options, third.options, "{}: options", path.display());
        assert!(third.file.urdf.is_empty());
    }
}

// a drive of every kind, built from a few numbers
fn drive_text(kind: u8, a: f64, b: f64, c: f64) -> String {
    let (lo, hi) = (a.min(b), a.max(b) + 0.5);
    match kind % 7 {
        0 => format!("kind = \"constant\"\nvalue = {c:?}"),
        1 => format!("kind = \"linear\"\noffset = {a:?}\nrate = {c:?}"),
        2 => format!("kind = \"ramp\"\nstart = {lo:?}\nend = {hi:?}\nto = {c:?}"),
        3 => format!(
            "kind = \"sine\"\namplitude = {a:?}\nfrequency = {:?}\nphase = {c:?}",
            b.abs()
        ),
        4 => format!(
            "kind = \"smooth_step\"\nstart = {lo:?}\nend = {hi:?}\nfrom = {a:?}\nto = {c:?}"
        ),
        5 => format!("kind = \"table\"\npoints = [[{lo:?}, {a:?}], [{hi:?}, {c:?}]]"),
        _ => format!(
            "kind = \"sum\"\nterms = [{{ kind = \"constant\", value = {a:?} }}, {{ kind = \"sine\", amplitude = {c:?}, frequency = 2.0 }}]"
        ),
    }
}

proptest! {
    #[test]
    fn drives_and_chains_round_trip_exactly(
        kind in 0u8..7,
        a in -10.0f64..10.0,
        b in -10.0f64..10.0,
        c in -10.0f64..10.0,
        deg in -360.0f64..360.0,
    ) {
        let text = format!(
            "version = 1\n[model]\nname = \"p\"\n[[bodies]]\nname = \"s\"\nmass = 1.0\ninertia = 0.1\n\
             [[joints]]\nname = \"j\"\nbody = \"s\"\n\
             chain = [{{ tc = \"u\", value = {a:?} }}, {{ rc_deg = {deg:?} }}, {{ tt = \"w\", drive = \"d\" }}, \
             {{ rv = true, dof = \"phi\", initial_deg = {deg:?}, rate = {b:?} }}]\n\
             [[drives]]\nname = \"d\"\n{}\n",
            drive_text(kind, a, b, c)
        );
        let path = Path::new("p.toml");
        let first = mbs_models::load_str(&text, path, &LoadOptions::default()).unwrap();
        let second = roundtrip(&first.file, path);
        prop_assert_eq!(&first.file, &second.file);
        prop_assert_eq!(&first.model.joints, &second.model.joints);
        prop_assert_eq!(&first.model.dofs, &second.model.dofs);
        prop_assert_eq!(&first.model.drives, &second.model.drives);
    }
}
