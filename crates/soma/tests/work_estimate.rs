//! The engine's work estimate ([`soma::simulate::estimate_work`]) against the results folder a
//! run writes: the rows and numbers per row are those of the files, the bytes within 15%.

use soma::results::{row_size, OutputFolder, RunInfo, RunStatus};
use soma::simulate::{estimate_work, load_scenario, run, RunSettings};
use soma::view::ResultPlots;
use std::sync::atomic::AtomicBool;

#[test]
fn the_size_estimate_follows_the_files_written() {
    // A real short run of every built-in scenario: the streamed files' size is within
    // 15% of the estimate, and the rows are those estimated.
    for name in ["fall", "drop", "lift"] {
        let sc = load_scenario(name).unwrap();
        let y0 = sc
            .initial
            .speeds
            .clone()
            .unwrap_or_else(|| vec![0.0; sc.initial.q.len()]);
        let settings = RunSettings {
            duration: 0.2,
            ..sc.settings
        };
        let row = row_size(&sc.model, sc.setup.contacts.len(), None);
        let e = estimate_work(&settings, row);
        let dir =
            std::env::temp_dir().join(format!("soma-work-estimate-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut out = OutputFolder::create(&dir, &sc.model, &RunInfo::default()).unwrap();
        run(
            &sc.model,
            &sc.setup,
            &sc.initial.configuration,
            &y0,
            &settings,
            &mut out,
            &AtomicBool::new(false),
            &mut |_| {},
        )
        .unwrap();
        let s = out.finish(RunStatus::Completed, &ResultPlots).unwrap();
        assert_eq!(s.samples as f64, e.rows, "{name}");
        let mut bytes = 0u64;
        let mut numbers = 0usize;
        for file in [
            "trajectory.csv",
            "trajectory.mot",
            "joint_moments.csv",
            "contacts.csv",
            "energy.csv",
            "momentum.csv",
        ] {
            let text = std::fs::read_to_string(dir.join(file)).unwrap();
            let last = text.lines().last().unwrap();
            numbers += last.split([',', '\t']).count();
            bytes += text.len() as u64;
        }
        assert_eq!(numbers, e.numbers_per_row, "{name}");
        let ratio = bytes as f64 / e.bytes;
        assert!(
            (0.85..1.15).contains(&ratio),
            "{name}: {bytes} bytes, {ratio}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
