//! PNG line plots of series: one file per column, the curve drawn, readable labels, and the
//! errors that name their file.

use mbs_io::plot::{PLOT_HEIGHT, PLOT_WIDTH};
use mbs_io::{Curve, IoError, PlotSpec, Series, column_label, line_plot_png, plot_series, plot_xy};
use std::path::{Path, PathBuf};
use tiny_skia::Pixmap;

/// A directory of its own under the system's temporary directory, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let d = std::env::temp_dir().join(format!("mbs-io-plot-{name}-{}", std::process::id()));
        std::fs::remove_dir_all(&d).ok();
        std::fs::create_dir_all(&d).unwrap();
        TempDir(d)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

/// The colour of the first curve, and of the second.
const FIRST: [u8; 3] = [31, 119, 180];
const SECOND: [u8; 3] = [214, 39, 40];

/// Writes a series with the given columns (after `t_s` and `step`) and rows from `f(t)`.
fn write_series(path: &Path, columns: &[&str], f: impl Fn(f64) -> Vec<f64>) {
    let mut header = vec!["t_s".to_string(), "step".to_string()];
    header.extend(columns.iter().map(|c| c.to_string()));
    let mut s = Series::new(path.to_path_buf(), header);
    for k in 0..200 {
        let t = 0.005 * k as f64;
        let mut row = vec![t, k as f64];
        row.extend(f(t));
        s.push(row);
    }
    s.flush().unwrap();
}

/// The pixels of `png` in the plot area (inside the axes' label areas) of the colour `rgb`
/// (within a few levels, for anti-aliasing), and the pixels there that are not white.
fn count(png: &Path, rgb: [u8; 3]) -> (usize, usize) {
    let pixmap = Pixmap::load_png(png).unwrap();
    assert_eq!((pixmap.width(), pixmap.height()), (PLOT_WIDTH, PLOT_HEIGHT));
    let (w, h) = (pixmap.width(), pixmap.height());
    let (mut coloured, mut not_white) = (0, 0);
    for y in h / 10..h * 85 / 100 {
        for x in w * 12 / 100..w * 97 / 100 {
            let Some(p) = pixmap.pixel(x, y) else {
                continue;
            };
            let p = [p.red(), p.green(), p.blue()];
            if p.iter().zip(rgb).all(|(&a, b)| a.abs_diff(b) <= 24) {
                coloured += 1;
            }
            if p != [255, 255, 255] {
                not_white += 1;
            }
        }
    }
    (coloured, not_white)
}

#[test]
fn a_series_gets_one_png_per_column_with_the_curve_drawn() {
    let dir = TempDir::new("columns");
    let csv = dir.0.join("fill.csv");
    let columns = ["kinetic_energy_J", "max_speed_m_s", "box.bottom_Fw_N"];
    write_series(&csv, &columns, |t| {
        vec![(6.0 * t).sin().powi(2), 1.0 - t, -2e3 * t * t]
    });
    let out = dir.0.join("plots");
    let written = plot_series(&csv, &out, "fill_").unwrap();
    let names: Vec<_> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "fill_kinetic_energy_J.png",
            "fill_max_speed_m_s.png",
            "fill_box.bottom_Fw_N.png"
        ]
    );
    for p in &written {
        assert_eq!(p.parent(), Some(out.as_path()));
        let (curve, not_white) = count(p, FIRST);
        // a curve across the plot is at least its width long, 2 pixels thick
        assert!(curve > 900, "{}: {curve} pixels of the curve", p.display());
        assert!(not_white > curve, "the grid is drawn too");
    }
}

#[test]
fn a_constant_column_still_plots() {
    let dir = TempDir::new("constant");
    let csv = dir.0.join("s.csv");
    write_series(&csv, &["gap_m", "zero_N"], |_| vec![2.5e-3, 0.0]);
    let written = plot_series(&csv, &dir.0, "").unwrap();
    assert_eq!(written.len(), 2);
    for p in &written {
        let (curve, _) = count(p, FIRST);
        assert!(curve > 900, "{}: {curve} pixels of the line", p.display());
    }
}

#[test]
fn non_finite_points_are_skipped_and_a_plot_of_none_is_an_error_naming_its_file() {
    let dir = TempDir::new("finite");
    let path = dir.0.join("p.png");
    let spec = |points: Vec<(f64, f64)>| PlotSpec {
        title: "a title".into(),
        x_label: "t (s)".into(),
        y_label: "x (m)".into(),
        curves: vec![Curve {
            label: "x".into(),
            points,
            marks: false,
        }],
    };
    let some = (0..100)
        .map(|k| {
            let t = k as f64 * 0.01;
            (t, if k % 10 == 5 { f64::NAN } else { t * t })
        })
        .chain([(f64::INFINITY, 1.0), (2.0, f64::NEG_INFINITY)])
        .collect();
    line_plot_png(&path, &spec(some), PLOT_WIDTH, PLOT_HEIGHT).unwrap();
    let (curve, _) = count(&path, FIRST);
    assert!(curve > 600, "{curve} pixels of the curve");

    let other = dir.0.join("none.png");
    let none = vec![(f64::NAN, 1.0), (0.0, f64::INFINITY)];
    for spec in [spec(none), spec(Vec::new())] {
        let e = line_plot_png(&other, &spec, PLOT_WIDTH, PLOT_HEIGHT).unwrap_err();
        assert!(matches!(e, IoError::Plot { .. }), "{e:?}");
        assert!(e.to_string().contains("none.png"), "{e}");
        assert!(e.to_string().contains("nothing to plot"), "{e}");
    }
    assert!(!other.exists());
}

#[test]
fn a_missing_file_is_an_error_naming_it() {
    let dir = TempDir::new("missing");
    let csv = dir.0.join("no-such-series.csv");
    let e = plot_series(&csv, &dir.0, "").unwrap_err();
    assert!(matches!(e, IoError::File { .. }), "{e:?}");
    assert!(e.to_string().contains("no-such-series.csv"), "{e}");
    let e = plot_xy(&csv, "t_s", &["x_m"], &dir.0.join("xy.png"), "x").unwrap_err();
    assert!(e.to_string().contains("no-such-series.csv"), "{e}");
}

#[test]
fn a_missing_column_or_a_malformed_row_is_an_error_naming_the_file() {
    let dir = TempDir::new("malformed");
    let csv = dir.0.join("s.csv");
    write_series(&csv, &["x_m"], |t| vec![t]);
    let e = plot_xy(&csv, "x_m", &["F_N"], &dir.0.join("xy.png"), "F").unwrap_err();
    assert!(matches!(e, IoError::Plot { .. }), "{e:?}");
    assert!(
        e.to_string().contains("s.csv") && e.to_string().contains("F_N"),
        "{e}"
    );

    let bad = dir.0.join("bad.csv");
    std::fs::write(&bad, "t_s,step,x_m\n0.0,0,1.0\n0.1,1,oops\n").unwrap();
    let e = plot_series(&bad, &dir.0, "").unwrap_err();
    assert!(matches!(e, IoError::Series { .. }), "{e:?}");
    assert!(e.to_string().contains("bad.csv: line 3"), "{e}");

    let short = dir.0.join("short.csv");
    std::fs::write(&short, "t_s,step,x_m\n0.0,0\n").unwrap();
    let e = plot_series(&short, &dir.0, "").unwrap_err();
    assert!(e.to_string().contains("short.csv: line 2"), "{e}");

    let no_time = dir.0.join("no-time.csv");
    std::fs::write(&no_time, "step,x_m\n0,1.0\n").unwrap();
    let e = plot_series(&no_time, &dir.0, "").unwrap_err();
    assert!(
        e.to_string().contains("no-time.csv") && e.to_string().contains("t_s"),
        "{e}"
    );
}

#[test]
fn several_columns_against_another_get_a_curve_each() {
    let dir = TempDir::new("xy");
    let csv = dir.0.join("press.csv");
    write_series(&csv, &["sleeper_y_m", "left_F_N", "right_F_N"], |t| {
        vec![-1e-3 * t, 5e3 * t, 5e3 * t * t]
    });
    let png = dir.0.join("force-displacement.png");
    plot_xy(
        &csv,
        "sleeper_y_m",
        &["left_F_N", "right_F_N"],
        &png,
        "force against displacement",
    )
    .unwrap();
    let (first, _) = count(&png, FIRST);
    let (second, _) = count(&png, SECOND);
    assert!(first > 600 && second > 600, "{first} and {second} pixels");
}

#[test]
fn unsafe_characters_in_column_names_are_replaced_in_file_names() {
    let dir = TempDir::new("names");
    let csv = dir.0.join("s.csv");
    write_series(&csv, &["a/b c_N", "a:b c_N"], |t| vec![t, 2.0 * t]);
    let written = plot_series(&csv, &dir.0, "run ").unwrap();
    let names: Vec<_> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    // the second would have the first's name: it gets a number
    assert_eq!(names, ["run_a_b_c_N.png", "run_a_b_c_N_2.png"]);
    assert!(written.iter().all(|p| p.exists()));
}

#[test]
fn units_in_column_names_become_readable_labels() {
    for (column, label) in [
        ("t_s", "t (s)"),
        ("kinetic_energy_J", "kinetic energy (J)"),
        ("max_speed_m_s", "max speed (m/s)"),
        ("box.bottom_Fw_N", "box.bottom Fw (N)"),
        ("sleeper_y_m", "sleeper y (m)"),
        ("pressure_Pa", "pressure (Pa)"),
        ("angle_rad", "angle (rad)"),
        ("rate_rad_s", "rate (rad/s)"),
        ("frequency_Hz", "frequency (Hz)"),
        ("area_m2", "area (m^2)"),
        ("acceleration_m_s2", "acceleration (m/s^2)"),
        ("secant_stiffness_N_m", "secant stiffness (N/m)"),
        ("min_corner_angle_deg", "min corner angle (deg)"),
        ("contacts", "contacts"),
        ("coordination", "coordination"),
    ] {
        assert_eq!(column_label(column), label, "{column}");
    }
}

#[test]
fn a_plot_set_groups_speeds_porosities_reactions_and_force_against_displacement() {
    let dir = TempDir::new("set");
    let csv = dir.0.join("series.csv");
    let columns = [
        "kinetic_energy_J",
        "max_speed_m_s",
        "mean_speed_m_s",
        "contacts",
        "porosity",
        "porosity_under_sleeper",
        "load_N",
        "displacement_m",
        "resistance_N",
        "left_Fu_N",
        "left_Fw_N",
        "bottom_Fu_N",
        "bottom_Fw_N",
    ];
    write_series(&csv, &columns, |t| {
        let mut row = vec![t * t, 1.0 - t, 0.5 - 0.4 * t, 100.0 + t, 0.3 - 0.1 * t];
        row.extend([0.25 - 0.1 * t * t, 1e3 * t, 1e-3 * t * t, 9e2 * t]);
        row.extend([t, -t, 2.0 * t, -2.0 * t]);
        row
    });
    let out = dir.0.join("plots");
    let written = mbs_io::plot_series_set(&csv, &out).unwrap();
    let names: Vec<_> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "speeds.png",
            "porosity.png",
            "reactions-horizontal.png",
            "reactions-vertical.png",
            "force-displacement.png",
            "kinetic_energy_J.png",
            "contacts.png",
            "load_N.png",
            "displacement_m.png",
            "resistance_N.png",
        ]
    );
    // a group has a curve per member: the second colour is drawn, and not on a single plot
    for group in [
        "speeds",
        "porosity",
        "reactions-vertical",
        "force-displacement",
    ] {
        let (second, _) = count(&out.join(format!("{group}.png")), SECOND);
        assert!(second > 900, "{group}: {second} pixels of the second curve");
    }
    let (second, _) = count(&out.join("contacts.png"), SECOND);
    assert!(second < 50, "contacts: {second} pixels of a second colour");
}

#[test]
fn a_plot_set_of_a_series_without_time_is_an_error_naming_it() {
    let dir = TempDir::new("set-no-time");
    let csv = dir.0.join("x.csv");
    std::fs::write(&csv, "a,b\n1,2\n").unwrap();
    let e = mbs_io::plot_series_set(&csv, &dir.0).unwrap_err();
    let m = e.to_string();
    assert!(m.contains("x.csv") && m.contains("t_s"), "{m}");
}
