//! What the person should know before a sentence's preferences are added: a preference
//! that repeats one in force, one that pulls the opposite way, a deadline no plan can keep.

use prefsched_model::Problem;
use prefsched_prefs::{Preference, Template};

use crate::records::Pending;
use crate::Session;

impl Session {
    /// What the person should know before adding `pending`: each of its preferences that says
    /// again what one in force says (it would count twice), or pulls the opposite way from one
    /// in force or from another of the same sentence (they are weighed against each other,
    /// and neither can be met fully), or is a deadline that a task of its set cannot keep in
    /// any plan. Plain sentences, for every front end.
    pub fn notes(&self, pending: &Pending) -> Vec<String> {
        use prefsched_prefs::relation::{relation, Relation};
        let problem = &self.problem;
        let mut out = Vec::new();
        let finishes = prefsched_model::earliest_finishes(problem);
        for (k, it) in pending.items.iter().enumerate() {
            if let Some(n) = unkeepable_deadline(problem, &it.preference, &finishes) {
                out.push(n);
            }
            for e in self.active() {
                match relation(problem, &it.preference, &e.preference) {
                    Some(Relation::Same) => out.push(format!(
                        "Note: “{}” is in force already; adding it again counts it twice \
                         (to make it count more, edit its weight instead).",
                        e.echo
                    )),
                    Some(Relation::Opposite) => out.push(format!(
                        "Note: this pulls the opposite way from “{}”, which is in force: {}",
                        e.echo,
                        opposite_consequence(&it.preference, &e.preference)
                    )),
                    None => {}
                }
            }
            for other in &pending.items[..k] {
                if relation(problem, &it.preference, &other.preference) == Some(Relation::Opposite)
                {
                    out.push(format!(
                        "Note: this sentence asks for opposite things, “{}” and “{}”: {}",
                        other.echo,
                        it.echo,
                        opposite_consequence(&it.preference, &other.preference)
                    ));
                }
            }
        }
        out
    }
}

/// A deadline that no plan can keep, in words: the task of its set that cannot end by then
/// (`finishes`: [`prefsched_model::earliest_finishes`]) and what follows. `None` when it can.
fn unkeepable_deadline(problem: &Problem, p: &Preference, finishes: &[i64]) -> Option<String> {
    let Template::Deadline { tasks, time } = &p.template else {
        return None;
    };
    // The task that ends latest at the earliest (the first such in the instance's order).
    let latest = tasks
        .resolve(problem)
        .ok()?
        .into_iter()
        .filter(|&i| finishes[i] > *time)
        .max_by_key(|&i| (finishes[i], std::cmp::Reverse(i)))?;
    let (late, earliest) = (&problem.tasks[latest].id, finishes[latest]);
    let consequence = if p.enforced() {
        "as a rule no plan can meet it and the next round will fail: give a later time, or \
         make it weighed"
    } else {
        "every plan misses it; they keep it as well as they can"
    };
    Some(format!(
        "Note: no plan can end every one of these tasks by {time}: {late} cannot end before \
         {earliest} (with the tasks it waits for); {consequence}."
    ))
}

/// What follows from two preferences that pull opposite ways: two rules cannot both hold (no
/// plan meets them: the next round fails with the conflict), a rule wins over a weighed
/// preference, and two weighed ones are traded against each other.
fn opposite_consequence(a: &Preference, b: &Preference) -> &'static str {
    match (a.enforced(), b.enforced()) {
        (true, true) => {
            "both are rules, so no plan can meet them both and the next round will fail; make \
             one of them weighed (or drop it)."
        }
        (true, false) | (false, true) => {
            "the rule holds in every plan, so the weighed one can only be met as far as the rule \
             allows."
        }
        (false, false) => "the two are weighed against each other and neither can be met fully.",
    }
}
