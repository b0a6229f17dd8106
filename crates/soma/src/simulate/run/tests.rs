//! Tests of the run loop: the samples of every integrator, interrupted runs.

use super::*;
use crate::io::scenario::BUILTIN_SCENARIOS;
use crate::simulate::Memory;
use crate::simulate::Sample;
use std::sync::atomic::Ordering;

/// Memory that asks for the speed rates or not.
struct Asking(Memory, bool);

impl Recorder for Asking {
    type Error = std::convert::Infallible;
    fn record(&mut self, s: &Sample) -> Result<(), Self::Error> {
        if self.1 {
            assert_eq!(s.ydot.len(), s.y.len());
        }
        self.0.record(s)
    }
    fn needs_rates(&self) -> bool {
        self.1
    }
}

#[test]
fn samples_without_rates_are_those_of_the_explicit_evaluation() {
    // Every built-in scenario (short), with every integrator: the samples of a recorder
    // that needs no rates equal, bit for bit, those taken after a full evaluation (with
    // the implicit steps and nothing driven, they are read off the next step's
    // evaluation).
    let methods = [
        None,
        Some(Method::Rk4 { step: 1e-4 }),
        Some(Method::SemiImplicitEuler { step: 1e-3 }),
        Some(Method::Dopri5(Tolerances {
            rtol: 1e-6,
            atol: 1e-8,
            max_step: 1e-2,
            min_step: 1e-12,
        })),
    ];
    let mut observed = 0;
    for b in BUILTIN_SCENARIOS {
        let (sc, y0) = crate::test_util::builtin_scenario(b.name);
        for method in methods {
            let settings = RunSettings {
                duration: sc.settings.duration.min(0.3),
                output_rate: 100.0,
                method: method.unwrap_or(sc.settings.method),
                ..sc.settings
            };
            let go = |rates: bool| {
                let mut rec = Asking(Memory::default(), rates);
                let outcome = run(
                    &sc.model,
                    &sc.setup,
                    &sc.initial.configuration,
                    &y0,
                    &settings,
                    &mut rec,
                    &AtomicBool::new(false),
                    &mut |_| {},
                )
                .unwrap();
                (outcome, rec.0)
            };
            let (full, cheap) = (go(true), go(false));
            assert!(cheap.1.t.len() > 10, "{}", b.name);
            assert_eq!(full, cheap, "{} {method:?}", b.name);
            if sc.setup.drivers.is_empty() {
                observed += 1;
            }
        }
    }
    assert!(observed >= 6, "{observed}");
}

#[test]
fn an_interrupted_implicit_run_keeps_every_sample_up_to_its_stop() {
    // The samples of the implicit steps are recorded from the next step's evaluation (a
    // stop seen while one is pending records it by an explicit evaluation first): the
    // interrupted run's samples are those of the uninterrupted run up to the time it
    // names.
    let (sc, y0) = crate::test_util::builtin_scenario("fall");
    for method in [sc.settings.method, Method::SemiImplicitEuler { step: 1e-3 }] {
        let settings = RunSettings {
            duration: 0.3,
            method,
            ..sc.settings
        };
        let go = |stop_at: f64| {
            let mut rec = Memory::default();
            let stop = AtomicBool::new(false);
            let outcome = run(
                &sc.model,
                &sc.setup,
                &sc.initial.configuration,
                &y0,
                &settings,
                &mut rec,
                &stop,
                &mut |t| {
                    if t >= stop_at {
                        stop.store(true, Ordering::Relaxed);
                    }
                },
            )
            .unwrap();
            (outcome, rec)
        };
        let (_, full) = go(f64::INFINITY);
        let (outcome, part) = go(0.1);
        let Outcome::Interrupted { at } = outcome else {
            panic!("{outcome:?}")
        };
        assert_eq!(part.t.last(), Some(&at), "{method:?}");
        assert!((0.1..=0.11).contains(&at), "{method:?}: stopped at {at}");
        let k = part.t.len();
        assert_eq!(part.t[..], full.t[..k]);
        assert_eq!(part.q[..], full.q[..k]);
        assert_eq!(part.energy[..], full.energy[..k]);
    }
}
