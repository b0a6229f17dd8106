//! Forward dynamics: load the built-in 50th percentile male, bend the left elbow to 90°, and
//! find the accelerations ẏ of the body released at rest in gravity with a 5 N m moment at the
//! elbow, by the articulated-body algorithm (ABA), checked against the mass matrix (CRBA).
//!
//! Run: `cargo run -p soma --example forward_dynamics`

use soma::dynamics::forward_dynamics_crba;
use soma::{forward_dynamics_aba, load_builtin, Configuration, Forces, Workspace};

pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = load_builtin("huston-male-50")?;
    let mut q = vec![0.0; model.layout().dof()];
    let beta = model.coordinate_index("left_elbow.beta")?;
    q[beta] = 90f64.to_radians();
    let cfg = Configuration::from_coordinates(&model, &q)?;
    let mut ws = Workspace::new(&model);
    let (y, mut tau) = (vec![0.0; q.len()], vec![0.0; q.len()]);
    tau[beta] = 5.0;
    let f = Forces {
        tau: &tau,
        ..Forces::default()
    };
    let aba = forward_dynamics_aba(&model, &cfg, &y, &f, &mut ws)?.to_vec();
    let crba = forward_dynamics_crba(&model, &cfg, &y, &f, &mut ws)?;
    let worst = aba
        .iter()
        .zip(crba)
        .map(|(a, c)| (a - c).abs())
        .fold(0.0, f64::max);
    println!("acceleration of O1 along Z: {:.5} m/s^2", aba[2]);
    let elbow = model.joint_range("left_elbow")?;
    println!(
        "left elbow's angular acceleration: {:?} rad/s^2",
        &aba[elbow]
    );
    println!("largest ABA - CRBA difference: {worst:.2e}");
    assert!(worst < 1e-9, "the two algorithms disagree");
    Ok(())
}
