//! Recordings: frames and shapes read back as written, every complete frame of a file cut at
//! any byte reads, a resumed recording ends in the bytes of an uninterrupted one, and damage
//! or another model's recording is refused.

use mbs_io::record::{
    AreaKind, AreaRecord, ContactRecord, Frame, RecordHeader, RecordReader, RecordWriter,
    ShapeRecord,
};
use std::path::PathBuf;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbs-record-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn header() -> RecordHeader {
    RecordHeader {
        model: "two grains and a third".into(),
        plane: "YZ".into(),
        thickness: 1.0,
        bodies: vec!["box.left".into(), "box.right".into(), "box.bottom".into()],
        outlines: vec![
            Vec::new(),
            Vec::new(),
            vec![[-0.5, -0.1], [0.5, -0.1], [0.5, 0.0], [-0.5, 0.0]],
        ],
    }
}

// frame k at t = 0.1 k: two particles, a third from frame 2 on
fn frame(k: usize) -> Frame {
    let n = if k < 2 { 2 } else { 3 };
    let t = 0.1 * k as f64;
    Frame {
        t,
        step: 100 * k as u64,
        stage: if k < 3 {
            "fill".into()
        } else {
            "vertical".into()
        },
        id: (0..n as u64).map(|i| 10 + i).collect(),
        fraction: (0..n as u16).map(|i| i % 2).collect(),
        vertices: (0..n).map(|i| if i == 2 { 0 } else { 5 }).collect(),
        pose: (0..n)
            .map(|i| [i as f64 * 0.1, 0.5 - t * t, 0.3 * t])
            .collect(),
        velocity: (0..n).map(|i| [0.0, -2.0 * t, 0.3 + i as f64]).collect(),
        acceleration: (0..n).map(|_| [0.0, -9.81, 0.0]).collect(),
        force_factor: (0..n).map(|i| i as f64 * t).collect(),
        bodies: vec![[0.0; 3], [0.0; 3], [0.0, 1e-3 * (t * 157.0).sin(), 0.0]],
        contacts: if k > 0 {
            vec![
                ContactRecord {
                    a: 0,
                    b: 1,
                    normal_force: 12.5 * t,
                },
                ContactRecord {
                    a: 1,
                    b: u32::MAX - 2,
                    normal_force: 3.0,
                },
            ]
        } else {
            Vec::new()
        },
        // from frame 3 on, the occupied area and a window (format version 2's tail)
        areas: if k >= 3 {
            vec![
                AreaRecord {
                    kind: AreaKind::Occupied,
                    name: "occupied".into(),
                    outline: vec![[-0.5, 0.0], [0.5, 0.0], [0.5, 0.4 - 0.01 * t], [-0.5, 0.4]],
                },
                AreaRecord {
                    kind: AreaKind::Window,
                    name: "under sleeper".into(),
                    outline: vec![[-0.2, 0.1], [0.2, 0.1], [0.2, 0.3], [-0.2, 0.3]],
                },
            ]
        } else {
            Vec::new()
        },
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
                    let a = std::f64::consts::TAU * v as f64 / 5.0 + i as f64;
                    [0.03 * a.cos(), 0.03 * a.sin()]
                })
                .collect(),
        }
    }
}

fn write(path: &std::path::Path, frames: std::ops::Range<usize>) {
    let mut w = RecordWriter::create(path, &header()).unwrap();
    for k in frames {
        w.write(&frame(k), shape).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn frames_and_shapes_read_back_as_written_and_are_found_by_index() {
    let d = dir("roundtrip");
    let p = d.join("run.xva");
    write(&p, 0..6);
    let mut r = RecordReader::open(&p).unwrap();
    assert_eq!(r.header(), &header());
    assert_eq!(r.len(), 6);
    assert!(r.torn().is_none());
    // any frame, in any order
    for k in [4, 0, 5, 2] {
        assert_eq!(r.frame(k).unwrap(), frame(k), "frame {k}");
        assert_eq!(r.time(k), Some(0.1 * k as f64));
    }
    // the third particle was described when it first appeared
    for (i, id) in [10u64, 11, 12].into_iter().enumerate() {
        assert_eq!(r.shape(id), Some(&shape(i)));
    }
    assert!(r.frame(6).is_err());
}

#[test]
fn every_complete_frame_of_a_file_cut_at_any_byte_reads() {
    let d = dir("cut");
    let whole = d.join("whole.xva");
    write(&whole, 0..5);
    let bytes = std::fs::read(&whole).unwrap();
    let cut = d.join("cut.xva");
    let (mut last, mut torn) = (0, 0);
    let header_len = 16 + serde_json::to_vec(&header()).unwrap().len();
    for len in header_len..=bytes.len() {
        std::fs::write(&cut, &bytes[..len]).unwrap();
        let mut r = RecordReader::open(&cut).unwrap();
        let n = r.len();
        // frames only ever appear as the file grows, and a cut file is torn unless it ends
        // between two chunks
        assert!(n >= last, "{len} bytes: {n} frames after {last}");
        last = n;
        torn += usize::from(r.torn().is_some());
        for k in 0..n {
            assert_eq!(r.frame(k).unwrap(), frame(k), "{len} bytes, frame {k}");
        }
        if len == bytes.len() {
            assert_eq!(n, 5);
            assert!(r.torn().is_none());
        }
    }
    // most cuts fall inside a chunk
    assert!(torn > (bytes.len() - header_len) / 2, "{torn} torn cuts");
    // shorter than the header: refused as no recording
    std::fs::write(&cut, &bytes[..10]).unwrap();
    let e = RecordReader::open(&cut).err().unwrap().to_string();
    assert!(e.contains("not a recording"), "{e}");
}

#[test]
fn a_recording_resumed_after_a_kill_ends_in_the_bytes_of_an_uninterrupted_one() {
    let d = dir("resume");
    let whole = d.join("whole.xva");
    write(&whole, 0..6);
    // a run that wrote frames 0..5, was killed while writing the sixth, and resumes from its
    // checkpoint at t = 0.25: frames 3 and 4 go, the torn tail too, and 3..6 are written again
    let p = d.join("killed.xva");
    write(&p, 0..5);
    let sixth = std::fs::read(&whole).unwrap();
    let mut torn = std::fs::read(&p).unwrap();
    torn.extend_from_slice(&sixth[torn.len()..torn.len() + 30]);
    std::fs::write(&p, &torn).unwrap();
    assert!(RecordReader::open(&p).unwrap().torn().is_some());
    let mut w = RecordWriter::resume(&p, &header(), 0.25).unwrap();
    assert_eq!(w.frames(), 3);
    for k in 3..6 {
        w.write(&frame(k), shape).unwrap();
    }
    w.finish().unwrap();
    assert_eq!(std::fs::read(&p).unwrap(), std::fs::read(&whole).unwrap());
    // another model's recording is not continued
    let other = RecordHeader {
        model: "another".into(),
        ..header()
    };
    let e = RecordWriter::resume(&p, &other, 0.25)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("not continued"), "{e}");
}

#[test]
fn a_damaged_frame_is_refused_by_its_checksum_and_the_others_still_read() {
    let d = dir("damaged");
    let p = d.join("run.xva");
    write(&p, 0..4);
    let mut bytes = std::fs::read(&p).unwrap();
    let n = bytes.len();
    bytes[n - 5] ^= 0x10;
    std::fs::write(&p, &bytes).unwrap();
    let mut r = RecordReader::open(&p).unwrap();
    assert_eq!(r.len(), 4);
    let e = r.frame(3).err().unwrap().to_string();
    assert!(e.contains("checksum"), "{e}");
    for k in 0..3 {
        assert_eq!(r.frame(k).unwrap(), frame(k));
    }
}

// the documented Python reader (docs/read_recording.py) in the virtual environment
// made once by scripts/python-env.sh
fn python() -> PathBuf {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let venv = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("python-env");
    let out = std::process::Command::new("bash")
        .arg(root.join("scripts/python-env.sh"))
        .arg(&venv)
        .output()
        .expect("bash runs");
    assert!(
        out.status.success(),
        "scripts/python-env.sh failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    PathBuf::from(String::from_utf8_lossy(&out.stdout).trim())
}

#[test]
fn the_documented_python_reader_loads_a_frame_into_numpy() {
    let d = dir("python");
    let p = d.join("run.xva");
    write(&p, 0..5);
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/read_recording.py");
    assert!(std::fs::read_to_string(&script).unwrap().lines().count() < 40);
    for k in [0, 3] {
        let out = std::process::Command::new(python())
            .arg(&script)
            .arg(&p)
            .arg(k.to_string())
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let f = frame(k);
        assert_eq!(v["model"], header().model.as_str());
        assert_eq!(v["t"].as_f64(), Some(f.t));
        assert_eq!(v["stage"], f.stage.as_str());
        let ids: Vec<u64> = v["id"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_u64().unwrap())
            .collect();
        assert_eq!(ids, f.id);
        let pose: Vec<f64> = v["pose0"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(pose, f.pose[0].to_vec());
        assert_eq!(v["contacts"].as_u64(), Some(f.contacts.len() as u64));
        assert_eq!(v["bodies"].as_u64(), Some(3));
    }
}

#[test]
fn a_version_1_recording_reads_and_is_not_continued_by_a_version_2_writer() {
    let d = dir("version-1");
    let path = d.join("old.xva");
    // frames without areas have the bytes of version 1: a version-1 file is this one with
    // its version word set back
    write(&path, 0..3);
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[8..12].copy_from_slice(&1u32.to_le_bytes());
    std::fs::write(&path, &bytes).unwrap();
    let mut r = RecordReader::open(&path).unwrap();
    assert_eq!(r.len(), 3);
    for k in 0..3 {
        assert_eq!(r.frame(k).unwrap(), frame(k));
    }
    let e = RecordWriter::resume(&path, &header(), 0.15).err().unwrap();
    assert!(e.to_string().contains("format version 1"), "{e}");
}

#[test]
fn a_still_marks_the_occupied_area_in_red_and_a_window_in_green_only_when_asked() {
    use mbs_io::record::colour::Colouring;
    let f = frame(3);
    let shapes = |id: u64| Some(shape((id - 10) as usize));
    let force = Colouring::preset("force").unwrap();
    let marked = mbs_io::record::still(&header(), &shapes, &f, &force, 400, true).unwrap();
    let plain = mbs_io::record::still(&header(), &shapes, &f, &force, 400, false).unwrap();
    let window = mbs_io::record::Window::of(&header(), &[&f], &shapes).unwrap();
    let (w, h) = marked.size();
    // the pixel of a world point (y up)
    let at = |c: &mbs_io::Canvas, x: f64, y: f64| {
        let s = w as f64 / (window.hi.x - window.lo.x);
        let (px, py) = ((x - window.lo.x) * s, h as f64 - (y - window.lo.y) * s);
        let i = 4 * (py as usize * w as usize + px as usize);
        let rgba = c.rgba();
        [rgba[i], rgba[i + 1], rgba[i + 2]]
    };
    // no grain at these points: the occupied area's pores, and the window's
    let red = at(&marked, -0.4, 0.05);
    let green = at(&marked, 0.0, 0.2);
    assert!(
        red[0] > red[1] + 50 && red[0] > red[2] + 50,
        "occupied: {red:?}"
    );
    assert!(
        green[1] > green[0] + 50 && green[1] > green[2] + 50,
        "window: {green:?}"
    );
    assert_eq!(at(&plain, -0.4, 0.05), [255, 255, 255]);
    assert_eq!(at(&plain, 0.0, 0.2), [255, 255, 255]);
}
