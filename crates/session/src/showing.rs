//! Choosing the plans to show out of a given set, outside a session (`prefsched select`, the
//! Python package's `Problem.select`): the preferences compiled for the set's bound and
//! weighed over the plans themselves (no solver runs), each plan's cost, the selection and
//! what sets each chosen plan apart in words.

use prefsched_model::Problem;
use prefsched_plan::makespan;
use prefsched_prefs::{Preference, Preferences, Weighting};
use prefsched_select::{describe_plans, select, Cost, SelectConfig, Selection};

use crate::{plan_costs, SessionError};

/// What [`choose_to_show`] chose, with what it was measured by.
#[derive(Clone, Debug)]
pub struct Showing {
    /// The preferences compiled for the bound, scale-free weights measured over the plans.
    pub terms: Preferences,
    /// Each plan's cost (A·t + W·Σ c·λ).
    pub costs: Vec<Cost>,
    /// The chosen plans (indices into the plans given), each with its cluster.
    pub selection: Selection,
    /// Per chosen plan, what sets it apart from the other chosen ones, in words.
    pub descriptions: Vec<String>,
    /// How many preferences are weighed by the scales the plans' file states (the run they
    /// came from) rather than by the plans themselves.
    pub reused: usize,
}

/// The plans of `plans` (indices) that meet every hard preference of `preferences` compiled
/// for `bound`: only those may be shown (a plan that breaks a rule is no candidate, whatever
/// its cost). An error when none does.
pub fn admissible(
    problem: &Problem,
    plans: &[Vec<i64>],
    bound: i64,
    preferences: &[Preference],
) -> Result<Vec<usize>, SessionError> {
    if !preferences.iter().any(Preference::enforced) {
        return Ok((0..plans.len()).collect());
    }
    let terms = Preferences::compile(problem, preferences, bound)?;
    let ok: Vec<usize> = (0..plans.len())
        .filter(|&i| {
            prefsched_plan::ObjectiveTerms::violations(&terms, problem, &plans[i]).is_empty()
        })
        .collect();
    if ok.is_empty() {
        let rules: Vec<String> = preferences
            .iter()
            .filter(|p| p.enforced())
            .map(|p| format!("“{}”", p.origin))
            .collect();
        return Err(SessionError::BadInput(format!(
            "none of the {} plans given meets the hard preferences {}",
            plans.len(),
            rules.join(", ")
        )));
    }
    Ok(ok)
}

/// Choose `cfg.n` plans of `plans` to show. `bound` is the makespan bound of the run the
/// plans came from (the horizon of "as late as possible"). Scale-free weights are those the
/// run measured when `written` (the preference rows of the plans' file,
/// [`prefsched_model::PlanSet::preferences`]) states them for the same preference; the others
/// are measured over the plans given (the best value among them; 0 % on the shortest plan, the
/// first among equals), since no solver runs here. (The shortest of a run made *with* the
/// preference is no preference-free plan: measured over such plans alone, a plan can read
/// −550 %.)
#[allow(clippy::too_many_arguments, reason = "each is one input of the choice")]
pub fn choose_to_show(
    problem: &Problem,
    plans: &[Vec<i64>],
    bound: i64,
    preferences: &[Preference],
    weighting: Weighting,
    written: Option<&serde_json::Value>,
    a: i64,
    cfg: &SelectConfig,
) -> Result<Showing, SessionError> {
    let terms = Preferences::compile(problem, preferences, bound)?;
    let (terms, reused) = match weighting {
        Weighting::Raw => (terms, 0),
        Weighting::ScaleFree => {
            let shortest = (0..plans.len())
                .min_by_key(|&i| (makespan(problem, &plans[i]), i))
                .unwrap_or(0);
            let scales = prefsched_prefs::scale::over_plans(&terms, plans, shortest);
            let terms = terms.with_scales(scales);
            match written {
                Some(rows) => {
                    let echoes = prefsched_prefs::report::echo_lines(problem, preferences);
                    prefsched_prefs::report::reuse_scales(terms, &echoes, rows)
                }
                None => (terms, 0),
            }
        }
    };
    let costs = plan_costs(problem, plans, a, &terms, bound);
    let selection = select(problem, plans, &costs, cfg)?;
    let shown: Vec<usize> = selection.chosen.iter().map(|c| c.plan).collect();
    let descriptions = describe_plans(problem, plans, &shown, &cfg.embed.features, 2)?;
    Ok(Showing {
        terms,
        costs,
        selection,
        descriptions,
        reused,
    })
}
