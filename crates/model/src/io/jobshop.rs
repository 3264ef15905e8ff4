//! Job-shop files in: the OR-Library / JSPLIB text format and Taillard's, as instance JSON.
//!
//! A job shop is a set of jobs, each a sequence of operations on given machines: exactly our
//! model with agents = machines and one sequential HTN node per job. The instance written has
//! an agent `m{k}` (kind `machine`) per machine, a task `j{j}-o{o}` per operation with the
//! feature `job` = j, and an HTN whose root runs the jobs in parallel, each job a sequential
//! node of its operations. Durations of 0 are kept (milestones).
//!
//! - **OR-Library** (JSPLIB, `ft06`, `la01`, …): `#` comment lines, then a line `J M`, then per
//!   job M pairs `machine duration`, machines numbered from 0.
//! - **Taillard** (`ta01`, …): a header line naming the columns, a line `J M` (then seeds and
//!   bounds, ignored), `Times` and J rows of M durations, `Machines` and J rows of M machines
//!   numbered from 1.

use std::fmt;
use std::str::FromStr;

use serde_json::{json, Value};

use super::{LoadError, MAX_DURATION};
use crate::problem::{FeatureValue, HtnNode, Problem};

/// A job-shop text format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JobShopFormat {
    /// OR-Library / JSPLIB: `J M`, then per job `machine duration` pairs (machines from 0).
    OrLibrary,
    /// Taillard: `Times` and `Machines` blocks (machines from 1).
    Taillard,
    /// Taillard when the text has a `Times` line, else OR-Library.
    Auto,
}

impl FromStr for JobShopFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "orlib" | "jsplib" | "or-library" => Ok(JobShopFormat::OrLibrary),
            "taillard" => Ok(JobShopFormat::Taillard),
            "auto" => Ok(JobShopFormat::Auto),
            other => Err(format!(
                "unknown job-shop format {other:?}; use orlib, taillard or auto"
            )),
        }
    }
}

impl fmt::Display for JobShopFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            JobShopFormat::OrLibrary => "orlib",
            JobShopFormat::Taillard => "taillard",
            JobShopFormat::Auto => "auto",
        })
    }
}

/// The shop read from a file: per job, its operations as (machine from 0, duration).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JobShop {
    /// Number of machines.
    pub machines: usize,
    /// Per job, its operations in order.
    pub jobs: Vec<Vec<(usize, i64)>>,
}

/// Numbers of the lines `lines` (0-based, end excluded) of a text, with the line each is on;
/// `#` starts a comment to the end of the line.
fn numbers(
    text: &str,
    file: &str,
    lines: std::ops::Range<usize>,
) -> Result<Vec<(i64, usize)>, LoadError> {
    let mut out = Vec::new();
    for (i, line) in text
        .lines()
        .enumerate()
        .skip(lines.start)
        .take(lines.end.saturating_sub(lines.start))
    {
        let line = line.split('#').next().unwrap_or("");
        for word in line.split_whitespace() {
            let n = word
                .parse::<i64>()
                .map_err(|_| err(file, i + 1, format!("{word:?} is not a whole number")))?;
            out.push((n, i + 1));
        }
    }
    Ok(out)
}

/// The shop of `jobs` × `machines` operations, operation `k` = job · machines + position
/// read by `op(k)`.
fn shop(
    jobs: usize,
    machines: usize,
    op: impl Fn(usize) -> Result<(usize, i64), LoadError>,
) -> Result<JobShop, LoadError> {
    let jobs = (0..jobs)
        .map(|j| (0..machines).map(|o| op(j * machines + o)).collect())
        .collect::<Result<_, _>>()?;
    Ok(JobShop { machines, jobs })
}

fn err(file: &str, line: usize, message: String) -> LoadError {
    LoadError::JobShop {
        file: file.to_string(),
        line,
        message,
    }
}

/// `J M` as sizes (both ≥ 1).
fn sizes(file: &str, j: (i64, usize), m: (i64, usize)) -> Result<(usize, usize), LoadError> {
    let size = |(n, line): (i64, usize), what: &str| -> Result<usize, LoadError> {
        usize::try_from(n)
            .ok()
            .filter(|&n| (1..=100_000).contains(&n))
            .ok_or_else(|| {
                err(
                    file,
                    line,
                    format!("the number of {what} must be in 1..=100000, got {n}"),
                )
            })
    };
    Ok((size(j, "jobs")?, size(m, "machines")?))
}

fn duration(file: &str, (d, line): (i64, usize)) -> Result<i64, LoadError> {
    if (0..=MAX_DURATION).contains(&d) {
        Ok(d)
    } else {
        Err(err(
            file,
            line,
            format!("a duration must be in 0..={MAX_DURATION}, got {d}"),
        ))
    }
}

fn machine(
    file: &str,
    (k, line): (i64, usize),
    first: i64,
    machines: usize,
) -> Result<usize, LoadError> {
    let last = first + machines as i64 - 1;
    if (first..=last).contains(&k) {
        Ok((k - first) as usize)
    } else {
        Err(err(
            file,
            line,
            format!("machine {k} is not one of {first}..={last}"),
        ))
    }
}

fn take<'a>(
    file: &str,
    items: &'a [(i64, usize)],
    count: usize,
    what: &str,
    last_line: usize,
) -> Result<&'a [(i64, usize)], LoadError> {
    items.get(..count).ok_or_else(|| {
        err(
            file,
            items.last().map_or(last_line, |x| x.1),
            format!("expected {count} {what}, found {}", items.len()),
        )
    })
}

/// Read a job-shop file.
pub fn parse_jobshop(text: &str, file: &str, format: JobShopFormat) -> Result<JobShop, LoadError> {
    let taillard = match format {
        JobShopFormat::Auto => text.lines().any(|l| l.trim().eq_ignore_ascii_case("times")),
        f => f == JobShopFormat::Taillard,
    };
    if taillard {
        parse_taillard(text, file)
    } else {
        parse_orlib(text, file)
    }
}

fn last_line(text: &str) -> usize {
    text.lines().count().max(1)
}

/// OR-Library / JSPLIB: `J M`, then J·M pairs `machine duration` (machines from 0).
fn parse_orlib(text: &str, file: &str) -> Result<JobShop, LoadError> {
    let nums = numbers(text, file, 0..usize::MAX)?;
    let [j, m, rest @ ..] = &nums[..] else {
        return Err(err(
            file,
            last_line(text),
            "expected a line \"jobs machines\"".into(),
        ));
    };
    let (jobs, machines) = sizes(file, *j, *m)?;
    // One line per job is the format: when the count is off, name the first job line whose
    // own count is (the total alone would point at the file's end).
    if rest.len() != 2 * jobs * machines {
        let mut lines: Vec<(usize, usize)> = Vec::new(); // (line, numbers on it)
        for &(_, line) in rest {
            match lines.last_mut() {
                Some((l, n)) if *l == line => *n += 1,
                _ => lines.push((line, 1)),
            }
        }
        if let Some(&(line, n)) = lines.iter().take(jobs).find(|&&(_, n)| n != 2 * machines) {
            return Err(err(
                file,
                line,
                format!(
                    "this job line has {n} numbers, expected {} (one job per line: a machine \
                     and a duration for each of its {machines} operations)",
                    2 * machines
                ),
            ));
        }
    }
    let pairs = take(
        file,
        rest,
        2 * jobs * machines,
        "numbers (a machine and a duration per operation)",
        last_line(text),
    )?;
    if let Some(extra) = rest.get(2 * jobs * machines) {
        return Err(err(
            file,
            extra.1,
            format!("more numbers than {jobs} jobs × {machines} operations"),
        ));
    }
    shop(jobs, machines, |k| {
        Ok((
            machine(file, pairs[2 * k], 0, machines)?,
            duration(file, pairs[2 * k + 1])?,
        ))
    })
}

/// Taillard: a header, `J M …`, `Times` and J·M durations, `Machines` and J·M machines
/// (from 1).
fn parse_taillard(text: &str, file: &str) -> Result<JobShop, LoadError> {
    let line_of = |word: &str| {
        text.lines()
            .position(|l| l.trim().eq_ignore_ascii_case(word))
    };
    let (Some(times), Some(mach)) = (line_of("times"), line_of("machines")) else {
        return Err(err(
            file,
            last_line(text),
            "a Taillard file has a \"Times\" line and a \"Machines\" line".into(),
        ));
    };
    if mach < times {
        return Err(err(
            file,
            mach + 1,
            "\"Machines\" comes after \"Times\"".into(),
        ));
    }
    // The header: the first line whose first word is a number.
    let head = text
        .lines()
        .take(times)
        .position(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|w| w.parse::<i64>().is_ok())
        })
        .ok_or_else(|| {
            err(
                file,
                1,
                "no line \"jobs machines …\" before \"Times\"".into(),
            )
        })?;
    let header = numbers(text, file, head..head + 1)?;
    let [j, m, ..] = header[..] else {
        return Err(err(
            file,
            head + 1,
            "expected the numbers of jobs and machines".into(),
        ));
    };
    let (jobs, machines) = sizes(file, j, m)?;
    let n = jobs * machines;
    // The numbers between a keyword's line and `to`, exactly n of them.
    let block = |keyword: usize, to: usize, what: &str| -> Result<Vec<(i64, usize)>, LoadError> {
        let nums = numbers(text, file, keyword + 1..to)?;
        if nums.len() != n {
            let line = nums
                .get(n)
                .map_or(nums.last().map_or(keyword + 1, |x| x.1), |x| x.1);
            return Err(err(
                file,
                line,
                format!(
                    "expected {n} {what} ({jobs} jobs × {machines} machines), found {}",
                    nums.len()
                ),
            ));
        }
        Ok(nums)
    };
    let durations = block(times, mach, "durations")?;
    let ms = block(mach, usize::MAX, "machines")?;
    shop(jobs, machines, |k| {
        Ok((
            machine(file, ms[k], 1, machines)?,
            duration(file, durations[k])?,
        ))
    })
}

/// Task id of operation `o` of job `j`.
fn task_id(j: usize, o: usize) -> String {
    format!("j{j}-o{o}")
}

impl JobShop {
    /// The instance JSON (docs/formats.md) of this shop, named `name`.
    pub fn to_instance_json(&self, name: &str) -> Value {
        let agents: Vec<Value> = (0..self.machines)
            .map(|k| json!({"id": format!("m{k}"), "kind": "machine"}))
            .collect();
        let mut tasks = Vec::new();
        let mut jobs = Vec::new();
        for (j, ops) in self.jobs.iter().enumerate() {
            let mut children = Vec::new();
            for (o, &(m, d)) in ops.iter().enumerate() {
                tasks.push(
                    json!({"id": task_id(j, o), "agent": format!("m{m}"), "duration": d,
                                  "features": {"job": j}}),
                );
                children.push(json!(task_id(j, o)));
            }
            jobs.push(
                json!({"type": "sequential", "name": format!("job {j}"), "children": children}),
            );
        }
        json!({"name": name, "agents": agents, "tasks": tasks,
               "htn": {"type": "parallel", "name": "shop", "children": jobs}})
    }

    /// The shop an instance of [`JobShop::to_instance_json`]'s shape holds (agents `m{k}`, a
    /// parallel root of sequential jobs), or `None` for any other instance.
    pub fn of(problem: &Problem) -> Option<JobShop> {
        let machine = |agent: usize| {
            problem
                .agents
                .get(agent)?
                .id
                .strip_prefix('m')?
                .parse::<usize>()
                .ok()
        };
        let HtnNode::Parallel { children, .. } = problem.htn.as_ref()? else {
            return None;
        };
        let mut jobs = Vec::new();
        for (j, job) in children.iter().enumerate() {
            let HtnNode::Sequential { children: ops, .. } = job else {
                return None;
            };
            let mut out = Vec::new();
            for op in ops {
                let HtnNode::Task(t) = op else { return None };
                let task = &problem.tasks[*t];
                if task.features.get("job") != Some(&FeatureValue::Int(j as i64)) {
                    return None;
                }
                out.push((machine(task.agent)?, task.duration));
            }
            jobs.push(out);
        }
        Some(JobShop {
            machines: problem.agents.len(),
            jobs,
        })
    }

    /// The shop in the OR-Library format (`J M`, then a line of `machine duration` pairs per
    /// job, machines from 0).
    pub fn to_orlib(&self) -> String {
        let mut s = format!("{} {}\n", self.jobs.len(), self.machines);
        for ops in &self.jobs {
            let line: Vec<String> = ops.iter().map(|(m, d)| format!("{m} {d}")).collect();
            s.push_str(&line.join("  "));
            s.push('\n');
        }
        s
    }
}
