//! The DLL's fallback log, for errors with no run event log to go to (MODE 0 failed before
//! the log could be opened, MODE 1 before MODE 0).

use std::fs::OpenOptions;
use std::io::Write;
use std::path::PathBuf;

use crate::mooring::config::LOG_DIR_ENV;
use crate::mooring::log::{write_one_line, write_stamp};

/// Appends one line to the fallback log used when no run log is open (MODE 0 failed before
/// the log could be opened, MODE 1 before MODE 0): `$FUZZYMOOR_LOG_DIR/fuzzymoor-fallback.log`,
/// else `fuzzymoor-fallback.log` in the working directory; a missing `$FUZZYMOOR_LOG_DIR` is
/// created, as the run logs' folder is. Failures are ignored (there is nowhere left to report
/// them; ERRORFLAG still carries the code). Returns the path written.
pub fn fallback_line(time: f64, level: &str, message: std::fmt::Arguments<'_>) -> Option<PathBuf> {
    let dir = std::env::var_os(LOG_DIR_ENV)
        .filter(|v| !v.is_empty())
        .map_or_else(|| PathBuf::from("."), PathBuf::from);
    // A folder that does not exist yet would lose the line (the run logs create theirs).
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join(FALLBACK_FILE_NAME);
    let mut f = append_no_follow(&path).ok()?;
    let mut line = Vec::with_capacity(256);
    write_stamp(&mut line).ok()?;
    #[allow(clippy::cast_possible_truncation)]
    let t = time as f32;
    write!(line, " t={t} {level} ").ok()?;
    write_one_line(&mut line, message).ok()?;
    writeln!(line).ok()?;
    f.write_all(&line).ok()?;
    Some(path)
}

/// Opens `path` for appending, creating it if missing; never follows a symlink at `path` (unix:
/// `O_NOFOLLOW`), so the fallback log cannot be redirected outside its folder.
fn append_no_follow(path: &std::path::Path) -> std::io::Result<std::fs::File> {
    let mut o = OpenOptions::new();
    o.create(true).append(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.custom_flags(libc::O_NOFOLLOW);
    }
    o.open(path)
}

/// File name of the fallback log.
pub const FALLBACK_FILE_NAME: &str = "fuzzymoor-fallback.log";
