//! Plans told apart in words: each shown plan described by what sets it apart from the *other*
//! shown plans, with numbers a person can check on its Gantt chart
//! ("red assembly finished at 79, the earliest shown; inspection tasks in 2 blocks, the fewest
//! shown"). [`distinguish`] chooses the facts, [`describe_line`] joins them into one line.
//! Everything here is a pure function of the problem, the start times and the arguments.
//!
//! **Groups** ([`feature_groups`]). For each feature described (all of the problem's features
//! when none are named) and each of its values, the tasks with that value: `assembly = red`,
//! `low_stock = true`, `low_stock = false`, … A task without the feature is in none of its
//! groups. [`AGENT_FEATURE`] (when no task has a feature of that name) groups the tasks by
//! agent, as the selection graphs do.
//!
//! **Statistics** of one plan (start times s_i, durations d_i, end e_i = s_i + d_i):
//! - *makespan*: the latest end over all tasks (0 without tasks), the chart's right edge;
//! - a group's *first start*: the earliest s_i of its tasks, the left edge of its first bar;
//! - a group's *finish*: the latest e_i of its tasks, the right edge of its last bar;
//! - a group's *blocks*: on each agent's lane take the agent's tasks of positive duration in
//!   order of start (equal starts: task order); a block is a maximal run of consecutive tasks
//!   of the group in that order — idle time does not split a block, another task does — and
//!   the group's blocks are the number of such runs summed over the agents. Milestones
//!   (duration 0) are left out: they do not occupy their agent and may sit inside another
//!   task's bar, so they neither make a block nor split one, and a group of milestones alone has
//!   no block count. One block per agent that does some of the group is the fewest possible.
//!
//! Two statistics that are equal on every shown plan and measure the same kind of thing (both a
//! right edge — makespan or a finish —, both a left edge, or both block counts), such as the
//! finish of a feature every task has and the makespan, are one statistic: the first is kept
//! (makespan first, then the groups in order, finish before first start before blocks).
//!
//! **Standing** ([`Standing`]) of a plan's value among the n shown plans, from the nearer end:
//! towards the low end (earliest, fewest, shortest) when at least as many shown plans have a
//! larger value as have a smaller one, else towards the high end; the rank is 1 + the number of
//! other shown plans strictly beyond it on that side (competition ranking), the ties are the
//! other shown plans with the same value. A plan is *the* earliest (latest, fewest, …) shown
//! when its rank is 1 with no ties.
//!
//! **Choice** (at most `max_facts` facts per plan, most telling first; "statistic order" is the
//! order above: makespan, then the groups, each group's finish, first start, blocks):
//! 1. Extremes: every statistic where the plan is strictly the earliest/latest/fewest/most
//!    shown, scored by gap/spread + gap/scale — the gap to the nearest other shown value over
//!    the spread of the shown values (how far it stands out from the pack) plus the gap over the
//!    scale (the longest shown makespan for times, the largest shown count for blocks: how
//!    visible it is on the chart) — best first, ties in statistic order. First one fact per
//!    group, then the rest in the same order; the blocks of the two groups of a two-valued
//!    feature (low-stock tasks and tasks without low stock) count as one group there, since
//!    where every task has the feature they alternate on each lane. Never two facts naming the
//!    same edge at the same instant (the makespan and a finish at 217 are one bar's edge).
//! 2. Without an extreme, the facts that tell it apart: greedily, the statistic whose value
//!    differs from the most shown plans not yet told apart (ties: the better rank, then
//!    statistic order), until every other shown plan differs in one of the facts.
//! 3. If shown plans with other start times are left that no group statistic tells apart:
//!    single tasks' starts ("task t12 started at 40, …"), chosen the same greedy way (a task's
//!    id is on its bar's hover title).
//! 4. If no shown plan differs from it in any statistic: its makespan and standing.
//!
//! Each fact of steps 1–3 is true of this plan and false of some other shown plan, and taken
//! together (unless `max_facts` cuts them short) they are false of every other shown plan with
//! other start times, so two such plans never get the same line (unless two groups have the
//! same name). One shown plan is described by its own numbers: its makespan, then the groups'
//! finishes, earliest first, each instant once. No shown plan: no lists.

/// What the words of a plan's description and its cluster size mean, said once beside them in
/// every view (the terminal, the web, `select`, the demo report).
pub const DESCRIBE_MEANS: &str = "a block = tasks of one group one after another on one agent, \
with no other task between; stands for N plans = the plans found that are most like it";

use std::collections::BTreeMap;

use prefsched_model::{FeatureValue, Problem};

use crate::graph::{check_features, AGENT_FEATURE};
use crate::SelectError;

/// What a [`Fact`] measures ([the module documentation](self) defines each).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stat {
    /// The plan's makespan: the latest end over all tasks.
    Makespan,
    /// A group's finish: the latest end of its tasks.
    Finish,
    /// A group's first start: the earliest start of its tasks.
    FirstStart,
    /// A group's blocks: maximal runs of its tasks of positive duration on an agent's lane with
    /// no other task in between, summed over the agents.
    Blocks,
    /// One task's start (only where no group statistic tells two shown plans apart).
    TaskStart,
}

impl Stat {
    /// The words for the low and the high end.
    fn ends(self) -> [&'static str; 2] {
        match self {
            Stat::Makespan => ["shortest", "longest"],
            Stat::Finish | Stat::FirstStart | Stat::TaskStart => ["earliest", "latest"],
            Stat::Blocks => ["fewest", "most"],
        }
    }

    /// What kind of thing it measures: 0 a right edge, 1 a left edge, 2 a count.
    fn kind(self) -> u8 {
        match self {
            Stat::Makespan | Stat::Finish => 0,
            Stat::FirstStart | Stat::TaskStart => 1,
            Stat::Blocks => 2,
        }
    }
}

/// Which end of the shown values a [`Standing`] counts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Direction {
    /// Earliest, fewest, shortest.
    Low,
    /// Latest, most, longest.
    High,
}

/// Where a plan's value stands among the shown plans' values ([the module documentation](self)
/// says how it is counted).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Standing {
    /// The end it is counted from.
    pub direction: Direction,
    /// 1 + the number of other shown plans strictly beyond it towards that end.
    pub rank: usize,
    /// Other shown plans with the same value.
    pub ties: usize,
    /// Number of shown plans.
    pub shown: usize,
}

impl Standing {
    /// Strictly the earliest (latest, fewest, …) of the shown plans.
    pub fn is_extreme(&self) -> bool {
        self.rank == 1 && self.ties == 0 && self.shown > 1
    }
}

/// The tasks with one value of one feature.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Group {
    /// The feature (or [`AGENT_FEATURE`]).
    pub feature: String,
    /// The value (an agent's id for [`AGENT_FEATURE`]).
    pub value: FeatureValue,
    /// The group in words: "red assembly", "low-stock tasks", "tasks without low stock",
    /// "assembly A", "priority 2", "tasks of robot1".
    pub name: String,
    /// Its tasks, indices into [`Problem::tasks`], in task order.
    pub tasks: Vec<usize>,
}

/// One checkable fact about a plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fact {
    /// The fact in words, e.g. "red assembly finished at 79, the earliest shown".
    pub text: String,
    /// What it measures.
    pub stat: Stat,
    /// The group measured (None for the makespan and a task's start).
    pub group: Option<Group>,
    /// The task measured, index into [`Problem::tasks`] (only for [`Stat::TaskStart`]).
    pub task: Option<usize>,
    /// The plan's value of the statistic: the number in the text.
    pub value: i64,
    /// Its standing among the shown plans (None when one plan is shown).
    pub standing: Option<Standing>,
}

/// The groups of these features (all of the problem's features when `features` is empty), in
/// feature order, each feature's values in [`FeatureValue`] order (agents in problem order); a
/// feature named twice counts once; an unknown feature is an error naming the known ones.
pub fn feature_groups(problem: &Problem, features: &[String]) -> Result<Vec<Group>, SelectError> {
    check_features(problem, features)?;
    let all;
    let features = if features.is_empty() {
        all = problem.feature_names();
        &all[..]
    } else {
        features
    };
    let known = problem.feature_names();
    let mut groups = Vec::new();
    for (k, f) in features.iter().enumerate() {
        if features[..k].contains(f) {
            continue;
        }
        if f == AGENT_FEATURE && !known.contains(f) {
            let mut by_agent: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
            for (i, t) in problem.tasks.iter().enumerate() {
                by_agent.entry(t.agent).or_default().push(i);
            }
            groups.extend(by_agent.into_iter().map(|(a, tasks)| {
                let id = problem.agents[a].id.clone();
                Group {
                    feature: f.clone(),
                    name: format!("tasks of {id}"),
                    value: FeatureValue::Str(id),
                    tasks,
                }
            }));
            continue;
        }
        let mut by_value: BTreeMap<&FeatureValue, Vec<usize>> = BTreeMap::new();
        for (i, t) in problem.tasks.iter().enumerate() {
            if let Some(v) = t.features.get(f) {
                by_value.entry(v).or_default().push(i);
            }
        }
        groups.extend(by_value.into_iter().map(|(v, tasks)| Group {
            feature: f.clone(),
            value: v.clone(),
            name: group_name(f, v),
            tasks,
        }));
    }
    Ok(groups)
}

/// For each shown plan (in the order of `shown`, indices into `plans`; start times indexed like
/// `problem.tasks`), at most `max_facts` facts that set it apart from the other shown plans,
/// most telling first, about the groups of `features` (all of the problem's features when
/// empty). [The module documentation](self) defines the statistics and how the facts are
/// chosen. Plans that are not shown are not read. A shown index out of range, a shown plan
/// with the wrong number of start times or an unknown feature is an error.
pub fn distinguish(
    problem: &Problem,
    plans: &[Vec<i64>],
    shown: &[usize],
    features: &[String],
    max_facts: usize,
) -> Result<Vec<Vec<Fact>>, SelectError> {
    check_plans(problem, plans, shown)?;
    let groups = feature_groups(problem, features)?;
    let starts: Vec<&[i64]> = shown.iter().map(|&p| &plans[p][..]).collect();
    let table = Table::new(problem, &groups, &starts);
    Ok((0..starts.len())
        .map(|a| {
            table
                .choose(a, max_facts, problem, &starts)
                .into_iter()
                .map(|(column, standing)| table.fact(&column, a, standing, problem, &groups))
                .collect()
        })
        .collect())
}

/// The facts of one plan as one line: their texts joined by "; " (empty without facts).
pub fn describe_line(facts: &[Fact]) -> String {
    facts
        .iter()
        .map(|f| f.text.as_str())
        .collect::<Vec<_>>()
        .join("; ")
}

/// [`distinguish`], each plan's facts as one line ([`describe_line`]).
pub fn describe_plans(
    problem: &Problem,
    plans: &[Vec<i64>],
    shown: &[usize],
    features: &[String],
    max_facts: usize,
) -> Result<Vec<String>, SelectError> {
    Ok(distinguish(problem, plans, shown, features, max_facts)?
        .iter()
        .map(|facts| describe_line(facts))
        .collect())
}

/// Each plan's group statistics (module docs: its makespan, then every group's finish, first
/// start and blocks), each with what it measures: the numbers its description is made of. Two
/// plans with the same profile cannot be told apart by any group statistic. Plans with the
/// wrong number of start times are an error, like an unknown feature.
pub fn profiles(
    problem: &Problem,
    plans: &[Vec<i64>],
    features: &[String],
) -> Result<Vec<Vec<(Stat, i64)>>, SelectError> {
    let all: Vec<usize> = (0..plans.len()).collect();
    check_plans(problem, plans, &all)?;
    let groups = feature_groups(problem, features)?;
    let starts: Vec<&[i64]> = plans.iter().map(Vec::as_slice).collect();
    if starts.is_empty() {
        return Ok(Vec::new());
    }
    let table = Table::new(problem, &groups, &starts);
    Ok((0..starts.len())
        .map(|a| {
            table
                .columns
                .iter()
                .map(|c| (c.stat, c.values[a]))
                .collect()
        })
        .collect())
}

/// Every index of `shown` names a plan of `plans` with one start time per task.
fn check_plans(problem: &Problem, plans: &[Vec<i64>], shown: &[usize]) -> Result<(), SelectError> {
    for &p in shown {
        let plan = plans.get(p).ok_or_else(|| {
            SelectError::BadSetting(format!("shown plan {p} of {} plans", plans.len()))
        })?;
        if plan.len() != problem.tasks.len() {
            return Err(SelectError::BadPlan {
                index: p,
                reason: format!(
                    "{} start times for {} tasks",
                    plan.len(),
                    problem.tasks.len()
                ),
            });
        }
    }
    Ok(())
}

/// One statistic over the shown plans.
#[derive(Clone, Debug)]
struct Column {
    stat: Stat,
    /// Index into the groups (group statistics), or the task (task starts).
    of: usize,
    /// The value per shown plan.
    values: Vec<i64>,
}

/// Every group statistic of every shown plan, duplicates left out.
#[derive(Debug)]
struct Table {
    columns: Vec<Column>,
    /// Longest shown makespan (at least 1): the scale of times.
    time_scale: i64,
    /// Per group, its family: the first group of its feature when the feature has two values,
    /// else itself. Where every task has the feature, the two groups' blocks alternate on each
    /// lane, so their counts say much the same.
    family: Vec<usize>,
}

impl Table {
    fn new(problem: &Problem, groups: &[Group], starts: &[&[i64]]) -> Table {
        let n_tasks = problem.tasks.len();
        let duration = |i: usize| problem.tasks[i].duration;
        let mut member = vec![vec![false; n_tasks]; groups.len()];
        for (g, group) in groups.iter().enumerate() {
            group.tasks.iter().for_each(|&i| member[g][i] = true);
        }
        let mut columns = vec![Column {
            stat: Stat::Makespan,
            of: 0,
            values: Vec::new(),
        }];
        for (g, group) in groups.iter().enumerate() {
            columns.push(Column {
                stat: Stat::Finish,
                of: g,
                values: Vec::new(),
            });
            columns.push(Column {
                stat: Stat::FirstStart,
                of: g,
                values: Vec::new(),
            });
            if group.tasks.iter().any(|&i| duration(i) > 0) {
                columns.push(Column {
                    stat: Stat::Blocks,
                    of: g,
                    values: Vec::new(),
                });
            }
        }
        for s in starts {
            let end = |i: usize| s[i].saturating_add(duration(i));
            let mut lanes: Vec<Vec<usize>> = vec![Vec::new(); problem.agents.len()];
            for i in (0..n_tasks).filter(|&i| duration(i) > 0) {
                lanes[problem.tasks[i].agent].push(i);
            }
            lanes
                .iter_mut()
                .for_each(|lane| lane.sort_by_key(|&i| (s[i], i)));
            for c in &mut columns {
                let tasks = &groups.get(c.of).map_or(&[][..], |g| &g.tasks[..]);
                let value = match c.stat {
                    Stat::Makespan => (0..n_tasks).map(end).max().unwrap_or(0),
                    Stat::Finish => tasks.iter().map(|&i| end(i)).max().unwrap_or(0),
                    Stat::FirstStart => tasks.iter().map(|&i| s[i]).min().unwrap_or(0),
                    Stat::Blocks => blocks(&lanes, &member[c.of]),
                    Stat::TaskStart => s[c.of],
                };
                c.values.push(value);
            }
        }
        let mut kept: Vec<Column> = Vec::new();
        for c in columns {
            if !kept
                .iter()
                .any(|k| k.stat.kind() == c.stat.kind() && k.values == c.values)
            {
                kept.push(c);
            }
        }
        let time_scale = kept[0].values.iter().copied().max().unwrap_or(0).max(1);
        let family = (0..groups.len())
            .map(|g| {
                let same: Vec<usize> = (0..groups.len())
                    .filter(|&h| groups[h].feature == groups[g].feature)
                    .collect();
                if same.len() == 2 {
                    same[0]
                } else {
                    g
                }
            })
            .collect();
        Table {
            columns: kept,
            time_scale,
            family,
        }
    }

    /// The facts of shown plan `a`: columns (group statistics, or task starts made on the way)
    /// with the plan's standing in each.
    fn choose(
        &self,
        a: usize,
        max_facts: usize,
        problem: &Problem,
        starts: &[&[i64]],
    ) -> Vec<(Column, Option<Standing>)> {
        let n = starts.len();
        if max_facts == 0 {
            return Vec::new();
        }
        if n == 1 {
            return self.own_numbers(max_facts);
        }
        let extremes = self.extremes(a, max_facts);
        if !extremes.is_empty() {
            return extremes;
        }
        let mut apart: Vec<bool> = (0..n).map(|q| q == a).collect();
        let mut chosen = cover(&self.columns, a, &mut apart, max_facts);
        let unresolved = (0..n).any(|q| !apart[q] && starts[q] != starts[a]);
        if unresolved && chosen.len() < max_facts {
            let tasks: Vec<Column> = (0..problem.tasks.len())
                .map(|i| Column {
                    stat: Stat::TaskStart,
                    of: i,
                    values: starts.iter().map(|s| s[i]).collect(),
                })
                .collect();
            chosen.extend(cover(&tasks, a, &mut apart, max_facts - chosen.len()));
        }
        if chosen.is_empty() {
            let c = self.columns[0].clone();
            let st = standing(&c.values, a);
            chosen.push((c, Some(st)));
        }
        chosen
    }

    /// One shown plan: its makespan, then the groups' finishes, earliest first.
    fn own_numbers(&self, max_facts: usize) -> Vec<(Column, Option<Standing>)> {
        let mut finishes: Vec<&Column> = self
            .columns
            .iter()
            .filter(|c| c.stat == Stat::Finish)
            .collect();
        finishes.sort_by_key(|c| c.values[0]);
        let mut out: Vec<(Column, Option<Standing>)> = Vec::new();
        for c in std::iter::once(&self.columns[0]).chain(finishes) {
            if out.len() == max_facts {
                break;
            }
            if !out.iter().any(|(k, _)| k.values == c.values) {
                out.push((c.clone(), None));
            }
        }
        out
    }

    /// Step 1 of the choice: the statistics where plan `a` is strictly the most extreme.
    fn extremes(&self, a: usize, max_facts: usize) -> Vec<(Column, Option<Standing>)> {
        let mut candidates: Vec<(f64, usize, Standing)> = Vec::new();
        for (k, c) in self.columns.iter().enumerate() {
            let st = standing(&c.values, a);
            if !st.is_extreme() {
                continue;
            }
            let v = c.values[a];
            let others = c.values.iter().enumerate().filter(|&(q, _)| q != a);
            let gap = match st.direction {
                Direction::Low => others.map(|(_, &x)| x - v).min(),
                Direction::High => others.map(|(_, &x)| v - x).min(),
            }
            .unwrap_or(0);
            let (lo, hi) = min_max(&c.values);
            let scale = match c.stat {
                Stat::Blocks => hi.max(1),
                _ => self.time_scale,
            };
            let score = gap as f64 / (hi - lo) as f64 + gap as f64 / scale as f64;
            candidates.push((score, k, st));
        }
        candidates.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
        let mut chosen: Vec<(usize, Standing)> = Vec::new();
        for second in [false, true] {
            for &(_, k, st) in &candidates {
                if chosen.len() == max_facts {
                    break;
                }
                let c = &self.columns[k];
                let taken = chosen.iter().any(|&(j, _)| j == k);
                let same_group = chosen.iter().any(|&(j, _)| {
                    let o = &self.columns[j];
                    let group = |x: &Column| x.stat != Stat::Makespan;
                    group(o)
                        && group(c)
                        && (o.of == c.of
                            || (o.stat == Stat::Blocks
                                && c.stat == Stat::Blocks
                                && self.family[o.of] == self.family[c.of]))
                });
                let same_edge = c.stat.kind() < 2
                    && chosen.iter().any(|&(j, _)| {
                        let o = &self.columns[j];
                        o.stat.kind() == c.stat.kind() && o.values[a] == c.values[a]
                    });
                if !taken && !same_edge && (second || !same_group) {
                    chosen.push((k, st));
                }
            }
        }
        chosen
            .into_iter()
            .map(|(k, st)| (self.columns[k].clone(), Some(st)))
            .collect()
    }

    fn fact(
        &self,
        c: &Column,
        a: usize,
        standing: Option<Standing>,
        problem: &Problem,
        groups: &[Group],
    ) -> Fact {
        let value = c.values[a];
        let (group, task) = match c.stat {
            Stat::Makespan => (None, None),
            Stat::TaskStart => (None, Some(c.of)),
            _ => (Some(groups[c.of].clone()), None),
        };
        let head = match c.stat {
            Stat::Makespan => format!("makespan {value}"),
            Stat::Finish => format!("{} finished at {value}", groups[c.of].name),
            Stat::FirstStart => format!("{} started at {value}", groups[c.of].name),
            Stat::Blocks => format!(
                "{} in {value} block{}",
                groups[c.of].name,
                if value == 1 { "" } else { "s" }
            ),
            Stat::TaskStart => format!("task {} started at {value}", problem.tasks[c.of].id),
        };
        let text = match standing {
            None => head,
            Some(st) => format!("{head}, {}", standing_words(c.stat, &st)),
        };
        Fact {
            text,
            stat: c.stat,
            group,
            task,
            value,
            standing,
        }
    }
}

/// Steps 2 and 3 of the choice: greedily, the column whose value for plan `a` differs from the
/// most plans not yet told apart (`apart`, updated), ties by the better rank, then column order.
fn cover(
    columns: &[Column],
    a: usize,
    apart: &mut [bool],
    max_facts: usize,
) -> Vec<(Column, Option<Standing>)> {
    let mut chosen: Vec<(Column, Option<Standing>)> = Vec::new();
    while chosen.len() < max_facts {
        let best = columns
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let v = c.values[a];
                let told = (0..apart.len())
                    .filter(|&q| !apart[q] && c.values[q] != v)
                    .count();
                (told, standing(&c.values, a).rank, k)
            })
            .filter(|&(told, _, _)| told > 0)
            .min_by_key(|&(told, rank, k)| (usize::MAX - told, rank, k));
        let Some((_, _, k)) = best else { break };
        let c = &columns[k];
        for (q, done) in apart.iter_mut().enumerate() {
            *done |= c.values[q] != c.values[a];
        }
        chosen.push((c.clone(), Some(standing(&c.values, a))));
    }
    chosen
}

/// The blocks of a group (membership per task) on these lanes (each agent's tasks of positive
/// duration in order).
fn blocks(lanes: &[Vec<usize>], member: &[bool]) -> i64 {
    let mut count = 0;
    for lane in lanes {
        let mut inside = false;
        for &i in lane {
            if member[i] && !inside {
                count += 1;
            }
            inside = member[i];
        }
    }
    count
}

/// The standing of value `a` among `values` (see the module documentation).
fn standing(values: &[i64], a: usize) -> Standing {
    let v = values[a];
    let below = values.iter().filter(|&&x| x < v).count();
    let above = values.iter().filter(|&&x| x > v).count();
    let ties = values.len() - 1 - below - above;
    let (direction, beyond) = if below <= above {
        (Direction::Low, below)
    } else {
        (Direction::High, above)
    };
    Standing {
        direction,
        rank: beyond + 1,
        ties,
        shown: values.len(),
    }
}

fn min_max(values: &[i64]) -> (i64, i64) {
    let lo = values.iter().copied().min().unwrap_or(0);
    let hi = values.iter().copied().max().unwrap_or(0);
    (lo, hi)
}

/// "the earliest shown", "the 3rd fewest shown", "tied with 2 others for the latest shown".
fn standing_words(stat: Stat, st: &Standing) -> String {
    let end = stat.ends()[match st.direction {
        Direction::Low => 0,
        Direction::High => 1,
    }];
    let place = if st.rank == 1 {
        format!("the {end} shown")
    } else {
        format!("the {} {end} shown", ordinal(st.rank))
    };
    match st.ties {
        0 => place,
        1 => format!("tied with 1 other for {place}"),
        t => format!("tied with {t} others for {place}"),
    }
}

/// 1st, 2nd, 3rd, 4th, …, 11th, 12th, 13th, …, 21st.
fn ordinal(n: usize) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

/// A group in words, from its feature and value: a true flag as a modifier ("low-stock tasks"),
/// a false one as "tasks without low stock"; a word value before the feature ("red assembly"),
/// a number, a one-character value or one with digits after it ("assembly A", "priority 2").
fn group_name(feature: &str, value: &FeatureValue) -> String {
    let words = |s: &str| {
        s.split(|c: char| c == '_' || c.is_whitespace())
            .filter(|w| !w.is_empty())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let f = words(feature);
    match value {
        FeatureValue::Bool(true) => format!("{} tasks", f.replace(' ', "-")),
        FeatureValue::Bool(false) => format!("tasks without {f}"),
        FeatureValue::Int(i) => format!("{f} {i}"),
        FeatureValue::Str(s) => {
            let v = words(s);
            if v.chars().count() <= 1 || v.chars().any(|c| c.is_ascii_digit()) {
                format!("{f} {v}")
            } else {
                format!("{v} {f}")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_give_each_plan_its_statistics() {
        let problem = prefsched_model::parse_problem(
            r#"{"agents": [{"id": "h", "kind": "human"}], "tasks": [
                {"id": "a", "agent": "h", "duration": 10, "features": {"c": "red"}},
                {"id": "b", "agent": "h", "duration": 5, "features": {"c": "blue"}}]}"#,
            "t.json",
        )
        .unwrap();
        let plans = vec![vec![0, 10], vec![5, 20]];
        let p = profiles(&problem, &plans, &[]).unwrap();
        assert_eq!(p.len(), 2);
        // Makespan first, then per group (blue, red) its finish, first start and blocks.
        assert_eq!(p[0][0], (Stat::Makespan, 15));
        assert_eq!(p[1][0], (Stat::Makespan, 25));
        assert!(p[1].contains(&(Stat::FirstStart, 20)) && p[1].contains(&(Stat::Finish, 15)));
        assert!(
            profiles(&problem, &[vec![0]], &[]).is_err(),
            "one start for two tasks"
        );
    }

    #[test]
    fn ordinals() {
        let got: Vec<String> = [1, 2, 3, 4, 11, 12, 13, 21, 22, 101, 111]
            .map(ordinal)
            .to_vec();
        assert_eq!(
            got,
            [
                "1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "101st",
                "111th"
            ]
        );
    }

    #[test]
    fn group_names_come_from_the_feature_and_value() {
        let s = |v: &str| FeatureValue::Str(v.into());
        assert_eq!(group_name("assembly", &s("red")), "red assembly");
        assert_eq!(group_name("assembly", &s("A")), "assembly A");
        assert_eq!(group_name("zone", &s("b2")), "zone b2");
        assert_eq!(
            group_name("part_kind", &s("dark_red")),
            "dark red part kind"
        );
        assert_eq!(
            group_name("low_stock", &FeatureValue::Bool(true)),
            "low-stock tasks"
        );
        assert_eq!(
            group_name("low_stock", &FeatureValue::Bool(false)),
            "tasks without low stock"
        );
        assert_eq!(group_name("priority", &FeatureValue::Int(2)), "priority 2");
    }

    #[test]
    fn standing_counts_from_the_nearer_end() {
        let v = [5, 3, 3, 9, 7];
        let st = |a| {
            let s = standing(&v, a);
            (s.direction, s.rank, s.ties)
        };
        assert_eq!(st(1), (Direction::Low, 1, 1));
        assert_eq!(st(0), (Direction::Low, 3, 0));
        assert_eq!(st(3), (Direction::High, 1, 0));
        assert_eq!(st(4), (Direction::High, 2, 0));
        assert!(standing(&v, 3).is_extreme() && !standing(&v, 1).is_extreme());
    }
}
