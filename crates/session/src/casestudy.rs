//! The paper's case study, bundled: the instance, its latent preferences P1–P3 and the
//! sentences that state them.

use prefsched_model::{parse_problem, FeatureValue, Problem};
use prefsched_prefs::{Preference, Selector, Template};

/// The case-study instance (`data/case-study.json` at the workspace root: 4 robots, 1 human,
/// 44 tasks), bundled so that the demo and the web UI work anywhere. The tests read the same
/// file, so there is one copy.
pub const CASE_STUDY_JSON: &str = include_str!("../../../data/case-study.json");

/// The sentences of the case study's story: P1 and P2 (said together before round 1), then P3
/// (before round 2).
pub const CASE_STUDY_SENTENCES: [&str; 3] = [
    "Finish the red assembly as early as possible",
    "Leave the low-stock parts for as late as possible, a delivery is coming",
    "Let me do all my inspections in one go",
];

/// The bundled case study as a problem.
pub fn case_study() -> Problem {
    // A test checks that the bundled file is valid and its sentences state P1–P3.
    parse_problem(CASE_STUDY_JSON, "case-study.json").expect("the bundled case study is valid")
}

/// The case study's latent preferences: P1 assembly red as early as possible, P2 low-stock
/// tasks as late as possible, P3 inspections grouped (weight 1, soft).
pub fn case_study_latent() -> Vec<Preference> {
    let feature = |name: &str, value: FeatureValue| Selector::Feature {
        name: name.into(),
        value,
    };
    let pref = |template, origin: &str| Preference {
        template,
        weight: 1,
        hard: false,
        origin: origin.into(),
    };
    vec![
        pref(
            Template::Early(feature("assembly", FeatureValue::Str("red".into()))),
            "P1 red early",
        ),
        pref(
            Template::Late(feature("low_stock", FeatureValue::Bool(true))),
            "P2 low-stock late",
        ),
        pref(
            Template::Group(feature("inspection", FeatureValue::Bool(true))),
            "P3 inspections grouped",
        ),
    ]
}
