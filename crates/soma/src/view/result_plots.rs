//! The plots of a results folder as its writer makes them ([`ResultPlots`], the
//! [`PlotRenderer`] that `soma simulate` gives [`crate::results::OutputFolder::finish`]):
//! energy, momentum, contacts, joint moments and mass centre, one SVG file each.

use super::chart::{render, time_range, Panel};
use crate::results::{Envelope, PlotFailure, PlotRenderer, Plots, Summary};
use crate::simulate::DRIFT_FLOOR_J;

/// soma's plots of a results folder: `energy.svg`, `momentum.svg`, `contacts.svg`,
/// `joint_moments.svg` and `mass_center.svg` (see [`crate::results::FILES`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct ResultPlots;

impl PlotRenderer for ResultPlots {
    fn render(
        &self,
        plots: &Plots,
        summary: &Summary,
    ) -> Result<Vec<(&'static str, String)>, PlotFailure> {
        let x_range = time_range(summary.start_time_s, summary.final_time_s);
        plot_panels(plots, summary)
            .into_iter()
            .map(|(file, panels)| {
                render(x_range, &panels)
                    .map(|svg| (file, svg))
                    .map_err(|message| PlotFailure { file, message })
            })
            .collect()
    }
}

/// The panels of each plot file of the folder.
fn plot_panels(p: &Plots, s: &Summary) -> Vec<(&'static str, Vec<Panel>)> {
    let pts = |e: &Envelope| e.points();
    let energy = vec![
        Panel {
            title: "Energy".into(),
            y_desc: "energy (J)".into(),
            series: ["kinetic", "potential", "elastic", "total"]
                .iter()
                .zip(&p.energy)
                .map(|(l, e)| (l.to_string(), pts(e)))
                .collect(),
        },
        Panel {
            title: format!(
                "Relative drift of the total energy, (E - E0) / {:.6} J",
                s.energy.drift_reference.unwrap_or(DRIFT_FLOOR_J)
            ),
            y_desc: "drift (-)".into(),
            series: vec![("drift".into(), pts(&p.drift))],
        },
    ];
    let momentum = vec![
        Panel {
            title: "Angular momentum about the mass centre".into(),
            y_desc: "|H| (kg m^2/s)".into(),
            series: vec![("|H|".into(), pts(&p.h_norm))],
        },
        Panel {
            title: "Linear momentum".into(),
            y_desc: "p (kg m/s)".into(),
            series: ["p.x", "p.y", "p.z"]
                .iter()
                .zip(&p.p)
                .map(|(l, e)| (l.to_string(), pts(e)))
                .collect(),
        },
    ];
    let mut contact_series: Vec<(String, Vec<(f64, f64)>)> = s
        .contacts
        .each
        .iter()
        .zip(&p.contact_fz)
        .filter(|(c, _)| c.peak_force.value > 0.0)
        .map(|(c, e)| (c.name.clone(), pts(e)))
        .collect();
    contact_series.push(("total".into(), pts(&p.total_fz)));
    let contacts = vec![Panel {
        title: "Vertical ground force (contacts that never touched are left out)".into(),
        y_desc: "Fz (N)".into(),
        series: contact_series,
    }];
    const LARGEST: usize = 5;
    let mut order: Vec<usize> = (0..s.joints.len()).collect();
    // Largest peak first; ties in body order (a stable sort), so the choice is reproducible.
    order.sort_by(|&a, &b| {
        s.joints[b]
            .peak_moment
            .value
            .total_cmp(&s.joints[a].peak_moment.value)
    });
    let joints = vec![Panel {
        title: format!("Joint moment magnitudes (the largest {LARGEST})"),
        y_desc: "|M| (N m)".into(),
        series: order
            .iter()
            .take(LARGEST)
            .map(|&i| (s.joints[i].joint.clone(), pts(&p.joint_m[i])))
            .collect(),
    }];
    let com = vec![
        Panel {
            title: "Mass-centre height".into(),
            y_desc: "z (m)".into(),
            series: vec![("z (up)".into(), pts(&p.com[2]))],
        },
        Panel {
            title: "Mass-centre horizontal position".into(),
            y_desc: "position (m)".into(),
            series: vec![
                ("x (forward)".into(), pts(&p.com[0])),
                ("y (left)".into(), pts(&p.com[1])),
            ],
        },
    ];
    vec![
        ("energy.svg", energy),
        ("momentum.svg", momentum),
        ("contacts.svg", contacts),
        ("joint_moments.svg", joints),
        ("mass_center.svg", com),
    ]
}
