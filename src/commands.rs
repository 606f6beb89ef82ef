//! The commands as library functions: the binary parses arguments and calls these, and the
//! end-to-end tests call them too.

use crate::cli::*;
use crate::output::{Series, write_atomic, write_atomic_with};
use crate::progress::Progress;
use crate::render::{self, Canvas, Drawn};
use anyhow::{Context, Result, anyhow, bail};
use mbs_ballast::stages::{self, FillReport, FillStop};
use mbs_core::{Method, RunStats, Simulation, State, StepObserver, StepStats};
use mbs_models::{LoadOptions, LoadedModel};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How a command failed, for the exit code.
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    /// Bad input: a model, file or option the user can fix (exit code 1).
    #[error(transparent)]
    Input(anyhow::Error),
    /// The simulation failed; the last good state was saved (exit code 3).
    #[error(transparent)]
    Simulation(anyhow::Error),
}

impl Failure {
    /// The process exit code of this failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::Input(_) => 1,
            Failure::Simulation(_) => 3,
        }
    }
}

fn input<T>(r: Result<T>) -> Result<T, Failure> {
    r.map_err(Failure::Input)
}

/// Loads a model, applying integrator overrides from the command line.
pub fn load(path: &Path, args: &IntegratorArgs) -> Result<LoadedModel> {
    let mut options = LoadOptions {
        plugin_dirs: args.plugin_dirs.clone(),
        options: None,
    };
    let mut loaded = mbs_models::load_with(path, &options).map_err(|e| anyhow!("{e}"))?;
    let mut o = loaded.model.options;
    if let Some(m) = &args.integrator {
        o.method = m
            .parse::<Method>()
            .map_err(|e| anyhow!("--integrator: {e}"))?;
        if o.method.is_explicit() {
            o.adaptive = None;
        }
    }
    if let Some(j) = &args.jacobian {
        o.jacobian = parse_policy(j)?;
    }
    if let Some(h) = args.step {
        if !(h > 0.0 && h.is_finite()) {
            bail!("--step must be a positive number of seconds, got {h}");
        }
        o.step = h;
        o.auto_step = None;
    }
    if o != loaded.model.options {
        // compile again with the overridden options
        options.options = Some(o);
        loaded = mbs_models::load_with(path, &options).map_err(|e| anyhow!("{e}"))?;
    }
    Ok(loaded)
}

fn parse_policy(s: &str) -> Result<mbs_core::JacobianPolicy> {
    use mbs_core::JacobianPolicy::*;
    Ok(match s {
        "block-diagonal" => BlockDiagonal,
        "full" => Full,
        "none" => None,
        other => {
            bail!("unknown Jacobian policy \"{other}\"; expected block-diagonal, full or none")
        }
    })
}

/// `ballast check`: the summary text.
pub fn check(model: &Path, plugin_dirs: &[PathBuf]) -> Result<String, Failure> {
    let args = IntegratorArgs {
        integrator: None,
        jacobian: None,
        step: None,
        plugin_dirs: plugin_dirs.to_vec(),
    };
    let loaded = input(load(model, &args))?;
    let mut s = format!("{}", loaded.summary());
    if let Some(b) = loaded.ballast_setup() {
        s.push_str(&b.summary());
    }
    // a model that loads must also build: its subsystems and options are checked here
    input(loaded.simulation().map(|_| ()).map_err(|e| anyhow!("{e}")))?;
    Ok(s)
}

/// The result of `ballast run`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunSummary {
    /// Model name.
    pub model: String,
    /// Method.
    pub method: String,
    /// Jacobian policy.
    pub jacobian: String,
    /// Final model time (s).
    pub time: f64,
    /// Integrator totals.
    pub run: RunStats,
    /// Mean Newton iterations per step.
    pub newton_iterations_per_step: f64,
    /// Wall time (s).
    pub wall_seconds: f64,
    /// Kinetic energy at the end (J).
    pub kinetic_energy: f64,
    /// Potential energy of the force elements at the end (J).
    pub potential_energy: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl std::fmt::Display for RunSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "model      {}", self.model)?;
        writeln!(f, "method     {} (jacobian {})", self.method, self.jacobian)?;
        writeln!(
            f,
            "time       {:.6} s in {:.3} s of wall time",
            self.time, self.wall_seconds
        )?;
        writeln!(
            f,
            "steps      {} accepted, {} rejected, step {:.3e} .. {:.3e} s",
            self.run.steps, self.run.rejected, self.run.min_step, self.run.max_step
        )?;
        writeln!(
            f,
            "newton     {:.2} iterations per step, {} Jacobian updates, {} force evaluations",
            self.newton_iterations_per_step, self.run.jacobian_updates, self.run.evaluations
        )?;
        writeln!(
            f,
            "energy     kinetic {:.6e} J, potential {:.6e} J",
            self.kinetic_energy, self.potential_energy
        )?;
        for p in &self.files {
            writeln!(f, "wrote      {}", p.display())?;
        }
        Ok(())
    }
}

fn write_json<T: serde::Serialize>(path: &Path, v: &T) -> Result<()> {
    let s = serde_json::to_string_pretty(v)?;
    write_atomic(path, s.as_bytes()).with_context(|| format!("writing {}", path.display()))
}

// saves the last good state after a failure and explains where it is
fn save_failure(sim: &Simulation, out: &Path, e: mbs_core::CoreError) -> Failure {
    let p = out.join("failure-state.mbs");
    let saved = write_atomic_with(&p, |w| sim.write_state(w));
    let note = match saved {
        Ok(()) => format!(
            "the last good state (t = {:.6e} s) is in {}",
            sim.time(),
            p.display()
        ),
        Err(w) => format!(
            "and saving the last good state to {} failed: {w}",
            p.display()
        ),
    };
    Failure::Simulation(anyhow!("{e}; {note}"))
}

/// `ballast run`: integrates and writes `series.csv`, `summary.json`, `summary.txt` and the
/// final `state.mbs` into the output directory.
pub fn run(args: &RunArgs, quiet: bool) -> Result<RunSummary, Failure> {
    let loaded = input(load(&args.model, &args.integrator))?;
    let mut sim = input(loaded.simulation().map_err(|e| anyhow!("{e}")))?;
    let t_end = args.until.unwrap_or(loaded.model.options.end_time);
    if !(t_end > 0.0 && t_end.is_finite()) {
        return Err(Failure::Input(anyhow!(
            "the end time must be positive, got {t_end} s"
        )));
    }
    let model = loaded.model.clone();
    let out = &args.out;
    input(std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display())))?;
    // columns: time, then value and rate of each recorded dof, then energies
    let mut header = vec!["t_s".to_string()];
    for d in &loaded.output.dofs {
        let dof = &model.dofs[d.0];
        let (u, r) = match dof.kind {
            mbs_core::DofKind::Translation => ("m", "m_s"),
            mbs_core::DofKind::Rotation => ("rad", "rad_s"),
        };
        header.push(format!("{}_{u}", dof.name));
        header.push(format!("{}_rate_{r}", dof.name));
    }
    if loaded.output.energy {
        header.push("kinetic_J".into());
        header.push("potential_J".into());
    }
    let series_path = out.join("series.csv");
    let mut series = Series::new(series_path.clone(), header);
    let row = |s: &Simulation| {
        let mut r = vec![s.time()];
        for d in &loaded.output.dofs {
            r.push(s.state().q[d.0]);
            r.push(s.state().v[d.0]);
        }
        if loaded.output.energy {
            r.push(s.kinetic_energy());
            r.push(s.potential_energy());
        }
        r
    };
    series.push(row(&sim));
    let every = loaded.output.every.max(1);
    let mut progress = Progress::new("run", 0.0, t_end, quiet);
    let start = Instant::now();
    let mut count = 0u64;
    let result = sim.run_until(t_end, &mut |s: &Simulation, _: &StepStats| {
        count += 1;
        if count.is_multiple_of(every) {
            series.push(row(s));
        }
        progress.update(s.time());
        Ok(())
    });
    progress.finish();
    let wall = start.elapsed().as_secs_f64();
    if !count.is_multiple_of(every) {
        series.push(row(&sim));
    }
    let flushed = series
        .flush()
        .with_context(|| format!("writing {}", series_path.display()));
    let run = match result {
        Ok(run) => run,
        Err(e) => {
            let _ = flushed;
            return Err(save_failure(&sim, out, e));
        }
    };
    input(flushed)?;
    let state_path = out.join("state.mbs");
    input(
        write_atomic_with(&state_path, |w| sim.write_state(w))
            .with_context(|| format!("writing {}", state_path.display())),
    )?;
    let o = model.options;
    let summary = RunSummary {
        model: model.name.clone(),
        method: o.method.name().into(),
        jacobian: format!("{:?}", o.jacobian),
        time: sim.time(),
        newton_iterations_per_step: run.iterations_per_step(),
        run,
        wall_seconds: wall,
        kinetic_energy: sim.kinetic_energy(),
        potential_energy: sim.potential_energy(),
        files: vec![
            series_path,
            state_path,
            out.join("summary.json"),
            out.join("summary.txt"),
        ],
    };
    input(write_json(&out.join("summary.json"), &summary))?;
    input(
        write_atomic(&out.join("summary.txt"), summary.to_string().as_bytes())
            .context("writing summary.txt"),
    )?;
    Ok(summary)
}

/// Names and columns of the fill time series.
fn fill_header(sim: &Simulation) -> Vec<String> {
    let mut h: Vec<String> = [
        "t_s",
        "step",
        "kinetic_energy_J",
        "max_speed_m_s",
        "mean_speed_m_s",
        "contacts",
        "coordination",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let model = sim.model();
    use mbs_core::Contactable;
    for cb in sim.main().contact_bodies() {
        let name = &model.bodies[cb.body.0].name;
        h.push(format!("{name}_Fu_N"));
        h.push(format!("{name}_Fw_N"));
    }
    h
}

fn fill_row(sim: &Simulation) -> Vec<f64> {
    use mbs_core::Contactable;
    let (b, k) = stages::ballast(sim).expect("a ballast model");
    let kin = mbs_ballast::metrics::kinematics(b, sim.coords(k).v);
    let (_, coord) = b.coordination();
    let mut r = vec![
        sim.time(),
        sim.state().stats.steps as f64,
        kin.kinetic_energy,
        kin.max_speed,
        kin.mean_speed,
        b.loaded_contacts() as f64,
        coord,
    ];
    let n = sim.main().contact_bodies().len();
    for w in b.body_reactions(n) {
        r.push(w.force.x);
        r.push(w.force.y);
    }
    r
}

/// The result of `ballast fill`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FillSummary {
    /// Model name.
    pub model: String,
    /// Method.
    pub method: String,
    /// The plane of 3-D space the medium lies in (`YZ`, `XZ` or `XY`): its first letter is
    /// the axis of `u`, the second that of `w`, in every result below.
    pub plane: String,
    /// The stage's report.
    pub report: FillReport,
    /// Wall time of this invocation (s).
    pub wall_seconds: f64,
    /// True when the run continued from a checkpoint.
    pub resumed: bool,
    /// Hash of the final time, coordinates and velocities, bit for bit (the same on any
    /// number of threads; unchanged by a change of the checkpoint's format).
    pub motion_hash: String,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl std::fmt::Display for FillSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.report;
        writeln!(f, "model       {}", self.model)?;
        let axes: Vec<char> = self.plane.chars().collect();
        if let [u, w] = axes.as_slice() {
            writeln!(f, "plane       {} (u along {u}, w along {w})", self.plane)?;
        }
        match r.stop {
            FillStop::AtRest(t) => writeln!(f, "stopped     at rest at t = {t:.6} s")?,
            FillStop::EndTime => writeln!(f, "stopped     at the end time t = {:.6} s", r.time)?,
        }
        writeln!(
            f,
            "integrator  {}: {} steps, {:.2} Newton iterations per step, {} rejected, {:.3} s wall{}",
            self.method,
            r.run.steps,
            r.run.iterations_per_step(),
            r.run.rejected,
            self.wall_seconds,
            if self.resumed { " (resumed)" } else { "" }
        )?;
        writeln!(f, "particles   {}", r.particles)?;
        writeln!(f, "mass        {:.6e} kg (per m of thickness)", r.mass)?;
        writeln!(f, "area        {:.6e} m^2", r.area)?;
        writeln!(f, "top level   {:.6} m", r.structure.top_level)?;
        writeln!(
            f,
            "porosity    {:.4} (global: (S - S1) / S, S = {:.6e} m^2, S1 = {:.6e} m^2)",
            r.structure.porosity, r.structure.occupied_area, r.structure.particle_area
        )?;
        writeln!(
            f,
            "contacts    {} loaded points, mean coordination {:.3}",
            r.contacts, r.coordination
        )?;
        writeln!(
            f,
            "kinematics  kinetic energy {:.3e} J, max speed {:.3e} m/s, mean speed {:.3e} m/s",
            r.kinematics.kinetic_energy, r.kinematics.max_speed, r.kinematics.mean_speed
        )?;
        writeln!(f, "forces are per metre of out-of-plane thickness")?;
        for p in &self.files {
            writeln!(f, "wrote       {}", p.display())?;
        }
        Ok(())
    }
}

// checkpoints and the time series during a fill
struct FillRecorder {
    series: Series,
    every: u64,
    checkpoint: PathBuf,
    checkpoint_every: f64,
    next_checkpoint: f64,
    progress: Progress,
}

impl StepObserver for FillRecorder {
    fn after_step(&mut self, sim: &Simulation, _: &StepStats) -> Result<(), String> {
        // rows on the grid of the run's step number, so that a resumed run records the same
        if sim.state().stats.steps.is_multiple_of(self.every) {
            self.series.push(fill_row(sim));
        }
        if sim.time() >= self.next_checkpoint {
            self.next_checkpoint = sim.time() + self.checkpoint_every;
            write_atomic_with(&self.checkpoint, |w| sim.write_state(w))
                .map_err(|e| format!("writing {}: {e}", self.checkpoint.display()))?;
            self.series
                .flush()
                .map_err(|e| format!("writing the time series: {e}"))?;
        }
        self.progress.update(sim.time());
        Ok(())
    }
}

/// Draws the medium and the main-system outlines.
pub fn picture(sim: &Simulation, width: u32) -> Result<Vec<u8>> {
    use mbs_core::Contactable;
    let (b, k) = stages::ballast(sim).ok_or_else(|| anyhow!("no ballast subsystem"))?;
    let q = sim.coords(k).q;
    let p = b.params();
    let (lo_u, hi_u) = (
        p.box_.shift - 0.5 * p.box_.width - p.box_.wall_thickness,
        p.box_.shift + 0.5 * p.box_.width + p.box_.wall_thickness,
    );
    // the window: the medium's extent, the box around it
    let mut lo = mbs_core::Vec2::new(f64::INFINITY, -p.box_.wall_thickness);
    let mut hi = mbs_core::Vec2::new(f64::NEG_INFINITY, 0.0);
    for i in 0..b.len() {
        let r = b.shapes()[i].radius;
        lo.x = lo.x.min(q[3 * i] - r);
        hi.x = hi.x.max(q[3 * i] + r);
        hi.y = hi.y.max(q[3 * i + 1] + r);
    }
    if !lo.x.is_finite() {
        lo.x = lo_u;
        hi.x = hi_u;
        hi.y = p.box_.height;
    }
    let pad = 0.05 * (hi.x - lo.x).max(hi.y - lo.y);
    lo.x = (lo.x - pad).max(lo_u - pad);
    hi.x = (hi.x + pad).min(hi_u + pad);
    hi.y = hi.y.max(p.box_.height.min(hi.y * 1.5)) + pad;
    lo.y -= pad;
    let mut canvas = Canvas::new(lo, hi, width).ok_or_else(|| anyhow!("empty picture"))?;
    for cb in sim.main().contact_bodies() {
        let w: Vec<_> = cb
            .outline
            .vertices()
            .iter()
            .map(|v| cb.frame.transform_point(*v))
            .collect();
        canvas.polygon(&w, [110, 110, 110], [60, 60, 60]);
    }
    let ff = b.force_factor();
    let fmax = ff.iter().copied().fold(0.0, f64::max).max(1e-300);
    for i in 0..b.len() {
        canvas.particle(&Drawn {
            shape: &b.shapes()[i],
            pose: mbs_core::Pose2::new(mbs_core::Vec2::new(q[3 * i], q[3 * i + 1]), q[3 * i + 2]),
            color: render::ramp(ff[i] / fmax),
        });
    }
    canvas
        .png()
        .map_err(|e| anyhow!("encoding the picture: {e}"))
}

/// `ballast fill`: the filling stage with checkpoints; see the command's help.
pub fn fill(args: &FillArgs, quiet: bool) -> Result<FillSummary, Failure> {
    let loaded = input(load(&args.model, &args.integrator))?;
    if loaded.ballast_setup().is_none() {
        return Err(Failure::Input(anyhow!(
            "{}: the model has no [ballast] section; `ballast fill` needs one",
            args.model.display()
        )));
    }
    let out = &args.out;
    input(std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display())))?;
    let checkpoint = out.join("checkpoint.mbs");
    let mut resumed = false;
    let mut sim = if args.resume && checkpoint.exists() {
        let bytes = input(
            std::fs::read(&checkpoint).with_context(|| format!("reading {}", checkpoint.display())),
        )?;
        let state =
            input(State::from_bytes(&bytes).map_err(|e| anyhow!("{}: {e}", checkpoint.display())))?;
        let subs = input(loaded.subsystems().map_err(|e| anyhow!("{e}")))?;
        resumed = true;
        input(
            Simulation::restore(loaded.model.clone(), subs, state)
                .map_err(|e| anyhow!("{}: {e}", checkpoint.display())),
        )?
    } else {
        input(loaded.simulation().map_err(|e| anyhow!("{e}")))?
    };
    let t_end = args.until.unwrap_or(loaded.model.options.end_time);
    if !(t_end > 0.0 && t_end.is_finite()) {
        return Err(Failure::Input(anyhow!(
            "the end time must be positive, got {t_end} s"
        )));
    }
    if !(args.checkpoint_every > 0.0) {
        return Err(Failure::Input(anyhow!(
            "--checkpoint-every must be positive"
        )));
    }
    let series_path = out.join("fill.csv");
    let header = fill_header(&sim);
    let every = loaded.output.every.max(1);
    let mut series = if resumed {
        // keep the rows up to the checkpoint that lie on the grid (not a final row)
        let steps = sim.state().stats.steps;
        let mut s = Series::resume(series_path.clone(), header, sim.time());
        s.retain(|r| {
            let k = r[1] as u64;
            k <= steps && k.is_multiple_of(every)
        });
        s
    } else {
        Series::new(series_path.clone(), header)
    };
    if series.is_empty() {
        series.push(fill_row(&sim));
    }
    let mut rec = FillRecorder {
        series,
        every,
        checkpoint: checkpoint.clone(),
        checkpoint_every: args.checkpoint_every,
        next_checkpoint: sim.time() + args.checkpoint_every,
        progress: Progress::new("fill", sim.time(), t_end, quiet),
    };
    let start = Instant::now();
    let result = stages::fill(&mut sim, t_end, &mut rec);
    rec.progress.finish();
    let report = match result {
        Ok(r) => r,
        Err(e) => {
            let _ = rec.series.flush();
            return Err(save_failure(&sim, out, e));
        }
    };
    if rec.series.rows().last().map(|r| r[0]) != Some(sim.time()) {
        rec.series.push(fill_row(&sim));
    }
    input(rec.series.flush().context("writing fill.csv"))?;
    input(
        write_atomic_with(&checkpoint, |w| sim.write_state(w))
            .with_context(|| format!("writing {}", checkpoint.display())),
    )?;
    let png = out.join("final.png");
    let pic = input(picture(&sim, args.picture_width))?;
    input(write_atomic(&png, &pic).with_context(|| format!("writing {}", png.display())))?;
    let summary = FillSummary {
        model: loaded.model.name.clone(),
        method: loaded.model.options.method.name().into(),
        plane: loaded.model.plane.to_string(),
        report,
        wall_seconds: start.elapsed().as_secs_f64(),
        resumed,
        motion_hash: format!("{:016x}", sim.motion_hash()),
        files: vec![
            checkpoint,
            series_path,
            png,
            out.join("summary.json"),
            out.join("summary.txt"),
        ],
    };
    input(write_json(&out.join("summary.json"), &summary))?;
    input(
        write_atomic(&out.join("summary.txt"), summary.to_string().as_bytes())
            .context("writing summary.txt"),
    )?;
    Ok(summary)
}

/// `ballast geometry`: the report text; writes `sample-sheet.png` and `geometry.bst`.
pub fn geometry(args: &GeometryArgs) -> Result<String, Failure> {
    use mbs_ballast::bst::GeometryStats;
    use mbs_ballast::generate::{ParticleGenerator, RealizedStats};
    let stats = input(GeometryStats::from_path(&args.file).map_err(|e| anyhow!("{e}")))?;
    if args.count == 0 {
        return Err(Failure::Input(anyhow!("--count must be at least 1")));
    }
    if !(args.thickness > 0.0) {
        return Err(Failure::Input(anyhow!("--thickness must be positive")));
    }
    let generator = input(ParticleGenerator::new(&stats).map_err(|e| anyhow!("{e}")))?;
    let mut rng = mbs_core::Rng::new(args.seed);
    let particles = generator.generate_many(args.count, &mut rng);
    let realized = RealizedStats::from_particles(&stats, &particles, args.thickness);
    let out = &args.out;
    input(std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display())))?;
    // the sheet: up to 8 samples of every fraction and size cell, one row each, to scale
    let mut rows: Vec<Vec<mbs_ballast::generate::GeneratedParticle>> = Vec::new();
    let mut sample_rng = mbs_core::Rng::new(args.seed ^ 0x5a4d_504c);
    for (fi, f) in stats.fractions.iter().enumerate() {
        for (i, row) in f.rates.iter().enumerate() {
            for (j, &rate) in row.iter().enumerate() {
                if rate > 0.0 {
                    let samples: Vec<_> = (0..8)
                        .filter_map(|_| generator.generate_in(fi, (i, j), &mut sample_rng))
                        .collect();
                    rows.push(samples);
                }
            }
        }
    }
    let cell = rows
        .iter()
        .flatten()
        .map(|p| 2.2 * p.shape.radius)
        .fold(0.0, f64::max);
    let lo = mbs_core::Vec2::new(0.0, -(rows.len() as f64) * cell);
    let hi = mbs_core::Vec2::new(8.0 * cell, 0.0);
    let mut canvas = input(Canvas::new(lo, hi, 960).ok_or_else(|| anyhow!("empty sheet")))?;
    for (r, samples) in rows.iter().enumerate() {
        for (c, p) in samples.iter().enumerate() {
            let centre = mbs_core::Vec2::new((c as f64 + 0.5) * cell, -(r as f64 + 0.5) * cell);
            canvas.particle(&Drawn {
                shape: &p.shape,
                pose: mbs_core::Pose2::new(centre, 0.0),
                color: render::fraction_color(p.fraction),
            });
        }
    }
    let sheet = out.join("sample-sheet.png");
    let png = input(canvas.png().map_err(|e| anyhow!("{e}")))?;
    input(write_atomic(&sheet, &png).with_context(|| format!("writing {}", sheet.display())))?;
    let bst = out.join("geometry.bst");
    let text = input(stats.to_toml_string().map_err(|e| anyhow!("{e}")))?;
    input(
        write_atomic(&bst, text.as_bytes()).with_context(|| format!("writing {}", bst.display())),
    )?;
    let mut s = format!(
        "{}: {} particles, seed {}, thickness {} m\n\n{realized}",
        args.file.display(),
        args.count,
        args.seed,
        args.thickness
    );
    let _ = writeln!(s, "\nwrote {}", sheet.display());
    let _ = writeln!(s, "wrote {}", bst.display());
    Ok(s)
}

/// `ballast export`: writes the effective `.blt` and `.bst` of a model.
pub fn export(args: &ExportArgs) -> Result<String, Failure> {
    let no = IntegratorArgs {
        integrator: None,
        jacobian: None,
        step: None,
        plugin_dirs: Vec::new(),
    };
    let loaded = input(load(&args.model, &no))?;
    let setup = loaded.ballast_setup().ok_or_else(|| {
        Failure::Input(anyhow!(
            "{}: the model has no [ballast] section",
            args.model.display()
        ))
    })?;
    if args.blt.is_none() && args.bst.is_none() {
        return Err(Failure::Input(anyhow!("give --blt FILE and/or --bst FILE")));
    }
    let mut s = String::new();
    if let Some(p) = &args.blt {
        let text = input(setup.blt_string().map_err(|e| anyhow!("{e}")))?;
        input(
            write_atomic(p, text.as_bytes()).with_context(|| format!("writing {}", p.display())),
        )?;
        let _ = writeln!(s, "wrote {}", p.display());
    }
    if let Some(p) = &args.bst {
        let text = input(setup.stats.to_toml_string().map_err(|e| anyhow!("{e}")))?;
        input(
            write_atomic(p, text.as_bytes()).with_context(|| format!("writing {}", p.display())),
        )?;
        let _ = writeln!(s, "wrote {}", p.display());
    }
    Ok(s)
}
