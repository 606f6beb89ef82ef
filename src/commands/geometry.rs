//! `ballast geometry`: particles drawn from geometry statistics, the realized statistics
//! beside the requested ones, and a sheet of samples.

use super::{Failure, input};
use crate::cli::GeometryArgs;
use anyhow::anyhow;
use mbs_ballast::bst::GeometryStats;
use mbs_ballast::generate::{ParticleGenerator, RealizedStats};
use mbs_ballast::picture::sample_sheet;
use mbs_io::IoError;
use std::fmt::Write as _;

/// `ballast geometry`: the report text; writes `sample-sheet.png` and `geometry.bst`.
pub fn geometry(args: &GeometryArgs) -> Result<String, Failure> {
    let stats = input(GeometryStats::from_path(&args.file))?;
    if args.count == 0 {
        return Err(Failure::Input(anyhow!("--count must be at least 1")));
    }
    mbs_ballast::limits::check_particle_count(args.count)
        .map_err(|m| Failure::Input(anyhow!("--count: {m}")))?;
    mbs_ballast::limits::check_length(args.thickness)
        .map_err(|m| Failure::Input(anyhow!("--thickness: {m}")))?;
    let generator = input(ParticleGenerator::new(&stats))?;
    let mut rng = mbs_core::Rng::new(args.seed);
    let particles = generator.generate_many(args.count, &mut rng);
    let realized = RealizedStats::from_particles(&stats, &particles, args.thickness);
    let out = &args.out;
    let sheet = out.join("sample-sheet.png");
    let png = input(sample_sheet(&stats, &generator, args.seed))?;
    input(mbs_io::write_atomic(&sheet, &png).map_err(|e| IoError::file("writing", &sheet, e)))?;
    let bst = out.join("geometry.bst");
    let text = input(stats.to_toml_string())?;
    input(
        mbs_io::write_atomic(&bst, text.as_bytes()).map_err(|e| IoError::file("writing", &bst, e)),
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
