//! Every example of `crates/soma/examples/` runs, as a user would run it, and succeeds.

#[path = "../examples/forward_dynamics.rs"]
mod forward_dynamics;
#[path = "../examples/inverse_motion.rs"]
mod inverse_motion;
#[path = "../examples/simulate.rs"]
mod simulate;

#[test]
fn forward_dynamics_runs() {
    forward_dynamics::main().unwrap();
}

#[test]
fn simulate_runs() {
    simulate::main().unwrap();
}

#[test]
fn inverse_motion_runs() {
    inverse_motion::main().unwrap();
}

#[test]
fn examples_are_short() {
    // The examples show the library's API at a glance: under 40 lines each.
    for (name, text) in [
        (
            "forward_dynamics",
            include_str!("../examples/forward_dynamics.rs"),
        ),
        ("simulate", include_str!("../examples/simulate.rs")),
        (
            "inverse_motion",
            include_str!("../examples/inverse_motion.rs"),
        ),
    ] {
        assert!(
            text.lines().count() < 40,
            "{name}: {} lines",
            text.lines().count()
        );
    }
}
