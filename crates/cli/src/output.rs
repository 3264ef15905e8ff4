//! Terminal and file output helpers.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

/// A spinner on stderr while the solver runs (hidden when stderr is not a terminal).
pub(crate) fn spinner(msg: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new_spinner();
    pb.set_style(
        ProgressStyle::with_template("{spinner} {msg} {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    pb.set_message(msg.to_string());
    pb.enable_steady_tick(Duration::from_millis(100));
    pb
}

/// Columns of the terminal (COLUMNS, else 100).
pub(crate) fn terminal_width() -> usize {
    std::env::var("COLUMNS")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(100)
}

/// The temporary file beside `path` that [`write_atomic`] writes first.
fn temporary(path: &Path) -> Result<PathBuf> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .with_context(|| format!("output path {} has no file name", path.display()))?;
    Ok(dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    )))
}

/// Check, before any work, that `path` can be written: it names a file (not a folder) in an
/// existing folder where a file can be created. Bad input (exit 2) otherwise, so a long solve
/// never ends in "cannot write".
pub(crate) fn check_writable(path: &Path, flag: &str) -> Result<()> {
    let fail = |why: String| Err(crate::bad(format!("{flag} {}: {why}", path.display())));
    if path.is_dir() {
        return fail("is a folder, not a file".into());
    }
    let tmp = match temporary(path) {
        Ok(t) => t,
        Err(_) => return fail("has no file name".into()),
    };
    if let Some(dir) = tmp.parent().filter(|d| !d.is_dir()) {
        return fail(format!("the folder {} does not exist", dir.display()));
    }
    match std::fs::File::create(&tmp) {
        Ok(_) => {
            let _ = std::fs::remove_file(&tmp);
            Ok(())
        }
        Err(e) => fail(format!("cannot be written ({e})")),
    }
}

/// Write a file all at once: to a temporary file beside it, then renamed over it, so a
/// failure never leaves a half-written file.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_all_atomic(&[(path, bytes)])
}

/// Write several files all or none: every one to its temporary file first; only when all are
/// written are they renamed into place (so a failure leaves none of them half-written, and
/// none written beside an old one).
pub(crate) fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<()> {
    let mut written: Vec<(PathBuf, &Path)> = Vec::new();
    let clean = |w: &[(PathBuf, &Path)]| {
        for (tmp, _) in w {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for &(path, bytes) in files {
        let tmp = match temporary(path) {
            Ok(t) => t,
            Err(e) => {
                clean(&written);
                return Err(e);
            }
        };
        let write = || -> std::io::Result<()> {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(bytes)?;
            f.sync_all()
        };
        if let Err(e) = write() {
            let _ = std::fs::remove_file(&tmp);
            clean(&written);
            anyhow::bail!("cannot write {}: {e}", path.display());
        }
        written.push((tmp, path));
    }
    for (k, (tmp, path)) in written.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, path) {
            clean(&written[k..]);
            anyhow::bail!("cannot write {}: {e}", path.display());
        }
    }
    Ok(())
}
