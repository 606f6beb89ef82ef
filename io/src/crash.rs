//! What a crash leaves behind, and the test hook that makes one at a chosen moment.
//!
//! * [`kill_point`]: a named moment between two file operations. When the environment
//!   variable `BALLAST_KILL_AT` is `NAME#N`, the process aborts the `N`-th time it reaches
//!   the point `NAME` (no destructor runs, nothing more is written: as a SIGKILL), so that a
//!   test can check what a resume makes of the files at every such moment. Unset, a point
//!   costs one relaxed atomic load.
//! * [`remove_stale_temporaries`]: the temporary files of atomic writes whose process is dead,
//!   removed when a run starts in their directory.

use std::path::Path;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

/// The environment variable of [`kill_point`]: `NAME#N`.
pub const KILL_AT_VAR: &str = "BALLAST_KILL_AT";

// the point and arrival to abort at, parsed once
fn target() -> &'static Option<(String, u64)> {
    static TARGET: OnceLock<Option<(String, u64)>> = OnceLock::new();
    TARGET.get_or_init(|| {
        let v = std::env::var(KILL_AT_VAR).ok()?;
        let (name, n) = v.rsplit_once('#').unwrap_or((&v, "1"));
        Some((name.to_string(), n.parse().ok()?))
    })
}

/// A named moment between two file operations: aborts the process at the arrival that
/// `BALLAST_KILL_AT` names (see the module docs).
pub fn kill_point(name: &str) {
    static ARRIVALS: AtomicU64 = AtomicU64::new(0);
    if let Some((point, n)) = target()
        && point == name
        && ARRIVALS.fetch_add(1, Ordering::Relaxed) + 1 == *n
    {
        std::process::abort();
    }
}

/// The temporary file name of an atomic write of `name` by process `pid`.
pub(crate) fn temporary_name(name: &str, pid: u32) -> String {
    format!(".{name}.tmp-{pid}")
}

/// Removes from `dir` the temporary files of atomic writes (`.NAME.tmp-PID`) whose process is
/// no longer running; returns how many. Where processes cannot be looked up (no `/proc`),
/// nothing is removed. A directory that cannot be read has nothing to remove.
pub fn remove_stale_temporaries(dir: &Path) -> usize {
    let proc_fs = Path::new("/proc/self");
    if !proc_fs.exists() {
        return 0;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let own = std::process::id();
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix('.')
            .and_then(|n| n.rsplit_once(".tmp-"))
            .and_then(|(_, pid)| pid.parse::<u32>().ok())
        else {
            continue;
        };
        let alive = pid == own || Path::new("/proc").join(pid.to_string()).exists();
        if !alive && std::fs::remove_file(e.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporaries_of_dead_processes_are_removed_and_the_others_kept() {
        let dir = std::env::temp_dir().join(format!("ballast-stale-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // pid_max is at most 2^22 on Linux: this process cannot exist
        let dead = temporary_name("fill.csv", 4_194_305);
        let mine = temporary_name("checkpoint.mbs", std::process::id());
        for f in [
            dead.as_str(),
            mine.as_str(),
            "fill.csv",
            ".hidden.tmp-notapid",
        ] {
            std::fs::write(dir.join(f), b"x").unwrap();
        }
        assert_eq!(remove_stale_temporaries(&dir), 1);
        let mut left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, [mine.as_str(), ".hidden.tmp-notapid", "fill.csv"]);
        std::fs::remove_dir_all(dir).ok();
    }
}
