//! Charts of schedules: a text Gantt chart for terminals and an SVG Gantt chart.
//!
//! Both draw one lane per agent (in the problem's agent order) and colour tasks by the value
//! of one feature. Colours are assigned to the sorted feature values, so the same problem and
//! feature always give the same colours.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

use std::collections::BTreeSet;
use std::fmt::Write as _;

use prefsched_model::{FeatureValue, Problem, Schedule};
use unicode_width::{UnicodeWidthChar as _, UnicodeWidthStr as _};

/// Fill colours (SVG) for feature values, in order; they repeat past the end.
const PALETTE: [&str; 10] = [
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7",
    "#9c755f", "#bab0ac",
];
/// ANSI 256-colour backgrounds close to [`PALETTE`].
const ANSI: [u8; 10] = [67, 208, 167, 109, 71, 221, 139, 218, 137, 145];

/// Well-known colour names used as colours when a feature's values are such names.
fn named_colour(value: &str) -> Option<(&'static str, u8)> {
    Some(match value.to_ascii_lowercase().as_str() {
        "red" => ("#e15759", 167),
        "green" => ("#59a14f", 71),
        "orange" => ("#f28e2b", 208),
        "blue" => ("#4e79a7", 67),
        "yellow" => ("#edc948", 221),
        "purple" => ("#b07aa1", 139),
        "pink" => ("#ff9da7", 218),
        "brown" => ("#9c755f", 137),
        "grey" | "gray" => ("#bab0ac", 145),
        _ => return None,
    })
}

/// The colour key of a chart: which feature, and the colour of each of its values.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorKey {
    /// Feature name (`None`: every task the same colour).
    pub feature: Option<String>,
    /// `(value, svg colour, ansi colour)` in sorted value order; the last entry, if its value
    /// is `"(none)"`, is for tasks without the feature.
    pub entries: Vec<(String, String, u8)>,
}

impl ColorKey {
    /// The key for colouring `problem`'s tasks by `feature`.
    pub fn new(problem: &Problem, feature: Option<&str>) -> ColorKey {
        let Some(feature) = feature else {
            return ColorKey {
                feature: None,
                entries: vec![("task".into(), PALETTE[0].into(), ANSI[0])],
            };
        };
        let mut values: BTreeSet<String> = BTreeSet::new();
        let mut missing = false;
        for t in &problem.tasks {
            match t.features.get(feature) {
                Some(v) => {
                    values.insert(v.to_string());
                }
                None => missing = true,
            }
        }
        let all_named = values.iter().all(|v| named_colour(v).is_some());
        let mut entries: Vec<(String, String, u8)> = values
            .into_iter()
            .enumerate()
            .map(|(i, v)| {
                let (svg, ansi) = match named_colour(&v) {
                    Some((s, a)) if all_named => (s.to_string(), a),
                    _ => (PALETTE[i % PALETTE.len()].to_string(), ANSI[i % ANSI.len()]),
                };
                (v, svg, ansi)
            })
            .collect();
        if missing {
            entries.push(("(none)".into(), "#dddddd".into(), 252));
        }
        ColorKey {
            feature: Some(feature.to_string()),
            entries,
        }
    }

    fn entry_of(&self, value: Option<&FeatureValue>) -> usize {
        if self.feature.is_none() {
            return 0;
        }
        let label = value.map_or_else(|| "(none)".to_string(), ToString::to_string);
        self.entries.iter().position(|e| e.0 == label).unwrap_or(0)
    }

    fn entry_of_task(&self, problem: &Problem, task: usize) -> usize {
        let f = self.feature.as_deref();
        self.entry_of(f.and_then(|f| problem.tasks[task].features.get(f)))
    }
}

/// Options of the text chart.
#[derive(Clone, Debug)]
pub struct TextOptions {
    /// Columns for the time axis.
    pub width: usize,
    /// Use ANSI colours.
    pub color: bool,
}

impl Default for TextOptions {
    fn default() -> Self {
        TextOptions {
            width: 100,
            color: false,
        }
    }
}

/// A text Gantt chart: a row per agent, each task a labelled bar `[id--]` (coloured
/// backgrounds with `color`), a milestone (a task of duration 0) a `◆` drawn over the bars, a
/// time axis, and the colour legend.
pub fn text_gantt(
    problem: &Problem,
    schedule: &Schedule,
    key: &ColorKey,
    opts: &TextOptions,
) -> String {
    let width = opts.width.max(10);
    let span = schedule.makespan.max(1) as f64;
    let col = |t: i64| ((t.max(0) as f64 / span) * width as f64).round() as usize;
    // Columns on a terminal, not bytes: "机器人1" takes 7 columns and is 10 bytes long.
    let name_w = problem
        .agents
        .iter()
        .map(|a| a.id.width())
        .max()
        .unwrap_or(5)
        .max(5);
    let pad = |name: &str| " ".repeat(name_w.saturating_sub(name.width()));
    let mut out = String::new();
    for agent in &problem.agents {
        // (milestone, first column, last column exclusive, label, colour entry); milestones
        // sort last, so they are drawn over the bars they sit in.
        let mut bars: Vec<(bool, usize, usize, String, usize)> = schedule
            .tasks
            .iter()
            .filter(|t| t.agent == agent.id)
            .map(|t| {
                let a = col(t.start).min(width - 1);
                let b = col(t.end).clamp(a + 1, width);
                let e = problem
                    .task_index(&t.id)
                    .map_or(0, |i| key.entry_of_task(problem, i));
                (t.end <= t.start, a, b, t.id.clone(), e)
            })
            .collect();
        bars.sort();
        let mut cells: Vec<(char, Option<usize>)> = vec![('·', None); width];
        for (milestone, a, b, label, e) in &bars {
            let w = b - a;
            let text: Vec<char> = if *milestone {
                vec![MILESTONE]
            } else if opts.color {
                let mut s = fit_label(label, w);
                s.resize(w, ' ');
                s
            } else if w == 1 {
                vec!['|']
            } else {
                let mut s = vec!['['];
                s.extend(fit_label(label, w - 2));
                s.resize(w - 1, '-');
                s.push(']');
                s
            };
            for (k, ch) in text.into_iter().enumerate() {
                cells[a + k] = (ch, Some(*e));
            }
        }
        let _ = write!(out, "{}{} ", pad(&agent.id), agent.id);
        let mut current: Option<usize> = None;
        for (ch, e) in cells {
            if opts.color && e != current {
                match e {
                    Some(e) => {
                        let _ = write!(out, "\x1b[48;5;{}m\x1b[38;5;16m", key.entries[e].2);
                    }
                    None => out.push_str("\x1b[0m"),
                }
                current = e;
            }
            out.push(ch);
        }
        if opts.color && current.is_some() {
            out.push_str("\x1b[0m");
        }
        out.push('\n');
    }
    // Time axis: a tick every ~10 columns, or wider apart where the numbers are long.
    let label_len = schedule.makespan.max(0).to_string().len();
    let step = nice_step(schedule.makespan.max(1), width / (label_len + 2).max(10));
    // Room after the last column for the last tick's whole number.
    let mut axis: Vec<char> = vec![' '; width + 1 + schedule.makespan.max(0).to_string().len()];
    let mut t = 0;
    while t <= schedule.makespan {
        let c = col(t);
        for (k, ch) in t.to_string().chars().enumerate() {
            if c + k < axis.len() {
                axis[c + k] = ch;
            }
        }
        t += step;
    }
    let _ = writeln!(
        out,
        "{:>name_w$} {}",
        "t",
        axis.iter().collect::<String>().trim_end()
    );
    if let Some(f) = &key.feature {
        let _ = write!(out, "{:>name_w$} {f}:", "");
        for (v, _, ansi) in &key.entries {
            if opts.color {
                let _ = write!(out, " \x1b[48;5;{ansi}m\x1b[38;5;16m {v} \x1b[0m");
            } else {
                let _ = write!(out, " {v}");
            }
        }
        out.push('\n');
    }
    out
}

/// A task's label in at most `room` cells, each a character of one column: whole when it fits,
/// else cut with "…" (a cut "t19" must not read "t1", another task's id), nothing when not
/// even that fits. A label with characters of other widths (wide CJK, combining marks) is
/// "…": the chart counts one column per character.
fn fit_label(label: &str, room: usize) -> Vec<char> {
    let chars: Vec<char> = label.chars().collect();
    let simple = chars.iter().all(|c| c.width() == Some(1));
    if simple && chars.len() <= room {
        return chars;
    }
    if room == 0 {
        return Vec::new();
    }
    if !simple {
        return vec!['…'];
    }
    let mut out: Vec<char> = chars.into_iter().take(room - 1).collect();
    out.push('…');
    out
}

/// The text chart's mark of a milestone (a task of duration 0).
pub const MILESTONE: char = '◆';

/// A round step (1, 2 or 5 × 10^k) giving about `ticks` ticks over `span`.
fn nice_step(span: i64, ticks: usize) -> i64 {
    let raw = (span as f64 / ticks.max(1) as f64).max(1.0);
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    step as i64
}

/// Escape text for XML/HTML element content and quoted attribute values.
pub fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// The opening of an SVG document: size, white background, a bold title at (`left`, 20).
fn svg_start(width: f64, height: f64, left: f64, title: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{left}" y="20" font-size="14" font-weight="bold">{}</text>"#,
        xml_escape(title)
    );
    s
}

/// An SVG Gantt chart: one lane per agent, a rectangle per task coloured by the key (a
/// `<title>` on each shows id, agent, times and features on hover), a time axis and a legend.
pub fn svg_gantt(problem: &Problem, schedule: &Schedule, key: &ColorKey, title: &str) -> String {
    svg_gantt_to(problem, schedule, key, title, schedule.makespan)
}

/// [`svg_gantt`] with the time axis running to `end` (at least the makespan), so that charts of
/// several plans can share one scale.
pub fn svg_gantt_to(
    problem: &Problem,
    schedule: &Schedule,
    key: &ColorKey,
    title: &str,
    end: i64,
) -> String {
    let end = end.max(schedule.makespan);
    let (left, top, lane_h, plot_w) = (90.0, 40.0, 34.0, 900.0);
    let lanes = problem.agents.len().max(1) as f64;
    let span = end.max(1) as f64;
    let x = |t: i64| left + t as f64 / span * plot_w;
    let legend_y = top + lanes * lane_h + 40.0;
    let height = legend_y + 30.0;
    let width = left + plot_w + 30.0;
    let mut s = svg_start(width, height, left, title);
    for (ai, agent) in problem.agents.iter().enumerate() {
        let y = top + ai as f64 * lane_h;
        let _ = writeln!(
            s,
            r##"<rect x="{left}" y="{y}" width="{plot_w}" height="{lane_h}" fill="{}"/><text x="{}" y="{}" text-anchor="end">{}</text>"##,
            if ai % 2 == 0 { "#f6f6f6" } else { "#ffffff" },
            left - 8.0,
            y + lane_h / 2.0 + 4.0,
            xml_escape(&agent.id)
        );
    }
    // Bars first, then milestones (duration 0) as diamonds on top of the bars they sit in.
    let bars = schedule.tasks.iter().filter(|t| t.end > t.start);
    let milestones = schedule.tasks.iter().filter(|t| t.end <= t.start);
    for t in bars.chain(milestones) {
        let Some(ai) = problem.agent_index(&t.agent) else {
            continue;
        };
        let ti = problem.task_index(&t.id);
        let e = ti.map_or(0, |i| key.entry_of_task(problem, i));
        let (x0, x1) = (x(t.start), x(t.end));
        let y = top + ai as f64 * lane_h + 4.0;
        let features = ti
            .map(|i| {
                problem.tasks[i]
                    .features
                    .iter()
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            })
            .unwrap_or_default();
        let _ = write!(
            s,
            "<g><title>{} ({}): {}–{}{}{}</title>",
            xml_escape(&t.id),
            xml_escape(&t.agent),
            t.start,
            t.end,
            if features.is_empty() { "" } else { "; " },
            xml_escape(&features),
        );
        let h = lane_h - 8.0;
        if t.end <= t.start {
            // A milestone: a diamond centred on its instant, as tall as a bar.
            let _ = writeln!(
                s,
                r##"<path class="milestone" d="M{x0:.2} {y} L{:.2} {:.2} L{x0:.2} {:.2} L{:.2} {:.2} Z" fill="{}" stroke="#333" stroke-width="0.8"/>"##,
                x0 + 6.0,
                y + h / 2.0,
                y + h,
                x0 - 6.0,
                y + h / 2.0,
                key.entries[e].1
            );
        } else {
            let _ = writeln!(
                s,
                r##"<rect x="{x0:.2}" y="{y}" width="{:.2}" height="{h}" fill="{}" stroke="#333" stroke-width="0.6"/>"##,
                (x1 - x0).max(0.5),
                key.entries[e].1
            );
        }
        // Label inside the bar when it fits (about 6 px per character).
        if x1 - x0 > 6.5 * t.id.len() as f64 {
            let _ = write!(
                s,
                r#"<text x="{:.2}" y="{}" font-size="9" fill="black">{}</text>"#,
                x0 + 3.0,
                y + lane_h / 2.0,
                xml_escape(&t.id)
            );
        }
        s.push_str("</g>\n");
    }
    let axis_y = top + lanes * lane_h;
    let _ = writeln!(
        s,
        r##"<line x1="{left}" y1="{axis_y}" x2="{}" y2="{axis_y}" stroke="#333"/>"##,
        left + plot_w
    );
    let step = nice_step(end.max(1), 10);
    let mut t = 0;
    while t <= end {
        let _ = writeln!(
            s,
            r##"<line x1="{0:.2}" y1="{axis_y}" x2="{0:.2}" y2="{1}" stroke="#333"/><text x="{0:.2}" y="{2}" text-anchor="middle">{3}</text>"##,
            x(t),
            axis_y + 4.0,
            axis_y + 16.0,
            t
        );
        t += step;
    }
    let mut lx = left;
    if let Some(f) = &key.feature {
        let _ = writeln!(
            s,
            r#"<text x="{lx}" y="{}">{}:</text>"#,
            legend_y + 10.0,
            xml_escape(f)
        );
        lx += 8.0 + 7.0 * f.len() as f64;
    }
    for (v, c, _) in &key.entries {
        let _ = writeln!(
            s,
            r##"<rect x="{lx}" y="{legend_y}" width="12" height="12" fill="{c}" stroke="#333" stroke-width="0.6"/><text x="{}" y="{}">{}</text>"##,
            lx + 16.0,
            legend_y + 10.0,
            xml_escape(v)
        );
        lx += 30.0 + 7.0 * v.len() as f64;
    }
    s.push_str("</svg>\n");
    s
}

/// One series of a [`scatter_svg`]: a name for the legend and its points.
#[derive(Clone, Debug, PartialEq)]
pub struct ScatterSeries {
    /// Legend name.
    pub name: String,
    /// The points (x, y).
    pub points: Vec<(f64, f64)>,
    /// A short label per point drawn beside its mark ("#3"), or none (empty).
    pub labels: Vec<String>,
}

impl ScatterSeries {
    /// A named series.
    pub fn new(name: &str, points: Vec<(f64, f64)>) -> ScatterSeries {
        ScatterSeries {
            name: name.to_string(),
            points,
            labels: Vec::new(),
        }
    }

    /// A named series whose points carry labels, one per point (e.g. the number a plan has
    /// on its card), drawn beside the marks so that a point can be found on the page.
    pub fn labelled(name: &str, points: Vec<(f64, f64)>, labels: Vec<String>) -> ScatterSeries {
        ScatterSeries {
            labels,
            ..ScatterSeries::new(name, points)
        }
    }
}

/// A coordinate for a tooltip: an integer as such, else one decimal.
fn coordinate(v: f64) -> String {
    if v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

/// An SVG scatter plot of several series over shared axes (the first series is drawn as small
/// grey dots — the background, e.g. every plan —, the others as larger coloured marks on top),
/// with axis ticks, labels and a legend.
pub fn scatter_svg(title: &str, x_label: &str, y_label: &str, series: &[ScatterSeries]) -> String {
    let (left, top, w, h) = (70.0, 40.0, 520.0, 380.0);
    let all = series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |lo: f64, hi: f64| {
        let d = if hi > lo { (hi - lo) * 0.05 } else { 1.0 };
        (lo - d, hi + d)
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let px = |x: f64| left + (x - x0) / (x1 - x0) * w;
    let py = |y: f64| top + h - (y - y0) / (y1 - y0) * h;
    let width = left + w + 190.0;
    let height = top + h + 50.0;
    let mut s = svg_start(width, height, left, title);
    let _ = writeln!(
        s,
        r##"<rect x="{left}" y="{top}" width="{w}" height="{h}" fill="none" stroke="#333"/>"##
    );
    for (lo, hi, vertical) in [(x0, x1, true), (y0, y1, false)] {
        // Whole ticks, counted in integers (no "-0", no drift).
        let step = nice_step(((hi - lo).ceil() as i64).max(1), 6);
        let mut t = (lo / step as f64).ceil() as i64 * step;
        while t as f64 <= hi {
            if vertical {
                let x = px(t as f64);
                let _ = writeln!(
                    s,
                    r##"<line x1="{x:.1}" y1="{}" x2="{x:.1}" y2="{}" stroke="#333"/><text x="{x:.1}" y="{}" text-anchor="middle">{t}</text>"##,
                    top + h,
                    top + h + 4.0,
                    top + h + 16.0
                );
            } else {
                let y = py(t as f64);
                let _ = writeln!(
                    s,
                    r##"<line x1="{}" y1="{y:.1}" x2="{left}" y2="{y:.1}" stroke="#333"/><text x="{}" y="{:.1}" text-anchor="end">{t}</text>"##,
                    left - 4.0,
                    left - 6.0,
                    y + 4.0
                );
            }
            t += step;
        }
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
        left + w / 2.0,
        top + h + 36.0,
        xml_escape(x_label)
    );
    let _ = writeln!(
        s,
        r#"<text transform="translate(16 {}) rotate(-90)" text-anchor="middle">{}</text>"#,
        top + h / 2.0,
        xml_escape(y_label)
    );
    const MARKS: [&str; 5] = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"];
    for (k, series) in series.iter().enumerate() {
        let (color, r) = if k == 0 {
            ("#bbbbbb", 2.0)
        } else {
            (MARKS[(k - 1) % MARKS.len()], 4.5)
        };
        let _ = write!(
            s,
            r#"<g class="series" data-name="{}">"#,
            xml_escape(&series.name)
        );
        // Marks at the same place share one label ("#1, #10"), drawn at the first of them.
        let mut at_place: Vec<((u64, u64), String)> = Vec::new();
        for (n, &(x, y)) in series.points.iter().enumerate() {
            let Some(l) = series.labels.get(n).filter(|l| !l.is_empty()) else {
                continue;
            };
            match at_place
                .iter_mut()
                .find(|(p, _)| *p == (x.to_bits(), y.to_bits()))
            {
                Some((_, all)) => {
                    all.push_str(", ");
                    all.push_str(l);
                }
                None => at_place.push(((x.to_bits(), y.to_bits()), l.clone())),
            }
        }
        for (n, &(x, y)) in series.points.iter().enumerate() {
            if k == 0 {
                let _ = write!(
                    s,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="{r}" fill="{color}"/>"#,
                    px(x),
                    py(y)
                );
                continue;
            }
            let label = series.labels.get(n).map_or("", String::as_str);
            let place = (x.to_bits(), y.to_bits());
            let shared = at_place
                .iter()
                .find(|(p, _)| *p == place)
                .map(|(_, l)| l.as_str())
                // Drawn once, at the first mark of its place.
                .filter(|_| {
                    !series.points[..n]
                        .iter()
                        .any(|&(a, b)| (a.to_bits(), b.to_bits()) == place)
                });
            let tip = {
                let at = format!("{}, {}", coordinate(x), coordinate(y));
                xml_escape(&if label.is_empty() {
                    at
                } else {
                    format!("{label}: {at}")
                })
            };
            // A different shape per series, so overlapping marks stay apart in print.
            let (cx, cy) = (px(x), py(y));
            let _ = match k % 3 {
                1 => write!(
                    s,
                    r#"<circle cx="{cx:.1}" cy="{cy:.1}" r="{r}" fill="none" stroke="{color}" stroke-width="1.8"><title>{tip}</title></circle>"#
                ),
                2 => write!(
                    s,
                    r#"<rect x="{:.1}" y="{:.1}" width="{}" height="{}" fill="none" stroke="{color}" stroke-width="1.8"><title>{tip}</title></rect>"#,
                    cx - r,
                    cy - r,
                    2.0 * r,
                    2.0 * r
                ),
                _ => write!(
                    s,
                    r#"<path d="M{cx:.1} {:.1} L{:.1} {:.1} L{:.1} {:.1} Z" fill="none" stroke="{color}" stroke-width="1.8"><title>{tip}</title></path>"#,
                    cy - r,
                    cx + r,
                    cy + r,
                    cx - r,
                    cy + r
                ),
            };
            if let Some(all) = shared {
                let _ = write!(
                    s,
                    r#"<text class="mark-label" x="{:.1}" y="{:.1}" font-size="10" fill="{color}">{}</text>"#,
                    cx + r + 2.0,
                    cy - r,
                    xml_escape(all)
                );
            }
        }
        s.push_str("</g>\n");
        let ly = top + 10.0 + k as f64 * 18.0;
        let lx = left + w + 16.0;
        let _ = writeln!(
            s,
            r#"<circle cx="{lx}" cy="{ly}" r="{r}" fill="{}" stroke="{color}" stroke-width="1.8"/><text x="{}" y="{}">{} ({})</text>"#,
            if k == 0 { color } else { "none" },
            lx + 10.0,
            ly + 4.0,
            xml_escape(&series.name),
            series.points.len()
        );
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scatter_has_every_point_and_a_legend() {
        let svg = scatter_svg(
            "t",
            "x <cost>",
            "y",
            &[
                ScatterSeries::new("all", vec![(0.0, 0.0), (10.0, 5.0), (3.0, 2.0)]),
                ScatterSeries::new("shown", vec![(10.0, 5.0)]),
            ],
        );
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<circle").count(), 3 + 1 + 2);
        assert!(svg.contains("all (3)") && svg.contains("shown (1)"));
        assert!(svg.contains("x &lt;cost&gt;"));
    }

    #[test]
    fn labelled_marks_carry_their_labels() {
        let svg = scatter_svg(
            "t",
            "x",
            "y",
            &[
                ScatterSeries::new("all", vec![(0.0, 0.0), (1.0, 2.5)]),
                ScatterSeries::labelled(
                    "shown",
                    vec![(0.0, 0.0), (1.0, 2.5)],
                    vec!["#1".into(), "#2".into()],
                ),
            ],
        );
        assert_eq!(svg.matches(r#"class="mark-label""#).count(), 2);
        // Marks at one place share one label; a negative zero tick reads "0".
        let same = scatter_svg(
            "t",
            "x",
            "y",
            &[
                ScatterSeries::new("all", vec![(-30.0, -5.0), (40.0, 20.0)]),
                ScatterSeries::labelled(
                    "shown",
                    vec![(1.0, 2.0), (1.0, 2.0), (3.0, 2.0)],
                    vec!["#1".into(), "#10".into(), "#2".into()],
                ),
            ],
        );
        assert_eq!(same.matches(r#"class="mark-label""#).count(), 2, "{same}");
        assert!(same.contains(">#1, #10</text>") && same.contains(">#2</text>"));
        assert!(!same.contains(">-0<"), "{same}");
        assert!(svg.contains(">#2</text>"), "{svg}");
        assert!(svg.contains("<title>#2: 1, 2.5</title>"), "{svg}");
        // Unlabelled series draw no labels.
        let plain = scatter_svg(
            "t",
            "x",
            "y",
            &[
                ScatterSeries::new("all", vec![(1.0, 1.0)]),
                ScatterSeries::new("shown", vec![(1.0, 1.0)]),
            ],
        );
        assert!(!plain.contains("mark-label"));
    }

    #[test]
    fn nice_steps_are_round() {
        assert_eq!(nice_step(217, 10), 50);
        assert_eq!(nice_step(1000, 10), 100);
        assert_eq!(nice_step(3, 10), 1);
    }

    #[test]
    fn escaping() {
        assert_eq!(xml_escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
    }
}
