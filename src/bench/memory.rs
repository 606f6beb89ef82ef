//! The process's memory, from `/proc/self/status` (Linux; 0 elsewhere).

/// Peak resident set size of this process (bytes), from `/proc/self/status` (`VmHWM`).
pub fn peak_memory() -> u64 {
    process_status_bytes("VmHWM:")
}

/// Resident set size of this process now (bytes), from `/proc/self/status` (`VmRSS`).
pub fn resident_memory() -> u64 {
    process_status_bytes("VmRSS:")
}

// a size in kB of /proc/self/status, in bytes (0 where there is no such file)
fn process_status_bytes(field: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(field))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}
