//! Exports: a disk and a polygon become two polygons with their points and cell data, the
//! bodies their posed outlines, the contacts lines with their normal forces; the collections
//! list every file with its time; a recording exports the frames of its window, and a window
//! without frames or a particle of unknown shape is refused naming the file.

use mbs_io::IoError;
use mbs_io::export::{ExportOptions, Exporter, export_recording, vtk::DISK_SIDES};
use mbs_io::record::{ContactRecord, Frame, RecordHeader, RecordWriter, ShapeRecord};
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbs-export-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

// a floor (body 1) with an outline, and a wall (body 0) without one
fn header() -> RecordHeader {
    RecordHeader {
        model: "a disk and a square".into(),
        plane: "YZ".into(),
        thickness: 1.0,
        bodies: vec!["wall".into(), "floor".into()],
        outlines: vec![
            Vec::new(),
            vec![[-1.0, -0.1], [1.0, -0.1], [1.0, 0.0], [-1.0, 0.0]],
        ],
    }
}

// particle 7 a disk of radius 0.1, particle 9 a square of side 0.2
fn shape(id: u64) -> Option<ShapeRecord> {
    match id {
        7 => Some(ShapeRecord::Disk { radius: 0.1 }),
        9 => Some(ShapeRecord::Polygon {
            radius: 0.1 * 2f64.sqrt(),
            vertices: vec![[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]],
        }),
        _ => None,
    }
}

// the disk at (0, 0.1) resting on the floor, the square at (0.3, 0.1) turned by a quarter
fn frame(t: f64, contacts: bool) -> Frame {
    Frame {
        t,
        step: 10,
        stage: "fill".into(),
        id: vec![7, 9],
        fraction: vec![1, 2],
        vertices: vec![0, 4],
        pose: vec![[0.0, 0.1, 0.0], [0.3, 0.1, std::f64::consts::FRAC_PI_2]],
        velocity: vec![[3.0, 4.0, 0.5], [0.0, -1.0, -2.0]],
        acceleration: vec![[0.0, -9.81, 1.5], [0.25, 0.0, 0.0]],
        force_factor: vec![12.5, 0.0],
        bodies: vec![[-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
        contacts: if contacts {
            vec![
                ContactRecord {
                    a: 0,
                    b: 1,
                    normal_force: 2.0,
                },
                ContactRecord {
                    a: 0,
                    b: u32::MAX - 1,
                    normal_force: 9.5,
                },
            ]
        } else {
            Vec::new()
        },
        areas: Vec::new(),
    }
}

fn vtk_options(d: &Path) -> ExportOptions {
    ExportOptions {
        increment: 1,
        vtk: Some(d.to_path_buf()),
        ..Default::default()
    }
}

fn export(d: &Path, frames: &[Frame]) {
    let mut e = Exporter::new(Path::new("test.xva"), &header(), &vtk_options(d)).unwrap();
    for f in frames {
        e.frame(&shape, f).unwrap();
    }
    e.finish().unwrap();
}

// the value of an attribute of the first element that has it
fn attribute(text: &str, name: &str) -> String {
    let at = text.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
    text[at..at + text[at..].find('"').unwrap()].to_string()
}

// the numbers of a data array, by name: its base64 block decoded, the length in front checked
fn array(text: &str, name: &str) -> Vec<f64> {
    let start = text
        .find(&format!("Name=\"{name}\""))
        .unwrap_or_else(|| panic!("no array {name}"));
    let element = &text[text[..start].rfind('<').unwrap()..];
    assert!(element.contains(r#"format="binary""#));
    let kind = attribute(element, "type");
    let body = &element[element.find('>').unwrap() + 1..element.find("</DataArray>").unwrap()];
    let raw = base64(body.trim());
    let (len, data) = raw.split_at(8);
    assert_eq!(
        u64::from_le_bytes(len.try_into().unwrap()),
        data.len() as u64
    );
    data.chunks(8)
        .map(|b| {
            let b: [u8; 8] = b.try_into().unwrap();
            match kind.as_str() {
                "Float64" => f64::from_le_bytes(b),
                "Int64" => i64::from_le_bytes(b) as f64,
                "UInt64" => u64::from_le_bytes(b) as f64,
                k => panic!("type {k}"),
            }
        })
        .collect()
}

fn base64(text: &str) -> Vec<u8> {
    let value = |c: u8| {
        b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"
            .iter()
            .position(|&x| x == c)
            .unwrap() as u32
    };
    let mut out = Vec::new();
    for group in text.as_bytes().chunks(4) {
        let pad = group.iter().filter(|&&c| c == b'=').count();
        let n = group
            .iter()
            .map(|&c| if c == b'=' { 0 } else { value(c) })
            .fold(0, |n, v| n << 6 | v);
        out.extend(&n.to_be_bytes()[1..4 - pad]);
    }
    out
}

fn points(text: &str) -> Vec<[f64; 3]> {
    array(text, "Points")
        .chunks(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect()
}

#[test]
fn a_disk_and_a_polygon_become_two_polygons_with_their_points_and_cell_data() {
    let d = dir("two");
    export(&d, &[frame(0.5, false)]);
    let text = std::fs::read_to_string(d.join("particles_00000.vtp")).unwrap();
    assert_eq!(attribute(&text, "NumberOfPolys"), "2");
    assert_eq!(
        attribute(&text, "NumberOfPoints"),
        (DISK_SIDES + 4).to_string()
    );
    let offsets = array(&text, "offsets");
    assert_eq!(offsets, [DISK_SIDES as f64, DISK_SIDES as f64 + 4.0]);
    let p = points(&text);
    // the disk's vertices lie on its circle, the first at its angle (0)
    for v in &p[..DISK_SIDES] {
        assert!(((v[0]).hypot(v[1] - 0.1) - 0.1).abs() < 1e-12, "{v:?}");
        assert_eq!(v[2], 0.0);
    }
    assert!((p[0][0] - 0.1).abs() < 1e-15 && (p[0][1] - 0.1).abs() < 1e-15);
    // the square's first vertex (-0.1, -0.1), turned by a quarter, about (0.3, 0.1)
    let q = p[DISK_SIDES];
    assert!((q[0] - 0.4).abs() < 1e-12 && q[1].abs() < 1e-12, "{q:?}");
    assert_eq!(array(&text, "id"), [7.0, 9.0]);
    assert_eq!(array(&text, "fraction"), [1.0, 2.0]);
    assert_eq!(array(&text, "vertices"), [0.0, 4.0]);
    assert_eq!(array(&text, "velocity"), [3.0, 4.0, 0.0, 0.0, -1.0, 0.0]);
    assert_eq!(array(&text, "angular_velocity"), [0.5, -2.0]);
    assert_eq!(array(&text, "speed"), [5.0, 1.0]);
    assert_eq!(
        array(&text, "acceleration"),
        [0.0, -9.81, 0.0, 0.25, 0.0, 0.0]
    );
    assert_eq!(array(&text, "angular_acceleration"), [1.5, 0.0]);
    assert_eq!(array(&text, "force_factor"), [12.5, 0.0]);
    assert_eq!(array(&text, "angle")[1], std::f64::consts::FRAC_PI_2);
    assert_eq!(array(&text, "TimeValue"), [0.5]);
}

#[test]
fn the_bodies_are_their_outlines_at_the_frame_poses_and_bodies_without_one_are_left_out() {
    let d = dir("bodies");
    let mut f = frame(0.0, false);
    f.bodies[1] = [0.5, 0.25, 0.0];
    export(&d, &[f]);
    let text = std::fs::read_to_string(d.join("bodies_00000.vtp")).unwrap();
    assert_eq!(attribute(&text, "NumberOfPolys"), "1");
    assert_eq!(array(&text, "body"), [1.0]);
    let p = points(&text)[0];
    assert!(
        (p[0] + 0.5).abs() < 1e-15 && (p[1] - 0.15).abs() < 1e-15,
        "{p:?}"
    );
}

#[test]
fn contacts_are_lines_from_a_centre_to_a_centre_or_to_the_nearest_point_of_a_body() {
    let d = dir("contacts");
    // the first frame has no contacts: its file is there, empty, so that no frame shows
    // another's network
    export(&d, &[frame(0.0, false), frame(0.1, true)]);
    let empty = std::fs::read_to_string(d.join("contacts_00000.vtp")).unwrap();
    assert_eq!(attribute(&empty, "NumberOfLines"), "0");
    let text = std::fs::read_to_string(d.join("contacts_00001.vtp")).unwrap();
    assert_eq!(attribute(&text, "NumberOfLines"), "2");
    assert_eq!(attribute(&text, "NumberOfPolys"), "0");
    assert_eq!(
        points(&text),
        [
            [0.0, 0.1, 0.0],
            [0.3, 0.1, 0.0],
            [0.0, 0.1, 0.0],
            [0.0, 0.0, 0.0]
        ]
    );
    assert_eq!(array(&text, "normal_force"), [2.0, 9.5]);
    assert_eq!(array(&text, "particle_a"), [7.0, 7.0]);
    assert_eq!(array(&text, "particle_b"), [9.0, -1.0]);
    assert_eq!(array(&text, "body"), [-1.0, 1.0]);
    let pvd = std::fs::read_to_string(d.join("contacts.pvd")).unwrap();
    assert!(pvd.contains(r#"timestep="0" group="" part="0" file="contacts_00000.vtp""#));
    assert!(pvd.contains(r#"timestep="0.1" group="" part="0" file="contacts_00001.vtp""#));
}

#[test]
fn the_pvd_lists_every_frame_file_with_its_time_in_order() {
    let d = dir("pvd");
    let frames: Vec<Frame> = [0.0, 0.25, 1e-7 + 0.5]
        .iter()
        .map(|&t| frame(t, false))
        .collect();
    export(&d, &frames);
    for series in ["particles", "bodies"] {
        let pvd = std::fs::read_to_string(d.join(format!("{series}.pvd"))).unwrap();
        let listed: Vec<(f64, String)> = pvd
            .lines()
            .filter(|l| l.contains("<DataSet"))
            .map(|l| {
                (
                    attribute(l, "timestep").parse().unwrap(),
                    attribute(l, "file"),
                )
            })
            .collect();
        let expected: Vec<(f64, String)> = frames
            .iter()
            .enumerate()
            .map(|(n, f)| (f.t, format!("{series}_{n:05}.vtp")))
            .collect();
        assert_eq!(listed, expected, "{series}");
        assert!(pvd.starts_with("<?xml") && pvd.contains(r#"<VTKFile type="Collection""#));
    }
    assert!(!d.join("contacts.pvd").exists(), "no frame had contacts");
}

#[test]
fn a_recording_exports_every_kth_frame_of_its_window_and_an_empty_window_is_refused() {
    let d = dir("recording");
    let path = d.join("run.xva");
    let mut w = RecordWriter::create(&path, &header()).unwrap();
    let by_index = |i: usize| shape([7, 9][i]).unwrap();
    for k in 0..6 {
        w.write(&frame(0.1 * k as f64, k > 2), by_index).unwrap();
    }
    w.finish().unwrap();
    let o = ExportOptions {
        increment: 2,
        from: Some(0.1),
        vtk: Some(d.join("vtk")),
        csv: Some(d.join("csv")),
        ..Default::default()
    };
    let report = export_recording(&path, &o).unwrap();
    // frames 1, 3 and 5
    assert_eq!(report.frames, 3);
    assert_eq!(report.span_s, (0.1, 0.5));
    assert!(d.join("vtk/particles_00002.vtp").is_file());
    assert!(!d.join("vtk/particles_00003.vtp").exists());
    assert!(d.join("csv/particles_00002.csv").is_file());
    let index = std::fs::read_to_string(d.join("csv/frames.csv")).unwrap();
    assert_eq!(
        index.lines().collect::<Vec<_>>(),
        [
            "frame,t_s,step,stage,particles,file",
            "0,0.1,10,fill,2,particles_00000.csv",
            "1,0.30000000000000004,10,fill,2,particles_00001.csv",
            "2,0.5,10,fill,2,particles_00002.csv"
        ]
    );
    let empty = ExportOptions {
        from: Some(2.0),
        ..o.clone()
    };
    let e = export_recording(&path, &empty).unwrap_err();
    assert!(matches!(e, IoError::Record { .. }), "{e:?}");
    let m = e.to_string();
    assert!(
        m.starts_with(&path.display().to_string()) && m.contains("no frame between t = 2 s"),
        "{m}"
    );
}

#[test]
fn a_particle_of_unknown_shape_or_a_contact_of_a_missing_body_is_refused_naming_the_file() {
    let d = dir("refused");
    let mut e = Exporter::new(Path::new("run.xva"), &header(), &vtk_options(&d)).unwrap();
    let mut f = frame(0.0, false);
    f.id[1] = 11;
    let m = e.frame(&shape, &f).unwrap_err().to_string();
    assert!(
        m.starts_with("run.xva: ") && m.contains("particle id 11"),
        "{m}"
    );
    let mut f = frame(0.0, true);
    f.contacts[1].b = u32::MAX - 5;
    let m = e.frame(&shape, &f).unwrap_err().to_string();
    assert!(
        m.starts_with("run.xva: ") && m.contains("a contact of 0 and"),
        "{m}"
    );
    let nothing = Exporter::new(Path::new("run.xva"), &header(), &ExportOptions::default());
    assert!(nothing.is_err());
}
