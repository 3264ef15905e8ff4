//! The terminal session's commands: how a line of input becomes a command (any other line is
//! a sentence), the help text, and reading a line.

use std::io::BufRead;
use std::path::PathBuf;

use anyhow::{Context, Result};

/// A command of the loop; any other line is a sentence.
#[derive(Debug, PartialEq)]
pub(super) enum Cmd {
    Help,
    Run,
    Show(Option<usize>),
    Pick(usize),
    Why(usize),
    Details,
    List,
    Schedules,
    Undo,
    Remove(usize),
    Edit(usize, i64, Option<bool>),
    Export(PathBuf),
    Save(PathBuf),
    Quit,
    /// A command word with an argument it cannot take ("pick abc", "pick -1"): how to use it.
    Usage(&'static str),
}

/// Whether a command's argument was meant as a number ("-1", "2.5", "#3"), though it is not
/// one a command takes: then the line is that command used wrongly, not a sentence ("pick up
/// the blue parts", "remove red" stay sentences).
fn numeric(arg: &str) -> bool {
    arg.starts_with(|c: char| c.is_ascii_digit() || matches!(c, '-' | '+' | '#'))
}

/// Whether the words after `export`/`save` name a file: one word, or words that end in a
/// file name with an extension ("my session.json"), start with a path ("out/plan one",
/// "./plan one"), or are quoted. Otherwise the line is a sentence ("Export the packing tasks
/// late", "Save the fragile tasks for the end of the day": was a file named "the packing tasks
/// late"; "save the red and/or blue tasks for later" holds a "/" but names no path).
fn names_file(arg: &str) -> bool {
    let arg = arg.trim();
    if !arg.contains(char::is_whitespace) {
        return true;
    }
    let quoted = arg.len() >= 2
        && ((arg.starts_with('"') && arg.ends_with('"'))
            || (arg.starts_with('\'') && arg.ends_with('\'')));
    let last = arg.split_whitespace().last().unwrap_or("");
    let extension = last.rsplit_once('.').is_some_and(|(stem, ext)| {
        !stem.is_empty()
            && ext.len() <= 5
            && ext.starts_with(|c: char| c.is_ascii_alphabetic())
            && ext.chars().all(|c| c.is_ascii_alphanumeric())
    });
    let first = arg.split_whitespace().next().unwrap_or("");
    quoted || extension || first.contains(['/', '\\'])
}

/// A file argument without the quotes that may surround it.
fn unquoted(arg: &str) -> PathBuf {
    let arg = arg.trim();
    let inner = arg
        .strip_prefix('"')
        .and_then(|a| a.strip_suffix('"'))
        .or_else(|| arg.strip_prefix('\'').and_then(|a| a.strip_suffix('\'')))
        .unwrap_or(arg);
    PathBuf::from(inner)
}

impl Cmd {
    /// The command a line is, if it is one (a leading `:` is allowed).
    pub(super) fn parse(line: &str) -> Option<Cmd> {
        let line = line.trim().trim_start_matches(':');
        let words: Vec<&str> = line.split_whitespace().collect();
        let lower: Vec<String> = words.iter().map(|w| w.to_lowercase()).collect();
        let num = |i: usize| -> Option<usize> { words.get(i)?.parse().ok() };
        let w: Vec<&str> = lower.iter().map(String::as_str).collect();
        // A file name is the rest of the line (it may hold spaces: see `names_file`).
        let rest = {
            let after = line.trim_start();
            let cut = after.find(char::is_whitespace).unwrap_or(after.len());
            after[cut..].trim()
        };
        // For `export` and `save`: `None` when the rest is a sentence, else the file it names
        // (`None` inside when it names none).
        let file =
            names_file(rest).then(|| Some(unquoted(rest)).filter(|p| !p.as_os_str().is_empty()));
        const EXPORT: &str = "export FILE: write the whole session as JSON to FILE";
        const SAVE: &str = "save FILE: write the picked schedule as JSON to FILE";
        const SHOW: &str = "show [N]: N is the number of a shown schedule, from 1";
        const PICK: &str = "pick N: N is the number of a shown schedule, from 1";
        const WHY: &str = "why N: N is the number of a shown schedule, from 1";
        const REMOVE: &str = "remove N: N is the number of a preference in list, from 1";
        const EDIT: &str = "edit N W [hard|soft]: N is the number of a preference in list, \
                            W its new weight (a whole number from 1), then hard or soft if you \
                            want to change that too";
        Some(match w.as_slice() {
            ["help"] | ["?"] => Cmd::Help,
            ["run"] | ["next"] | ["r"] => Cmd::Run,
            ["show"] => Cmd::Show(None),
            // Not a number where one belongs, or more than the command takes: the command's
            // usage, not a sentence.
            ["show", _] if num(1).is_some() => Cmd::Show(num(1)),
            ["show", a, ..] if numeric(a) => Cmd::Usage(SHOW),
            ["pick", _] if num(1).is_some() => Cmd::Pick(num(1)?),
            ["pick"] => Cmd::Usage(PICK),
            ["pick", a, ..] if numeric(a) => Cmd::Usage(PICK),
            ["why", _] if num(1).is_some() => Cmd::Why(num(1)?),
            ["why"] => Cmd::Usage(WHY),
            ["why", a, ..] if numeric(a) => Cmd::Usage(WHY),
            ["details"] => Cmd::Details,
            ["list"] | ["prefs"] | ["preferences"] => Cmd::List,
            ["schedules"] | ["plans"] => Cmd::Schedules,
            ["undo"] => Cmd::Undo,
            ["remove", _] if num(1).is_some() => Cmd::Remove(num(1)?),
            ["remove"] => Cmd::Usage(REMOVE),
            ["remove", a, ..] if numeric(a) => Cmd::Usage(REMOVE),
            ["edit", _, b] | ["edit", _, b, "hard" | "soft"]
                if num(1).is_some() && b.parse::<i64>().is_ok() =>
            {
                Cmd::Edit(num(1)?, b.parse().ok()?, w.get(3).map(|h| *h == "hard"))
            }
            ["edit"] => Cmd::Usage(EDIT),
            ["edit", a, ..] if numeric(a) => Cmd::Usage(EDIT),
            // No name, or an empty one in quotes (`export ""`): the usage.
            ["export", ..] if file.is_some() => {
                file.flatten().map_or(Cmd::Usage(EXPORT), Cmd::Export)
            }
            ["save", ..] if file.is_some() => file.flatten().map_or(Cmd::Usage(SAVE), Cmd::Save),
            ["quit"] | ["exit"] | ["q"] => Cmd::Quit,
            _ => return None,
        })
    }
}

pub(super) const HELP: &str = "\
Say what you want in plain words (\"Finish the red assembly as early as possible\"), or:
  run              run the next round with the preferences in force
  show [N]         the Gantt chart of schedule N of the last round (default: the best)
  schedules        the last round's schedules again
  pick N           pick schedule N of the last round as the final schedule
  why N            what each preference costs schedule N (re-solves without each one)
  details          show (or hide again) the solver's arithmetic: penalties λ and costs
  list             the preferences in force
  undo             remove the preference added last
  remove N         remove preference N
  edit N W [hard|soft]  give preference N weight W (and make it hard or soft)
  save FILE        write the picked schedule as JSON
  export FILE      write the whole session as JSON (quote a name of several words
                   without an extension: export \"my session\")
  quit             end (everything is saved; continue later with --resume)";

/// One line of input, `None` at its end. A line that is not UTF-8 does not end the session:
/// its undecodable bytes read as U+FFFD (said so on stderr), so the line is refused as any
/// line without meaning is, and the session goes on.
pub(super) fn read_line(input: &mut dyn BufRead) -> Result<Option<String>> {
    let mut bytes = Vec::new();
    let n = input
        .read_until(b'\n', &mut bytes)
        .context("reading standard input")?;
    if n == 0 {
        return Ok(None);
    }
    let line = match String::from_utf8(bytes) {
        Ok(line) => line,
        Err(e) => {
            eprintln!("note: that line is not UTF-8 text; its undecodable bytes read as \u{fffd}");
            String::from_utf8_lossy(e.as_bytes()).into_owned()
        }
    };
    Ok(Some(line.trim_end_matches(['\n', '\r']).to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_and_sentences() {
        assert_eq!(Cmd::parse("run"), Some(Cmd::Run));
        assert_eq!(Cmd::parse(":next"), Some(Cmd::Run));
        assert_eq!(Cmd::parse("show 3"), Some(Cmd::Show(Some(3))));
        assert_eq!(Cmd::parse("Show"), Some(Cmd::Show(None)));
        assert_eq!(Cmd::parse("pick 2"), Some(Cmd::Pick(2)));
        assert_eq!(
            Cmd::parse("edit 1 5 hard"),
            Some(Cmd::Edit(1, 5, Some(true)))
        );
        assert_eq!(Cmd::parse("edit 1 5"), Some(Cmd::Edit(1, 5, None)));
        assert_eq!(
            Cmd::parse("export out.json"),
            Some(Cmd::Export("out.json".into()))
        );
        // sentences that start like a command are sentences
        assert_eq!(Cmd::parse("show the red assembly first"), None);
        assert_eq!(Cmd::parse("pick up the blue parts early"), None);
        assert_eq!(Cmd::parse("run the inspections together"), None);
        assert_eq!(Cmd::parse("remove red"), None);
        assert_eq!(Cmd::parse("pick abc"), None);
        // a number meant, but not one: the command's usage
        for line in ["pick -1", "pick 2.5", "why #3", "show -2", "remove -1"] {
            assert!(matches!(Cmd::parse(line), Some(Cmd::Usage(_))), "{line}");
        }
        // a command without what it needs, or with more than it takes: its usage
        for line in [
            "pick",
            "why",
            "remove",
            "edit",
            "edit 1",
            "edit 1 NaN",
            "edit 1 5 maybe",
            "pick 2 3",
            "show 3 4",
            "why 1 2",
            "save",
            "export",
        ] {
            assert!(matches!(Cmd::parse(line), Some(Cmd::Usage(_))), "{line}");
        }
        // a file name may hold spaces
        assert_eq!(
            Cmd::parse("export my session.json"),
            Some(Cmd::Export("my session.json".into()))
        );
        assert_eq!(
            Cmd::parse(":save  plan one.json "),
            Some(Cmd::Save("plan one.json".into()))
        );
        assert_eq!(
            Cmd::parse("export \"my session\""),
            Some(Cmd::Export("my session".into()))
        );
        assert_eq!(
            Cmd::parse("save out/plan one"),
            Some(Cmd::Save("out/plan one".into()))
        );
        assert_eq!(
            Cmd::parse("export final"),
            Some(Cmd::Export("final".into()))
        );
        // several words that name no file: a sentence
        assert_eq!(Cmd::parse("Export the packing tasks late"), None);
        assert_eq!(
            Cmd::parse("Save the fragile tasks for the end of the day"),
            None
        );
        assert_eq!(Cmd::parse("save the inspections for last."), None);
        assert_eq!(Cmd::parse("save the red and/or blue tasks for later"), None);
        assert!(matches!(Cmd::parse("export \"\""), Some(Cmd::Usage(_))));
    }
}
