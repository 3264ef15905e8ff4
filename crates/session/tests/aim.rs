//! Aimed solves: a round holds, and shows, a plan near the best for each simple preference
//! the person has not said yet, while keeping what they said; the aimed directions are
//! stored with the round and old settings read as "no aimed solves".

use prefsched_model::check;
use prefsched_plan::Limit;
use prefsched_prefs::whatif::is_kept;
use prefsched_prefs::{latent, OfflineTranslator, Preferences};
use prefsched_session::{Round, Settings, Store};
use prefsched_testkit::{case_study, cpsat};

fn settings() -> Settings {
    Settings {
        k: 1,
        round_limit: Limit::Deterministic(0.05),
        seed_limit: Limit::Deterministic(0.5),
        ..Settings::default()
    }
}

/// Mean over the aimed latent directions of the shown plans' capture relative to the round's
/// own best plan for each: (b − min shown λ)/(b − min over Π_all λ), b the direction's value on
/// the baseline (the stored best alone is at most the pool's best).
fn shown_capture(problem: &prefsched_model::Problem, round: &Round) -> f64 {
    let mut caps = Vec::new();
    for d in latent::directions(problem) {
        let p = d.preference(1);
        let key = prefsched_prefs::probe_key(problem, &p);
        let Some(a) = round.aimed.iter().find(|a| a.key == key) else {
            continue;
        };
        let c = Preferences::compile(problem, std::slice::from_ref(&p), round.bound).unwrap();
        let v = |s: &Vec<i64>| c.values(s)[0];
        let pool = round.plans.iter().map(v).min().unwrap();
        let shown = round
            .shown
            .iter()
            .map(|s| v(&round.plans[s.plan]))
            .min()
            .unwrap();
        // The baseline is the first plan of Π_all (the seed solve's, without preferences).
        let b = v(&round.plans[0]).max(pool);
        assert!(
            a.best <= pool,
            "{key}: best alone {} above the pool's {pool}",
            a.best
        );
        if b > pool {
            caps.push((b - shown) as f64 / (b - pool) as f64);
        }
    }
    assert!(!caps.is_empty());
    caps.iter().sum::<f64>() / caps.len() as f64
}

#[test]
fn a_round_aims_at_every_latent_direction_and_shows_what_it_found() {
    let problem = case_study();
    let backend = cpsat();
    let store = Store::in_memory().unwrap();
    let mut s = store.create(&problem, settings(), "aim").unwrap();
    let round = s.run_round(&backend, None, &mut |_| {}).unwrap().clone();
    let directions = latent::directions(&problem);
    assert_eq!(round.aimed.len(), directions.len(), "{:?}", round.aimed);
    for a in &round.aimed {
        let plan = &round.plans[a.plan];
        let schedule = prefsched_model::Schedule::from_starts(&problem, plan);
        assert!(check(&problem, &schedule, Some(round.bound)).is_empty());
    }
    assert!(round.found_in.contains(&(round.settings.k + 1)));
    let with = shown_capture(&problem, &round);
    assert!(with >= 0.9, "shown capture {with}");

    // Without aimed solves (the paper's method) the round has none.
    let mut off = store
        .create(
            &problem,
            Settings {
                aim: 0,
                ..settings()
            },
            "no aim",
        )
        .unwrap();
    let plain = off.run_round(&backend, None, &mut |_| {}).unwrap().clone();
    assert!(plain.aimed.is_empty());
    assert!(!plain.found_in.contains(&(plain.settings.k + 1)));

    // Stored and loaded, the round keeps its aimed directions, and the next round reuses
    // their best values instead of solving them alone again.
    let id = s.id();
    let loaded = store.load(id).unwrap();
    assert_eq!(loaded.rounds()[0].aimed, round.aimed);
    let carry = loaded.carry();
    for a in &round.aimed {
        assert!(carry
            .probed
            .iter()
            .any(|p| p.key == a.key && p.best == a.best));
    }
}

#[test]
fn with_preferences_said_the_aimed_plans_keep_them() {
    let problem = case_study();
    let backend = cpsat();
    let store = Store::in_memory().unwrap();
    let mut s = store.create(&problem, settings(), "aim").unwrap();
    let first = s.run_round(&backend, None, &mut |_| {}).unwrap().clone();
    for text in [
        "Finish the red assembly as early as possible",
        "Let me do all my inspections in one go",
    ] {
        let p = s.say(text, &OfflineTranslator, "offline").unwrap();
        s.confirm(p.utterance, None, None).unwrap();
    }
    let round = s.run_round(&backend, None, &mut |_| {}).unwrap().clone();
    let compiled = round.compiled(&problem).unwrap();
    // Two soft preferences said: each is also kept at 80 % or more with the most for the
    // other (no key; in the order said), and the directions said are not aimed at again.
    let kept: Vec<_> = round.aimed.iter().filter(|a| a.key.is_empty()).collect();
    assert_eq!(kept.len(), 2, "{:?}", round.aimed);
    for (k, a) in kept.iter().enumerate() {
        assert!(a.direction.contains("kept at 80 %"), "{}", a.direction);
        let sat = compiled.satisfaction(&round.plans[a.plan])[k].expect("scaled");
        assert!(is_kept(sat), "{}: {sat}", a.direction);
    }
    let said: Vec<String> = round
        .preferences
        .iter()
        .map(|p| prefsched_prefs::probe_key(&problem, &p.preference))
        .collect();
    assert!(round.aimed.iter().all(|a| !said.contains(&a.key)));
    // Said in other words is said: only the human inspects, so "my inspections" (the human's)
    // is the latent direction "inspections grouped", and neither it nor "red early" is aimed
    // at again — every other direction is.
    let latent_aimed = round.aimed.iter().filter(|a| !a.key.is_empty()).count();
    assert_eq!(latent_aimed, latent::directions(&problem).len() - 2);
    // Every aimed plan keeps what was said better than the preference-free baseline does:
    // its scale-free cost for the stated ones stays below their total weight (2).
    for a in &round.aimed {
        let cost = compiled.scale_free_cost(&round.plans[a.plan]);
        assert!(cost < 2.0, "{}: stated cost {cost}", a.direction);
    }
    // The first round's aimed plans were this round's warm-start candidates (its carry),
    // stored with it so that a replay starts from the same.
    let lent: Vec<Vec<i64>> = first
        .aimed
        .iter()
        .map(|a| first.plans[a.plan].clone())
        .collect();
    assert!(!lent.is_empty());
    assert_eq!(round.carry.aimed, lent);
    assert_eq!(store.load(s.id()).unwrap().rounds()[1].carry.aimed, lent);
}

#[test]
fn settings_stored_before_aimed_solves_read_as_none() {
    let mut v = Settings::default().to_json();
    let back = Settings::from_json(&v).unwrap();
    assert_eq!(back, Settings::default());
    v.as_object_mut().unwrap().remove("aim");
    assert_eq!(Settings::from_json(&v).unwrap().aim, 0);
    assert!(Settings {
        aim: 10_001,
        ..Settings::default()
    }
    .validate(&case_study())
    .is_err());
}
