//! Command-line arguments (clap).

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// The most worker threads `--threads` accepts (each one has a stack of its own).
pub const MAX_THREADS: u16 = 1024;

/// Planar multibody simulator of railway ballast and other granular media.
///
/// Models are TOML files (see models/library for examples). Every command writes its results
/// into the directory given by --out (created if needed); files are written atomically.
#[derive(Debug, Parser)]
#[command(name = "ballast", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// Worker threads for the contact loops, 1 to 1024 (default: all cores). Results do not
    /// depend on it.
    #[arg(short = 'j', long, global = true, value_name = "N", allow_hyphen_values = true,
          value_parser = clap::value_parser!(u16).range(1..=MAX_THREADS as i64))]
    pub threads: Option<u16>,
    /// No progress bar.
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Validate a model and print a summary of its bodies, degrees of freedom, forces and
    /// ballast parameters.
    Check {
        /// The model file (.toml).
        model: PathBuf,
        /// Directories searched for plugin libraries given by bare name.
        #[arg(long = "plugin-dir", value_name = "DIR")]
        plugin_dirs: Vec<PathBuf>,
    },
    /// Integrate a model and write a CSV time series of its coordinates and a run summary.
    Run(RunArgs),
    /// The filling stage: generate the medium and integrate until it is at rest (or the end
    /// time); write a checkpoint, a time series, a summary and a picture.
    Fill(FillArgs),
    /// Run the chain of stages of a model's [[stages]] (fill, vibrocompaction, insert, load,
    /// tamping, add_particles, shift_particles, run): each stage writes DIR/NN-name/ with its checkpoint, series, plots,
    /// picture and summary, and starts from the end of the one before.
    Stages(StagesArgs),
    /// Linear analysis: the lowest eigenfrequencies and modes of a state (a checkpoint, or a
    /// model's initial state), the manual's resonance check against the planned
    /// vibrocompaction, frequencies.csv, a summary and a picture per mode.
    Modes(ModesArgs),
    /// Play a recording (record.xva): every K-th frame between two times as PNG pictures, an
    /// animated GIF and, when ffmpeg is on the machine, an MP4; the particles coloured by their
    /// force factor on one scale, the time and stage on each frame.
    Play(PlayArgs),
    /// Write a recording as one self-contained web page (DIR/view.html, nothing fetched from
    /// the network) that plays it in a browser: play, pause, scrub, zoom, pan, colours, the
    /// particle under the pointer, and the series under the animation; --serve also serves it
    /// on 127.0.0.1.
    View(ViewArgs),
    /// Generate particles from geometry statistics (.bst) and compare the realized statistics
    /// with the requested ones; write a sheet of sample particles.
    Geometry(GeometryArgs),
    /// Write a model's effective ballast parameters (.blt) and geometry statistics (.bst).
    Export(ExportArgs),
    /// Export a recording's frames (every K-th between two times), or a checkpoint's state, for
    /// other tools: VTK PolyData (.vtp) of the particles, bodies and contacts with ParaView
    /// collections (.pvd), and CSV tables with a row per particle.
    ExportFrames(ExportFramesArgs),
    /// Run named benchmark scenes and print particle-steps per second, model seconds per wall
    /// second, contacts and Newton iterations per step, and peak memory.
    Bench(BenchArgs),
    /// Parameter sweeps of a model's chain of stages (a sweep file, *.sweep.toml): plan the
    /// jobs and write the scripts of GNU parallel and Slurm, run one job, gather the results.
    #[command(subcommand)]
    Sweep(SweepCommand),
}

/// `ballast sweep`.
#[derive(Debug, Subcommand, Clone)]
pub enum SweepCommand {
    /// Check every job of a sweep file (its model with the job's values, compiled with its
    /// chain) and write into DIR the job list (jobs.tsv), the plan (plan.json), a GNU parallel
    /// script (parallel.sh) and a Slurm batch script with a job array (slurm.sbatch), whose
    /// time and memory limits come from a short probe run.
    Plan {
        /// The sweep file (.sweep.toml).
        sweep: PathBuf,
        /// The sweep's folder.
        #[arg(long, short, default_value = "out/sweep", value_name = "DIR")]
        out: PathBuf,
    },
    /// Run job INDEX of the sweep planned in DIR into DIR/jobs/NAME/ (what the scripts run): a
    /// job whose folder holds its complete summary is skipped, an interrupted one continues
    /// from its last checkpoint.
    RunOne {
        /// The sweep's folder.
        dir: PathBuf,
        /// The job's index in jobs.tsv (from 0).
        index: usize,
    },
    /// Gather the finished jobs of the sweep in DIR: results.csv (a row per job), stats.csv
    /// (mean, standard deviation and count over the seeds of each point), plots/ (each output
    /// against each axis, with error bars), and the jobs that failed or did not run with their
    /// exit codes and last messages.
    Gather {
        /// The sweep's folder.
        dir: PathBuf,
    },
    /// Internal: the probe run of `plan` (the first job's first stage for a short model time),
    /// in a process of its own for its peak memory; prints its figures as JSON.
    #[command(hide = true)]
    Probe {
        /// The sweep's folder.
        dir: PathBuf,
    },
}

/// Options shared by the integrating commands.
#[derive(Debug, Args, Clone, Default)]
pub struct IntegratorArgs {
    /// Override the integration method: symplectic-euler, velocity-verlet, implicit-euler,
    /// bdf2 or park.
    #[arg(long, value_name = "METHOD", value_parser = method)]
    pub integrator: Option<String>,
    /// Override the Jacobian policy of the implicit methods: block-diagonal, full or none.
    #[arg(long, value_name = "POLICY", value_parser = jacobian)]
    pub jacobian: Option<String>,
    /// Override the step (s).
    #[arg(long, value_name = "H", allow_hyphen_values = true, value_parser = positive_seconds)]
    pub step: Option<f64>,
    /// Run a fixed explicit step above the stable step (refused otherwise).
    #[arg(long)]
    pub allow_unstable_step: bool,
    /// Directories searched for plugin libraries given by bare name.
    #[arg(long = "plugin-dir", value_name = "DIR")]
    pub plugin_dirs: Vec<PathBuf>,
}

/// `ballast run`.
#[derive(Debug, Args, Clone)]
pub struct RunArgs {
    /// The model file (.toml).
    pub model: PathBuf,
    /// End time (s); default: the model's `integrator.end_time`.
    #[arg(long, value_name = "T", allow_hyphen_values = true, value_parser = positive_seconds)]
    pub until: Option<f64>,
    /// Output directory.
    #[arg(long, short, default_value = "out/run", value_name = "DIR")]
    pub out: PathBuf,
    /// Recording.
    #[command(flatten)]
    pub record: RecordArgs,
    /// Plot the series into DIR/plots/ (PNG, with axes, units and legends).
    #[arg(long)]
    pub plots: bool,
    /// Integrator overrides.
    #[command(flatten)]
    pub integrator: IntegratorArgs,
}

/// `ballast fill`.
#[derive(Debug, Args, Clone)]
pub struct FillArgs {
    /// The model file (.toml) with a [ballast] section.
    pub model: PathBuf,
    /// Stop after the first whole step at or after model time T (s), unless the medium comes
    /// to rest or the model's `integrator.end_time` comes first; the step is not shortened, so
    /// that `--resume` with a later T continues to the bits of one run to it.
    #[arg(long, value_name = "T", allow_hyphen_values = true, value_parser = positive_seconds)]
    pub until: Option<f64>,
    /// Output directory.
    #[arg(long, short, default_value = "out/fill", value_name = "DIR")]
    pub out: PathBuf,
    /// Continue from the checkpoint in the output directory (an error when there is none, or
    /// when it is a state of another model).
    #[arg(long)]
    pub resume: bool,
    /// With `--resume`: continue a checkpoint of another model (or of this model file before
    /// an edit) under this one.
    #[arg(long, requires = "resume")]
    pub force_model_change: bool,
    /// Write a checkpoint every so many seconds of model time (default: 0.05 s).
    #[arg(long, value_name = "S", default_value_t = 0.05, allow_hyphen_values = true,
          value_parser = positive_seconds)]
    pub checkpoint_every: f64,
    /// Width of the picture (pixels).
    #[arg(long, default_value_t = 1200, allow_hyphen_values = true, value_parser = picture_width)]
    pub picture_width: u32,
    /// Colours of the picture.
    #[command(flatten)]
    pub colours: ColourArgs,
    /// Recording.
    #[command(flatten)]
    pub record: RecordArgs,
    /// Plot the series into DIR/plots/ (PNG, with axes, units and legends).
    #[arg(long)]
    pub plots: bool,
    /// Integrator overrides.
    #[command(flatten)]
    pub integrator: IntegratorArgs,
}

/// Recording options of `ballast fill` and `ballast run`.
#[derive(Debug, Args, Clone, Default)]
pub struct RecordArgs {
    /// Record into DIR/record.xva: a frame whenever the model time passes a multiple of S
    /// seconds (docs/recording.md).
    #[arg(long, value_name = "S", conflicts_with = "record_every",
          allow_hyphen_values = true, value_parser = positive_seconds)]
    pub record_interval: Option<f64>,
    /// Record a frame every N accepted steps.
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = every_steps)]
    pub record_every: Option<u64>,
    /// Record the contact network too.
    #[arg(long)]
    pub record_contacts: bool,
}

/// `ballast stages`.
#[derive(Debug, Args, Clone)]
pub struct StagesArgs {
    /// The model file (.toml) with [[stages]].
    pub model: PathBuf,
    /// Output directory of the chain.
    #[arg(long, short, default_value = "out/stages", value_name = "DIR")]
    pub out: PathBuf,
    /// Start at this stage, from the checkpoint of the stage before it in DIR.
    #[arg(long, value_name = "NAME", conflicts_with = "only")]
    pub from: Option<String>,
    /// Run this stage alone, from the checkpoint of the stage before it in DIR.
    #[arg(long, value_name = "NAME")]
    pub only: Option<String>,
    /// Skip the stages already done in DIR and continue an interrupted one from its
    /// checkpoint, to the bits of an uninterrupted chain.
    #[arg(long)]
    pub resume: bool,
    /// Start from a checkpoint of another model, or of this file edited in a stage already
    /// run (refused otherwise; an edit of a later stage needs no force).
    #[arg(long)]
    pub force_model_change: bool,
    /// A checkpoint every so many seconds of model time, in stages that do not give
    /// `checkpoint_every`.
    #[arg(long, value_name = "S", default_value_t = 0.05, allow_hyphen_values = true,
          value_parser = positive_seconds)]
    pub checkpoint_every: f64,
    /// Width of the pictures (pixels).
    #[arg(long, default_value_t = 1200, allow_hyphen_values = true, value_parser = picture_width)]
    pub picture_width: u32,
    /// Colours of the pictures.
    #[command(flatten)]
    pub colours: ColourArgs,
    /// Integrator overrides.
    #[command(flatten)]
    pub integrator: IntegratorArgs,
}

/// `ballast modes`.
#[derive(Debug, Args, Clone)]
pub struct ModesArgs {
    /// A checkpoint (.mbs, with --model) or a model file (.toml: its initial state).
    pub target: PathBuf,
    /// The model a checkpoint belongs to.
    #[arg(long, value_name = "MODEL")]
    pub model: Option<PathBuf>,
    /// Number of elastic modes, lowest first.
    #[arg(long, default_value_t = 20, allow_hyphen_values = true)]
    pub count: usize,
    /// Eigensolver: auto (dense up to 2,000 dofs), dense or sparse.
    #[arg(long, default_value = "auto")]
    pub solver: String,
    /// Also the damped modes from the state-space form (up to 1,000 dofs).
    #[arg(long)]
    pub damped: bool,
    /// Pictures of the lowest modes (default: up to 4).
    #[arg(long, allow_hyphen_values = true)]
    pub pictures: Option<usize>,
    /// The planned vibrocompaction frequency (Hz) for the resonance check (default: the
    /// model's compaction and vibrocompaction stages).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub vibration_frequency: Option<f64>,
    /// Output directory.
    #[arg(long, default_value = "out/modes")]
    pub out: PathBuf,
    /// Width of the pictures (pixels).
    #[arg(long, default_value_t = 1200, allow_hyphen_values = true, value_parser = picture_width)]
    pub width: u32,
    /// Directories searched for plugin libraries given by bare name.
    #[arg(long = "plugin-dir", value_name = "DIR")]
    pub plugin_dirs: Vec<PathBuf>,
}

/// `ballast play`.
#[derive(Debug, Args, Clone)]
pub struct PlayArgs {
    /// The recording (.xva).
    pub record: PathBuf,
    /// The frames taken.
    #[command(flatten)]
    pub frames: FrameArgs,
    /// Width of the pictures (pixels).
    #[arg(long, default_value_t = 800, allow_hyphen_values = true, value_parser = picture_width)]
    pub width: u32,
    /// Frames per second of the animations.
    #[arg(long, default_value_t = 25.0, allow_hyphen_values = true)]
    pub fps: f64,
    /// Colours.
    #[command(flatten)]
    pub colours: ColourArgs,
    /// Output directory.
    #[arg(long, default_value = "out/play")]
    pub out: PathBuf,
}

/// `ballast view`.
#[derive(Debug, Args, Clone)]
pub struct ViewArgs {
    /// The recording (.xva).
    pub record: PathBuf,
    /// The frames taken.
    #[command(flatten)]
    pub frames: FrameArgs,
    /// Output directory of view.html.
    #[arg(long, short, default_value = "out/view", value_name = "DIR")]
    pub out: PathBuf,
    /// Then serve the page on http://127.0.0.1:PORT/ until the command is ended.
    #[arg(long)]
    pub serve: bool,
    /// The port of --serve (0: a free one, printed).
    #[arg(
        long,
        default_value_t = 8000,
        requires = "serve",
        value_name = "P",
        allow_hyphen_values = true
    )]
    pub port: u16,
}

/// `ballast geometry`.
#[derive(Debug, Args, Clone)]
pub struct GeometryArgs {
    /// The geometry statistics (.bst).
    pub file: PathBuf,
    /// Number of particles to generate.
    #[arg(long, default_value_t = 1000, allow_hyphen_values = true)]
    pub count: usize,
    /// Seed of the generator.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub seed: u64,
    /// Out-of-plane thickness for the masses (m).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub thickness: f64,
    /// Output directory.
    #[arg(long, short, default_value = "out/geometry", value_name = "DIR")]
    pub out: PathBuf,
}

/// `ballast export`.
#[derive(Debug, Args, Clone)]
pub struct ExportArgs {
    /// The model file (.toml) with a [ballast] section.
    pub model: PathBuf,
    /// Where to write the ballast parameters (.blt).
    #[arg(long, value_name = "FILE")]
    pub blt: Option<PathBuf>,
    /// Where to write the geometry statistics (.bst).
    #[arg(long, value_name = "FILE")]
    pub bst: Option<PathBuf>,
}

/// `ballast export-frames`.
#[derive(Debug, Args, Clone)]
#[command(group(clap::ArgGroup::new("format").required(true).multiple(true).args(["vtk", "csv"])))]
pub struct ExportFramesArgs {
    /// A recording (.xva), or a checkpoint (.mbs, with --model).
    pub input: PathBuf,
    /// Write VTK PolyData files and their ParaView collections (.pvd) into DIR.
    #[arg(long, value_name = "DIR")]
    pub vtk: Option<PathBuf>,
    /// Write a CSV table per frame, and their index frames.csv, into DIR.
    #[arg(long, value_name = "DIR")]
    pub csv: Option<PathBuf>,
    /// The frames taken.
    #[command(flatten)]
    pub frames: FrameArgs,
    /// The model a checkpoint belongs to.
    #[arg(long, value_name = "MODEL")]
    pub model: Option<PathBuf>,
    /// Directories searched for plugin libraries given by bare name.
    #[arg(long = "plugin-dir", value_name = "DIR")]
    pub plugin_dirs: Vec<PathBuf>,
}

/// `ballast bench`.
#[derive(Debug, Args, Clone)]
pub struct BenchArgs {
    /// Scenes: pile-pentagons-N or pile-disks-N, with -rowW for W grains per lattice row and
    /// -aligned for the lattice without its sideways shift (default: the 1,000 and 10,000
    /// piles); with `--find-step`, also model files.
    pub scenes: Vec<String>,
    /// Model time per scene (s).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true, value_parser = positive_seconds)]
    pub time: f64,
    /// Method (default symplectic-euler at the automatic stable step).
    #[arg(long, default_value = "symplectic-euler", value_parser = method)]
    pub integrator: String,
    /// Jacobian policy of implicit methods.
    #[arg(long, default_value = "block-diagonal", value_parser = jacobian)]
    pub jacobian: String,
    /// A fixed step (s) for any method (default: an explicit method takes its automatic
    /// stable step at safety 0.5, an implicit one 1e-4 s).
    #[arg(long, allow_hyphen_values = true, value_parser = positive_seconds)]
    pub step: Option<f64>,
    /// Runs of each scene and thread count: the figures are the fastest run's (the machine's
    /// load only ever slows a run down), the slowest run's wall time is printed beside them,
    /// and every run must end in the same state.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true, value_parser = at_least_one)]
    pub repeat: usize,
    /// Thread counts to run each scene with (e.g. 1,2).
    #[arg(long, value_delimiter = ',', default_value = "1", allow_hyphen_values = true,
          value_parser = thread_count)]
    pub thread_counts: Vec<usize>,
    /// Also write the results as JSON here.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Run each scene as a fill: until the fill's rest criterion holds (the largest speed
    /// under 0.01 m/s for 0.05 s), `--time` being the longest it may take; the wall time is
    /// then the time to solution.
    #[arg(long)]
    pub until_rest: bool,
    /// The particle contacts' tangential stiffness ratio `c_t / c` (the scenes' is 1; LAMMPS's
    /// default is 2/7 = 0.2857).
    #[arg(long, allow_hyphen_values = true, value_parser = non_negative_ratio)]
    pub tangential_ratio: Option<f64>,
    /// Instead of one run per scene, search the largest fixed step at which each scene still
    /// comes to rest with the pile of its automatic step (the same packing, coordination and
    /// height within tolerances): the automatic step's run, then steps growing by half the
    /// automatic one until one fails, then bisection. `--time` bounds each fill.
    /// Scenes and model files (`*.toml` with a `[ballast]` section, searched through `ballast
    /// fill` runs) alike.
    #[arg(long, conflicts_with_all = ["step", "peer", "until_rest"])]
    pub find_step: bool,
    /// Where `--find-step` puts the fills of a model file (a folder per model and step).
    #[arg(long, default_value = "out/find-step", requires = "find_step")]
    pub search_dir: PathBuf,
    /// Also run a peer code on each scene's grains, one after the other in this run, and print
    /// the comparison: `lammps` (the `lmp` command; `bench/peers/lammps/install.sh` installs
    /// it). Disk scenes only.
    #[arg(long, value_parser = ["lammps"])]
    pub peer: Option<String>,
    /// The peer's step (s); default: Ballast's step in the same run.
    #[arg(long, requires = "peer", allow_hyphen_values = true, value_parser = positive_seconds)]
    pub peer_step: Option<f64>,
    /// Where the peer's decks, logs and `comparison.json` go (a folder per scene).
    #[arg(long, default_value = "out/peers", requires = "peer")]
    pub peer_dir: PathBuf,
    /// Instead of scenes, measure the machine's memory bandwidth (a streaming loop over
    /// working sets of 1.5, 24 and 240 MB) on each of the thread counts: how far a loop that
    /// reads more than it computes can speed up on this machine.
    #[arg(long, conflicts_with = "scenes")]
    pub bandwidth: bool,
    /// Internal: run one scene in this process and print its JSON (used for clean memory
    /// figures, one child process per scene).
    #[arg(long, hide = true)]
    pub child: bool,
}

/// How particles are coloured in pictures and animations (`ballast play`, and the `final.png`
/// of `ballast fill` and of every stage of `ballast stages`).
#[derive(Debug, Args, Clone, Default)]
pub struct ColourArgs {
    /// Colours: force (the default), speed or fraction.
    #[arg(long, value_name = "PRESET", conflicts_with_all = ["red", "green", "blue"],
          value_parser = colour_preset)]
    pub colour: Option<String>,
    /// The red channel, as in the manual: SOURCE[:LO:HI] with SOURCE force, speed, vertices,
    /// random or constant=V (give all three channels).
    #[arg(long, value_name = "SPEC", requires_all = ["green", "blue"], value_parser = channel)]
    pub red: Option<String>,
    /// The green channel (see --red).
    #[arg(long, value_name = "SPEC", requires_all = ["red", "blue"], value_parser = channel)]
    pub green: Option<String>,
    /// The blue channel (see --red).
    #[arg(long, value_name = "SPEC", requires_all = ["red", "green"], value_parser = channel)]
    pub blue: Option<String>,
    /// Do not mark the occupied area (red) and the porosity windows (green).
    #[arg(long)]
    pub no_areas: bool,
}

/// Which frames of a recording `play`, `view` and `export-frames` take.
#[derive(Debug, Args, Clone)]
pub struct FrameArgs {
    /// Every K-th frame of those between the two times.
    #[arg(
        long,
        default_value_t = 1,
        value_name = "K",
        allow_hyphen_values = true
    )]
    pub increment: usize,
    /// From this model time (s).
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// To this model time (s).
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub to: Option<f64>,
}

// a colouring preset's name, checked before anything runs (a picture is drawn at the end)
fn colour_preset(s: &str) -> Result<String, String> {
    mbs_io::record::colour::Colouring::preset(s).map(|_| s.to_string())
}

// a colour channel's spec, checked before anything runs
fn channel(s: &str) -> Result<String, String> {
    s.parse::<mbs_io::record::colour::Channel>()
        .map(|_| s.to_string())
}

// an integration method's name, checked
fn method(s: &str) -> Result<String, String> {
    s.parse::<mbs_core::Method>().map(|_| s.to_string())
}

// a Jacobian policy's name, checked
fn jacobian(s: &str) -> Result<String, String> {
    s.parse::<mbs_core::JacobianPolicy>().map(|_| s.to_string())
}

// a count of at least 1
fn at_least_one(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        Ok(n) => Err(format!("{n} is not at least 1")),
        Err(e) => Err(format!("{s:?} is not a whole number: {e}")),
    }
}

// a number of steps of at least 1
fn every_steps(s: &str) -> Result<u64, String> {
    at_least_one(s).map(|n| n as u64)
}

// a thread count, 1 to MAX_THREADS
fn thread_count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(n) if (1..=MAX_THREADS as usize).contains(&n) => Ok(n),
        Ok(n) => Err(format!("{n} is not in 1..={MAX_THREADS}")),
        Err(e) => Err(format!("{s:?} is not a whole number: {e}")),
    }
}

// a finite ratio of at least 0
fn non_negative_ratio(s: &str) -> Result<f64, String> {
    let r: f64 = s
        .parse()
        .map_err(|e| format!("{s:?} is not a number: {e}"))?;
    if r.is_finite() && r >= 0.0 {
        Ok(r)
    } else {
        Err(format!("{s} is not a finite ratio of at least 0"))
    }
}

// a time or interval in seconds: finite, positive, and at most the longest model time
fn positive_seconds(s: &str) -> Result<f64, String> {
    let t: f64 = s
        .parse()
        .map_err(|e| format!("{s:?} is not a number: {e}"))?;
    if !(t.is_finite() && t > 0.0) {
        Err(format!("{s} s is not a positive finite time"))
    } else if t > mbs_models::limits::MAX_TIME {
        Err(format!(
            "{s} s is longer than the longest model time, {:e} s",
            mbs_models::limits::MAX_TIME
        ))
    } else {
        Ok(t)
    }
}

/// The widest picture the commands draw (pixels).
pub const MAX_PICTURE_WIDTH: u32 = 16384;

// a picture width in pixels: 16 to 16384
fn picture_width(s: &str) -> Result<u32, String> {
    let w: u32 = s
        .parse()
        .map_err(|e| format!("{s:?} is not a whole number of pixels: {e}"))?;
    if (16..=MAX_PICTURE_WIDTH).contains(&w) {
        Ok(w)
    } else {
        Err(format!("{w} pixels is not in 16..={MAX_PICTURE_WIDTH}"))
    }
}
