//! `mbs-io`: results on disk. Every file is written atomically (a temporary file in the same
//! directory, synced, then renamed), so that a crash never leaves a half-written file under
//! its final name.
//!
//! * [`atomic`]: atomic writes, streamed or whole, and JSON documents;
//! * [`series`]: CSV time series that a resumed run continues without duplicates, read back
//!   for plots;
//! * [`checkpoint`]: checkpoints, the simulation state with the record of the stage that was
//!   running;
//! * [`crash`]: the temporaries a dead process left, and the kill points of the crash tests;
//! * [`picture`]: PNG pictures of a world window (polygons, disks, colour ramps);
//! * [`plot`]: PNG line plots of time series (a plot per column of a series, or columns
//!   against another), with error bars where asked;
//! * [`plot_set`]: the plots of a series grouped (speeds, porosities, reactions,
//!   force against displacement), the way `--plots` writes them;
//! * [`record`]: recordings of the particles' and bodies' motion frame by frame, chunked,
//!   compressed and append-only;
//! * [`export`]: frames exported for other tools, VTK PolyData with `.pvd` collections for
//!   ParaView and CSV tables.
//! * [`view`]: a recording as one self-contained web page that plays it in a browser.

pub mod atomic;
pub mod checkpoint;
pub mod crash;
pub mod error;
pub mod export;
pub mod picture;
pub mod plot;
pub mod plot_set;
pub mod record;
pub mod series;
mod text;
pub mod view;

pub use atomic::{write_atomic, write_atomic_with, write_json};
pub use checkpoint::{Checkpoint, StageRecord};
pub use crash::{kill_point, remove_stale_temporaries};
pub use error::IoError;
pub use picture::{Canvas, Rgb};
pub use plot::{
    Curve, PlotSpec, column_label, error_bar_plot_png, line_plot_png, plot_series, plot_xy,
};
pub use plot_set::plot_series_set;
pub use series::Series;
