//! `ballast fill` end to end: the files of a fill, the figures of its summary and the rows of
//! its series.

mod common;
use common::*;

#[test]
fn fill_writes_checkpoint_series_summary_and_picture() {
    let dir = scratch("fill");
    let out = ok(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--until",
        "0.1",
        "--out",
        &arg(&dir),
    ]);
    assert!(
        out.contains("porosity") && out.contains("particles   100"),
        "{out}"
    );
    for f in [
        "checkpoint.mbs",
        "fill.csv",
        "final.png",
        "summary.json",
        "summary.txt",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let png = std::fs::read(dir.join("final.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let report = &summary["report"];
    assert_eq!(report["stop"], "EndTime");
    // `--until` pauses after the whole step that reaches 0.1 s
    let (t, h) = (
        report["time"].as_f64().unwrap(),
        report["run"]["max_step"].as_f64().unwrap(),
    );
    assert!((0.1..0.1 + h).contains(&t), "t = {t} s, step {h} s");
    assert_eq!(report["particles"], 100);
    // the manual's example 1: 100 pentagons of 5, 10 and 20 cm at 1,800 kg/m^3 (per metre)
    let mass = report["mass"].as_f64().unwrap();
    let area = report["area"].as_f64().unwrap();
    assert!(
        (mass / area - 1800.0).abs() < 1e-9 * 1800.0,
        "{mass} kg on {area} m^2"
    );
    let csv = std::fs::read_to_string(dir.join("fill.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[..3], ["t_s", "step", "kinetic_energy_J"]);
    assert!(header.contains(&"box.bottom_Fw_N"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows.last().unwrap()[0], t);
    assert!(rows.windows(2).all(|w| w[1][1] > w[0][1]), "steps increase");
    // the grains fall: kinetic energy grows from rest
    assert_eq!(rows[0][2], 0.0);
    assert!(rows.last().unwrap()[2] > 0.0);
}
