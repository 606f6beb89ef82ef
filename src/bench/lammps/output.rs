//! Reading what LAMMPS wrote: the time loop's wall time and last thermo line from its log,
//! the total mass it printed, and the final positions from its dump.

use anyhow::{Result, anyhow, bail};

/// The time loop of a LAMMPS run, from its log.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopTime {
    /// Wall time of the loop (s).
    pub seconds: f64,
    /// Steps of the loop.
    pub steps: u64,
    /// The `c_contact_sum` column of the loop's last thermo line (0 without it).
    pub last_contact_sum: f64,
}

/// The last run's "Loop time of T on P procs for N steps with A atoms" and the last thermo
/// line above it; `None` without a loop line.
pub fn loop_time(log: &str) -> Option<LoopTime> {
    let lines: Vec<&str> = log.lines().collect();
    let at = lines.iter().rposition(|l| l.starts_with("Loop time of "))?;
    let words: Vec<&str> = lines[at].split_whitespace().collect();
    // Loop time of T on P procs for N steps with A atoms
    let seconds = words.get(3)?.parse().ok()?;
    let steps = words.get(8)?.parse().ok()?;
    let header = lines[..at]
        .iter()
        .rposition(|l| l.split_whitespace().next() == Some("Step"))?;
    let column = lines[header]
        .split_whitespace()
        .position(|w| w == "c_contact_sum");
    let last = lines[header + 1..at]
        .iter()
        .rev()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .find(|w| w.first().is_some_and(|s| s.parse::<u64>().is_ok()))?;
    let last_contact_sum = column
        .and_then(|c| last.get(c))
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.0);
    Some(LoopTime {
        seconds,
        steps,
        last_contact_sum,
    })
}

/// The total mass (kg) the deck prints after reading its data ("total mass M").
pub fn printed_mass(log: &str) -> Option<f64> {
    log.lines()
        .find_map(|l| l.strip_prefix("total mass "))
        .and_then(|m| m.trim().parse().ok())
}

/// The `x y vx vy` (m, m/s) of atoms 1 to `n` from a custom dump with the columns
/// `id x y vx vy`.
pub fn final_positions(dump: &str, n: usize) -> Result<Vec<[f64; 4]>> {
    let start = dump
        .lines()
        .position(|l| l.starts_with("ITEM: ATOMS"))
        .ok_or_else(|| anyhow!("the dump has no ITEM: ATOMS section"))?;
    let mut out = vec![[f64::NAN; 4]; n];
    let mut seen = 0;
    for line in dump.lines().skip(start + 1) {
        let w: Vec<&str> = line.split_whitespace().collect();
        let parse = |k: usize| -> Option<f64> { w.get(k)?.parse().ok() };
        let (Some(id), Some(x), Some(y), Some(vx), Some(vy)) = (
            w.first().and_then(|s| s.parse::<usize>().ok()),
            parse(1),
            parse(2),
            parse(3),
            parse(4),
        ) else {
            bail!("the dump line {line:?} is not `id x y vx vy`");
        };
        if id == 0 || id > n {
            bail!("the dump names atom {id} of {n}");
        }
        out[id - 1] = [x, y, vx, vy];
        seen += 1;
    }
    if seen != n {
        bail!("the dump holds {seen} atoms of {n} (LAMMPS lost some)");
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LOG: &str = "LAMMPS (7 Jan 2022)\n\
print \"total mass ${total_mass}\"\n\
total mass 12.5\n\
   Step          Time          Atoms        KinEng     c_contact_sum \n\
         0            0         1000            0            0 \n\
     20000            1         1000   0.00123         1942 \n\
Loop time of 1.75 on 1 procs for 20000 steps with 1000 atoms\n";

    #[test]
    fn the_log_gives_the_loop_time_the_steps_the_last_contact_sum_and_the_mass() {
        let l = loop_time(LOG).unwrap();
        assert_eq!(
            l,
            LoopTime {
                seconds: 1.75,
                steps: 20000,
                last_contact_sum: 1942.0
            }
        );
        assert_eq!(printed_mass(LOG), Some(12.5));
        assert_eq!(loop_time("LAMMPS (7 Jan 2022)\n"), None);
    }

    #[test]
    fn a_dump_gives_positions_by_id_and_a_lost_atom_is_an_error() {
        let dump = "ITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff fm pp\n0 1\n0 1\n-0.5 0.5\nITEM: ATOMS id x y vx vy\n2 0.5 0.25 0 0\n1 0.1 0.2 0 0\n";
        assert_eq!(
            final_positions(dump, 2).unwrap(),
            vec![[0.1, 0.2, 0.0, 0.0], [0.5, 0.25, 0.0, 0.0]]
        );
        let e = final_positions(dump, 3).unwrap_err().to_string();
        assert!(e.contains("2 atoms of 3"), "{e}");
    }
}
