//! The benchmark table: one line of figures per scene and thread count.

use super::BenchResult;

pub(super) const HEADER: &str = "scene                 N threads method          step s   steps  wall s  particle-steps/s  model s/s  contacts/step  newton/step  bytes/particle  medium B/p  swaps/p-s  broad ns  narrow ns  forces ns  other ns  runs  slowest s  hash              motion\n";

pub(super) fn row(r: &BenchResult) -> String {
    format!(
        "{:<20} {:>6} {:>3} {:<16} {:.2e} {:>6} {:>7.2} {:>16.3e} {:>10.4} {:>14.1} {:>12.2} {:>15.0} {:>11.0} {:>10.2} {:>9.1} {:>10.1} {:>10.1} {:>9.1} {:>5} {:>10.2}  {}  {}",
        r.scene,
        r.particles,
        r.threads,
        r.method,
        r.step,
        r.steps,
        r.wall_seconds,
        r.particle_steps_per_second,
        r.model_seconds_per_second,
        r.contacts_per_step,
        r.newton_iterations_per_step,
        r.bytes_per_particle,
        r.medium_bytes_per_particle,
        r.swaps_per_particle_step,
        r.broad_ns_per_particle_step,
        r.narrow_ns_per_particle_step,
        r.forces_ns_per_particle_step,
        r.other_ns_per_particle_step,
        r.runs,
        r.slowest_wall_seconds,
        r.state_hash,
        r.motion_hash
    )
}
