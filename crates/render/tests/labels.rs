//! The text chart never shows a cut label that reads as another task's id, lines up agent
//! names of any script, and prints the last tick's whole number.

use prefsched_model::{parse_problem, Schedule};
use prefsched_render::{text_gantt, ColorKey, TextOptions};

#[test]
fn a_label_that_does_not_fit_is_cut_with_an_ellipsis_and_names_line_up() {
    // t19 is short and sits in a narrow bar; t1 is a real task elsewhere.
    let p = parse_problem(
        r#"{"agents": [{"id": "机器人1"}, {"id": "arm"}],
            "tasks": [
              {"id": "t1", "agent": "机器人1", "duration": 1000000000000},
              {"id": "t19", "agent": "arm", "duration": 50000000000},
              {"id": "t2", "agent": "arm", "duration": 950000000000}
            ]}"#,
        "labels.json",
    )
    .unwrap();
    let s = Schedule::from_starts(&p, &[0, 0, 50_000_000_000]);
    let key = ColorKey::new(&p, None);
    let out = text_gantt(
        &p,
        &s,
        &key,
        &TextOptions {
            width: 60,
            color: false,
        },
    );
    let lines: Vec<&str> = out.lines().collect();
    let arm = lines[1];
    assert!(!arm.contains("[t1]") && !arm.contains("[t1-"), "{out}");
    assert!(arm.contains('…'), "{out}");
    // Both rows start their chart in the same terminal column: 机器人1 is 7 columns wide.
    use unicode_width::UnicodeWidthStr as _;
    let bar_at = |line: &str| line[..line.find('[').unwrap()].width();
    assert_eq!(bar_at(lines[0]), bar_at(arm), "{out}");
    // The axis ends with the whole last tick, and ticks do not run into each other.
    let axis = lines[2];
    assert!(axis.trim_end().ends_with("1000000000000"), "{out}");
    let ticks: Vec<&str> = axis.split_whitespace().skip(1).collect();
    assert!(ticks.len() >= 2, "{out}");
    for t in ticks {
        assert!(
            t.parse::<i64>().is_ok_and(|v| v % 100_000_000_000 == 0),
            "{out}"
        );
    }
}
