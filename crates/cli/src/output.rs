//! Terminal and file output helpers.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

/// Set once standard output is closed: nothing more is printed there.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Print to standard output (the [`outln!`] and [`out!`] macros). A reader that went away
/// (a broken pipe) is remembered and the rest is dropped, so the command goes on and writes
/// its files; other write errors are dropped too (there is nowhere left to report them).
pub(crate) fn print_out(args: std::fmt::Arguments<'_>) {
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if out.write_fmt(args).is_err() {
        STDOUT_CLOSED.store(true, Ordering::Relaxed);
    }
}

/// Whether `e` is, somewhere in its chain, a write to a reader that went away.
pub(crate) fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// A spinner on stderr while the solver runs (hidden when stderr is not a terminal).
pub(crate) fn spinner(msg: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new_spinner();
    pb.set_style(
        ProgressStyle::with_template("{spinner} {msg} {elapsed_precise}")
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

/// The file a write to `path` lands in: `path` itself, or where its symbolic links lead (so
/// a write goes through a link instead of replacing it). An existing folder, device, pipe or
/// socket there is refused: the temporary-file-and-rename of [`write_all_atomic`] would
/// replace it with a plain file.
fn destination(path: &Path) -> std::result::Result<PathBuf, String> {
    let mut p = path.to_path_buf();
    // The limit of links followed, as the kernel's (ELOOP).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p).map_err(|e| format!("cannot be read ({e})"))?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            Ok(m) if m.is_file() => return Ok(p),
            Ok(m) if m.is_dir() => return Err("is a folder, not a file".into()),
            Ok(_) => {
                return Err(
                    "is not a regular file (a device, a pipe or a socket): give a file's path"
                        .into(),
                )
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(p),
            Err(e) => return Err(format!("cannot be written ({e})")),
        }
    }
    Err("has too many levels of symbolic links".into())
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
    let path = &match destination(path) {
        Ok(p) => p,
        Err(why) => return fail(why),
    };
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
    let mut written: Vec<(PathBuf, &Path, &Path)> = Vec::new();
    let clean = |w: &[(PathBuf, &Path, &Path)]| {
        for (tmp, _, _) in w {
            let _ = std::fs::remove_file(tmp);
        }
    };
    let targets: Vec<PathBuf> = files
        .iter()
        .map(|(path, _)| {
            destination(path).map_err(|why| crate::bad(format!("{}: {why}", path.display())))
        })
        .collect::<Result<_>>()?;
    for (&(shown, bytes), path) in files.iter().zip(&targets) {
        let path = path.as_path();
        // A file written over keeps its permissions (the new one would get the default).
        let keep = std::fs::metadata(path).ok().map(|m| m.permissions());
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
            if let Some(p) = &keep {
                f.set_permissions(p.clone())?;
            }
            f.sync_all()
        };
        if let Err(e) = write() {
            let _ = std::fs::remove_file(&tmp);
            clean(&written);
            anyhow::bail!("cannot write {}: {e}", shown.display());
        }
        written.push((tmp, path, shown));
    }
    for (k, (tmp, path, shown)) in written.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, path) {
            clean(&written[k..]);
            anyhow::bail!("cannot write {}: {e}", shown.display());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn a_write_goes_through_a_link_and_keeps_the_files_permissions() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.json");
        std::fs::write(&target, "old").unwrap();
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o600)).unwrap();
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink("target.json", &link).unwrap();
        check_writable(&link, "--out").unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
        let mode = std::fs::metadata(&target).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600);
        // A link to nothing yet: the file is created where it points.
        let dangling = dir.path().join("dangling.json");
        std::os::unix::fs::symlink("made.json", &dangling).unwrap();
        write_atomic(&dangling, b"x").unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.path().join("made.json")).unwrap(),
            "x"
        );
    }

    #[test]
    fn a_device_or_a_folder_is_refused_and_left_as_it_is() {
        let dir = tempfile::tempdir().unwrap();
        for (path, why) in [
            (Path::new("/dev/null"), "not a regular file"),
            (dir.path(), "is a folder"),
        ] {
            let e = check_writable(path, "--out").unwrap_err().to_string();
            assert!(e.contains(why), "{e}");
            let e = write_atomic(path, b"x").unwrap_err().to_string();
            assert!(e.contains(why), "{e}");
        }
        assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
        let cycle = dir.path().join("a");
        std::os::unix::fs::symlink("b", &cycle).unwrap();
        std::os::unix::fs::symlink("a", dir.path().join("b")).unwrap();
        let e = write_atomic(&cycle, b"x").unwrap_err().to_string();
        assert!(e.contains("symbolic links"), "{e}");
    }
}
