//! The manual's tools as stages: grains added in a region of the box join the medium and
//! settle, grains selected by a rectangle or by id move by the distance at the stage's start,
//! the keys' errors are located in the model file, and a chain interrupted after an addition
//! resumes to the bits of one that was not.

mod chains;
use chains::{config, run_with};
use mbs_ballast::Ballast;
use mbs_core::Simulation;
use mbs_models::{LoadedModel, ModelError};
use mbs_stages::chain::ChainPlan;
use mbs_stages::compile_chain;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

// the box of 100 test1 pentagons, filled, then `stages`
fn model(stages: &str) -> String {
    chains::box_model("tools", stages)
}

const FILL: &str = r#"[[stages]]
name = "fill"
kind = "fill"
"#;

// 20 grains added over the filled medium, left to fall and settle
const ADD: &str = r#"[[stages]]
name = "add"
kind = "add_particles"
count = 20
region = { xb = -0.4, xe = 0.4, yb = 1.3, ye = 1.95 }
rest = { max_speed = 0.01, hold_time = 0.1 }
duration = 2.5
"#;

fn try_load(text: &str) -> Result<LoadedModel, ModelError> {
    chains::try_load(text, "tools.toml")
}

fn load(text: &str) -> LoadedModel {
    try_load(text).unwrap()
}

fn compile(loaded: &LoadedModel) -> Result<ChainPlan, ModelError> {
    compile_chain(loaded, &mbs_ballast::stages::kinds())
}

fn out(name: &str) -> PathBuf {
    chains::out_dir("tools", name)
}

// the simulation at the end of stage `k` of a chain run into `dir`, from its checkpoint
fn end_of(loaded: &LoadedModel, plan: &ChainPlan, dir: &Path, k: usize) -> Simulation {
    let st = &plan.stages[k];
    let path = dir.join(st.dir_name()).join("checkpoint.mbs");
    let c = mbs_io::checkpoint::read_if_present(&path).unwrap().unwrap();
    Simulation::restore(
        st.model.clone(),
        loaded.options,
        loaded.subsystems().unwrap(),
        c.state,
    )
    .unwrap()
}

// ids and positions (u, w, phi) of the medium's particles
fn particles(sim: &Simulation) -> Vec<(u64, [f64; 3])> {
    let b = sim.find::<Ballast>().unwrap();
    let (b, x) = sim.with_coords(b);
    b.info()
        .iter()
        .enumerate()
        .map(|(i, p)| (p.id, [x.q[3 * i], x.q[3 * i + 1], x.q[3 * i + 2]]))
        .collect()
}

#[test]
fn added_particles_join_the_medium_in_their_region_and_settle() {
    let loaded = load(&model(&format!("{FILL}{ADD}")));
    let plan = compile(&loaded).unwrap();
    let dir = out("add");
    let r = run_with(&loaded, &config(&dir), &mut |_| {});
    let add = &r.stages[1];
    eprintln!("{}", add);
    assert!(add.stopped.contains("at rest"), "{}", add.stopped);
    let before = particles(&end_of(&loaded, &plan, &dir, 0));
    let after_sim = end_of(&loaded, &plan, &dir, 1);
    let after = particles(&after_sim);
    assert_eq!(after.len(), before.len() + 20);
    let old: BTreeSet<u64> = before.iter().map(|p| p.0).collect();
    let new: Vec<&(u64, [f64; 3])> = after.iter().filter(|p| !old.contains(&p.0)).collect();
    assert_eq!(new.len(), 20, "the new particles' ids are new");
    let first = new.iter().map(|p| p.0).min().unwrap();
    let last = new.iter().map(|p| p.0).max().unwrap();
    assert_eq!(add.results["added_particles"], 20);
    assert_eq!(add.results["added_first_id"], first);
    assert_eq!(add.results["added_last_id"], last);
    assert_eq!(last - first, 19);
    // settled inside the box (the box at rest: u from -0.5 m to 0.5 m)
    for (id, q) in &new {
        assert!(
            q[0] > -0.5 && q[0] < 0.5 && q[1] > 0.0 && q[1] < 1.2,
            "new particle {id} at ({}, {})",
            q[0],
            q[1]
        );
    }
}

// the simulation at t = 0 of a model whose first stage is `stage`, and that stage begun
fn begun(stage: &str) -> (Simulation, Simulation, Result<(), String>, ChainPlan) {
    let loaded = load(&model(stage));
    let plan = compile(&loaded).unwrap();
    let before = loaded.simulation().unwrap();
    let mut sim = loaded.simulation().unwrap();
    let r = plan.stages[0]
        .plan
        .begin(&mut sim)
        .map_err(|e| e.to_string());
    (before, sim, r, plan)
}

#[test]
fn particles_selected_by_rectangle_move_by_the_distance() {
    let (before, after, r, plan) = begun(
        r#"[[stages]]
name = "nudge"
kind = "shift_particles"
select = { rectangle = { xb = -0.2, xe = 0.2, yb = 0.0, ye = 0.3 } }
direction = "right"
distance = 0.01
duration = 0.1
"#,
    );
    r.unwrap();
    let (p0, p1) = (particles(&before), particles(&after));
    let inside = |q: &[f64; 3]| q[0] >= -0.2 && q[0] <= 0.2 && q[1] >= 0.0 && q[1] <= 0.3;
    let mut moved = Vec::new();
    for ((id, a), (id1, b)) in p0.iter().zip(&p1) {
        assert_eq!(id, id1);
        if inside(a) {
            moved.push(*id);
            assert_eq!(b[0], a[0] + 0.01, "particle {id}");
        } else {
            assert_eq!(b[0], a[0], "particle {id} outside the rectangle");
        }
        assert_eq!((b[1], b[2]), (a[1], a[2]));
    }
    assert!(moved.len() >= 3, "the rectangle selects {moved:?}");
    // the shifted grains start from rest; the summary names them
    let h = after.find::<Ballast>().unwrap();
    let (b, x) = after.with_coords(h);
    for (i, p) in b.info().iter().enumerate() {
        if moved.contains(&p.id) {
            assert_eq!(&x.v[3 * i..3 * i + 3], &[0.0; 3]);
        }
    }
    let stage = plan.stages[0].plan.stage(&after).unwrap();
    let res = stage.results(&after);
    assert_eq!(res["shifted_particles"], moved.len());
    assert_eq!(res["shifted_ids"], serde_json::json!(moved));
}

#[test]
fn particles_selected_by_id_move_up() {
    let (before, after, r, _) = begun(
        r#"[[stages]]
name = "lift"
kind = "shift_particles"
select = { ids = [0, 5, 7] }
direction = "up"
distance = 0.05
duration = 0.1
"#,
    );
    r.unwrap();
    for ((id, a), (_, b)) in particles(&before).iter().zip(&particles(&after)) {
        let dw = if [0, 5, 7].contains(id) { 0.05 } else { 0.0 };
        assert_eq!(b[1], a[1] + dw, "particle {id}");
        assert_eq!((b[0], b[2]), (a[0], a[2]), "particle {id}");
    }
}

// the error of compiling `stage` after the fill, and its location's path
fn compile_error(stage: &str) -> (String, String) {
    let loaded = load(&model(&format!("{FILL}{stage}")));
    let e = compile(&loaded).err().expect("the chain does not compile");
    (e.to_string(), e.location().path.clone())
}

#[test]
fn a_region_outside_the_box_is_an_error_located_at_the_region() {
    let (e, at) = compile_error(&ADD.replace("xe = 0.4", "xe = 0.7"));
    assert_eq!(at, "stages[1] (\"add\").region", "{e}");
    assert!(e.contains("not inside the box"), "{e}");
}

const SHIFT: &str = r#"[[stages]]
name = "shift"
kind = "shift_particles"
select = { ids = [1, 2] }
direction = "up"
distance = 0.05
duration = 0.1
"#;

#[test]
fn an_unknown_direction_is_an_error_located_at_the_direction() {
    let (e, at) = compile_error(&SHIFT.replace("\"up\"", "\"sideways\""));
    assert_eq!(at, "stages[1] (\"shift\").direction", "{e}");
    assert!(e.contains("\"sideways\""), "{e}");
}

#[test]
fn a_negative_distance_is_an_error_located_at_the_distance() {
    let (e, at) = compile_error(&SHIFT.replace("0.05", "-0.05"));
    assert_eq!(at, "stages[1] (\"shift\").distance", "{e}");
    assert!(e.contains("positive"), "{e}");
}

#[test]
fn ids_that_do_not_exist_are_an_error_at_the_stages_start_naming_them() {
    let (before, after, r, _) = begun(&SHIFT.replace("[1, 2]", "[1, 500, 501]"));
    let e = r.unwrap_err();
    assert!(e.contains("stage \"shift\""), "{e}");
    assert!(e.contains("500, 501"), "{e}");
    assert_eq!(particles(&before), particles(&after), "nothing moved");
}

#[test]
fn new_grains_over_grains_of_the_medium_are_an_error_at_the_stages_start() {
    // at t = 0 the infill's rows fill the bottom of the box
    let stage = ADD
        .replace("yb = 1.3, ye = 1.95", "yb = 0.0, ye = 0.6")
        .replace("\"add\"", "\"crowd\"");
    let (before, after, r, _) = begun(&stage);
    let e = r.unwrap_err();
    assert!(
        e.contains("stage \"crowd\"") && e.contains("overlap"),
        "{e}"
    );
    assert_eq!(particles(&before).len(), particles(&after).len());
}

#[test]
fn a_region_too_small_for_the_count_is_an_error_at_the_stages_start() {
    let stage = ADD.replace(
        "xb = -0.4, xe = 0.4, yb = 1.3",
        "xb = -0.1, xe = 0.1, yb = 1.75",
    );
    let (_, _, r, _) = begun(&stage);
    let e = r.unwrap_err();
    assert!(
        e.contains("stage \"add\"") && e.contains("of the 20 grains fit"),
        "{e}"
    );
}

#[test]
fn a_chain_with_added_particles_resumes_to_the_same_bits() {
    let text = model(&format!(
        "{FILL}{}{}",
        ADD.replace("rest = { max_speed = 0.01, hold_time = 0.1 }\n", "")
            .replace("duration = 2.5", "duration = 0.6"),
        r#"[[stages]]
name = "settle"
kind = "run"
duration = 0.3
"#
    ));
    let loaded = load(&text);
    let whole = out("whole");
    // a copy of the addition's checkpoint some way into the stage, after the addition: the
    // state a killed run would have left
    let kept = out("kept");
    std::fs::create_dir_all(&kept).unwrap();
    let mut copied = false;
    let a = run_with(&loaded, &config(&whole), &mut |p| {
        if p.index == 1 && !copied && p.t > p.start + 0.3 {
            let d = whole.join("02-add");
            for f in ["checkpoint.mbs", "series.csv"] {
                std::fs::copy(d.join(f), kept.join(f)).unwrap();
            }
            copied = true;
        }
    });
    assert!(copied);
    let cut = out("cut");
    let fill = cut.join("01-fill");
    std::fs::create_dir_all(&fill).unwrap();
    for f in ["checkpoint.mbs", "summary.json"] {
        std::fs::copy(whole.join("01-fill").join(f), fill.join(f)).unwrap();
    }
    let add = cut.join("02-add");
    std::fs::create_dir_all(&add).unwrap();
    for f in ["checkpoint.mbs", "series.csv"] {
        std::fs::copy(kept.join(f), add.join(f)).unwrap();
    }
    let mut c = config(&cut);
    c.resume = true;
    let b = run_with(&loaded, &c, &mut |_| {});
    assert!(b.stages[0].resumed, "the addition resumed inside itself");
    assert_eq!(a.stages[1].motion_hash, b.stages[0].motion_hash);
    assert_eq!(a.stages[2].motion_hash, b.stages[1].motion_hash);
    // the resumed stage reports the grains its start added
    for k in ["added_particles", "added_first_id", "added_last_id"] {
        assert_eq!(a.stages[1].results[k], b.stages[0].results[k], "{k}");
    }
    assert_eq!(a.stages[1].results["added_particles"], 20);
    let series = |d: &Path| std::fs::read_to_string(d.join("02-add/series.csv")).unwrap();
    assert_eq!(series(&whole), series(&cut));
}
