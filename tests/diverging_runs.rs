//! A diverging run stops at the step that reaches a physical limit, with exit 3, a message
//! that names the particle, the quantity and the likely cause, and a saved state that is still
//! sane: the cases of a step three and 150 times the stable one, run anyway with
//! `--allow-unstable-step`, and of contacts too soft for the grains' fall.

mod common;

use common::*;
use std::path::Path;

// the number in `message` after `before` (up to the next space)
fn number_after(message: &str, before: &str) -> f64 {
    let at = message
        .find(before)
        .unwrap_or_else(|| panic!("no {before:?} in: {message}"));
    let rest = &message[at + before.len()..];
    let end = rest.find(' ').unwrap_or(rest.len());
    rest[..end].parse().unwrap()
}

// the largest particle speed (m/s, translation) and the time of a saved state
fn saved_speed(path: &Path) -> (f64, f64) {
    let c = mbs_io::checkpoint::read(path).unwrap();
    let s = &c.state;
    let medium = &s.v[s.layout[0]..];
    assert!(s.q.iter().chain(&s.v).all(|x| x.is_finite()));
    let fastest = medium
        .chunks(3)
        .map(|p| p[0].hypot(p[1]))
        .fold(0.0, f64::max);
    (fastest, s.t)
}

// a fill of box-test1 at `step` (s), forced past the step check; its stderr
fn forced_fill(name: &str, step: &str) -> (String, std::path::PathBuf) {
    let out = scratch(name);
    let o = ballast(&[
        "-q",
        "fill",
        &arg(&library("box-test1.toml")),
        "--out",
        &arg(&out),
        "--step",
        step,
        "--allow-unstable-step",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    (stderr(&o), out)
}

#[test]
fn a_step_three_times_the_stable_one_stops_with_exit_3_naming_the_particle_and_the_ratio() {
    let (e, out) = forced_fill("diverge-3x", "1e-3");
    for part in [
        "particle ",
        "speed",
        "the step 1.000e-3 s is 3.12x the stable step 3.207e-4 s",
        "failure-state.mbs",
    ] {
        assert!(e.contains(part), "{part:?} is not in: {e}");
    }
    // the state saved passed the checks: its grains are slower than the limit, and it is the
    // state the refused step started from
    let limit = number_after(&e, "beyond the ");
    let (fastest, t) = saved_speed(&out.join("failure-state.mbs"));
    assert!(
        fastest < limit,
        "saved speed {fastest} m/s, limit {limit} m/s"
    );
    // (the message prints seven significant digits)
    let printed = number_after(&e, "the step from t = ");
    assert!(
        (t - printed).abs() <= 1e-6 * t,
        "saved at {t} s, refused from {printed} s"
    );
}

#[test]
fn a_step_150_times_the_stable_one_stops_in_its_first_steps_with_a_sane_state() {
    let (e, out) = forced_fill("diverge-150x", "5e-2");
    assert!(e.contains("155.92x the stable step"), "{e}");
    let (fastest, t) = saved_speed(&out.join("failure-state.mbs"));
    assert!(t <= 0.1, "it ran to t = {t} s");
    assert!(
        fastest < number_after(&e, "beyond the "),
        "{fastest} m/s: {e}"
    );
}

#[test]
fn contacts_too_soft_for_the_fall_stop_the_fill_naming_the_key_to_raise() {
    // a partial frequency of 3 Hz instead of 100 Hz: at the automatic (stable) step the
    // grains sink through each other and the floor
    let dir = scratch("diverge-soft");
    let model = box_test1_edited(
        &dir,
        "soft.toml",
        &[("frequency = 100.0", "frequency = 3.0")],
    );
    let o = ballast(&["-q", "fill", &arg(&model), "--out", &arg(&dir.join("out"))]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let e = stderr(&o);
    for part in [
        "depth over the smaller particle's radius",
        "0.50x the stable step",
        "raise the frequency of `ballast.contact.particle`",
    ] {
        assert!(e.contains(part), "{part:?} is not in: {e}");
    }
}
