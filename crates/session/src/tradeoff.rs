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

impl Round {
    /// The trade-offs on show ([`trade_offs`] of the shown plans' satisfactions).
    pub fn trade_offs(&self) -> Vec<TradeOff> {
        let sat: Vec<Vec<Option<f64>>> =
            self.shown.iter().map(|s| s.satisfaction.clone()).collect();
        trade_offs(&sat)
    }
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
        let sat = round
            .shown
            .get(self.shown)
            .map_or(&[][..], |s| s.satisfaction.as_slice());
        let all: Vec<String> = sat
            .iter()
            .enumerate()
            .filter_map(|(k, x)| x.map(|y| format!("{} {:.0} %", label(k), y * 100.0)))
            .collect();
        format!(
            "for {}, #{} {}: {}",
            label(self.preference),
            self.shown + 1,
            self.lead(),
            all.join(", ")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
