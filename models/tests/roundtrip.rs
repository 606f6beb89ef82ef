//! load -> to_toml_string -> load gives the same core model, for drives and chains of every
//! kind (the library models' round trip, which needs the subsystems' sections, is in the
//! workspace's `tests/models_library.rs`).

use mbs_models::{LoadOptions, ModelFile};
use proptest::prelude::*;
use std::path::Path;

// the file written and loaded again
fn roundtrip(file: &ModelFile, path: &Path) -> mbs_models::LoadedModel {
    let text = file.to_toml_string().expect("the file serializes");
    mbs_models::load_str(&text, path, &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{e}\n--- written:\n{text}"))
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
