//! The plots of a series, grouped as a reader wants them: the speeds in one plot, the
//! porosities (global and every window) in one, the horizontal and the vertical reactions of
//! every body in one each, force against displacement when the series has both, and every
//! other column against time on its own.

use crate::plot::{
    Curve, PLOT_HEIGHT, PLOT_WIDTH, PlotSpec, column_label, file_safe, line_plot_png, points,
};
use crate::{IoError, Series};
use std::path::{Path, PathBuf};

/// The name of the time column, the abscissa of the time plots.
const TIME: &str = "t_s";
/// The columns that are never an ordinate.
const NOT_PLOTTED: [&str; 2] = [TIME, "step"];
/// The displacement column of a load or an insertion, the abscissa of force–displacement.
const DISPLACEMENT: &str = "displacement_m";
/// The force columns plotted against [`DISPLACEMENT`].
const FORCES: [&str; 2] = ["load_N", "resistance_N"];

/// A group of columns plotted together against time.
struct Group {
    /// The file's name without `.png`.
    file: &'static str,
    /// The title's and the axis's words.
    title: &'static str,
    /// The vertical axis label.
    y_label: &'static str,
    /// Whether a column belongs to the group.
    member: fn(&str) -> bool,
    /// The legend label of a member column.
    label: fn(&str) -> String,
}

/// The groups, in the order they are tried; a column goes to the first that takes it.
const GROUPS: [Group; 4] = [
    Group {
        file: "speeds",
        title: "speeds",
        y_label: "speed (m/s)",
        member: |c| c.ends_with("speed_m_s"),
        label: |c| column_label(c).replace(" (m/s)", ""),
    },
    Group {
        file: "porosity",
        title: "porosity, global and of the windows",
        y_label: "porosity",
        member: |c| c == "porosity" || (c.starts_with("porosity_") && !c.ends_with("_m")),
        label: |c| match c.strip_prefix("porosity_") {
            Some(window) => format!("window {window}"),
            None => "global".into(),
        },
    },
    Group {
        file: "reactions-horizontal",
        title: "horizontal reactions of the bodies (per thickness)",
        y_label: "Fu (N)",
        member: |c| c.ends_with("_Fu_N"),
        label: |c| c.trim_end_matches("_Fu_N").to_string(),
    },
    Group {
        file: "reactions-vertical",
        title: "vertical reactions of the bodies (per thickness)",
        y_label: "Fw (N)",
        member: |c| c.ends_with("_Fw_N"),
        label: |c| c.trim_end_matches("_Fw_N").to_string(),
    },
];

/// Writes the plots of the series at `series_csv` into `out_dir` (created if needed): a plot
/// per group of related columns (`speeds.png`, `porosity.png`, `reactions-horizontal.png`,
/// `reactions-vertical.png`), `force-displacement.png` when the series has a displacement and
/// a load or resistance, and `<column>.png` for every other column, each against time. A
/// column without a finite value gets no plot. Returns the files written. A file that is not
/// a series, has no `t_s` column or no rows, is an error naming it.
pub fn plot_series_set(series_csv: &Path, out_dir: &Path) -> Result<Vec<PathBuf>, IoError> {
    let series = Series::read(series_csv.to_path_buf())?;
    let fail = |message: &str| IoError::Plot {
        path: series_csv.to_path_buf(),
        message: message.into(),
    };
    let t = index(&series, TIME).ok_or_else(|| fail("the series has no column \"t_s\""))?;
    if series.is_empty() {
        return Err(fail("the series has no rows"));
    }
    std::fs::create_dir_all(out_dir).map_err(|e| IoError::file("creating", out_dir, e))?;
    let stem = series_csv
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut grouped: Vec<Vec<usize>> = vec![Vec::new(); GROUPS.len()];
    let mut single = Vec::new();
    for (c, column) in series.header().iter().enumerate() {
        if NOT_PLOTTED.contains(&column.as_str()) || !has_finite(&series, c) {
            continue;
        }
        match GROUPS.iter().position(|g| (g.member)(column)) {
            Some(g) => grouped[g].push(c),
            None => single.push(c),
        }
    }
    let mut written = Vec::new();
    let mut plot = |file: String, spec: PlotSpec| -> Result<(), IoError> {
        let path = out_dir.join(format!("{}.png", file_safe(&file)));
        line_plot_png(&path, &spec, PLOT_WIDTH, PLOT_HEIGHT)?;
        written.push(path);
        Ok(())
    };
    for (g, columns) in GROUPS.iter().zip(&grouped) {
        if columns.is_empty() {
            continue;
        }
        let curves = columns
            .iter()
            .map(|&c| Curve {
                label: (g.label)(&series.header()[c]),
                points: points(&series, t, c),
                marks: false,
            })
            .collect();
        plot(
            g.file.into(),
            PlotSpec {
                title: format!("{stem}: {}", g.title),
                x_label: column_label(TIME),
                y_label: g.y_label.into(),
                curves,
            },
        )?;
    }
    if let Some(d) = index(&series, DISPLACEMENT) {
        let curves: Vec<Curve> = FORCES
            .iter()
            .filter_map(|f| index(&series, f))
            .filter(|&c| has_finite(&series, c))
            .map(|c| Curve {
                label: column_label(&series.header()[c]),
                points: points(&series, d, c),
                marks: false,
            })
            .collect();
        if !curves.is_empty() {
            plot(
                "force-displacement".into(),
                PlotSpec {
                    title: format!("{stem}: force against displacement"),
                    x_label: column_label(DISPLACEMENT),
                    y_label: "force (N, per thickness)".into(),
                    curves,
                },
            )?;
        }
    }
    for c in single {
        let column = &series.header()[c];
        let label = column_label(column);
        plot(
            column.clone(),
            PlotSpec {
                title: format!("{stem}: {label}"),
                x_label: column_label(TIME),
                y_label: label.clone(),
                curves: vec![Curve {
                    label,
                    points: points(&series, t, c),
                    marks: false,
                }],
            },
        )?;
    }
    Ok(written)
}

fn index(series: &Series, column: &str) -> Option<usize> {
    series.header().iter().position(|c| c == column)
}

fn has_finite(series: &Series, c: usize) -> bool {
    series.rows().iter().any(|r| r[c].is_finite())
}
