//! The trade-offs on show: for each preference said, the shown plan that keeps it at
//! [`KEPT`] or more with the most for the others (the plan a round's kept target aims at,
//! `crate::aim`), else the shown plan that meets it best. The demo, the terminal session and
//! the web UI show them in the words of [`TradeOff::words`]; one rule and one wording for all.

use prefsched_prefs::whatif::{is_kept, KEPT};

use crate::Round;

/// One preference's trade-off among the shown plans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TradeOff {
    /// The preference (index into the round's preferences).
    pub preference: usize,
    /// The shown plan (index into the round's shown plans).
    pub shown: usize,
    /// Whether that plan keeps the preference at [`KEPT`] or more (else it only meets it
    /// best of the shown plans).
    pub kept: bool,
}

/// The trade-offs of shown plans with satisfactions `sat[plan][preference]` (`None`: no
/// scale, e.g. a hard preference), only with two or more scaled preferences: for each scaled
/// preference k, the plan with satisfaction ≥ [`KEPT`] for k and the largest sum for the
/// others, else the plan with the largest satisfaction for k; ties to the lower plan.
pub fn trade_offs(sat: &[Vec<Option<f64>>]) -> Vec<TradeOff> {
    let np = sat.iter().map(Vec::len).max().unwrap_or(0);
    let at = |j: usize, k: usize| sat[j].get(k).copied().flatten();
    let scaled: Vec<usize> = (0..np)
        .filter(|&k| (0..sat.len()).any(|j| at(j, k).is_some()))
        .collect();
    if scaled.len() < 2 {
        return Vec::new();
    }
    // The first plan with the largest key (ties to the lower plan).
    let first_max = |plans: Vec<usize>, key: &dyn Fn(usize) -> f64| {
        plans
            .into_iter()
            .fold(None, |best: Option<usize>, j| match best {
                Some(b) if key(b) >= key(j) => Some(b),
                _ => Some(j),
            })
    };
    let mut out = Vec::new();
    for &k in &scaled {
        let others = |j: usize| -> f64 {
            scaled
                .iter()
                .filter(|&&m| m != k)
                .filter_map(|&m| at(j, m))
                .sum()
        };
        let keeping: Vec<usize> = (0..sat.len())
            .filter(|&j| at(j, k).is_some_and(is_kept))
            .collect();
        let (shown, kept) = match first_max(keeping, &others) {
            Some(j) => (j, true),
            None => {
                let meeting: Vec<usize> = (0..sat.len()).filter(|&j| at(j, k).is_some()).collect();
                let best = |j: usize| at(j, k).unwrap_or(f64::NEG_INFINITY);
                match first_max(meeting, &best) {
                    Some(j) => (j, false),
                    None => continue,
                }
            }
        };
        out.push(TradeOff {
            preference: k,
            shown,
            kept,
        });
    }
    out
}

/// When the plan of every trade-off keeps every scaled preference at [`KEPT`] or more, there
/// is nothing to trade: one line instead of one per preference that each names a plan meeting
/// all of them. That plan (the one of them with the largest sum, ties to the lower), else
/// `None`.
pub fn all_kept(sat: &[Vec<Option<f64>>], offs: &[TradeOff]) -> Option<usize> {
    let keeps_all = |j: usize| {
        sat.get(j)
            .is_some_and(|row| row.iter().flatten().all(|&x| is_kept(x)))
    };
    if offs.is_empty() || !offs.iter().all(|t| keeps_all(t.shown)) {
        return None;
    }
    let sum = |j: usize| -> f64 { sat[j].iter().flatten().sum() };
    offs.iter()
        .map(|t| t.shown)
        .fold(None, |best: Option<usize>, j| match best {
            Some(b) if sum(b) > sum(j) || (sum(b) == sum(j) && b < j) => Some(b),
            _ => Some(j),
        })
}

impl Round {
    /// The shown plans' satisfactions, `[shown][preference]`.
    fn shown_satisfaction(&self) -> Vec<Vec<Option<f64>>> {
        self.shown.iter().map(|s| s.satisfaction.clone()).collect()
    }

    /// The trade-offs on show ([`trade_offs`] of the shown plans' satisfactions).
    pub fn trade_offs(&self) -> Vec<TradeOff> {
        trade_offs(&self.shown_satisfaction())
    }

    /// The trade-offs on show in words, each preference named by `label`: one line per
    /// preference ([`TradeOff::words`]), or one line when a shown plan keeps them all
    /// ([`all_kept`]): "#1 keeps every preference at 80 % or more: P1 100 %, P2 93 %".
    pub fn trade_off_words(&self, label: &dyn Fn(usize) -> String) -> Vec<TradeOffLine> {
        let sat = self.shown_satisfaction();
        let offs = trade_offs(&sat);
        if let Some(j) = all_kept(&sat, &offs) {
            return vec![TradeOffLine {
                preference: None,
                shown: j,
                words: format!(
                    "#{} keeps every preference at {:.0} % or more: {}",
                    j + 1,
                    KEPT * 100.0,
                    self.satisfaction_words(j, label)
                ),
            }];
        }
        offs.into_iter()
            .map(|t| TradeOffLine {
                preference: Some(t.preference),
                shown: t.shown,
                words: t.words(self, label),
            })
            .collect()
    }

    /// "P1 83 %, P2 68 %": every scaled preference's satisfaction on shown plan `shown`, each
    /// preference named by `label`.
    pub fn satisfaction_words(&self, shown: usize, label: &dyn Fn(usize) -> String) -> String {
        let sat = self
            .shown
            .get(shown)
            .map_or(&[][..], |s| s.satisfaction.as_slice());
        sat.iter()
            .enumerate()
            .filter_map(|(k, x)| {
                x.map(|y| format!("{} {}", label(k), prefsched_prefs::report::percent(y)))
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// One line of [`Round::trade_off_words`].
#[derive(Clone, Debug, PartialEq)]
pub struct TradeOffLine {
    /// The preference it is about (`None`: every one, kept by one plan).
    pub preference: Option<usize>,
    /// The shown plan it names (index into the round's shown plans).
    pub shown: usize,
    /// The line.
    pub words: String,
}

impl TradeOff {
    /// "keeps it at 80 % or more with the most for the others" or "meets it best".
    pub fn lead(&self) -> String {
        if self.kept {
            format!(
                "keeps it at {:.0} % or more with the most for the others",
                KEPT * 100.0
            )
        } else {
            "meets it best".to_string()
        }
    }

    /// The trade-off in words, each preference named by `label` (its index in the round's
    /// preferences): "for P1, #3 keeps it at 80 % or more with the most for the others: P1
    /// 83 %, P2 68 %" — the plan's number as shown (from 1) and the satisfaction of every
    /// scaled preference on it, so the person checks it on the plan's bars.
    pub fn words(&self, round: &Round, label: &dyn Fn(usize) -> String) -> String {
        format!(
            "for {}, #{} {}: {}",
            label(self.preference),
            self.shown + 1,
            self.lead(),
            round.satisfaction_words(self.shown, label)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_when_a_shown_plan_keeps_every_preference() {
        let s = |v: &[f64]| v.iter().map(|&x| Some(x)).collect::<Vec<_>>();
        // Plans 1 and 2 keep both; P0's line names plan 2 (more for P1), P1's plan 1 (more
        // for P0): nothing to trade, plan 2 has the larger sum.
        let sat = vec![s(&[1.0, 0.1]), s(&[0.95, 0.8]), s(&[0.8, 1.0])];
        let offs = trade_offs(&sat);
        assert_eq!(offs.len(), 2);
        assert_eq!(all_kept(&sat, &offs), Some(2));
        // When one line's plan misses a preference, every line is said.
        let sat = vec![s(&[1.0, 0.1]), s(&[0.7, 0.9]), s(&[0.9, 0.5])];
        let offs = trade_offs(&sat);
        assert_eq!(all_kept(&sat, &offs), None);
        // A hard preference (no satisfaction) does not count.
        let sat = vec![
            vec![Some(0.9), None, Some(0.85)],
            vec![Some(0.1), None, Some(1.0)],
        ];
        let offs = trade_offs(&sat);
        assert_eq!(all_kept(&sat, &offs), Some(0));
    }

    #[test]
    fn kept_plans_first_then_the_best_meeting_one() {
        let s = |v: &[f64]| v.iter().map(|&x| Some(x)).collect::<Vec<_>>();
        // P0 is kept by plans 0 and 2 (plan 2 has more for P1); P1 is kept by none: plan 1
        // meets it best.
        let sat = vec![
            s(&[0.9, 0.1]),
            s(&[0.2, 0.7]),
            s(&[0.8, 0.3]),
            s(&[0.5, 0.7]),
        ];
        let t = trade_offs(&sat);
        assert_eq!(
            t,
            vec![
                TradeOff {
                    preference: 0,
                    shown: 2,
                    kept: true
                },
                TradeOff {
                    preference: 1,
                    shown: 1,
                    kept: false
                },
            ]
        );
        assert!(t[0].lead().starts_with("keeps it at 80 %"));
        assert_eq!(t[1].lead(), "meets it best");
        // Exactly at 80 % keeps it.
        assert!(trade_offs(&[s(&[0.8, 0.0]), s(&[0.0, 0.8])])
            .iter()
            .all(|t| t.kept));
        // One scaled preference (the other hard, no satisfaction): nothing to trade.
        assert!(trade_offs(&[vec![Some(0.9), None], vec![Some(0.1), None]]).is_empty());
        assert!(trade_offs(&[]).is_empty());
    }
}
