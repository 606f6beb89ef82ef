//! A plugin library stays loaded while any element created from it lives, and only then.

mod common;

use mbs_core::{ForceElement, ForceInput};
use mbs_plugin_host::PluginRegistry;
use std::sync::Arc;

fn hysteretic(registry: &PluginRegistry) -> Box<dyn ForceElement> {
    registry
        .create_force(
            &common::library("hysteretic-spring"),
            "hysteretic_spring",
            &common::params(&[
                ("stiffness", 100.0),
                ("damping", 0.0),
                ("yield_force", 1e9),
                ("free_value", 0.0),
            ]),
        )
        .expect("created")
}

fn eval(e: &dyn ForceElement, q: f64) -> f64 {
    let mut f = [0.0];
    e.eval(
        &ForceInput {
            t: 0.0,
            x: &[q],
            xd: &[0.0],
            state: &[0.0],
        },
        &mut f,
    )
    .expect("eval");
    f[0]
}

#[test]
fn element_keeps_its_library_loaded_after_the_registry_is_dropped() {
    let registry = PluginRegistry::new();
    let library = Arc::downgrade(
        &registry
            .load(common::library("hysteretic-spring"))
            .expect("loads"),
    );
    let e = hysteretic(&registry);
    drop(registry);
    assert!(library.upgrade().is_some(), "the element holds the library");
    // its code is still mapped and callable
    assert_eq!(eval(&*e, 0.5), -50.0);
    drop(e);
    assert!(
        library.upgrade().is_none(),
        "the library is released with its last element"
    );
}

#[test]
fn elements_move_to_other_threads_and_evaluate_there() {
    let registry = PluginRegistry::new();
    let elements: Vec<Box<dyn ForceElement>> = (0..4).map(|_| hysteretic(&registry)).collect();
    drop(registry);
    let threads: Vec<_> = elements
        .into_iter()
        .enumerate()
        .map(|(i, e)| std::thread::spawn(move || eval(&*e, i as f64)))
        .collect();
    for (i, t) in threads.into_iter().enumerate() {
        assert_eq!(t.join().expect("no panic"), -100.0 * i as f64);
    }
}
