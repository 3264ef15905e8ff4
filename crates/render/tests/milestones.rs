//! A task of duration 0 (a milestone) is drawn as a visible marker, on top of the bar it sits
//! in, in the text and the SVG Gantt charts.

use prefsched_model::{parse_problem, Problem, Schedule};
use prefsched_render::{svg_gantt, text_gantt, ColorKey, TextOptions, MILESTONE};

/// L (robot, 10) from 0; the milestone `m` at 5, inside L; `h` (human, 3) after it.
fn problem() -> (Problem, Schedule) {
    let p = parse_problem(
        r#"{"agents": [{"id": "robot"}, {"id": "human", "kind": "human"}],
            "tasks": [
              {"id": "L", "agent": "robot", "duration": 10, "features": {"c": "red"}},
              {"id": "m", "agent": "robot", "duration": 0, "features": {"c": "blue"}},
              {"id": "h", "agent": "human", "duration": 3, "features": {"c": "red"}}
            ],
            "precedences": [["m", "h"]]}"#,
        "milestones.json",
    )
    .unwrap();
    let s = Schedule::from_starts(&p, &[0, 5, 5]);
    (p, s)
}

#[test]
fn the_text_chart_marks_a_milestone_inside_a_bar() {
    let (p, s) = problem();
    let key = ColorKey::new(&p, Some("c"));
    for color in [false, true] {
        let opts = TextOptions { width: 40, color };
        let out = text_gantt(&p, &s, &key, &opts);
        let robot = out.lines().next().unwrap();
        assert_eq!(robot.matches(MILESTONE).count(), 1, "{out}");
        let human = out.lines().nth(1).unwrap();
        assert!(!human.contains(MILESTONE), "{out}");
        if !color {
            // L spans the row; the marker replaces its cell at time 5.
            let cells: Vec<char> = robot.chars().skip("robot ".len()).collect();
            let at = cells.iter().position(|&c| c == MILESTONE).unwrap();
            assert_eq!(
                at,
                (5.0 / s.makespan as f64 * 40.0).round() as usize,
                "{out}"
            );
            assert_eq!(cells[0], '[', "{out}");
        }
    }
}

#[test]
fn the_svg_chart_draws_a_milestone_as_a_diamond_after_the_bars() {
    let (p, s) = problem();
    let svg = svg_gantt(&p, &s, &ColorKey::new(&p, Some("c")), "milestones");
    assert_eq!(svg.matches(r#"class="milestone""#).count(), 1, "{svg}");
    let diamond = svg.find(r#"class="milestone""#).unwrap();
    // Its group's title names it; it comes after every bar, so it is drawn on top.
    let title = svg[..diamond].rfind("<title>").unwrap();
    assert!(
        svg[title..diamond].starts_with("<title>m (robot): 5–5"),
        "{svg}"
    );
    let bars: Vec<usize> = svg
        .match_indices("<rect x=")
        .map(|(k, _)| k)
        .filter(|&k| {
            let tag = &svg[k..k + svg[k..].find("/>").unwrap()];
            tag.contains("stroke-width=\"0.6\"") && !tag.contains("height=\"12\"")
        })
        .collect();
    assert_eq!(bars.len(), 2, "{svg}");
    assert!(bars.iter().all(|&k| k < diamond), "{svg}");
    assert_eq!(
        svg.matches("stroke-width=\"0.6\"/>").count(),
        2 + 2,
        "two bars and two swatches"
    );
}
