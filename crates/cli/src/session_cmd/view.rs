//! How the terminal session shows things: a round's table of shown plans, a plan's cells and
//! satisfactions in words, the chart of one plan, and the progress bar of a round.

use std::io::{IsTerminal, Write};
use std::time::Duration;

use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use prefsched_prefs::ScaleSource;
use prefsched_render::text_gantt;
use prefsched_session::{Round, RoundEvent, Session};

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
        RoundEvent::Aiming { directions } => bar.set_message(format!(
            "round {round}: aimed solves 0 of {directions} done"
        )),
        RoundEvent::Aimed { done, of } => {
            bar.inc(1);
            bar.set_message(format!("round {round}: aimed solves {done} of {of} done"))
        }
        RoundEvent::Selecting { plans } => bar.set_message(format!(
            "round {round}: choosing the plans to show among {plans}"
        )),
        RoundEvent::Finished { .. } => bar.inc(1),
    }
}

/// A round as the terminal shows it.
impl super::Ui {
    /// The round's summary, its shown schedules, and the best one's chart.
    pub(super) fn print_round(
        &self,
        session: &Session,
        r: &Round,
        out: &mut dyn Write,
    ) -> Result<()> {
        let ms = r.makespans(session.problem());
        writeln!(
            out,
            "Round {}: {} in {:.1} s (makespan {}–{}, bound {}), {} shown{}.",
            r.index,
            prefsched_model::words::count(r.plans.len(), "plan"),
            r.solve_seconds + r.select_seconds,
            ms.iter().min().unwrap_or(&0),
            ms.iter().max().unwrap_or(&0),
            r.bound,
            r.shown.len(),
            if r.stopped { " (stopped early)" } else { "" }
        )?;
        let names = r.names();
        let label = |k: usize| {
            names
                .get(k)
                .map_or_else(|| format!("P{}", k + 1), |n| format!("P{} “{n}”", k + 1))
        };
        if let Some(why) = r.carried_left_out(session.problem(), &label) {
            writeln!(out, "  {}.", prefsched_model::words::sentence_case(&why))?;
        }
        let best = r.representative();
        let np = r.preferences.len();
        let details = self.details;
        let mut header = format!("  {:>3}  {:>8}", "#", "makespan");
        for k in 0..np {
            header.push_str(&format!("  {:>6}", format!("P{}", k + 1)));
            if details {
                header.push_str(&format!("  {:>6}", format!("λ{}", k + 1)));
            }
        }
        if np > 0 && details {
            header.push_str(&format!("  {:>8}", "cost"));
        }
        header.push_str("  stands for  what sets it apart");
        writeln!(out, "{header}")?;
        for (i, s) in r.shown.iter().enumerate() {
            let mut line = format!(
                "  {:>3}{} {:>8}",
                i + 1,
                if Some(i) == best { "*" } else { " " },
                s.makespan
            );
            for (k, v) in s.penalties.iter().enumerate() {
                line.push_str(&format!("  {:>6}", cell(r, k, s)));
                if details {
                    line.push_str(&format!("  {v:>6}"));
                }
            }
            if np > 0 && details {
                line.push_str(&format!("  {:>8}", s.cost));
            }
            line.push_str(&format!(
                "  {:>4} plan{}  {}{}",
                s.cluster_size,
                if s.cluster_size == 1 { " " } else { "s" },
                if s.kept {
                    format!("(kept: {}) ", r.carried_words())
                } else {
                    String::new()
                },
                s.description
            ));
            writeln!(out, "{line}")?;
        }
        for (k, p) in r.preferences.iter().enumerate() {
            let mut line = format!("  P{} = [{}] {}", k + 1, p.entry.wrapping_add(1), p.echo);
            // What it is on the best balance shown, in numbers found on its chart.
            if let Some(words) = best.and_then(|i| {
                let starts = r.plans.get(r.shown[i].plan)?;
                prefsched_prefs::report::on_the_chart(session.problem(), &p.preference, starts)
                    .map(|w| (i, w))
            }) {
                line.push_str(&format!("; on #{}*: {}", words.0 + 1, words.1));
            }
            // Its penalty's scale is the solver's arithmetic: shown on request.
            if let (true, Some(Some(sc))) = (details, r.scales.get(k)) {
                line.push_str(&format!(
                    "; 100 % = {} (its best within the bound{}), 0 % = {} (no preferences)",
                    sc.best,
                    match sc.source {
                        ScaleSource::Proven => "",
                        ScaleSource::Probe => ", best found",
                        ScaleSource::Estimated => ", estimated",
                        ScaleSource::Plans => ", over the plans found",
                        ScaleSource::Aimed => ", best found by a short solve",
                    },
                    sc.baseline
                ));
            }
            if details {
                line.push_str(&format!(
                    "; shown plans span {:.0} % of its range",
                    100.0 * r.coverage.get(k).copied().unwrap_or(0.0)
                ));
            }
            writeln!(out, "{line}")?;
        }
        for t in r.trade_off_words(&|k| format!("P{}", k + 1)) {
            writeln!(out, "  {}", t.words)?;
        }
        if let Some(t) = r.tension(session.problem()) {
            writeln!(out, "  {t}")?;
        }
        writeln!(out, "  {}", prefsched_select::DESCRIBE_MEANS)?;
        if np > 0 {
            writeln!(
                out,
                "  P = how well each preference is met ({}); * = the best balance shown",
                prefsched_prefs::report::PERCENT_MEANS
            )?;
            if details {
                writeln!(
                    out,
                    "  cost = makespan + {}·Σ c·λ (c: each preference's weight over its range); λ = its penalty",
                    r.scale
                )?;
            }
        } else {
            writeln!(out, "  * = the shortest shown")?;
        }
        if let Some(i) = best {
            self.print_gantt(session, r, i, out)?;
        }
        Ok(())
    }

    pub(super) fn print_gantt(
        &self,
        session: &Session,
        r: &Round,
        i: usize,
        out: &mut dyn Write,
    ) -> Result<()> {
        let s = &r.shown[i];
        let Some(schedule) = r.schedule(session.problem(), s.plan) else {
            return Ok(());
        };
        let words = satisfaction_words(r, &s.satisfaction);
        writeln!(
            out,
            "Schedule {} of round {} (makespan {}{}{}):",
            i + 1,
            r.index,
            s.makespan,
            if words.is_empty() { "" } else { "; " },
            words
        )?;
        write!(
            out,
            "{}",
            text_gantt(session.problem(), &schedule, &self.key, &self.text)
        )?;
        Ok(())
    }
}
