//! The report of a `people` run: the summary table per instance and arm, and each person.

use std::fmt::Write as _;

use anyhow::Result;

use super::{Arm, InstanceResult, Outcome, PeopleConfig, EPS};

fn mean_max(xs: &[f64]) -> String {
    if xs.is_empty() {
        return "–".into();
    }
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    let max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!("{mean:.3} / {max:.3}")
}

/// Summary row of one arm over some people.
fn row(md: &mut String, label: &str, arm: usize, people: &[&Outcome]) -> Result<()> {
    let mut cells = Vec::new();
    for j in 0..=3 {
        let xs: Vec<f64> = people
            .iter()
            .filter_map(|o| o.regrets(arm).get(j).copied())
            .collect();
        let n = if j == 3 {
            format!(" ({})", xs.len())
        } else {
            String::new()
        };
        cells.push(format!("{}{n}", mean_max(&xs)));
    }
    let rises = people.iter().filter(|o| !o.rises(arm).is_empty()).count();
    let misses: usize = people.iter().map(|o| o.runs[arm].misses).sum();
    let secs: f64 = people.iter().map(|o| o.runs[arm].seconds).sum();
    writeln!(
        md,
        "| {label} | {} | {} | {rises} | {misses} | {:.1} |",
        Arm::ALL[arm].name(),
        cells.join(" | "),
        secs / people.len().max(1) as f64
    )?;
    Ok(())
}

/// The report of a run.
pub(super) fn report(all: &[InstanceResult], c: &PeopleConfig, seconds: f64) -> Result<String> {
    let mut md = String::new();
    writeln!(
        md,
        "| instance | arm | regret after 0 | after 1 | after 2 | after 3 (people) | people with a rise after speaking | translation misses | s per person |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|")?;
    for r in all {
        let refs: Vec<&Outcome> = r.outcomes.iter().collect();
        for arm in 0..Arm::ALL.len() {
            row(&mut md, &r.name, arm, &refs)?;
        }
    }
    let people = if c.persons.is_empty() {
        format!("{} people per instance", c.people)
    } else {
        let chosen: Vec<String> = c.chosen().iter().map(usize::to_string).collect();
        format!(
            "people {} of each instance's {}",
            chosen.join(", "),
            c.people
        )
    };
    let every: Vec<&Outcome> = all.iter().flat_map(|r| r.outcomes.iter()).collect();
    if all.len() > 1 {
        for arm in 0..Arm::ALL.len() {
            row(&mut md, "**all**", arm, &every)?;
        }
    }
    writeln!(
        md,
        "\nRegret cells: mean / max over the people who reached that round, in units of the hidden cost Σ w_i·(λ_i − best_i)/span_i (a preference at its preference-free value costs its weight). {people}, seed {}, k = {}, {} deterministic s per diverse round, {} plans shown; optimum solves {} deterministic s; {seconds:.0} s in all.\n",
        c.seed, c.k, c.round_dtime, c.shown, c.optimum_dtime,
    )?;
    for r in all {
        let proven = r.outcomes.iter().filter(|o| o.person.solve_proven).count();
        let beaten: Vec<f64> = r
            .outcomes
            .iter()
            .map(|o| o.person.solve_cost - o.optimum)
            .filter(|&d| d > EPS)
            .collect();
        let by = if beaten.is_empty() {
            String::new()
        } else {
            format!(
                " (by at most {:.4})",
                beaten.iter().copied().fold(0.0, f64::max)
            )
        };
        writeln!(
            md,
            "- {}: {} tasks, bound {} (t_opt {}, {}), {} candidate preferences; the optimum solve proved optimal for {proven}/{} people, beaten by a round's plan for {}{by}.",
            r.name,
            r.tasks,
            r.baseline.bound.bound,
            r.baseline.bound.t_opt,
            r.baseline.bound.t_opt_status,
            r.candidates,
            r.outcomes.len(),
            beaten.len(),
        )?;
    }
    writeln!(md, "\n## People\n")?;
    writeln!(
        md,
        "| instance | person | hidden preferences (weight) | ours: regret by round (said) | paper: regret by round (said) |"
    )?;
    writeln!(md, "|---|---|---|---|---|")?;
    for r in all {
        for o in &r.outcomes {
            let k = o.index;
            let numbered: Vec<String> = (0..o.person.prefs.len())
                .map(|i| format!("{}. {}", i + 1, o.person.label(i)))
                .collect();
            writeln!(
                md,
                "| {} | {k} | {} | {} | {} |",
                r.name,
                numbered.join("; "),
                arm_cell(o, 0),
                arm_cell(o, 1)
            )?;
        }
    }
    Ok(md)
}

/// One person's regrets in one arm, what they said, and any rise.
fn arm_cell(o: &Outcome, arm: usize) -> String {
    let r: Vec<String> = o.regrets(arm).iter().map(|x| format!("{x:.3}")).collect();
    let run = &o.runs[arm];
    let order: Vec<String> = run.said.iter().map(|i| (i + 1).to_string()).collect();
    let mut s = format!("{} ({})", r.join(" → "), order.join(", "));
    if !run.unsayable.is_empty() {
        let u: Vec<String> = run.unsayable.iter().map(|i| (i + 1).to_string()).collect();
        s.push_str(&format!(", unsayable {}", u.join(", ")));
    }
    let rises = o.rises(arm);
    if !rises.is_empty() {
        let u: Vec<String> = rises.iter().map(ToString::to_string).collect();
        s.push_str(&format!(", **rise in round {}**", u.join(", ")));
    }
    s
}
