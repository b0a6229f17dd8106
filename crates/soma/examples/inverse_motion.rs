//! Inverse dynamics of a motion: standing still, the left elbow flexes from straight to 90° and
//! back in two seconds, sampled at 100 Hz. soma filters and differentiates the sampled angles
//! and finds the joint moments (and the root's forces that hold the body up) that make it.
//!
//! Run: `cargo run -p soma --example inverse_motion`

use soma::motion::Motion;
use soma::{inverse_dynamics_of_motion, load_builtin, Configuration, InverseSettings};
use std::f64::consts::PI;

pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = load_builtin("huston-male-50")?;
    let beta = model.coordinate_index("left_elbow.beta")?;
    let mut motion = Motion {
        source: "example: elbow flexion".into(),
        time_s: vec![],
        frames: vec![],
    };
    for i in 0..=200 {
        let t = i as f64 / 100.0;
        let mut q = vec![0.0; model.layout().dof()];
        q[beta] = 0.25 * PI * (1.0 - (PI * t).cos());
        motion.time_s.push(t);
        motion
            .frames
            .push(Configuration::from_coordinates(&model, &q)?);
    }
    let inv = inverse_dynamics_of_motion(&model, &motion, &InverseSettings::default())?;
    let (t, m) = (inv.time_s.iter().zip(&inv.tau))
        .map(|(t, tau)| (*t, tau[beta]))
        .fold(
            (0.0, 0.0),
            |a, b| if b.1.abs() > f64::abs(a.1) { b } else { a },
        );
    println!("largest left elbow moment about its β axis: {m:.3} N m at t = {t:.2} s");
    println!("{} samples at {:.0} Hz", inv.time_s.len(), inv.sample_hz);
    Ok(())
}
