//! How the terminal session shows things: a plan's cells and satisfactions in words, and the
//! progress bar of a round.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};
use prefsched_session::{Round, RoundEvent};

/// A shown plan's cell for preference `k`: its satisfaction, "met"/"MISSED" for a hard one,
/// λ under raw weighting.
pub(super) fn cell(r: &Round, k: usize, s: &prefsched_session::Shown) -> String {
    let hard = r
        .preferences
        .get(k)
        .is_some_and(|p| p.preference.enforced());
    match (s.satisfaction.get(k).copied().flatten(), s.penalties.get(k)) {
        (_, Some(&v)) if hard => (if v == 0 { "met" } else { "MISSED" }).to_string(),
        (Some(x), _) => crate::prefs_cmd::percent(x),
        (None, Some(v)) => format!("λ {v}"),
        (None, None) => "-".to_string(),
    }
}

/// "P1 82 %, P2 76 %" for a plan's satisfactions.
pub(super) fn satisfaction_words(r: &Round, sat: &[Option<f64>]) -> String {
    sat.iter()
        .enumerate()
        .filter_map(|(k, x)| {
            let hard = r
                .preferences
                .get(k)
                .is_some_and(|p| p.preference.enforced());
            match x {
                Some(x) if !hard => Some(format!("P{} {}", k + 1, crate::prefs_cmd::percent(*x))),
                _ => None,
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub(crate) fn progress_bar() -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(1);
    pb.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} {elapsed_precise}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb.enable_steady_tick(Duration::from_millis(200));
    pb
}

/// Move `bar` along with a round's events.
pub(crate) fn progress(bar: &ProgressBar, round: usize, ev: &RoundEvent) {
    match ev {
        RoundEvent::Started { steps } => {
            bar.set_length(*steps as u64);
            bar.set_position(0);
        }
        RoundEvent::SolveStarted { solve: 0, .. } => {
            bar.set_message(format!("round {round}: solving for the optimal makespan"))
        }
        RoundEvent::SolveStarted { solve, of } => {
            bar.set_message(format!("round {round}: diverse plans {solve}/{of}"))
        }
        RoundEvent::SolveDone { plans, .. } => {
            bar.inc(1);
            bar.set_message(format!("round {round}: {plans} plans"));
        }
        RoundEvent::Aiming { directions } => {
            bar.inc(1);
            bar.set_message(format!(
                "round {round}: aiming at {directions} preferences not said yet"
            ))
        }
        RoundEvent::Selecting { plans } => bar.set_message(format!(
            "round {round}: choosing the plans to show among {plans}"
        )),
        RoundEvent::Finished { .. } => bar.inc(1),
    }
}
