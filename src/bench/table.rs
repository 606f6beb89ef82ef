//! The benchmark table: one line of figures per scene and thread count.

use super::BenchResult;
use super::lammps::PeerResult;

pub(super) const HEADER: &str = "scene                 N threads method          step s   steps  wall s  particle-steps/s  model s/s  contacts/step  newton/step  bytes/particle  medium B/p  swaps/p-s  broad ns  narrow ns  forces ns  other ns  runs  slowest s  end c/p  end Z   end top m  end packing  at rest s  end v m/s  depth/d  hash              motion\n";

pub(super) fn row(r: &BenchResult) -> String {
    format!(
        "{:<20} {:>6} {:>3} {:<16} {:.2e} {:>6} {:>7.2} {:>16.3e} {:>10.4} {:>14.1} {:>12.2} {:>15.0} {:>11.0} {:>10.2} {:>9.1} {:>10.1} {:>10.1} {:>9.1} {:>5} {:>10.2} {:>8.2} {:>6.2} {:>10.4} {:>12.4} {:>10} {:>10.3e} {:>8.4}  {}  {}",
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
        r.end.contacts_per_particle,
        r.end.coordination,
        r.end.top_level,
        r.end.packing_fraction,
        r.end
            .at_rest
            .map_or_else(|| "-".to_string(), |t| format!("{t:.4}")),
        r.end.max_speed,
        r.end.max_depth_ratio,
        r.state_hash,
        r.motion_hash
    )
}

pub(super) const PEER_HEADER: &str = "the same grains, one core each (speed: model s per wall s of the time loop)\nscene                code      step s    steps  wall s  model s/s  ballast/peer  end c/p  end Z   end top m  end packing\n";

// a scene's Ballast row and the peer's row under it, the ratio of the speeds on the peer's
pub(super) fn peer_row(ours: &BenchResult, peer: &PeerResult) -> String {
    let line = |code: &str,
                step: f64,
                steps: u64,
                wall: f64,
                speed: f64,
                ratio: String,
                end: &super::PileEnd| {
        format!(
            "{:<20} {:<8} {:.2e} {:>8} {:>7.2} {:>10.4} {:>13} {:>8.2} {:>6.2} {:>10.4} {:>12.4}",
            ours.scene,
            code,
            step,
            steps,
            wall,
            speed,
            ratio,
            end.contacts_per_particle,
            end.coordination,
            end.top_level,
            end.packing_fraction
        )
    };
    let ratio = ours.model_seconds_per_second / peer.model_seconds_per_second;
    format!(
        "{}\n{}",
        line(
            "ballast",
            ours.step,
            ours.steps,
            ours.wall_seconds,
            ours.model_seconds_per_second,
            "-".into(),
            &ours.end
        ),
        line(
            "lammps",
            peer.step,
            peer.steps,
            peer.wall_seconds,
            peer.model_seconds_per_second,
            format!("{ratio:.3}"),
            &peer.end
        )
    )
}
