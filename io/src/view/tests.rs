//! The page's embedded data: the frames asked for, a known particle's coordinates in them,
//! the shape table and keys, the curves, the escaping of the script elements, and the server.

use super::data::base64;
use super::series::area_moments;
use super::*;
use crate::record::{ContactRecord, Frame, RecordHeader, RecordWriter, ShapeRecord};
use serde_json::Value;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbs-view-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn header(model: &str) -> RecordHeader {
    RecordHeader {
        model: model.into(),
        plane: "YZ".into(),
        thickness: 0.5,
        bodies: vec!["box.left".into(), "box.bottom".into()],
        outlines: vec![
            Vec::new(),
            vec![[-0.5, -0.1], [0.5, -0.1], [0.5, 0.0], [-0.5, 0.0]],
        ],
    }
}

// frame k at t = 0.1 k: two pentagons, a disk from frame 2 on
fn frame(k: usize) -> Frame {
    let n = if k < 2 { 2 } else { 3 };
    let t = 0.1 * k as f64;
    Frame {
        t,
        step: 100 * k as u64,
        stage: "fill".into(),
        id: (0..n as u64).map(|i| 10 + i).collect(),
        fraction: (0..n as u16).map(|i| i % 2).collect(),
        vertices: (0..n).map(|i| if i == 2 { 0 } else { 5 }).collect(),
        pose: (0..n)
            .map(|i| [i as f64 * 0.1, 0.5 - t * t, 0.3 * t])
            .collect(),
        velocity: (0..n).map(|i| [0.3, -2.0 * t, 0.3 + i as f64]).collect(),
        acceleration: (0..n).map(|_| [0.0, -9.81, 0.0]).collect(),
        force_factor: (0..n).map(|i| i as f64 * t).collect(),
        bodies: vec![[0.0; 3], [0.0, 1e-3 * k as f64, 0.0]],
        contacts: (0..k.min(2))
            .map(|c| ContactRecord {
                a: c as u32,
                b: u32::MAX - 1,
                normal_force: 2.0,
            })
            .collect(),
        areas: Vec::new(),
    }
}

fn shape(i: usize) -> ShapeRecord {
    if i == 2 {
        ShapeRecord::Disk { radius: 0.02 }
    } else {
        ShapeRecord::Polygon {
            radius: 0.03,
            vertices: (0..5)
                .map(|v| {
                    let a = std::f64::consts::TAU * v as f64 / 5.0;
                    [0.03 * a.cos(), 0.03 * a.sin()]
                })
                .collect(),
        }
    }
}

fn recording(name: &str, model: &str, frames: usize) -> PathBuf {
    let p = dir(name).join("record.xva");
    let mut w = RecordWriter::create(&p, &header(model)).unwrap();
    for k in 0..frames {
        w.write(&frame(k), shape).unwrap();
    }
    w.finish().unwrap();
    p
}

fn all() -> ViewOptions {
    ViewOptions {
        increment: 1,
        from: None,
        to: None,
    }
}

// the JSON of the page's script element `id`
fn embedded(html: &str, id: &str) -> Value {
    let open = format!("<script id=\"{id}\" type=\"application/json\">");
    let from = html.find(&open).unwrap() + open.len();
    let len = html[from..].find("</script>").unwrap();
    serde_json::from_str(&html[from..from + len]).unwrap()
}

fn page(report: &ViewReport) -> (Value, Value) {
    let html = std::fs::read_to_string(&report.page).unwrap();
    (embedded(&html, "frames"), embedded(&html, "record"))
}

fn unbase64(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        _ => 63,
    } as u32;
    let mut out = Vec::new();
    for q in s.as_bytes().chunks(4) {
        let pad = q.iter().filter(|&&c| c == b'=').count();
        let n = q
            .iter()
            .fold(0u32, |n, &c| n << 6 | if c == b'=' { 0 } else { val(c) });
        out.extend_from_slice(&n.to_be_bytes()[1..4 - pad]);
    }
    out
}

fn floats(s: &str) -> Vec<f32> {
    unbase64(s)
        .chunks(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

#[test]
fn base64_is_rfc_4648s() {
    for (plain, coded) in [
        ("", ""),
        ("f", "Zg=="),
        ("fo", "Zm8="),
        ("foo", "Zm9v"),
        ("foob", "Zm9vYg=="),
        ("foobar", "Zm9vYmFy"),
    ] {
        assert_eq!(base64(plain.as_bytes()), coded);
        assert_eq!(unbase64(coded), plain.as_bytes());
    }
}

#[test]
fn the_page_embeds_every_frame_with_a_known_particles_coordinates() {
    let rec = recording("all", "two pentagons and a disk", 4);
    let out = rec.parent().unwrap().join("view");
    let report = write_view(&rec, &out, &all()).unwrap();
    assert_eq!((report.frames, report.frames_in_record), (4, 4));
    assert_eq!(report.page, out.join("view.html"));
    assert_eq!(report.bytes, std::fs::metadata(&report.page).unwrap().len());
    let (frames, doc) = page(&report);
    let frames = frames.as_array().unwrap();
    assert_eq!(frames.len(), 4);
    // frame 3 (t = 0.3): particle 1 at (0.1, 0.5 - 0.09, 0.09), speed |(0.3, -0.6)|, force 0.3
    let f = &frames[3];
    assert_eq!(f["n"], 3);
    assert_eq!(f["s"], 300);
    assert_eq!(f["g"], "fill");
    let d = floats(f["d"].as_str().unwrap());
    assert_eq!(d.len(), 5 * 3 + 3 * 2);
    let t = 0.1 * 3.0f64;
    assert_eq!(&d[3..6], &[0.1f32, (0.5 - t * t) as f32, (0.3 * t) as f32]);
    assert_eq!(d[9 + 1], 0.3f64.hypot(-2.0 * t) as f32);
    assert_eq!(d[12 + 1], t as f32);
    // the bodies' poses last: the bottom at w = 3e-3
    assert_eq!(&d[18..21], &[0.0, 3e-3, 0.0]);
    // keys: embedded when the medium changes, else the frame that has them
    assert_eq!(frames[1]["k"], 0);
    assert_eq!(frames[3]["k"], 2);
    let keys = unbase64(frames[2]["k"].as_str().unwrap());
    assert_eq!(keys, [0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0]);
    // the shape table: ids, a pentagon's vertices, the disk
    let shapes = doc["shapes"].as_array().unwrap();
    let ids: Vec<u64> = shapes.iter().map(|s| s["id"].as_u64().unwrap()).collect();
    assert_eq!(ids, [10, 11, 12]);
    assert_eq!(shapes[0]["v"].as_array().unwrap().len(), 10);
    assert_eq!(shapes[0]["v"][0].as_f64().unwrap() as f32, 0.03f32);
    assert_eq!(
        (
            shapes[0]["vertices"].as_u64(),
            shapes[1]["fraction"].as_u64()
        ),
        (Some(5), Some(1))
    );
    assert_eq!(shapes[2]["v"].as_array().unwrap().len(), 0);
    assert_eq!(shapes[2]["r"].as_f64().unwrap() as f32, 0.02f32);
    assert_eq!(doc["model"], "two pentagons and a disk");
    assert_eq!(doc["bodies"][1], "box.bottom");
    assert_eq!(doc["outlines"][1].as_array().unwrap().len(), 8);
    // the window holds the bottom's outline and the particles, padded
    let w: Vec<f64> = doc["window"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(
        w[0] < -0.5 && w[1] < -0.1 && w[2] > 0.5 && w[3] > 0.53,
        "{w:?}"
    );
    assert_eq!(doc["note"]["frames"], 4);
    assert!(doc["note"]["series_file"].is_null());
    assert!(report.series.is_none() && report.notes.is_empty());
}

#[test]
fn only_the_frames_asked_for_are_embedded() {
    let rec = recording("picked", "m", 6);
    let out = rec.parent().unwrap().join("view");
    let o = ViewOptions {
        increment: 2,
        from: Some(0.1),
        to: Some(0.45),
    };
    let report = write_view(&rec, &out, &o).unwrap();
    // frames 1, 3 of those at 0.1 .. 0.45 s (1, 2, 3, 4)
    assert_eq!((report.frames, report.frames_in_record), (2, 6));
    let (frames, doc) = page(&report);
    let t: Vec<f64> = frames
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["t"].as_f64().unwrap())
        .collect();
    assert_eq!(t, [0.1, 0.30000000000000004]);
    assert_eq!(doc["note"]["increment"], 2);
    assert_eq!(doc["note"]["span_s"][0], 0.1);
    // the computed curves have a point a frame embedded
    for c in doc["series"].as_array().unwrap() {
        assert_eq!(c["t"].as_array().unwrap().len(), 2, "{}", c["name"]);
    }
    let late = ViewOptions {
        from: Some(9.0),
        ..all()
    };
    let e = write_view(&rec, &out, &late).unwrap_err();
    assert!(e.to_string().contains("no frame between"), "{e}");
}

#[test]
fn computed_curves_and_a_series_file_beside_the_recording_are_plotted() {
    let rec = recording("series", "m", 4);
    let csv = rec.parent().unwrap().join("series.csv");
    let rows: String = (0..=40)
        .map(|k| format!("{},{},{}\n", 0.01 * k as f64, 10 * k, 2.0 * k as f64))
        .collect();
    std::fs::write(&csv, format!("t_s,step,work_J\n{rows}")).unwrap();
    let out = rec.parent().unwrap().join("view");
    let report = write_view(&rec, &out, &all()).unwrap();
    assert_eq!(report.series.as_deref(), Some(csv.as_path()));
    let (_, doc) = page(&report);
    let series = doc["series"].as_array().unwrap();
    let names: Vec<&str> = series.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "kinetic energy / density (J m³/kg)",
            "mean speed (m/s)",
            "contacts",
            "particles touching (force factor > 0)",
            "work (J)"
        ]
    );
    // the kinetic energy over the density at t = 0: thickness 0.5 times the sum of
    // 1/2 (A v² + J w²) over the two pentagons
    let ShapeRecord::Polygon { vertices, .. } = shape(0) else {
        unreachable!()
    };
    let (a, j) = area_moments(0.03, &vertices);
    let ke: f64 = (0..2)
        .map(|i| 0.5 * (a * 0.09 + j * (0.3 + i as f64).powi(2)))
        .sum();
    let ke0 = series[0]["y"][0].as_f64().unwrap();
    assert!((ke0 - 0.5 * ke).abs() < 1e-12 * ke, "{ke0} {ke}");
    assert_eq!(series[1]["y"][0].as_f64().unwrap(), 0.3);
    assert_eq!(series[2]["y"], serde_json::json!([0.0, 1.0, 2.0, 2.0]));
    assert_eq!(series[3]["y"], serde_json::json!([0.0, 1.0, 2.0, 2.0]));
    // the file's rows within the frames' times (0 .. 0.3 s), its step column left out
    assert_eq!(series[4]["from_file"], true);
    assert_eq!(series[4]["t"].as_array().unwrap().len(), 31);
    assert_eq!(
        doc["note"]["series_file"],
        serde_json::json!(["series.csv", 41])
    );
    // a damaged series file is left out with a note, the page still written
    std::fs::write(&csv, "t_s,work_J\n0,x\n").unwrap();
    let report = write_view(&rec, &out, &all()).unwrap();
    assert!(report.series.is_none());
    assert!(
        report.notes[0].contains("not plotted"),
        "{:?}",
        report.notes
    );
}

#[test]
fn area_moments_of_a_square_and_a_disk() {
    let sq = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]];
    let (a, j) = area_moments(0.7, &sq);
    assert!(
        (a - 1.0).abs() < 1e-12 && (j - 1.0 / 6.0).abs() < 1e-12,
        "{a} {j}"
    );
    let (a, j) = area_moments(2.0, &[]);
    let pi = std::f64::consts::PI;
    assert!((a - 4.0 * pi).abs() < 1e-12 && (j - 8.0 * pi).abs() < 1e-12);
}

#[test]
fn nothing_embedded_can_close_a_script_element() {
    for script in SCRIPTS {
        assert!(!script.to_lowercase().contains("</script"));
    }
    assert_eq!(PAGE.matches(DATA_MARKER).count(), 1);
    assert_eq!(PAGE.matches(SCRIPT_MARKER).count(), 1);
    let rec = recording("escape", "a </script><b>model</b>", 2);
    let report = write_view(&rec, &rec.parent().unwrap().join("v"), &all()).unwrap();
    let html = std::fs::read_to_string(&report.page).unwrap();
    // four elements: the frames, the document, the two scripts; none closed early
    assert_eq!(html.matches("</script>").count(), 4);
    let (_, doc) = page(&report);
    assert_eq!(doc["model"], "a </script><b>model</b>");
}

#[test]
fn the_server_answers_get_with_the_page_and_nothing_else() {
    use std::io::{Read, Write};
    let d = dir("serve");
    let page = d.join("view.html");
    std::fs::write(&page, "<!DOCTYPE html><p>hello</p>").unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || serve(&page, 0, |a| tx.send(a).unwrap()));
    let address = rx.recv().unwrap();
    assert!(address.ip().is_loopback());
    let get = |request: &str| {
        let mut s = std::net::TcpStream::connect(address).unwrap();
        s.write_all(request.as_bytes()).unwrap();
        let mut text = String::new();
        s.read_to_string(&mut text).unwrap();
        text
    };
    let ok = get("GET / HTTP/1.1\r\nHost: x\r\n\r\n");
    assert!(ok.starts_with("HTTP/1.1 200 OK\r\n"), "{ok}");
    assert!(
        ok.contains("Content-Length: 27\r\n") && ok.ends_with("<p>hello</p>"),
        "{ok}"
    );
    assert!(get("GET /view.html?x=1 HTTP/1.1\r\n\r\n").starts_with("HTTP/1.1 200"));
    assert!(get("GET /etc/passwd HTTP/1.1\r\n\r\n").starts_with("HTTP/1.1 404"));
    assert!(get("POST / HTTP/1.1\r\n\r\n").starts_with("HTTP/1.1 405"));
    let head = get("HEAD / HTTP/1.1\r\n\r\n");
    assert!(
        head.starts_with("HTTP/1.1 200") && head.ends_with("\r\n\r\n"),
        "{head}"
    );
}
