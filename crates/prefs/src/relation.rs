//! How two preferences relate, to tell the person before they add one: the same thing said
//! again (it would count twice), or the opposite of one in force (the two are weighed against
//! each other and neither is met).

use prefsched_model::Problem;

use crate::{probe_key, Preference, Selector, Template};

/// What a new preference is to one already there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relation {
    /// The same kind, parameters and tasks (wording, weight and hardness aside).
    Same,
    /// The opposite pull on the same tasks: early against late, or one order against its
    /// reverse.
    Opposite,
}

/// How `new` relates to `old` in `problem`, if it does in one of the ways of [`Relation`].
/// Tasks are compared as the sets the selectors pick, so "the inspections" and "the human's
/// inspections" are the same tasks where only the human inspects.
pub fn relation(problem: &Problem, new: &Preference, old: &Preference) -> Option<Relation> {
    if probe_key(problem, new) == probe_key(problem, old) {
        return Some(Relation::Same);
    }
    let set = |s: &Selector| s.resolve(problem).ok();
    let same = |a: &Selector, b: &Selector| set(a).is_some() && set(a) == set(b);
    match (&new.template, &old.template) {
        (Template::Early(a), Template::Late(b)) | (Template::Late(a), Template::Early(b))
            if same(a, b) =>
        {
            Some(Relation::Opposite)
        }
        (
            Template::Precede {
                before: a1,
                after: b1,
            },
            Template::Precede {
                before: a2,
                after: b2,
            },
        ) if same(a1, b2) && same(b1, a2) => Some(Relation::Opposite),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prefsched_model::FeatureValue;

    fn pref(template: Template) -> Preference {
        Preference {
            template,
            weight: 1,
            hard: false,
            origin: String::new(),
        }
    }

    fn color(c: &str) -> Selector {
        Selector::Feature {
            name: "assembly".into(),
            value: FeatureValue::Str(c.into()),
        }
    }

    #[test]
    fn the_same_said_again_and_opposite_pulls_are_told_apart() {
        let p = prefsched_testkit::case_study();
        let early = pref(Template::Early(color("red")));
        let heavier = Preference {
            weight: 3,
            origin: "red first!".into(),
            ..early.clone()
        };
        assert_eq!(relation(&p, &heavier, &early), Some(Relation::Same));
        let late = pref(Template::Late(color("red")));
        assert_eq!(relation(&p, &late, &early), Some(Relation::Opposite));
        assert_eq!(relation(&p, &early, &late), Some(Relation::Opposite));
        let order = |a: &str, b: &str| {
            pref(Template::Precede {
                before: color(a),
                after: color(b),
            })
        };
        assert_eq!(
            relation(&p, &order("red", "blue"), &order("blue", "red")),
            Some(Relation::Opposite)
        );
        // Other tasks, or pulls that can both hold: no relation.
        assert_eq!(
            relation(&p, &pref(Template::Late(color("blue"))), &early),
            None
        );
        assert_eq!(
            relation(&p, &order("red", "blue"), &order("red", "green")),
            None
        );
        assert_eq!(
            relation(&p, &pref(Template::Group(color("red"))), &early),
            None
        );
    }
}
