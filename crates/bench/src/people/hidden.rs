//! Who the simulated people are: the candidate preferences of an instance, how a person is
//! drawn, and the sentences a person says a preference with.

use prefsched_model::{FeatureValue, Problem};
use prefsched_plan::SplitMix64;
use prefsched_prefs::{Preference, Selector, Template};

/// The feature words of a name ("low_stock" → "low stock").
fn words(name: &str) -> String {
    name.replace('_', " ")
}

/// Noun phrases for the tasks with `name = value`, most natural first; `bare` leaves "tasks"
/// out where it can (for "Do the red assembly before the blue assembly").
fn noun_phrases(name: &str, value: &FeatureValue, bare: bool) -> Vec<String> {
    let f = words(name);
    let tasks = if bare { "" } else { " tasks" };
    match value {
        FeatureValue::Str(v) => vec![
            format!("{v} {f}{tasks}"),
            format!("{v} {f} tasks"),
            format!("{f} {v} tasks"),
            format!("{v} tasks"),
        ],
        FeatureValue::Int(v) => vec![format!("{f} {v}{tasks}"), format!("{f} {v} tasks")],
        FeatureValue::Bool(true) => vec![format!("{f} tasks")],
        FeatureValue::Bool(false) => vec![
            format!("non-{} tasks", name.replace('_', "-")),
            format!("tasks without {f}"),
        ],
    }
}

fn feature_of(s: &Selector) -> Option<(&str, &FeatureValue)> {
    match s {
        Selector::Feature { name, value } => Some((name, value)),
        _ => None,
    }
}

fn dedup(v: Vec<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for s in v {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// The sentences a person tries, in order, to say `template` (templates × noun phrases).
pub(super) fn sentences(template: &Template) -> Vec<String> {
    let nps = |s: &Selector, bare: bool| {
        feature_of(s).map_or_else(Vec::new, |(n, v)| noun_phrases(n, v, bare))
    };
    let mut out = Vec::new();
    match template {
        Template::Early(s) => {
            for np in nps(s, false) {
                out.push(format!("Finish the {np} as early as possible"));
            }
            for np in nps(s, false) {
                out.push(format!("Do the {np} first"));
            }
        }
        Template::Late(s) => {
            for np in nps(s, false) {
                out.push(format!("Leave the {np} for as late as possible"));
            }
            for np in nps(s, false) {
                out.push(format!("Leave the {np} for later"));
            }
        }
        Template::Group(s) => {
            for np in nps(s, false) {
                out.push(format!("Do all the {np} in one go"));
            }
            for np in nps(s, false) {
                out.push(format!("Keep the {np} together"));
            }
        }
        Template::Precede { before, after } => {
            for (a, b) in nps(before, true).into_iter().zip(nps(after, true)) {
                out.push(format!("Do the {a} before the {b}"));
            }
            for (a, b) in nps(before, false).into_iter().zip(nps(after, false)) {
                out.push(format!("Finish the {a} before starting the {b}"));
            }
        }
        _ => {}
    }
    dedup(out)
}

/// Every preference a person may hold about `problem`: the latent directions
/// ([`prefsched_prefs::latent`]), with the feature values each one names.
pub(super) fn candidates(problem: &Problem) -> Vec<(Template, Vec<(String, FeatureValue)>)> {
    prefsched_prefs::latent::directions(problem)
        .into_iter()
        .map(|d| (d.template, d.named))
        .collect()
}

/// Draw one person: 2–3 preferences of weights 1–3, no feature value named twice.
pub(super) fn draw_person(
    cands: &[(Template, Vec<(String, FeatureValue)>)],
    rng: &mut SplitMix64,
) -> Vec<Preference> {
    let want = 2 + (rng.next_u64() % 2) as usize;
    let mut named: Vec<&(String, FeatureValue)> = Vec::new();
    let mut out = Vec::new();
    // A bounded number of draws: an instance with few values may not fit three.
    for _ in 0..1000 {
        if out.len() == want {
            break;
        }
        let (t, vals) = &cands[(rng.next_u64() % cands.len() as u64) as usize];
        if vals.iter().any(|v| named.contains(&v)) {
            continue;
        }
        named.extend(vals.iter());
        let weight = 1 + (rng.next_u64() % 3) as i64;
        out.push(Preference {
            template: t.clone(),
            weight,
            hard: false,
            origin: "hidden".into(),
        });
    }
    out
}

/// A seed per instance (FNV-1a of its name, mixed with the run's seed).
pub(super) fn instance_seed(seed: u64, name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h ^ seed.wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

#[cfg(test)]
mod tests {
    use super::*;
    use prefsched_prefs::{OfflineTranslator, Translator};

    /// Every candidate of the case study, a grid instance and the tiny instance can be said:
    /// some sentence translates to exactly it.
    #[test]
    fn every_candidate_has_a_sentence() {
        let grid = prefsched_testkit::instance("t50-low-s1");
        for problem in [
            prefsched_testkit::case_study(),
            grid,
            prefsched_testkit::tiny(),
        ] {
            let cands = candidates(&problem);
            assert!(!cands.is_empty());
            for (t, _) in &cands {
                let ok = sentences(t).iter().any(|s| {
                    OfflineTranslator.translate(&problem, s).is_ok_and(|tr| {
                        tr.preferences.len() == 1 && tr.preferences[0].template == *t
                    })
                });
                assert!(
                    ok,
                    "{}: nothing says {t:?}: {:?}",
                    problem.name,
                    sentences(t)
                );
            }
        }
    }

    /// People are drawn deterministically, 2–3 preferences of weight 1–3, no value twice.
    #[test]
    fn people_are_seeded() {
        let problem = prefsched_testkit::case_study();
        let cands = candidates(&problem);
        let draw = |seed| {
            let mut rng = SplitMix64(instance_seed(seed, "case-study"));
            (0..20)
                .map(|_| draw_person(&cands, &mut rng))
                .collect::<Vec<_>>()
        };
        let a = draw(1);
        assert_eq!(a, draw(1));
        assert_ne!(a, draw(2));
        for p in &a {
            assert!((2..=3).contains(&p.len()), "{p:?}");
            assert!(p.iter().all(|x| (1..=3).contains(&x.weight) && !x.hard));
        }
        assert!(a.iter().any(|p| p.len() == 3) && a.iter().any(|p| p.len() == 2));
    }
}
