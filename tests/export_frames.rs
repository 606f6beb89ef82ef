//! `ballast export-frames` end to end: a recorded fill exported to VTK files that VTK's own
//! reader (the one ParaView uses) reads with a cell per particle at the recording's times, its
//! checkpoint exported to a CSV table that pandas reads with a row per particle, and bad inputs
//! refused naming the file.

mod common;
use common::*;
use mbs_io::export::{csv::COLUMNS, vtk::PARTICLE_FIELDS};
use mbs_io::record::RecordReader;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

// one fill of box-test1 to 0.3 s for every test, a frame every 0.05 s (7 frames) with contacts
fn recorded() -> &'static Path {
    static OUT: OnceLock<PathBuf> = OnceLock::new();
    OUT.get_or_init(|| recorded_fill(&scratch("export-fill"), "0.05"))
}

// what one of tests/python/*.py prints about DIR
fn check(script: &str, dir: &Path) -> Value {
    let out = std::process::Command::new(python())
        .arg(root().join("tests/python").join(script))
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{script}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

// a number the scripts print: a float as the text that reads back to its bits
fn number(v: &Value) -> f64 {
    match v {
        Value::String(s) => s.parse().unwrap(),
        x => x.as_f64().unwrap(),
    }
}

fn f64s(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(a) => a.iter().map(number).collect(),
        x => vec![number(x)],
    }
}

#[test]
fn a_recorded_fill_exports_vtk_files_that_vtk_reads_with_a_cell_per_particle_at_the_recording_times()
 {
    let rec = recorded().join("record.xva");
    let dir = scratch("export-vtk");
    let text = ok(&[
        "export-frames",
        &arg(&rec),
        "--vtk",
        &arg(&dir),
        "--increment",
        "2",
    ]);
    assert!(
        // (the fill paused after the step that reached 0.3 s)
        text.contains("exported    4 frames from t = 0.0000 s to 0.3002 s"),
        "{text}"
    );
    let read = check("check_vtk.py", &dir);
    let mut r = RecordReader::open(&rec).unwrap();
    assert_eq!(r.len(), 7);
    let picked = [0, 2, 4, 6];
    let particles = read["particles"].as_array().unwrap();
    assert_eq!(particles.len(), picked.len());
    for (n, (set, &k)) in particles.iter().zip(&picked).enumerate() {
        let f = r.frame(k).unwrap();
        assert_eq!(
            Some(number(&set["t"])),
            r.time(k),
            "the pvd's time of frame {k}"
        );
        assert_eq!(number(&set["time_value"]), f.t);
        assert_eq!(set["file"], format!("particles_{n:05}.vtp"));
        assert_eq!(set["polys"].as_u64(), Some(f.id.len() as u64), "frame {k}");
        assert_eq!(f.id.len(), 100);
        for (name, _) in PARTICLE_FIELDS {
            let components = if name.ends_with("velocity") && !name.starts_with("angular")
                || name == "acceleration"
            {
                3
            } else {
                1
            };
            assert_eq!(set["arrays"][name].as_u64(), Some(components), "{name}");
        }
    }
    // the first particle of the last frame, as VTK read it
    let f = r.frame(6).unwrap();
    let first = &particles[3]["first"];
    let v = f.velocity[0];
    assert_eq!(first["id"].as_u64(), Some(f.id[0]));
    assert_eq!(first["fraction"].as_u64(), Some(f.fraction[0] as u64));
    assert_eq!(first["vertices"].as_u64(), Some(f.vertices[0] as u64));
    assert_eq!(f64s(&first["velocity"]), [v[0], v[1], 0.0]);
    assert_eq!(f64s(&first["angular_velocity"]), [v[2]]);
    assert_eq!(f64s(&first["speed"]), [v[0].hypot(v[1])]);
    assert_eq!(f64s(&first["force_factor"]), [f.force_factor[0]]);
    assert!(f.force_factor[0] > 0.0, "the grains have landed by 0.3 s");
    // the box's three walls, and the contact network with its normal forces
    let bodies = read["bodies"].as_array().unwrap();
    assert_eq!(bodies.len(), 4);
    assert_eq!(bodies[3]["polys"].as_u64(), Some(3));
    let contacts = read["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 4);
    assert_eq!(contacts[3]["lines"].as_u64(), Some(f.contacts.len() as u64));
    assert!(!f.contacts.is_empty());
    assert_eq!(
        f64s(&contacts[3]["first"]["normal_force"]),
        [f.contacts[0].normal_force]
    );
}

#[test]
fn a_checkpoint_exports_one_csv_table_that_pandas_reads_with_a_row_per_particle() {
    let out = recorded();
    let dir = scratch("export-csv");
    let text = ok(&[
        "export-frames",
        &arg(&out.join("checkpoint.mbs")),
        "--model",
        &arg(&library("box-test1.toml")),
        "--csv",
        &arg(&dir),
    ]);
    assert!(text.starts_with("checkpoint "), "{text}");
    let read = check("check_csv.py", &dir);
    let index = read["index"].as_array().unwrap();
    assert_eq!(index.len(), 1);
    assert_eq!(index[0]["file"], "particles_00000.csv");
    let table = &read["tables"][0];
    let columns: Vec<&str> = table["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert_eq!(columns, COLUMNS);
    // the checkpoint's state is the recording's last frame
    let last = RecordReader::open(&out.join("record.xva"))
        .unwrap()
        .frame(6)
        .unwrap();
    assert_eq!(table["rows"].as_u64(), Some(last.id.len() as u64));
    assert_eq!(index[0]["particles"].as_u64(), Some(last.id.len() as u64));
    let row = &table["first"];
    assert_eq!(number(&row["t_s"]), last.t);
    assert_eq!(number(&row["id"]), last.id[0] as f64);
    assert_eq!(number(&row["x_m"]), last.pose[0][0]);
    assert_eq!(number(&row["vy_m_s"]), last.velocity[0][1]);
    // a checkpoint holds no contact forces: they are evaluated at its state. The recording's
    // last frame holds those of the step that ended there, whose dashpots saw velocity
    // Verlet's predicted velocity, not the final one: they agree to O(h a / v) (1.5e-5 here)
    let (evaluated, recorded) = (number(&row["force_factor_N"]), last.force_factor[0]);
    eprintln!("force factor {evaluated} N evaluated, {recorded} N recorded");
    assert!(recorded > 0.0, "the grain is loaded");
    assert!(
        (evaluated / recorded - 1.0).abs() < 1e-3,
        "{evaluated} against {recorded}"
    );
}

#[test]
fn a_missing_file_another_file_an_empty_window_or_a_checkpoint_without_its_model_is_refused() {
    let out = recorded();
    let dir = scratch("export-bad");
    let d = arg(&dir);
    let refused = |args: &[&str], says: &str| {
        let o = ballast(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    };
    let missing = arg(&dir.join("none.xva"));
    refused(
        &["export-frames", &missing, "--vtk", &d],
        &format!("reading {missing}"),
    );
    let model = arg(&library("box-test1.toml"));
    refused(
        &["export-frames", &model, "--csv", &d],
        &format!("{model}: neither a recording"),
    );
    let rec = arg(&out.join("record.xva"));
    refused(
        &["export-frames", &rec, "--csv", &d, "--from", "5"],
        &format!("{rec}: no frame between t = 5 s and the end"),
    );
    let ckpt = arg(&out.join("checkpoint.mbs"));
    refused(
        &["export-frames", &ckpt, "--csv", &d],
        &format!("{ckpt}: a checkpoint does not name its model"),
    );
    refused(
        &["export-frames", &rec, "--csv", &d, "--increment", "0"],
        "--increment",
    );
    // neither --vtk nor --csv: bad usage
    assert_eq!(ballast(&["export-frames", &rec]).status.code(), Some(2));
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing written"
    );
}
