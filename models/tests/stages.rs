//! `[[stages]]`: read generically (name, kind and bodies, every other key kept raw for the
//! stage's kind, the stages in file order), the bodies a stage adds held out of the base model
//! and joining the model of their stage, each stage's model extending the one before it, and
//! the writer's round trip. The bad definitions are in `malformed.rs` (`stage-*.toml`).

use mbs_core::Model;
use mbs_models::{LoadOptions, LoadedModel, ModelError};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/staged.toml")
}

fn text() -> String {
    std::fs::read_to_string(path()).expect("the fixture exists")
}

// the fixture: a slab in the base model, a sleeper added by stage 1 ("insert"), a clip on it
// by stage 2 ("clip-on"); stages 0 ("fill") and 3 ("load_1") add no bodies
fn staged() -> LoadedModel {
    mbs_models::load(&path()).unwrap_or_else(|e| panic!("{e}"))
}

// the 1-based line of the fixture that holds `needle`
fn line_of(needle: &str) -> usize {
    text()
        .lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("no line holds {needle:?}"))
}

fn bodies(m: &Model) -> Vec<&str> {
    m.bodies.iter().map(|b| b.name.as_str()).collect()
}

fn forces(m: &Model) -> Vec<&str> {
    m.forces.iter().map(|f| f.name.as_str()).collect()
}

#[test]
fn stages_keep_their_order_names_kinds_and_bodies() {
    let m = staged();
    let listed: Vec<(usize, &str, &str, Vec<&str>)> = m
        .stages
        .iter()
        .map(|s| {
            let b = s.bodies.iter().map(String::as_str).collect();
            (s.index, s.name.as_str(), s.kind.as_str(), b)
        })
        .collect();
    assert_eq!(
        listed,
        [
            (0, "fill", "fill", vec![]),
            (1, "insert", "insert", vec!["sleeper"]),
            (2, "clip-on", "insert", vec!["clip"]),
            (3, "load_1", "load", vec![]),
        ]
    );
    assert_eq!(m.file.stages.len(), 4);
}

#[test]
fn a_stages_other_keys_are_kept_raw_for_its_kind() {
    let m = staged();
    let fill = &m.stages[0].table;
    assert_eq!(fill.keys().collect::<Vec<_>>(), ["hold_time", "max_speed"]);
    assert_eq!(fill["max_speed"].as_float(), Some(0.01));
    let insert = &m.stages[1].table;
    assert_eq!(insert.keys().collect::<Vec<_>>(), ["settle"]);
    assert_eq!(insert["settle"]["time"].as_float(), Some(0.5));
    assert_eq!(m.file.stages[1].table, *insert);
}

#[test]
fn a_stage_reads_its_keys_as_its_own_type() {
    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Fill {
        max_speed: f64,
        hold_time: f64,
    }
    let fill: Fill = staged().stages[0].deserialize().unwrap();
    assert_eq!(
        fill,
        Fill {
            max_speed: 0.01,
            hold_time: 0.2
        }
    );
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct Settle {
    time: f64,
    max_speed: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(dead_code)]
struct Insert {
    settle: Settle,
}

#[test]
fn an_unknown_key_of_a_stage_is_located_at_the_key() {
    let text = text().replace("settle = {", "settel = {");
    let m = mbs_models::load_str(&text, Path::new("staged.toml"), &LoadOptions::default()).unwrap();
    let e = m.stages[1].deserialize::<Insert>().unwrap_err();
    let line = line_of("settle = {");
    let s = e.to_string();
    assert!(
        s.starts_with(&format!(
            "staged.toml:{line}:1: stages[1] (\"insert\").settel:"
        )),
        "{s}"
    );
    assert!(s.contains("unknown key `settel`; expected `settle`"), "{s}");
}

#[test]
fn a_wrong_type_in_a_stages_key_is_located_at_the_value() {
    let text = text().replace("time = 0.5", "time = \"long\"");
    let m = mbs_models::load_str(&text, Path::new("staged.toml"), &LoadOptions::default()).unwrap();
    let e = m.stages[1].deserialize::<Insert>().unwrap_err();
    assert!(matches!(e, ModelError::Schema { .. }), "{e:?}");
    let at = e.location();
    assert_eq!(at.line, line_of("settle = {"));
    assert_eq!(at.path, "stages[1] (\"insert\").settle.time");
}

#[test]
fn a_stage_locates_its_keys_and_itself() {
    let m = staged();
    let fill = &m.stages[0];
    assert_eq!(fill.locate("hold_time").line, line_of("hold_time = 0.2"));
    assert_eq!(
        fill.locate("hold_time").path,
        "stages[0] (\"fill\").hold_time"
    );
    let insert = &m.stages[1];
    assert_eq!(insert.locate("").line, line_of("name = \"insert\"") - 1);
    assert_eq!(insert.locate("").path, "stages[1] (\"insert\")");
    assert_eq!(
        insert.locate("settle.time").path,
        "stages[1] (\"insert\").settle.time"
    );
}

#[test]
fn a_staged_body_is_held_out_of_the_base_model_with_its_joint_and_dofs() {
    let m = staged();
    assert_eq!(bodies(&m.model), ["slab"]);
    assert_eq!(m.model.joints.len(), 1);
    let dofs: Vec<&str> = m.model.dofs.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(dofs, ["slab_w"]);
}

#[test]
fn a_staged_body_is_in_the_model_of_its_stage_and_of_every_later_one() {
    let m = staged();
    assert_eq!(bodies(&m.model_at(0)), ["slab"]);
    assert_eq!(bodies(&m.model_at(1)), ["slab", "sleeper"]);
    assert_eq!(bodies(&m.model_at(2)), ["slab", "sleeper", "clip"]);
    assert_eq!(bodies(&m.model_at(3)), ["slab", "sleeper", "clip"]);
}

#[test]
fn each_stages_model_extends_the_one_before() {
    let m = staged();
    assert_eq!(m.model_at(0).extends(&m.model), Ok(()));
    for k in 1..m.stages.len() {
        assert_eq!(
            m.model_at(k).extends(&m.model_at(k - 1)),
            Ok(()),
            "stage {k}"
        );
    }
}

#[test]
fn a_stage_that_adds_no_bodies_runs_under_the_model_before_it() {
    let m = staged();
    assert!(Arc::ptr_eq(&m.model_at(0), &m.model));
    assert!(Arc::ptr_eq(&m.model_at(3), &m.model_at(2)));
}

#[test]
fn a_force_element_naming_a_staged_body_enters_with_it() {
    let m = staged();
    assert!(!forces(&m.model_at(0)).contains(&"pad"));
    assert!(forces(&m.model_at(1)).contains(&"pad"));
}

#[test]
fn a_force_element_naming_bodies_of_two_stages_enters_with_the_later() {
    let m = staged();
    assert!(!forces(&m.model_at(1)).contains(&"tether"));
    assert!(forces(&m.model_at(2)).contains(&"tether"));
}

#[test]
fn a_force_element_on_a_dof_of_a_staged_body_enters_with_the_body() {
    let m = staged();
    assert!(!forces(&m.model_at(1)).contains(&"clip_spring"));
    assert!(forces(&m.model_at(2)).contains(&"clip_spring"));
}

#[test]
fn an_unknown_body_in_a_force_element_is_listed_among_every_body_of_the_file() {
    let text = text().replace("body_b = \"clip\"", "body_b = \"clips\"");
    let p = Path::new("staged.toml");
    let e = mbs_models::load_str(&text, p, &LoadOptions::default()).unwrap_err();
    let s = e.to_string();
    let line = line_of("body_b = \"clip\"");
    assert!(
        s.starts_with(&format!("staged.toml:{line}:"))
            && s.contains("forces[2] (\"tether\").body_b"),
        "{s}"
    );
    assert!(
        s.contains("unknown body \"clips\" (known: \"base\", \"slab\", \"sleeper\", \"clip\")"),
        "{s}"
    );
}

#[test]
fn drives_are_in_the_base_model() {
    let m = staged();
    assert_eq!(m.model.drives.len(), 1);
    assert_eq!(m.model.drives[0].name, "press");
}

#[test]
fn a_simulation_grows_through_the_models_of_the_stages_and_steps() {
    let m = staged();
    let mut sim = m.simulation().unwrap();
    sim.run_until(0.01, &mut ()).unwrap();
    for k in 0..m.stages.len() {
        if !Arc::ptr_eq(sim.model(), &m.model_at(k)) {
            sim.extend_model(m.model_at(k)).unwrap();
        }
        sim.run_until(0.01 * (k + 2) as f64, &mut ()).unwrap();
    }
    assert_eq!(sim.state().q.len(), 5);
    assert!(sim.state().q.iter().all(|x| x.is_finite()));
}

#[test]
fn a_state_written_during_a_stage_restores_under_that_stages_model() {
    let m = staged();
    let mut sim = m.simulation().unwrap();
    sim.extend_model(m.model_at(1)).unwrap();
    sim.run_until(0.01, &mut ()).unwrap();
    let state = sim.snapshot();
    let restored = m.restore_at(1, state.clone()).unwrap();
    assert_eq!(restored.motion_hash(), sim.motion_hash());
    assert!(m.restore(state).is_err(), "the base model has fewer dofs");
}

#[test]
fn the_summary_lists_the_stages_with_the_bodies_they_add() {
    let s = staged().summary().to_string();
    assert!(s.contains("  stages (4):\n"), "{s}");
    assert!(
        s.contains("    insert               insert, adds sleeper\n"),
        "{s}"
    );
    assert!(s.contains("    load_1               load\n"), "{s}");
}

#[test]
fn the_writer_round_trips_a_model_with_stages() {
    let first = staged();
    let text = first.file.to_toml_string().unwrap();
    let second = mbs_models::load_str(&text, &path(), &LoadOptions::default())
        .unwrap_or_else(|e| panic!("{e}\n--- written:\n{text}"));
    assert_eq!(second.file, first.file);
    for k in 0..first.stages.len() {
        let (a, b) = (first.model_at(k), second.model_at(k));
        assert_eq!(a.bodies, b.bodies, "stage {k}");
        assert_eq!(a.joints, b.joints, "stage {k}");
        assert_eq!(a.dofs, b.dofs, "stage {k}");
        assert_eq!(forces(&a), forces(&b), "stage {k}");
    }
}

#[test]
fn a_written_stage_leads_with_its_name_and_kind() {
    let text = staged().file.to_toml_string().unwrap();
    assert!(
        text.contains("[[stages]]\nname = \"insert\"\nkind = \"insert\"\nbodies = [\"sleeper\"]\n"),
        "{text}"
    );
}

#[test]
fn a_model_file_without_stages_loads_as_before() {
    let full = text();
    let stageless = &full[..full.find("[[stages]]").expect("the fixture has stages")];
    let p = Path::new("stageless.toml");
    let m = mbs_models::load_str(stageless, p, &LoadOptions::default()).unwrap();
    assert!(m.stages.is_empty() && m.file.stages.is_empty());
    assert_eq!(bodies(&m.model), ["slab", "sleeper", "clip"]);
    assert!(!m.summary().to_string().contains("stages"));
    assert!(!m.file.to_toml_string().unwrap().contains("stages"));
    // stages that add no bodies change nothing of the model either
    let with_stages = format!("{stageless}[[stages]]\nname = \"fill\"\nkind = \"fill\"\n");
    let s = mbs_models::load_str(&with_stages, p, &LoadOptions::default()).unwrap();
    assert_eq!(s.model.bodies, m.model.bodies);
    assert_eq!(s.model.joints, m.model.joints);
    assert_eq!(s.model.dofs, m.model.dofs);
    assert_eq!(s.model.drives, m.model.drives);
    assert_eq!(forces(&s.model), forces(&m.model));
}

// a subsystem's section that adds one fixed body, "wall", to the main system
struct WallSection;

#[derive(Debug)]
struct Wall;

impl mbs_models::SectionCompiler for WallSection {
    fn key(&self) -> &'static str {
        "wall"
    }

    fn compile(
        &self,
        _raw: mbs_models::RawSection,
        _dir: &Path,
    ) -> Result<Arc<dyn mbs_models::CompiledSection>, ModelError> {
        Ok(Arc::new(Wall))
    }
}

impl mbs_models::CompiledSection for Wall {
    fn key(&self) -> &'static str {
        "wall"
    }

    fn main_parts(&self, nbody: usize, _ndrive: usize) -> mbs_models::MainParts {
        use mbs_core::{Body, BodyId, Elementary, ElementaryAxis, Joint, Motion, math::Vec2};
        mbs_models::MainParts {
            bodies: vec![Body {
                name: "wall".into(),
                mass: 0.0,
                inertia: 0.0,
                com: Vec2::zeros(),
                surface: None,
            }],
            joints: vec![Joint {
                name: "wall_fixed".into(),
                parent: None,
                child: BodyId(nbody),
                chain: vec![Elementary {
                    axis: ElementaryAxis::TranslateU,
                    motion: Motion::Constant(2.0),
                }],
            }],
            drives: Vec::new(),
        }
    }

    fn subsystem(&self) -> Result<Box<dyn mbs_core::Subsystem>, ModelError> {
        unimplemented!("these tests build no simulation with the wall")
    }

    fn empty_subsystem(&self) -> Result<Box<dyn mbs_core::Subsystem>, ModelError> {
        unimplemented!("these tests build no simulation with the wall")
    }

    fn summary(&self) -> String {
        String::new()
    }
}

#[test]
fn the_parts_of_a_subsystems_section_are_in_every_stages_model() {
    let options = LoadOptions {
        sections: mbs_models::SectionRegistry::new().with(WallSection),
        ..Default::default()
    };
    let text = format!("{}\n[wall]\n", text());
    let m = mbs_models::load_str(&text, &path(), &options).unwrap();
    assert_eq!(bodies(&m.model), ["slab", "wall"]);
    assert_eq!(bodies(&m.model_at(1)), ["slab", "wall", "sleeper"]);
    assert_eq!(bodies(&m.model_at(2)), ["slab", "wall", "sleeper", "clip"]);
    assert_eq!(m.model_at(1).extends(&m.model), Ok(()));
    assert_eq!(m.model_at(2).extends(&m.model_at(1)), Ok(()));
}
