//! The checks every value of a `.blt` or `[ballast]` section passes: signs, the range of a
//! length, and a particle count the machine's memory can hold. Each names the value's path.

use crate::config::ConfigError;

/// The error of the value at `path`.
pub(crate) fn invalid(path: &str, message: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        path: path.into(),
        message: message.into(),
    }
}

pub(crate) fn positive(path: &str, x: f64) -> Result<(), ConfigError> {
    if x > 0.0 && x.is_finite() {
        Ok(())
    } else {
        Err(invalid(
            path,
            format!("must be positive and finite, got {x}"),
        ))
    }
}

/// The lengths a model may give (m): a micrometre to a hundred kilometres. Outside, the
/// geometry's arithmetic loses its digits (or overflows) long before the physics means anything.
pub const LENGTH_RANGE: (f64, f64) = (1e-6, 1e5);

/// Whether `x` (m) is a length in [`LENGTH_RANGE`]: the message says why not.
pub fn check_length(x: f64) -> Result<(), String> {
    let (lo, hi) = LENGTH_RANGE;
    if (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(format!(
            "must be a length between {lo:e} m and {hi:e} m, got {} m",
            shown(x)
        ))
    }
}

/// A length (m) in [`LENGTH_RANGE`].
pub(crate) fn length(path: &str, x: f64) -> Result<(), ConfigError> {
    check_length(x).map_err(|m| invalid(path, m))
}

/// A number as a reader takes it in: plain when moderate, in exponent form when not.
pub(crate) fn shown(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-3..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A length (m) that may be 0, else in [`LENGTH_RANGE`].
pub(crate) fn length_or_zero(path: &str, x: f64) -> Result<(), ConfigError> {
    if x == 0.0 { Ok(()) } else { length(path, x) }
}

/// The memory a particle of a medium takes at most while it runs (bytes): its state, shape,
/// contacts, broad-phase boxes and workspace, with room to spare (docs/benchmarks.md measures
/// 0.6 to 3.2 kB).
pub const BYTES_PER_PARTICLE: u64 = 4096;

/// The physical memory of this machine (bytes), from `/proc/meminfo`; 16 GiB where it cannot
/// be read.
pub fn machine_memory() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| {
            m.lines()
                .find_map(|l| l.strip_prefix("MemTotal:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        })
        .map_or(16 << 30, |kb| kb * 1024)
}

/// Whether this machine's memory holds `n` particles: the message gives the estimate.
pub fn check_particle_count(n: usize) -> Result<(), String> {
    let need = (n as u64).saturating_mul(BYTES_PER_PARTICLE);
    let have = machine_memory();
    if need <= have {
        Ok(())
    } else {
        Err(format!(
            "{n} particles would take about {:.1} GB ({BYTES_PER_PARTICLE} bytes each), more than this machine's {:.1} GB",
            need as f64 / 1e9,
            have as f64 / 1e9
        ))
    }
}

/// A particle count the machine's memory can hold.
pub(crate) fn particle_count(path: &str, n: usize) -> Result<(), ConfigError> {
    check_particle_count(n).map_err(|m| invalid(path, m))
}

pub(crate) fn non_negative(path: &str, x: f64) -> Result<(), ConfigError> {
    if x >= 0.0 && x.is_finite() {
        Ok(())
    } else {
        Err(invalid(
            path,
            format!("must be non-negative and finite, got {x}"),
        ))
    }
}

/// The largest speed a model may give (m/s): the feed speed, the rest criterion's speed.
pub const MAX_SPEED: f64 = 1e3;

/// The largest frequency a model may give (Hz): a contact's partial frequency, a vibration's.
pub const MAX_FREQUENCY: f64 = 1e6;

/// The largest partial contact frequency as `k_c` (rad/s): about 2 pi times [`MAX_FREQUENCY`].
pub const MAX_K_C: f64 = 6.3e6;

/// The largest normal stiffness of a contact in manual mode (N/m, per unit thickness).
pub const MAX_STIFFNESS: f64 = 1e15;

/// The largest damping coefficient a model may give: a contact's in manual mode (N s/m),
/// the ground layer's (kg/s, kg m^2/s), per unit thickness.
pub const MAX_DAMPING: f64 = 1e12;

/// A finite value in `[0, max]` (`unit` names its unit in the message).
pub(crate) fn at_most(path: &str, x: f64, max: f64, unit: &str) -> Result<(), ConfigError> {
    non_negative(path, x)?;
    if x <= max {
        Ok(())
    } else {
        Err(invalid(
            path,
            format!("must be at most {max:e} {unit}, got {} {unit}", shown(x)),
        ))
    }
}

/// A positive finite value of at most `max`.
pub(crate) fn positive_at_most(
    path: &str,
    x: f64,
    max: f64,
    unit: &str,
) -> Result<(), ConfigError> {
    positive(path, x)?;
    at_most(path, x, max, unit)
}
