//! PNG line plots of time series (plotters). A plot is drawn into an RGB buffer in memory,
//! encoded as PNG and written atomically; its text is set in the DejaVu Sans font shipped in
//! `io/fonts/`, so that plots do not depend on the fonts of the machine.

use crate::atomic::write_atomic;
use crate::{IoError, Series};
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Once;
use std::sync::atomic::{AtomicBool, Ordering};

/// The width (pixels) of the plots that [`plot_series`] and [`plot_xy`] write.
pub const PLOT_WIDTH: u32 = 900;
/// The height (pixels) of the plots that [`plot_series`] and [`plot_xy`] write.
pub const PLOT_HEIGHT: u32 = 560;

/// The name of the time column of a series, the abscissa of [`plot_series`].
const TIME_COLUMN: &str = "t_s";
/// The columns of a series that [`plot_series`] does not plot.
const NOT_PLOTTED: [&str; 2] = [TIME_COLUMN, "step"];

/// One line of a plot: a label for the legend and its points `(x, y)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// The label in the legend (shown when a plot has more than one curve).
    pub label: String,
    /// The points in the order they are joined; a point that is not finite is left out and
    /// breaks the line.
    pub points: Vec<(f64, f64)>,
    /// Whether each point is also marked by a dot (a list of frequencies, say).
    pub marks: bool,
}

/// What a line plot shows: a title, the axis labels (with units) and the curves.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// The title above the plot.
    pub title: String,
    /// The label of the horizontal axis, e.g. "t (s)".
    pub x_label: String,
    /// The label of the vertical axis, e.g. "kinetic energy (J)".
    pub y_label: String,
    /// The curves, drawn in this order.
    pub curves: Vec<Curve>,
}

/// Writes a line plot of `spec`, `width` × `height` pixels, as a PNG file at `path`
/// (atomically). The axis ranges are those of the finite points with a small margin; a
/// constant curve gets a range around its value. A plot without any finite point, or a size
/// outside 64 to 8192 pixels, is an [`IoError::Plot`] naming `path`.
pub fn line_plot_png(path: &Path, spec: &PlotSpec, width: u32, height: u32) -> Result<(), IoError> {
    plot_png(path, spec, None, width, height)
}

/// Like [`line_plot_png`], with an error bar at every point: `bars[c][k]` is the half length
/// of the bar at point `k` of curve `c` (in the units of the vertical axis; a bar that is not
/// finite or not positive is left out), and the vertical range holds the bars. Bars that do
/// not match the curves point for point are an [`IoError::Plot`] naming `path`.
pub fn error_bar_plot_png(
    path: &Path,
    spec: &PlotSpec,
    bars: &[Vec<f64>],
    width: u32,
    height: u32,
) -> Result<(), IoError> {
    let fits = bars.len() == spec.curves.len()
        && bars
            .iter()
            .zip(&spec.curves)
            .all(|(b, c)| b.len() == c.points.len());
    if !fits {
        return Err(IoError::Plot {
            path: path.to_path_buf(),
            message: "the error bars do not match the curves point for point".into(),
        });
    }
    plot_png(path, spec, Some(bars), width, height)
}

// the plot of `spec`, with error bars when there are some
fn plot_png(
    path: &Path,
    spec: &PlotSpec,
    bars: Option<&[Vec<f64>]>,
    width: u32,
    height: u32,
) -> Result<(), IoError> {
    let fail = |message: String| IoError::Plot {
        path: path.to_path_buf(),
        message,
    };
    if !((64..=8192).contains(&width) && (64..=8192).contains(&height)) {
        return Err(fail(format!(
            "a plot of {width} × {height} pixels: each side must be 64 to 8192"
        )));
    }
    let (x_range, y_range) = ranges(&spec.curves, bars)
        .ok_or_else(|| fail("nothing to plot: no curve has a finite point".into()))?;
    register_the_font().map_err(fail)?;
    let mut rgb = vec![255u8; width as usize * height as usize * 3];
    draw(&mut rgb, (width, height), spec, bars, x_range, y_range)
        .map_err(|e| fail(format!("drawing: {e}")))?;
    let png = encode_png(&rgb, width, height).map_err(fail)?;
    write_atomic(path, &png).map_err(|e| IoError::file("writing", path, e))
}

/// Writes one plot per column of the series at `series_csv` (as written by [`Series`]) other
/// than `t_s` and `step`, against `t_s`, to `out_dir/{prefix}{column}.png`, with the
/// characters that are unsafe in a file name replaced by `_`. A column without a finite value
/// gets no plot. Returns the files written, in the order of the columns. A file that cannot
/// be read, is not a series, has no `t_s` column or no rows, is an error naming it.
pub fn plot_series(
    series_csv: &Path,
    out_dir: &Path,
    prefix: &str,
) -> Result<Vec<PathBuf>, IoError> {
    let series = Series::read(series_csv.to_path_buf())?;
    let t = column_index(&series, TIME_COLUMN)?;
    if series.is_empty() {
        return Err(IoError::Plot {
            path: series_csv.to_path_buf(),
            message: "the series has no rows".into(),
        });
    }
    let stem = series_csv
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut names = HashSet::new();
    let mut written = Vec::new();
    for (c, column) in series.header().iter().enumerate() {
        if NOT_PLOTTED.contains(&column.as_str()) {
            continue;
        }
        let points = points(&series, t, c);
        if !points.iter().any(|&(x, y)| x.is_finite() && y.is_finite()) {
            continue;
        }
        // two columns that differ only in unsafe characters must not share a file
        let base = file_safe(&format!("{prefix}{column}"));
        let mut name = base.clone();
        let mut k = 2;
        while !names.insert(name.clone()) {
            name = format!("{base}_{k}");
            k += 1;
        }
        let label = column_label(column);
        let spec = PlotSpec {
            title: format!("{stem}: {label}"),
            x_label: column_label(TIME_COLUMN),
            y_label: label.clone(),
            curves: vec![Curve {
                label,
                points,
                marks: false,
            }],
        };
        let path = out_dir.join(format!("{name}.png"));
        line_plot_png(&path, &spec, PLOT_WIDTH, PLOT_HEIGHT)?;
        written.push(path);
    }
    Ok(written)
}

/// Writes a plot of the columns `y_columns` of the series at `series_csv` against its column
/// `x_column` (force against displacement, say) as a PNG file at `path`, titled `title`, with
/// a legend when there are several curves. A column that the series lacks is an error naming
/// the series and the column.
pub fn plot_xy(
    series_csv: &Path,
    x_column: &str,
    y_columns: &[&str],
    path: &Path,
    title: &str,
) -> Result<(), IoError> {
    let series = Series::read(series_csv.to_path_buf())?;
    let x = column_index(&series, x_column)?;
    let mut curves = Vec::with_capacity(y_columns.len());
    for &y in y_columns {
        let c = column_index(&series, y)?;
        curves.push(Curve {
            label: column_label(y),
            points: points(&series, x, c),
            marks: false,
        });
    }
    let y_label = match y_columns {
        [one] => column_label(one),
        _ => curves
            .iter()
            .map(|c| c.label.as_str())
            .collect::<Vec<_>>()
            .join(", "),
    };
    let spec = PlotSpec {
        title: title.to_string(),
        x_label: column_label(x_column),
        y_label,
        curves,
    };
    line_plot_png(path, &spec, PLOT_WIDTH, PLOT_HEIGHT)
}

/// The units that a column name may end in (after `_`, its parts joined by `_`), and how an
/// axis label shows them; the longer ones first, so that `m_s` wins over `s`.
const UNITS: [(&str, &str); 25] = [
    ("kg_m3", "kg/m^3"),
    ("rad_s2", "rad/s^2"),
    ("m_s2", "m/s^2"),
    ("rad_s", "rad/s"),
    ("deg_s", "deg/s"),
    ("m_s", "m/s"),
    // the project writes a stiffness (force per displacement) as `_N_m`, as `m_s` is m/s
    ("N_m", "N/m"),
    ("m2", "m^2"),
    ("m3", "m^3"),
    ("mm", "mm"),
    ("kN", "kN"),
    ("kPa", "kPa"),
    ("MPa", "MPa"),
    ("GPa", "GPa"),
    ("Pa", "Pa"),
    ("rad", "rad"),
    ("deg", "deg"),
    ("Hz", "Hz"),
    ("kg", "kg"),
    ("ms", "ms"),
    ("s", "s"),
    ("m", "m"),
    ("N", "N"),
    ("J", "J"),
    ("W", "W"),
];

/// The axis label of a column name with its unit suffix: `kinetic_energy_J` is "kinetic
/// energy (J)", `max_speed_m_s` "max speed (m/s)", `area_m2` "area (m^2)"; the other `_`
/// become spaces. A name without a known unit suffix is returned as it is.
pub fn column_label(column: &str) -> String {
    for (suffix, unit) in UNITS {
        if let Some(name) = column.strip_suffix(suffix)
            && let Some(name) = name.strip_suffix('_')
            && !name.is_empty()
        {
            return format!("{} ({unit})", name.replace('_', " "));
        }
    }
    column.to_string()
}

// the column's index, or an error naming the series and the column
fn column_index(series: &Series, column: &str) -> Result<usize, IoError> {
    series
        .header()
        .iter()
        .position(|c| c == column)
        .ok_or_else(|| IoError::Plot {
            path: series.path().to_path_buf(),
            message: format!("the series has no column {column:?}"),
        })
}

// the points (column x, column y) of the rows
pub(crate) fn points(series: &Series, x: usize, y: usize) -> Vec<(f64, f64)> {
    series.rows().iter().map(|r| (r[x], r[y])).collect()
}

// a file name with every character but letters, digits, '.', '-' and '_' replaced by '_'
pub(crate) fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

static FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();
static REGISTERED: AtomicBool = AtomicBool::new(false);

// registers the shipped font as plotters' "sans-serif", once per process
fn register_the_font() -> Result<(), String> {
    REGISTER.call_once(|| {
        let ok = register_font("sans-serif", FontStyle::Normal, FONT).is_ok();
        REGISTERED.store(ok, Ordering::Release);
    });
    if REGISTERED.load(Ordering::Acquire) {
        Ok(())
    } else {
        Err("the shipped font DejaVuSans.ttf could not be loaded".into())
    }
}

type Range = (f64, f64);

// the ranges (x, y) of the finite points and their error bars with a margin, or None without
// any point
fn ranges(curves: &[Curve], bars: Option<&[Vec<f64>]>) -> Option<(Range, Range)> {
    let finite = || {
        curves
            .iter()
            .flat_map(|c| c.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let span = |v: &mut dyn Iterator<Item = f64>| {
        v.fold(None, |r: Option<Range>, a| match r {
            None => Some((a, a)),
            Some((lo, hi)) => Some((lo.min(a), hi.max(a))),
        })
    };
    let x = span(&mut finite().map(|p| p.0))?;
    let ends = bar_segments(curves, bars).flat_map(|(_, (_, lo), (_, hi))| [lo, hi]);
    let y = span(&mut finite().map(|p| p.1).chain(ends))?;
    Some((with_margin(x), with_margin(y)))
}

// the error bars to draw, as (curve, bottom, top): at finite points, of finite positive length
fn bar_segments<'a>(
    curves: &'a [Curve],
    bars: Option<&'a [Vec<f64>]>,
) -> impl Iterator<Item = (usize, (f64, f64), (f64, f64))> + 'a {
    bars.into_iter().flat_map(move |bars| {
        curves
            .iter()
            .zip(bars)
            .enumerate()
            .flat_map(|(i, (c, b))| c.points.iter().zip(b).map(move |(p, e)| (i, *p, *e)))
            .filter(|(_, (x, y), e)| x.is_finite() && y.is_finite() && e.is_finite() && *e > 0.0)
            .map(|(i, (x, y), e)| (i, (x, y - e), (x, y + e)))
    })
}

// a range widened by 5 % on each side; a range of (nearly) one value becomes one around it
fn with_margin((lo, hi): Range) -> Range {
    let size = lo.abs().max(hi.abs());
    let (lo, hi) = if hi - lo <= 1e-9 * size || size == 0.0 {
        let half = if size > 0.0 { 0.1 * size } else { 1.0 };
        let mid = 0.5 * lo + 0.5 * hi;
        (mid - half, mid + half)
    } else {
        (lo, hi)
    };
    let m = 0.05 * hi - 0.05 * lo;
    let wide = (lo - m, hi + m);
    if wide.0.is_finite() && wide.1.is_finite() {
        wide
    } else {
        (lo, hi)
    }
}

// a tick label with as many digits as the ticks of the range `(lo, hi)` need
fn tick_label(v: f64, (lo, hi): Range) -> String {
    let size = lo.abs().max(hi.abs());
    let step = (0.1 * hi - 0.1 * lo).max(f64::MIN_POSITIVE);
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&size) {
        let digits = (size / step).log10().ceil().clamp(1.0, 6.0) as usize;
        format!("{v:.digits$e}")
    } else {
        let digits = (-step.log10().floor()).clamp(0.0, 8.0) as usize;
        format!("{v:.digits$}")
    }
}

/// The colours of the curves, in order (then again).
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

// draws the plot into `rgb`
fn draw(
    rgb: &mut [u8],
    size: (u32, u32),
    spec: &PlotSpec,
    bars: Option<&[Vec<f64>]>,
    x_range: Range,
    y_range: Range,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::with_buffer(rgb, size).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&spec.title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(84)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)?;
    chart
        .configure_mesh()
        .x_desc(spec.x_label.as_str())
        .y_desc(spec.y_label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .x_label_formatter(&|v| tick_label(*v, x_range))
        .y_label_formatter(&|v| tick_label(*v, y_range))
        .max_light_lines(4)
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()?;
    for (i, curve) in spec.curves.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let style = ShapeStyle::from(colour).stroke_width(2);
        // the runs of finite points, each a line of its own
        let runs = curve
            .points
            .split(|(x, y)| !(x.is_finite() && y.is_finite()))
            .filter(|r| !r.is_empty());
        let mut labelled = false;
        for run in runs {
            if curve.marks && run.len() > 1 {
                chart.draw_series(run.iter().map(|&p| Circle::new(p, 3, style.filled())))?;
            }
            let drawn = if run.len() == 1 {
                chart.draw_series(std::iter::once(Circle::new(run[0], 3, style.filled())))?
            } else {
                chart.draw_series(LineSeries::new(run.iter().copied(), style))?
            };
            if !labelled {
                drawn
                    .label(curve.label.as_str())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
                labelled = true;
            }
        }
    }
    // each bar a vertical line with a cap at either end, 1 % of the horizontal range wide
    let cap = 0.01 * (x_range.1 - x_range.0);
    for (i, (x, lo), (_, hi)) in bar_segments(&spec.curves, bars) {
        let style = ShapeStyle::from(COLOURS[i % COLOURS.len()]).stroke_width(2);
        chart.draw_series(
            [
                vec![(x, lo), (x, hi)],
                vec![(x - cap, lo), (x + cap, lo)],
                vec![(x - cap, hi), (x + cap, hi)],
            ]
            .into_iter()
            .map(|line| PathElement::new(line, style)),
        )?;
    }
    if spec.curves.len() > 1 {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

// PNG bytes of an RGB buffer (opaque, so premultiplying changes nothing)
fn encode_png(rgb: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    let rgba: Vec<u8> = rgb
        .chunks_exact(3)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    let size = tiny_skia::IntSize::from_wh(width, height).ok_or("a plot of no pixels")?;
    let pixmap = tiny_skia::Pixmap::from_vec(rgba, size).ok_or("a buffer of the wrong size")?;
    pixmap.encode_png().map_err(|e| format!("encoding: {e}"))
}
