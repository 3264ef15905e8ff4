//! Selection benchmarks: stage timings on a fixed set of plans, and the paper's case study
//! (three rounds, coverage of latent preferences by cluster / paper / top-k / random).

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use prefsched_cp::Backend;
use prefsched_model::{FeatureValue, Problem, Schedule};
use prefsched_plan::{DiverseConfig, Limit};
use prefsched_prefs::{Preference, Preferences, Selector, Template, Uncompiled};
use prefsched_render::{scatter_svg, svg_gantt, ColorKey, ScatterSeries};
use prefsched_select::{
    coverage, end_sum, feature_order, members, select, Cost, Linkage, Method, SelectConfig,
};

/// Read plans from a JSON file, gzip-compressed if its name ends in `.gz`.
pub(crate) fn read_plans(problem: &Problem, path: &Path) -> Result<Vec<Vec<i64>>> {
    Ok(prefsched_model::load_plans(problem, path)?.plans)
}

/// Stage timings of selecting `n` of `plans`, per method and thread count, with a check that
/// every thread count picks the same plans.
pub(crate) fn timing_table(
    problem: &Problem,
    plans: &[Vec<i64>],
    features: &[String],
    threads: &[usize],
    repeat: usize,
) -> Result<String> {
    let costs = plain_costs(problem, plans);
    let mut t = String::new();
    writeln!(
        t,
        "Selection of 20 from {} plans of {} ({} tasks), features {}; median of {repeat} runs, seconds; PV-DBOW kernel {}.\n",
        plans.len(),
        problem.name,
        problem.tasks.len(),
        features.join(","),
        prefsched_select::simd_kernel()
    )?;
    writeln!(t, "| method | threads | graphs | WL | PV-DBOW | linkage | choice | stages | speed-up vs 4.85 s | same 20 as 1 thread |")?;
    writeln!(t, "|---|---|---|---|---|---|---|---|---|---|")?;
    for method in [Method::Cluster, Method::Paper] {
        let mut first: Option<Vec<usize>> = None;
        for &th in threads {
            let mut cfg = SelectConfig::new(features.to_vec());
            cfg.method = method;
            cfg.embed.doc2vec.threads = th;
            let mut runs = Vec::new();
            let mut picks = Vec::new();
            for _ in 0..repeat.max(1) {
                let s = select(problem, plans, &costs, &cfg)?;
                picks = s.chosen.iter().map(|c| c.plan).collect::<Vec<_>>();
                runs.push(s.times);
            }
            runs.sort_by_key(|a| a.total());
            let m = runs[runs.len() / 2];
            let same = match &first {
                None => {
                    first = Some(picks);
                    "—".to_string()
                }
                Some(f) => (f == &picks).to_string(),
            };
            writeln!(
                t,
                "| {} | {th} | {:.3} | {:.3} | {:.3} | {:.3} | {:.4} | {:.3} | {:.1}× | {same} |",
                method.as_str(),
                m.graphs.as_secs_f64(),
                m.wl.as_secs_f64(),
                m.embedding.as_secs_f64(),
                m.clustering.as_secs_f64(),
                m.choice.as_secs_f64(),
                m.total().as_secs_f64(),
                4.85 / m.total().as_secs_f64(),
            )?;
        }
    }
    Ok(t)
}

/// Makespan-only costs (no preferences in force).
fn plain_costs(problem: &Problem, plans: &[Vec<i64>]) -> Vec<Cost> {
    plans
        .iter()
        .map(|s| Cost {
            cost: prefsched_plan::makespan(problem, s),
            tie: end_sum(problem, s),
        })
        .collect()
}

fn feature(name: &str, value: FeatureValue) -> Selector {
    Selector::Feature {
        name: name.into(),
        value,
    }
}

fn pref(template: Template, origin: &str) -> Preference {
    Preference {
        template,
        weight: 1,
        hard: false,
        origin: origin.into(),
    }
}

/// Latent preferences the system never saw: for every feature value and every agent that
/// selects a proper subset of at least two tasks, early, late and grouped; and for every
/// ordered pair of values of a string feature, precede.
pub(crate) fn generated_latent(problem: &Problem) -> Vec<Preference> {
    let n = problem.tasks.len();
    let mut sets: Vec<(Selector, String)> = Vec::new();
    let mut values: Vec<(String, FeatureValue)> = Vec::new();
    for t in &problem.tasks {
        for (k, v) in &t.features {
            if !values.contains(&(k.clone(), v.clone())) {
                values.push((k.clone(), v.clone()));
            }
        }
    }
    values.sort();
    for (k, v) in &values {
        sets.push((feature(k, v.clone()), format!("{k}={v}")));
    }
    for a in &problem.agents {
        sets.push((Selector::Agent(a.id.clone()), format!("agent={}", a.id)));
    }
    let mut out = Vec::new();
    for (s, name) in &sets {
        let size = s.resolve(problem).map(|v| v.len()).unwrap_or(0);
        if size < 2 || size + 2 > n {
            continue;
        }
        out.push(pref(Template::Early(s.clone()), &format!("{name} early")));
        out.push(pref(Template::Late(s.clone()), &format!("{name} late")));
        out.push(pref(Template::Group(s.clone()), &format!("{name} grouped")));
    }
    for (k1, v1) in &values {
        for (k2, v2) in &values {
            if k1 == k2 && v1 != v2 && matches!(v1, FeatureValue::Str(_)) {
                out.push(pref(
                    Template::Precede {
                        before: feature(k1, v1.clone()),
                        after: feature(k2, v2.clone()),
                    },
                    &format!("{k1}={v1} before {v2}"),
                ));
            }
        }
    }
    out
}

/// Coverage of selection variants: linkage × clusters cut × representative, mean over three
/// embedding seeds.
#[allow(
    clippy::too_many_arguments,
    reason = "one table row's inputs, used once"
)]
fn variant_table(
    md: &mut String,
    problem: &Problem,
    plans: &[Vec<i64>],
    features: &[String],
    n: usize,
    lv: &[Vec<i64>],
    uv: &[Vec<i64>],
    best: Option<usize>,
) -> Result<()> {
    let cfg = prefsched_select::EmbedConfig::new(features.to_vec());
    let seeds = [42u64, 1, 2];
    let embeddings: Vec<Vec<Vec<f32>>> = seeds
        .iter()
        .map(|&s| {
            let mut times = prefsched_select::StageTimes::default();
            prefsched_select::embed(problem, plans, &cfg, s, &mut times)
        })
        .collect::<Result<_, _>>()?;
    let profile = prefsched_select::timing_profile(problem, plans, features);
    writeln!(md, "Variants (mean span P1–P3 | unseen, mean of embedding seeds 42, 1, 2; clusters from the embedding; representatives: medoid, or farthest-first from the best plan by distance in the embedding, in the timing profile, or in both):\n\n| linkage | clusters | medoid | far: embedding | far: profile | far: both |\n|---|---|---|---|---|---|")?;
    let p = plans.len();
    for (lname, l) in [
        ("ward", Linkage::Ward),
        ("average", Linkage::Average),
        ("complete", Linkage::Complete),
        ("single", Linkage::Single),
    ] {
        for m in [n, 2 * n, 4 * n, p] {
            if m > p || (m == p && l != Linkage::Ward) {
                continue;
            }
            let mut acc = [0.0f64; 8];
            for pts in &embeddings {
                let a = prefsched_select::clusters(pts, m, l);
                let g = members(&a);
                let med: Vec<usize> = prefsched_select::medoids(pts, &g);
                // With more clusters than shown plans, the medoids of the largest clusters.
                let mut by_size: Vec<usize> = (0..g.len()).collect();
                by_size.sort_by_key(|&c| std::cmp::Reverse(g[c].len()));
                let med: Vec<usize> = by_size.iter().take(n).map(|&c| med[c]).collect();
                let pick = |space: &[Vec<f32>]| -> Vec<usize> {
                    prefsched_select::spread(space, &g, best)
                        .into_iter()
                        .take(n)
                        .map(|x| x.0)
                        .collect()
                };
                let far = pick(pts);
                let prof = pick(&profile);
                let both = prefsched_select::side_by_side(pts, &profile);
                let mix = pick(&both);
                for (k, sel) in [&med, &far, &prof, &mix].into_iter().enumerate() {
                    acc[2 * k] += coverage(lv, sel).mean_span;
                    acc[2 * k + 1] += coverage(uv, sel).mean_span;
                }
            }
            let k = embeddings.len() as f64;
            writeln!(
                md,
                "| {lname} | {} | {:.3} \\| {:.3} | {:.3} \\| {:.3} | {:.3} \\| {:.3} | {:.3} \\| {:.3} |",
                if m == p {
                    "every plan".to_string()
                } else {
                    m.to_string()
                },
                acc[0] / k,
                acc[1] / k,
                acc[2] / k,
                acc[3] / k,
                acc[4] / k,
                acc[5] / k,
                acc[6] / k,
                acc[7] / k
            )?;
        }
    }
    writeln!(md)?;
    Ok(())
}

/// Π_all of one elicitation round and its makespan bound: from `settings.cache` when it holds
/// this round's plans for the same settings, else from a diverse run (then cached).
fn round_plans(
    problem: &Problem,
    backend: &dyn Backend,
    config: &DiverseConfig,
    prefs: &[Preference],
    settings: &CaseStudy,
    round: usize,
) -> Result<(Vec<Vec<i64>>, i64)> {
    let key = format!(
        "{}-k{}-d{}-r{round}.json",
        problem.name, settings.k, settings.round_dtime
    );
    if let Some(dir) = &settings.cache {
        if let Ok(text) = std::fs::read_to_string(dir.join(&key)) {
            let set = prefsched_model::parse_plans(problem, &text, &key)?;
            return Ok((set.plans, set.bound.context("cached bound")?));
        }
    }
    // As a session's round: `diverse` decides the bound and compiles the preferences with it.
    let out = prefsched_plan::diverse(
        problem,
        backend,
        config,
        &Uncompiled::new(prefs),
        &mut |_| {},
    )?;
    let plans: Vec<Vec<i64>> = out.all.iter().map(|p| p.starts.clone()).collect();
    if let Some(dir) = &settings.cache {
        std::fs::create_dir_all(dir)?;
        let all: Vec<Schedule> = plans
            .iter()
            .map(|s| Schedule::from_starts(problem, s))
            .collect();
        std::fs::write(
            dir.join(&key),
            serde_json::json!({"bound": out.bound, "all": all}).to_string(),
        )?;
    }
    Ok((plans, out.bound))
}

/// Settings of the case study.
pub(crate) struct CaseStudy {
    /// Rounds of Algorithm 1 per elicitation round.
    pub k: usize,
    /// Deterministic time per round.
    pub round_dtime: f64,
    /// Plans shown.
    pub n: usize,
    /// Random seeds of the random baseline.
    pub random_seeds: u64,
    /// Linkage of `cluster`.
    pub linkage: Linkage,
    /// Also measure the variants of `cluster` (linkage × representative × scaling).
    pub variants: bool,
    /// Folder caching each round's plans (same settings → same plans, as the runs are
    /// deterministic).
    pub cache: Option<std::path::PathBuf>,
}

/// Run the case study: three elicitation rounds, each a diverse run and selections; returns the
/// report (Markdown) and writes SVGs into `out_dir`.
pub(crate) fn case_study(
    problem: &Problem,
    backend: &dyn Backend,
    settings: &CaseStudy,
    out_dir: &Path,
) -> Result<String> {
    std::fs::create_dir_all(out_dir)?;
    let features: Vec<String> = ["assembly", "low_stock", "inspection"]
        .map(String::from)
        .to_vec();
    let latent = prefsched_session::case_study_latent();
    let unseen = generated_latent(problem);
    let in_force: [Vec<Preference>; 3] = [vec![], latent[..2].to_vec(), latent.to_vec()];
    let mut md = String::new();
    writeln!(
        md,
        "# Case study: selection over three rounds\n\n`prefsched-bench casestudy` on {} ({} tasks): each round a diverse run (CP-SAT, one worker, k = {}, {} deterministic s per round, α = 1.2), then {} plans shown by each method. Coverage (docs/selection.md) of a latent preference = share of Π_all's value range spanned by the shown plans; best10 = a shown plan lies in Π_all's best 10%. `unseen` = mean over {} generated latent preferences (early / late / grouped for every feature value and agent, precede for every pair of assembly values) that no round optimises.\n",
        problem.name,
        problem.tasks.len(),
        settings.k,
        settings.round_dtime,
        settings.n,
        unseen.len()
    )?;
    let mut summary = String::from(
        "\n## Summary: mean span coverage (P1–P3 | unseen)\n\n| round | plans | cluster | paper | topk | random mean ± sd |\n|---|---|---|---|---|---|\n",
    );
    for (round, prefs) in in_force.iter().enumerate() {
        let started = Instant::now();
        let config = DiverseConfig {
            k: settings.k,
            round_limit: Limit::Deterministic(settings.round_dtime),
            seed_limit: Limit::Deterministic(settings.round_dtime * 5.0),
            ..DiverseConfig::default()
        };
        let (plans, bound) = round_plans(problem, backend, &config, prefs, settings, round)?;
        let makespans: Vec<i64> = plans
            .iter()
            .map(|s| prefsched_plan::makespan(problem, s))
            .collect();
        let forced = Preferences::compile(problem, prefs, bound)?;
        let costs = prefsched_session::plan_costs(problem, &plans, config.a, &forced, bound);
        let latent_c = Preferences::compile(problem, &latent, bound)?;
        let unseen_c = Preferences::compile(problem, &unseen, bound)?;
        let values = |p: &Preferences| -> Vec<Vec<i64>> {
            let per_plan: Vec<Vec<i64>> = plans.iter().map(|s| p.values(s)).collect();
            (0..p.items.len())
                .map(|k| per_plan.iter().map(|v| v[k]).collect())
                .collect()
        };
        let (lv, uv) = (values(&latent_c), values(&unseen_c));
        let mut cfg = SelectConfig::new(features.clone());
        cfg.n = settings.n;
        cfg.linkage = settings.linkage;
        let mut pick = |method: Method, seed: u64| -> Result<prefsched_select::Selection> {
            cfg.method = method;
            cfg.seed = seed;
            Ok(select(problem, &plans, &costs, &cfg)?)
        };
        let cl = pick(Method::Cluster, 42)?;
        let pa = pick(Method::Paper, 42)?;
        let tk = pick(Method::TopK, 42)?;
        let idx = |s: &prefsched_select::Selection| -> Vec<usize> {
            s.chosen.iter().map(|c| c.plan).collect()
        };
        let mut rnd_l = Vec::new();
        let mut rnd_u = Vec::new();
        let mut rnd_first = Vec::new();
        for seed in 0..settings.random_seeds {
            let r = idx(&pick(Method::Random, seed)?);
            rnd_l.push(coverage(&lv, &r));
            rnd_u.push(coverage(&uv, &r).mean_span);
            if seed == 0 {
                rnd_first = r;
            }
        }
        writeln!(
            md,
            "## Round {round}: {}\n\nPreferences in force: {}. Π_all: {} plans (makespan {}–{}, bound {}), {:.1} s.\n",
            ["initial", "after P1 + P2", "after P3"][round],
            if prefs.is_empty() {
                "none".to_string()
            } else {
                prefs.iter().map(|p| p.origin.clone()).collect::<Vec<_>>().join(", ")
            },
            plans.len(),
            makespans.iter().min().unwrap_or(&0),
            makespans.iter().max().unwrap_or(&0),
            bound,
            started.elapsed().as_secs_f64()
        )?;
        writeln!(md, "| method | P1 span | P2 span | P3 span | mean span | best10 share | unseen mean span |\n|---|---|---|---|---|---|---|")?;
        let row = |md: &mut String, name: &str, s: &[usize]| -> Result<f64> {
            let c = coverage(&lv, s);
            let u = coverage(&uv, s);
            writeln!(
                md,
                "| {name} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.3} |",
                c.per_pref[0].span,
                c.per_pref[1].span,
                c.per_pref[2].span,
                c.mean_span,
                c.best10_share,
                u.mean_span
            )?;
            Ok(c.mean_span)
        };
        let c_cl = row(&mut md, "cluster", &idx(&cl))?;
        let c_pa = row(&mut md, "paper", &idx(&pa))?;
        let c_tk = row(&mut md, "topk", &idx(&tk))?;
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let sd = |v: &[f64]| {
            let m = mean(v);
            (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len().max(1) as f64).sqrt()
        };
        let rl: Vec<f64> = rnd_l.iter().map(|c| c.mean_span).collect();
        let per = |k: usize| mean(&rnd_l.iter().map(|c| c.per_pref[k].span).collect::<Vec<_>>());
        writeln!(
            md,
            "| random ({} seeds) | {:.3} | {:.3} | {:.3} | {:.3} ± {:.3} | {:.2} | {:.3} ± {:.3} |\n",
            settings.random_seeds,
            per(0),
            per(1),
            per(2),
            mean(&rl),
            sd(&rl),
            mean(&rnd_l.iter().map(|c| c.best10_share).collect::<Vec<_>>()),
            mean(&rnd_u),
            sd(&rnd_u)
        )?;
        let u = |s: &[usize]| coverage(&uv, s).mean_span;
        writeln!(
            summary,
            "| {round} | {} | {:.3} \\| {:.3} | {:.3} \\| {:.3} | {:.3} \\| {:.3} | {:.3} ± {:.3} \\| {:.3} ± {:.3} |",
            plans.len(),
            c_cl,
            u(&idx(&cl)),
            c_pa,
            u(&idx(&pa)),
            c_tk,
            u(&idx(&tk)),
            mean(&rl),
            sd(&rl),
            mean(&rnd_u),
            sd(&rnd_u)
        )?;
        if settings.variants {
            variant_table(
                &mut md,
                problem,
                &plans,
                &features,
                settings.n,
                &lv,
                &uv,
                prefsched_select::best_plan(&costs),
            )?;
        }
        // What sets the shown clusters apart.
        if let Some(a) = &cl.assignment {
            let groups = members(a);
            writeln!(
                md,
                "Shown by `cluster` (first 5): plan, cluster size, feature order of the cluster:\n"
            )?;
            for c in cl.chosen.iter().take(5) {
                let g = groups
                    .get(c.cluster.unwrap_or(0))
                    .map_or(&[][..], |g| &g[..]);
                writeln!(
                    md,
                    "- plan {} (makespan {}), {} plans: {}",
                    c.plan,
                    makespans[c.plan],
                    c.cluster_size,
                    feature_order(problem, &plans, g, &features)
                )?;
            }
            writeln!(md)?;
        }
        // Scatter plots in latent-cost space, the analogues of the paper's Fig. 4d–f.
        for (a, b, name) in [(0usize, 1usize, "p1-p2"), (1, 2, "p2-p3")] {
            let pts = |s: &[usize]| -> Vec<(f64, f64)> {
                s.iter()
                    .map(|&i| (lv[a][i] as f64, lv[b][i] as f64))
                    .collect()
            };
            let all: Vec<usize> = (0..plans.len()).collect();
            let svg = scatter_svg(
                &format!(
                    "Round {round}: latent {} vs {}",
                    latent[a].origin, latent[b].origin
                ),
                &latent[a].origin,
                &latent[b].origin,
                &[
                    ScatterSeries::new("all plans", pts(&all)),
                    ScatterSeries::new("cluster", pts(&idx(&cl))),
                    ScatterSeries::new("top-k", pts(&idx(&tk))),
                    ScatterSeries::new("random (seed 0)", pts(&rnd_first)),
                ],
            );
            let file = format!("round{round}-{name}.svg");
            std::fs::write(out_dir.join(&file), svg)?;
            writeln!(md, "![{file}](casestudy/{file})")?;
        }
        let key = ColorKey::new(problem, Some("assembly"));
        for (i, c) in cl.chosen.iter().take(3).enumerate() {
            let s = Schedule::from_starts(problem, &plans[c.plan]);
            let file = format!("round{round}-gantt{i}.svg");
            std::fs::write(
                out_dir.join(&file),
                svg_gantt(
                    problem,
                    &s,
                    &key,
                    &format!(
                        "Round {round}, shown plan {} (makespan {})",
                        i + 1,
                        s.makespan
                    ),
                ),
            )?;
            writeln!(md, "![{file}](casestudy/{file})")?;
        }
        writeln!(md)?;
    }
    md.push_str(&summary);
    Ok(md)
}
