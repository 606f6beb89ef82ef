//! The plots of a sweep: each output against each axis that is not the seed axis, the mean
//! over the seeds with the standard deviation as error bars, a curve for each combination of
//! the other such axes' values. A sweep of seeds alone plots each output against the seed.

use crate::axes::{value_number as number, value_text as shown};
use crate::error::SweepError;
use crate::gather::PointRow;
use crate::plan::SweepPlan;
use mbs_io::{Curve, PlotSpec, column_label, error_bar_plot_png};
use std::path::{Path, PathBuf};

/// The folder of a sweep's folder that holds its plots.
pub const PLOTS_DIR: &str = "plots";
/// The size of a plot (pixels).
const WIDTH: u32 = 900;
const HEIGHT: u32 = 560;

/// Writes the plots into `dir/plots/`; returns the files written. An axis whose values are
/// not numbers gets no plot of its own (its values tell the curves apart).
pub fn write_plots(
    plan: &SweepPlan,
    points: &[PointRow],
    seeds: &[(f64, Vec<f64>)],
    dir: &Path,
) -> Result<Vec<PathBuf>, SweepError> {
    let out = dir.join(PLOTS_DIR);
    let listed: Vec<usize> = (0..plan.axes.len())
        .filter(|&a| !plan.axes[a].seed)
        .collect();
    let mut written = Vec::new();
    for (o, output) in plan.outputs.iter().enumerate() {
        let name = &output.output.name;
        if listed.is_empty() {
            // seeds alone: every job's value against its seed
            let Some(seed_axis) = plan.axes.iter().find(|a| a.seed) else {
                continue;
            };
            if seeds.is_empty() {
                continue;
            }
            let spec = PlotSpec {
                title: format!("{}: {} against the seed", plan.name, label(name)),
                x_label: label(&seed_axis.name),
                y_label: label(name),
                curves: vec![Curve {
                    label: label(name),
                    points: seeds.iter().map(|(s, v)| (*s, v[o])).collect(),
                    marks: true,
                }],
            };
            let path = out.join(format!("{name}-vs-{}.png", seed_axis.name));
            mbs_io::line_plot_png(&path, &spec, WIDTH, HEIGHT)?;
            written.push(path);
            continue;
        }
        for &a in &listed {
            if !points.iter().all(|p| number(&p.values[a]).is_some()) {
                continue;
            }
            let others: Vec<usize> = listed.iter().copied().filter(|&b| b != a).collect();
            let mut groups: Vec<(String, Vec<&PointRow>)> = Vec::new();
            for p in points {
                let label = others
                    .iter()
                    .map(|&b| format!("{} = {}", plan.axes[b].name, shown(&p.values[b])))
                    .collect::<Vec<_>>()
                    .join(", ");
                match groups.iter_mut().find(|(l, _)| *l == label) {
                    Some((_, g)) => g.push(p),
                    None => groups.push((label, vec![p])),
                }
            }
            let mut curves = Vec::with_capacity(groups.len());
            let mut bars = Vec::with_capacity(groups.len());
            for (label, mut group) in groups {
                group.sort_by(|p, q| {
                    number(&p.values[a])
                        .partial_cmp(&number(&q.values[a]))
                        .unwrap_or(std::cmp::Ordering::Equal)
                });
                let stats = group.iter().map(|p| p.stats[o]);
                curves.push(Curve {
                    label,
                    points: group
                        .iter()
                        .zip(stats.clone())
                        .map(|(p, s)| {
                            (
                                number(&p.values[a]).unwrap_or(f64::NAN),
                                s.mean.unwrap_or(f64::NAN),
                            )
                        })
                        .collect(),
                    marks: true,
                });
                bars.push(stats.map(|s| s.std.unwrap_or(0.0)).collect());
            }
            let axis = &plan.axes[a].name;
            let seeds = match plan.axes.iter().any(|x| x.seed) {
                true => format!(
                    ", mean ± std over {} seeds",
                    plan.jobs.len() / plan.points.max(1)
                ),
                false => String::new(),
            };
            let spec = PlotSpec {
                title: format!(
                    "{}: {} against {}{seeds}",
                    plan.name,
                    label(name),
                    label(axis)
                ),
                x_label: label(axis),
                y_label: label(name),
                curves,
            };
            let path = out.join(format!("{name}-vs-{axis}.png"));
            match error_bar_plot_png(&path, &spec, &bars, WIDTH, HEIGHT) {
                Ok(()) => written.push(path),
                // no finished job at any point: nothing to draw
                Err(mbs_io::IoError::Plot { .. })
                    if points.iter().all(|p| p.stats[o].mean.is_none()) => {}
                Err(e) => return Err(e.into()),
            }
        }
    }
    Ok(written)
}

// the axis label of a column: its unit in parentheses, every `_` a space
fn label(column: &str) -> String {
    column_label(column).replace('_', " ")
}
