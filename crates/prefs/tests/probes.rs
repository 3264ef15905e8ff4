//! Reused probe results: a value from an earlier probe is taken as it is; a value from a short
//! aimed solve (`ScaleSource::Aimed`) is only an upper bound, so a probe still runs and the
//! lower of the two counts — as a probe's result, reused by the next compile without a solve.

use std::sync::atomic::{AtomicUsize, Ordering};

use prefsched_cp::{Backend, Capabilities, CpError, Model, SolveParams, SolveResult};
use prefsched_model::FeatureValue;
use prefsched_plan::{probe_params, solve_baseline, CompileTerms};
use prefsched_prefs::{probe_key, Preference, Probed, ScaleSource, Selector, Template, Uncompiled};
use prefsched_testkit::{case_study, cpsat};

fn red_early() -> Preference {
    Preference {
        template: Template::Early(Selector::Feature {
            name: "assembly".into(),
            value: FeatureValue::Str("red".into()),
        }),
        weight: 1,
        hard: false,
        origin: "red early".into(),
    }
}

/// A backend that counts its solves.
struct Counting<'a> {
    inner: &'a dyn Backend,
    solves: AtomicUsize,
}

impl Backend for Counting<'_> {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn capabilities(&self) -> Capabilities {
        self.inner.capabilities()
    }
    fn solve(&self, model: &Model, params: &SolveParams) -> Result<SolveResult, CpError> {
        self.solves.fetch_add(1, Ordering::SeqCst);
        self.inner.solve(model, params)
    }
}

#[test]
fn an_aimed_value_is_an_upper_bound_and_a_probe_value_is_kept() {
    let problem = case_study();
    let backend = cpsat();
    let params = SolveParams {
        workers: 1,
        deterministic_limit: Some(0.5),
        ..SolveParams::default()
    };
    let baseline = solve_baseline(&problem, &backend, 1.2, &params).unwrap();
    let probe = probe_params(&params);
    let ctx = baseline.context(&backend, &probe);
    let prefs = [red_early()];
    let scale_with = |known: &[Probed]| {
        Uncompiled::new(&prefs)
            .known(known)
            .compile(&problem, &ctx)
            .unwrap()
            .scales[0]
            .unwrap()
    };
    let probed = scale_with(&[]);
    assert!(probed.best < probed.baseline, "{probed:?}");
    let known = |best: i64, source: ScaleSource| Probed {
        key: probe_key(&problem, &prefs[0]),
        bound: baseline.bound.bound,
        best,
        source,
    };
    // Worse than a probe finds: an aimed value is replaced by the probe's.
    let worse = probed.best + 10;
    let s = scale_with(&[known(worse, ScaleSource::Aimed)]);
    assert_eq!((s.best, s.source), (probed.best, probed.source));
    // The same value from a probe is trusted as it is (no solve).
    let s = scale_with(&[known(worse, ScaleSource::Probe)]);
    assert_eq!((s.best, s.source), (worse, ScaleSource::Probe));
    // Better than the probe finds: the aimed value counts, now as the probe's result.
    let better = probed.best - 1;
    let s = scale_with(&[known(better, ScaleSource::Aimed)]);
    assert_eq!((s.best, s.source), (better, ScaleSource::Probe));
    // What that compile found is reused by the next one without probing again (a round
    // compiles the said preferences once per aimed solve).
    let counting = Counting {
        inner: &backend,
        solves: AtomicUsize::new(0),
    };
    let ctx = baseline.context(&counting, &probe);
    let first = Uncompiled::new(&prefs)
        .known(&[known(better, ScaleSource::Aimed)])
        .compile(&problem, &ctx)
        .unwrap();
    assert_eq!(counting.solves.load(Ordering::SeqCst), 1, "the probe");
    let again = Uncompiled::new(&prefs)
        .known(&first.probed(&problem))
        .compile(&problem, &ctx)
        .unwrap();
    assert_eq!(counting.solves.load(Ordering::SeqCst), 1, "no second probe");
    assert_eq!(again.scales, first.scales);
}
