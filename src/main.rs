//! The `ballast` command: see `ballast --help`.

fn main() -> std::process::ExitCode {
    fix_mmap_threshold();
    std::process::ExitCode::from(ballast_cli::main_with(std::env::args().collect()))
}

/// Keeps every block of 128 KiB or more in a mapping of its own.
///
/// glibc raises its mmap threshold each time a mapped block is freed (up to 32 MiB). From
/// then on the lists that a step refills and that grow with the medium (contacts, their
/// forces and histories, the broad phase's pairs) live in the main heap, and every growth
/// leaves a hole behind: 340 bytes per particle, 15 % of a settled pile of 10,000 pentagons
/// (`docs/benchmarks.md`). Mapped blocks grow in place and go back to the system when freed.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[allow(unsafe_code)]
fn fix_mmap_threshold() {
    // SAFETY: mallopt only sets a tuning parameter of the allocator, and it is called
    // before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 128 * 1024);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn fix_mmap_threshold() {}
