//! What the `prefsched` binary's tests share: running it and reading what it printed.
#![allow(dead_code, reason = "each test binary uses a part of the helpers")]

use std::process::{Command, Output};

pub(crate) fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_prefsched"))
}

pub(crate) fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("runs")
}

pub(crate) fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Run and expect exit code 2 (bad input) with every `needle` on stderr.
pub(crate) fn assert_bad_input(args: &[&str], needles: &[&str]) {
    let out = run(args);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: expected {n:?} in {err}");
    }
}
