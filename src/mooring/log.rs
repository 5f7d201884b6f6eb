//! Log files of one run, named per run so runs never overwrite each other:
//!
//! * `<prefix>-<UTC>-p<pid>-<n>.events.log` — warnings, errors (with code, file, line, cause),
//!   alarms, pad releases; flushed after every line because the host may abort without
//!   finishing the run.
//!   At MODE 99 it gets one machine-readable `INFO SUMMARY unit=<k> …` line per platform (the
//!   run's extremes and alarm counts over every committed step, independent of the CSV and its
//!   decimation; format in [`super::Plugin::finish`]) and the `MODE 99:` totals line last.
//! * `<prefix>-<UTC>-p<pid>-<n>.csv` — one row per committed predictor step (every
//!   `decimation` steps); buffered, flushed every [`CSV_FLUSH_ROWS`] rows, on events and at MODE 99.
//! * `<prefix>-<UTC>-p<pid>-<n>.<ext>` — a front-end's own per-run files
//!   ([`RunLog::create_companion`]), e.g. the raw-call diagnostic log.
//!
//! Writing never allocates after [`RunLog::open`]: the buffers are sized there and numbers are
//! formatted by `core::fmt` on the stack.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use super::error::CoreError;
use super::platform::{Platform, PlatformResult, Quantity};

/// CSV rows between two flushes.
pub const CSV_FLUSH_ROWS: u32 = 50;
const BUF_BYTES: usize = 256 * 1024;

/// The open log files of a run.
#[derive(Debug)]
pub struct RunLog {
    events_path: PathBuf,
    events: BufWriter<File>,
    csv_path: Option<PathBuf>,
    csv: Option<BufWriter<File>>,
    rows_since_flush: u32,
    row: Vec<u8>,
    /// Folder and `<prefix>-<UTC>-p<pid>-<n>` stem shared by the run's files.
    stem: PathBuf,
    decimation: u32,
    /// Set by the first write failure: nothing more is written for the run.
    disabled: bool,
}

/// UTC civil date-time of a UNIX time (s): (year, month, day, hour, minute, second).
#[must_use]
pub fn civil_utc(unix: u64) -> (i64, u32, u32, u32, u32, u32) {
    // Days-from-civil inverse (H. Hinnant's public-domain algorithm, "chrono-Compatible
    // Low-Level Date Algorithms").
    let days = i64::try_from(unix / 86_400).unwrap_or(0);
    let secs = unix % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    let t = u32::try_from(secs).unwrap_or(0);
    (
        y,
        u32::try_from(m).unwrap_or(1),
        u32::try_from(d).unwrap_or(1),
        t / 3600,
        (t / 60) % 60,
        t % 60,
    )
}

fn now_unix() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

/// Writes the current UTC time as `YYYY-MM-DDTHH:MM:SSZ` without allocating.
pub fn write_stamp(w: &mut impl Write) -> std::io::Result<()> {
    let (y, mo, d, h, mi, s) = civil_utc(now_unix());
    write!(w, "{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}Z")
}

impl RunLog {
    /// Creates the run's log files in `dir` (created if missing). `<n>` is the next value of
    /// `run_counter` whose names are still free: a front-end keeps one counter per process, so
    /// the runs of a process count up.
    ///
    /// # Errors
    /// [`CoreError::LogIo`] naming the file.
    pub fn open(
        dir: &Path,
        prefix: &str,
        csv: bool,
        decimation: u32,
        platforms: &[Platform],
        run_counter: &AtomicU32,
    ) -> Result<Self, CoreError> {
        let io = |path: &Path, source| CoreError::LogIo {
            path: path.to_path_buf(),
            source,
        };
        ensure_folder(dir).map_err(|e| io(dir, e))?;
        let (y, mo, d, h, mi, s) = civil_utc(now_unix());
        let pid = std::process::id();
        let (base, events_file) = loop {
            let n = run_counter.fetch_add(1, Ordering::Relaxed) + 1;
            let base = format!("{prefix}-{y:04}{mo:02}{d:02}T{h:02}{mi:02}{s:02}Z-p{pid}-{n}");
            let path = dir.join(format!("{base}.events.log"));
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(f) => break (base, (path, f)),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io(&path, e)),
            }
        };
        let stem = dir.join(&base);
        let (csv_path, csv) = if csv {
            let (p, f) = create_new_unique(&stem, "csv")?;
            (Some(p), Some(BufWriter::with_capacity(BUF_BYTES, f)))
        } else {
            (None, None)
        };
        let mut log = Self {
            events_path: events_file.0,
            events: BufWriter::with_capacity(16 * 1024, events_file.1),
            csv_path,
            csv,
            rows_since_flush: 0,
            row: Vec::with_capacity(row_capacity(platforms)),
            stem,
            decimation,
            disabled: false,
        };
        log.write_headers(platforms)?;
        Ok(log)
    }

    /// Creates the run's log files (as [`RunLog::open`]) in the first folder of `dirs` where
    /// that works, and returns the log with the failure of every folder tried before it (empty
    /// when the first folder worked), so the caller can say where the logs went and why.
    ///
    /// # Errors
    /// When no folder works: [`CoreError::LogIo`] of the first folder, whose cause also names
    /// every fallback folder tried and its cause.
    pub fn open_first(
        dirs: &[PathBuf],
        prefix: &str,
        csv: bool,
        decimation: u32,
        platforms: &[Platform],
        run_counter: &AtomicU32,
    ) -> Result<(Self, Vec<CoreError>), CoreError> {
        let mut failures = Vec::new();
        for dir in dirs {
            match Self::open(dir, prefix, csv, decimation, platforms, run_counter) {
                Ok(log) => return Ok((log, failures)),
                Err(e) => failures.push(e),
            }
        }
        let mut rest = failures.into_iter();
        let Some(first) = rest.next() else {
            return Err(CoreError::LogIo {
                path: PathBuf::new(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no log folder given"),
            });
        };
        let others: Vec<String> = rest.map(|e| e.to_string()).collect();
        Err(match first {
            CoreError::LogIo { path, source } if !others.is_empty() => CoreError::LogIo {
                path,
                source: std::io::Error::new(
                    source.kind(),
                    format!(
                        "{source}; no fallback log folder is usable either ({})",
                        others.join("; ")
                    ),
                ),
            },
            e => e,
        })
    }

    /// The folder holding the run's log files.
    #[must_use]
    pub fn dir(&self) -> &Path {
        self.stem.parent().unwrap_or(Path::new("."))
    }

    /// Path of the event log.
    #[must_use]
    pub fn events_path(&self) -> &Path {
        &self.events_path
    }

    /// Path of the per-step CSV, if enabled.
    #[must_use]
    pub fn csv_path(&self) -> Option<&Path> {
        self.csv_path.as_deref()
    }

    /// Creates a new file `<stem>.<ext>` beside the run's other logs (a front-end's own
    /// per-run log, e.g. of the raw calls it receives) and returns its path and handle.
    ///
    /// # Errors
    /// [`CoreError::LogIo`] naming the file.
    pub fn create_companion(&self, ext: &str) -> Result<(PathBuf, File), CoreError> {
        create_new_unique(&self.stem, ext)
    }

    /// Replaces the CSV writer by an unbuffered one on `file` (tests inject a failing file).
    #[cfg(test)]
    pub(crate) fn set_csv_file(&mut self, file: File) {
        self.csv = Some(BufWriter::with_capacity(1, file));
    }

    /// CSV decimation (rows every n committed steps).
    #[must_use]
    pub fn decimation(&self) -> u32 {
        self.decimation
    }

    fn write_headers(&mut self, platforms: &[Platform]) -> Result<(), CoreError> {
        if let Some(w) = &mut self.csv {
            let r = (|| -> std::io::Result<()> {
                write!(w, "step,time_s")?;
                for (i, p) in platforms.iter().enumerate() {
                    let u = i + 1;
                    write!(
                        w,
                        ",u{u}_sd,u{u}_rate,u{u}_damp_level,u{u}_resilience_level,u{u}_c_Nspm,u{u}_k_Npm,\
u{u}_Fx_N,u{u}_Fy_N,u{u}_Fz_N,u{u}_Mx_Nm,u{u}_My_Nm,u{u}_Mz_Nm,u{u}_pad_pull_N,u{u}_pad_shear_N,\
u{u}_power_W,u{u}_ramp,u{u}_attached,u{u}_alarm_stroke,u{u}_alarm_leg_force,u{u}_alarm_holding,\
u{u}_util_stroke,u{u}_util_leg_force,u{u}_util_holding"
                    )?;
                    for l in 1..=p.legs {
                        write!(w, ",u{u}_stroke{l}_m")?;
                    }
                    for l in 1..=p.legs {
                        write!(w, ",u{u}_leg_force{l}_N")?;
                    }
                }
                writeln!(w)
            })();
            let path = self.csv_path.clone().unwrap_or_default();
            r.map_err(|e| CoreError::LogIo { path, source: e })?;
        }
        Ok(())
    }

    /// Writes one event line `<UTC> t=<TIME> <LEVEL> <message>` and flushes it.
    ///
    /// # Errors
    /// [`CoreError::LogIo`].
    pub fn event(
        &mut self,
        time: f64,
        level: &str,
        message: std::fmt::Arguments<'_>,
    ) -> Result<(), CoreError> {
        if self.disabled {
            return Err(CoreError::LogIo {
                path: self.events_path.clone(),
                source: std::io::Error::other("logging is disabled after an earlier failure"),
            });
        }
        self.write_event(time, level, message)
            .inspect_err(|e| self.disable(time, e))
    }

    /// True once a write failed: the run's logging is off.
    #[must_use]
    pub fn is_disabled(&self) -> bool {
        self.disabled
    }

    /// Turns the run's logging off after `failure`, reporting it once on stderr and once in the
    /// event log (when that write still works). Does nothing when already disabled.
    pub fn disable(&mut self, time: f64, failure: &CoreError) {
        if self.disabled {
            return;
        }
        self.disabled = true;
        eprintln!("fuzzymoor: {failure}; logging is disabled for the rest of this run");
        let _ = self.write_event(
            time,
            "ERROR",
            format_args!("{failure}; logging is disabled for the rest of this run"),
        );
    }

    fn write_event(
        &mut self,
        time: f64,
        level: &str,
        message: std::fmt::Arguments<'_>,
    ) -> Result<(), CoreError> {
        let w = &mut self.events;
        // TIME arrives as REAL*4: print it at that precision ("t=0.1", not 0.10000000149).
        #[allow(clippy::cast_possible_truncation)]
        let t = time as f32;
        let r = (|| -> std::io::Result<()> {
            write_stamp(w)?;
            write!(w, " t={t} {level} ")?;
            write_one_line(w, message)?;
            writeln!(w)?;
            w.flush()
        })();
        r.map_err(|e| CoreError::LogIo {
            path: self.events_path.clone(),
            source: e,
        })
    }

    /// Writes the CSV row of committed step `step` if it falls on the decimation.
    ///
    /// # Errors
    /// [`CoreError::LogIo`].
    pub fn row(
        &mut self,
        step: u64,
        time: f64,
        platforms: &[Platform],
        results: &[PlatformResult],
        alarms: &[[super::platform::AlarmLevel; 3]],
    ) -> Result<(), CoreError> {
        if self.disabled {
            return Ok(());
        }
        let Some(w) = &mut self.csv else {
            return Ok(());
        };
        if !step.is_multiple_of(u64::from(self.decimation)) {
            return Ok(());
        }
        let n = format_row(&mut self.row, step, time, platforms, results, alarms);
        let r = w.write_all(&self.row[..n]);
        let mut r = r;
        self.rows_since_flush += 1;
        if r.is_ok() && self.rows_since_flush >= CSV_FLUSH_ROWS {
            self.rows_since_flush = 0;
            r = w.flush();
        }
        r.map_err(|e| CoreError::LogIo {
            path: self.csv_path.clone().unwrap_or_default(),
            source: e,
        })
        .inspect_err(|e| self.disable(time, e))
    }

    /// Flushes every file.
    ///
    /// # Errors
    /// [`CoreError::LogIo`] naming the first file that failed.
    pub fn flush(&mut self) -> Result<(), CoreError> {
        self.rows_since_flush = 0;
        let pairs: [(Option<&mut BufWriter<File>>, &Path); 2] = [
            (Some(&mut self.events), self.events_path.as_path()),
            (
                self.csv.as_mut(),
                self.csv_path.as_deref().unwrap_or(Path::new("")),
            ),
        ];
        for (w, p) in pairs {
            if let Some(w) = w {
                w.flush().map_err(|e| CoreError::LogIo {
                    path: p.to_path_buf(),
                    source: e,
                })?;
            }
        }
        Ok(())
    }
}

/// Creates the folder `dir` (and its parents) if missing and checks that it is a folder: a
/// regular file, FIFO or device at the name is reported as what it is.
fn ensure_folder(dir: &Path) -> std::io::Result<()> {
    let created = std::fs::create_dir_all(dir);
    match std::fs::metadata(dir) {
        Ok(meta) if meta.is_dir() => Ok(()),
        Ok(meta) => {
            let kind = super::files::special_kind(&meta).unwrap_or("a regular file");
            Err(std::io::Error::new(
                std::io::ErrorKind::NotADirectory,
                format!("is {kind}, not a folder"),
            ))
        }
        Err(e) => Err(created.err().unwrap_or(e)),
    }
}

/// Most suffixes [`create_new_unique`] tries before giving up.
const MAX_SUFFIX: u32 = 1000;

/// Creates a new file `<stem>.<ext>`, or `<stem>.<k>.<ext>` (k = 2, 3, ...) when that name is
/// taken. Create-new semantics (`O_CREAT | O_EXCL`): an existing file is never truncated or
/// overwritten and a symlink at the name is never followed, so a log never writes outside its
/// folder.
///
/// # Errors
/// [`CoreError::LogIo`] naming the file.
pub fn create_new_unique(stem: &Path, ext: &str) -> Result<(PathBuf, File), CoreError> {
    let mut last = None;
    for k in 1..=MAX_SUFFIX {
        let mut name = stem.as_os_str().to_os_string();
        if k > 1 {
            name.push(format!(".{k}"));
        }
        name.push(".");
        name.push(ext);
        let path = PathBuf::from(name);
        match OpenOptions::new().write(true).create_new(true).open(&path) {
            Ok(f) => return Ok((path, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some((path, e)),
            Err(source) => return Err(CoreError::LogIo { path, source }),
        }
    }
    let (path, source) = last.unwrap_or_else(|| {
        (
            stem.to_path_buf(),
            std::io::Error::from(std::io::ErrorKind::AlreadyExists),
        )
    });
    Err(CoreError::LogIo { path, source })
}

/// Writes `message` to `w` as one line: every control character (a newline, a carriage
/// return, ...) is written escaped (`\n`, `\r`, `\u{1b}`), so no text that reaches a log
/// (platform names, paths, file contents quoted in errors) can start a forged line such as a
/// `SUMMARY`. Never allocates.
///
/// # Errors
/// The writer's error.
pub fn write_one_line(w: &mut impl Write, message: std::fmt::Arguments<'_>) -> std::io::Result<()> {
    struct OneLine<'a, W: Write> {
        w: &'a mut W,
        err: Option<std::io::Error>,
    }
    impl<W: Write> std::fmt::Write for OneLine<'_, W> {
        fn write_str(&mut self, s: &str) -> std::fmt::Result {
            let mut rest = s;
            while let Some(i) = rest.find(char::is_control) {
                let c = rest[i..].chars().next().unwrap_or('\0');
                let r = self
                    .w
                    .write_all(&rest.as_bytes()[..i])
                    .and_then(|()| write!(self.w, "{}", c.escape_debug()));
                if let Err(e) = r {
                    self.err = Some(e);
                    return Err(std::fmt::Error);
                }
                rest = &rest[i + c.len_utf8()..];
            }
            self.w.write_all(rest.as_bytes()).map_err(|e| {
                self.err = Some(e);
                std::fmt::Error
            })
        }
    }
    let mut o = OneLine { w, err: None };
    match std::fmt::write(&mut o, message) {
        Ok(()) => Ok(()),
        Err(_) => Err(o
            .err
            .unwrap_or_else(|| std::io::Error::other("formatting failed"))),
    }
}

/// Exact powers of ten representable in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// `1 / 10^k` for the exponents of [`POW10`], each the correctly rounded quotient (the same
/// bits a division at run time gives), so the formatter needs no division.
const INV_POW10: [f64; 23] = {
    let mut t = [0.0; 23];
    let mut k = 0;
    while k < t.len() {
        t[k] = 1.0 / POW10[k];
        k += 1;
    }
    t
};

fn pow10(e: i32) -> f64 {
    match e.unsigned_abs() as usize {
        k if k < POW10.len() && e >= 0 => POW10[k],
        k if k < POW10.len() => INV_POW10[k],
        _ => 10f64.powi(e),
    }
}

/// "00" "01" … "99": two decimal digits per lookup.
const DIGIT_PAIRS: [u8; 200] = {
    let mut t = [0u8; 200];
    let mut i = 0;
    while i < 100 {
        t[2 * i] = b'0' + (i / 10) as u8;
        t[2 * i + 1] = b'0' + (i % 10) as u8;
        i += 1;
    }
    t
};

/// Bytes of one CSV field chunk: the comma and the longest number [`push_sci`] writes
/// (`-1.234567e-308`, 14 bytes) fit, so every field is copied as one fixed-width chunk and
/// the row cursor advances by the field's real length (≤ `FIELD − 1`).
const FIELD: usize = 16;

/// Bytes a CSV row of `platforms` needs in the row buffer: the step (≤ 20 digits) and time
/// (≤ 48 bytes) columns, at most `FIELD − 1` bytes per number, the overhang of the last
/// fixed-width chunk and the newline.
#[must_use]
pub fn row_capacity(platforms: &[Platform]) -> usize {
    let fields: usize = platforms.iter().map(|p| 23 + 2 * p.legs).sum();
    70 + fields * (FIELD - 1) + 2
}

/// Writes the decimal digits of `v` into `chunk` from `start`; returns the end index.
fn format_u64(chunk: &mut [u8; 24], start: usize, mut v: u64) -> usize {
    let mut d = [0u8; 20];
    let mut i = d.len();
    loop {
        i -= 1;
        d[i] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    let n = d.len() - i;
    chunk[start..start + n].copy_from_slice(&d[i..]);
    start + n
}

/// Writes `t` into `out` exactly as `format!("{t}")` does (the shortest decimal that reads back
/// as `t`, without an exponent) and returns the length. The digits come from `zmij` (a
/// Schubfach formatter, many times cheaper than core's): it returns the same shortest digits
/// except that, when the value lies exactly halfway between two shortest candidates, it takes
/// the even one and core the upper one; that case is detected exactly and the upper one taken.
/// The few values whose halfway test would not be exact in f64 go through core's formatter.
fn format_f32(out: &mut [u8; 64], t: f32) -> usize {
    if !t.is_finite() || t == 0.0 {
        return format_f32_core(out, t);
    }
    let mut zbuf = zmij::Buffer::new();
    let text = zbuf.format_finite(t.abs()).as_bytes();
    // value = 0.d₁d₂…d_n × 10^point
    let mut digits = [0u8; 12];
    let (mut n, mut point, mut after_dot) = (0usize, 0i32, false);
    let mut bytes = text.iter();
    for &c in bytes.by_ref() {
        match c {
            b'.' => after_dot = true,
            b'e' => break,
            b'0' if n == 0 => point -= i32::from(after_dot),
            _ if n < digits.len() => {
                digits[n] = c - b'0';
                n += 1;
                point += i32::from(!after_dot);
            }
            _ => return format_f32_core(out, t),
        }
    }
    let exponent = std::str::from_utf8(bytes.as_slice())
        .ok()
        .filter(|e| !e.is_empty())
        .map_or(Some(0), |e| e.parse::<i32>().ok());
    let Some(exponent) = exponent else {
        return format_f32_core(out, t);
    };
    point += exponent;
    while n > 1 && digits[n - 1] == 0 {
        n -= 1;
    }
    let value: u64 = digits[..n].iter().fold(0, |v, &d| v * 10 + u64::from(d));
    // Digits after the decimal point, j: value·10^-j is the decimal candidate.
    let j = n as i32 - point;
    if digits[n - 1] % 2 == 0 {
        let a = f64::from(t.abs());
        if (1..=12).contains(&j) {
            // A halfway case is a = (value + 1/2)·10^-j, i.e. a·2·10^j = 2·value + 1; the
            // product is exact in f64 (24 + 28 significant bits for j ≤ 12).
            #[allow(clippy::cast_precision_loss)]
            if a * (2.0 * 10f64.powi(j)) == (2 * value + 1) as f64 {
                digits[n - 1] += 1;
            }
        } else {
            // The candidate equals the value itself (no halfway case), checked exactly when
            // value·10^-j is below 2^53; otherwise let core decide.
            #[allow(clippy::cast_precision_loss)]
            let exact = (-15..=0).contains(&j) && value as f64 * 10f64.powi(-j) == a;
            if !exact {
                return format_f32_core(out, t);
            }
        }
    }
    let mut len = 0;
    let mut put = |b: u8| {
        out[len] = b;
        len += 1;
    };
    if t < 0.0 {
        put(b'-');
    }
    let digits = &digits[..n];
    if point <= 0 {
        put(b'0');
        put(b'.');
        (0..-point).for_each(|_| put(b'0'));
        digits.iter().for_each(|&d| put(b'0' + d));
    } else {
        let point = point as usize;
        for (k, &d) in digits.iter().enumerate() {
            if k == point {
                put(b'.');
            }
            put(b'0' + d);
        }
        (n..point).for_each(|_| put(b'0'));
    }
    len
}

/// `format!("{t}")` into `out` through core's formatter (≤ 48 bytes for any f32).
fn format_f32_core(out: &mut [u8; 64], t: f32) -> usize {
    let mut cursor = &mut out[..];
    let _ = write!(cursor, "{t}");
    64 - cursor.len()
}

/// Writes `x` as [`push_sci`] does into `chunk` from `start` (≤ 2); returns the end index.
fn format_sci(chunk: &mut [u8; FIELD], start: usize, x: f64) -> usize {
    let mut n = start;
    if x.is_nan() {
        chunk[n..n + 3].copy_from_slice(b"NaN");
        return n + 3;
    }
    if x.is_infinite() {
        let s: &[u8] = if x > 0.0 { b"inf" } else { b"-inf" };
        chunk[n..n + s.len()].copy_from_slice(s);
        return n + s.len();
    }
    let a = x.abs();
    if a < 1e-290 {
        chunk[n] = b'0';
        return n + 1;
    }
    if x < 0.0 {
        chunk[n] = b'-';
        n += 1;
    }
    // Decimal exponent estimate from the binary one: floor(e2·log10 2) via 78913/2^18
    // (exact for |e2| < 1700), corrected by the mantissa checks below.
    let e2 = i32::try_from((a.to_bits() >> 52) & 0x7ff).unwrap_or(1023) - 1023;
    let mut e = (e2 * 78_913) >> 18;
    // Round half up by adding 0.5 and truncating: `f64::round` is a libm call on the x86-64
    // baseline (no SSE4.1) and dominated the cost of a CSV row.
    // Through i64 (the scaled value is below 10^8): one truncating conversion instruction on
    // x86-64, where a direct f64 -> u64 conversion takes a compare-and-adjust sequence.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let scaled = |e: i32| (a * pow10(6 - e) + 0.5) as i64 as u64;
    let mut m = scaled(e);
    if m >= 10_000_000 {
        e += 1;
        m = scaled(e).min(9_999_999);
    } else if m < 1_000_000 {
        e -= 1;
        m = scaled(e).clamp(1_000_000, 9_999_999);
    }
    // "d.dddddde[-]x", digits two at a time.
    let lead = m / 1_000_000;
    let mut rest = m % 1_000_000;
    chunk[n] = b'0' + lead as u8;
    chunk[n + 1] = b'.';
    for pair in (0..3).rev() {
        let k = (rest % 100) as usize * 2;
        rest /= 100;
        chunk[n + 2 + 2 * pair] = DIGIT_PAIRS[k];
        chunk[n + 3 + 2 * pair] = DIGIT_PAIRS[k + 1];
    }
    chunk[n + 8] = b'e';
    n += 9;
    if e < 0 {
        chunk[n] = b'-';
        n += 1;
    }
    let ea = e.unsigned_abs() as usize;
    if ea < 10 {
        chunk[n] = b'0' + ea as u8;
        n + 1
    } else if ea < 100 {
        chunk[n..n + 2].copy_from_slice(&DIGIT_PAIRS[2 * ea..2 * ea + 2]);
        n + 2
    } else {
        chunk[n] = b'0' + (ea / 100) as u8;
        let k = 2 * (ea % 100);
        chunk[n + 1..n + 3].copy_from_slice(&DIGIT_PAIRS[k..k + 2]);
        n + 3
    }
}

/// Appends `x` in scientific notation with 7 significant digits (`-1.234567e5`), `0` for
/// zero and magnitudes below 1e-290, `NaN`/`inf`/`-inf` otherwise. Never allocates when
/// `out` has 16 bytes of spare capacity.
pub fn push_sci(out: &mut Vec<u8>, x: f64) {
    let mut chunk = [0u8; FIELD];
    let n = format_sci(&mut chunk, 0, x);
    out.extend_from_slice(&chunk[..n]);
}

/// A CSV row being written into a preallocated buffer: each number field is formatted in
/// place into the fixed-width chunk at the cursor (no per-byte capacity checks, no copies);
/// the cursor then advances by the field's length.
struct RowWriter<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl RowWriter<'_> {
    /// `,x` in the format of [`push_sci`].
    fn sci(&mut self, x: f64) {
        // Formatted in place: the bytes are stored once, straight into the row. (Formatting
        // into a stack chunk and copying it as 16 bytes made the wide load wait for the
        // narrow stores it reads back, a store-to-load forwarding stall on every field.)
        let Some((chunk, _)) = self.buf[self.len..].split_first_chunk_mut::<FIELD>() else {
            unreachable!("row buffer shorter than row_capacity")
        };
        chunk[0] = b',';
        self.len += format_sci(chunk, 1, x);
    }

    /// `,v` (a small unsigned integer).
    fn small(&mut self, v: u8) {
        if v < 10 {
            self.bytes(&[b',', b'0' + v]);
        } else {
            let mut chunk = [0u8; 24];
            chunk[0] = b',';
            let end = format_u64(&mut chunk, 1, u64::from(v));
            self.bytes(&chunk[..end]);
        }
    }

    /// Raw bytes.
    fn bytes(&mut self, b: &[u8]) {
        self.buf[self.len..self.len + b.len()].copy_from_slice(b);
        self.len += b.len();
    }
}

/// Formats the CSV row of committed step `step` at `time` into `row` (grown once to
/// [`row_capacity`], within the capacity [`RunLog::open`] reserved) and returns its length.
/// The columns are those of the header: step, time (REAL*4 shortest form, as AQWA passed
/// it), then per platform its 23 results and its per-leg strokes and forces.
fn format_row(
    row: &mut Vec<u8>,
    step: u64,
    time: f64,
    platforms: &[Platform],
    results: &[PlatformResult],
    alarms: &[[super::platform::AlarmLevel; 3]],
) -> usize {
    let need = row_capacity(platforms);
    if row.len() < need {
        row.resize(need, 0);
    }
    let mut w = RowWriter { buf: row, len: 0 };
    let mut head = [0u8; 24];
    let end = format_u64(&mut head, 0, step);
    w.bytes(&head[..end]);
    w.bytes(b",");
    // TIME arrives as REAL*4: its shortest round-trip form (≤ 48 bytes for any f32).
    #[allow(clippy::cast_possible_truncation)]
    let t32 = time as f32;
    let mut tbuf = [0u8; 64];
    let tlen = format_f32(&mut tbuf, t32);
    w.bytes(&tbuf[..tlen]);
    for ((p, r), a) in platforms.iter().zip(results).zip(alarms) {
        for x in [
            r.sd,
            r.rate,
            r.damp_level,
            r.resilience_level,
            r.damping,
            r.stiffness,
        ] {
            w.sci(x);
        }
        for x in r.wrench {
            w.sci(x);
        }
        for x in [r.pad_pull, r.pad_shear, r.power, r.ramp] {
            w.sci(x);
        }
        w.small(u8::from(r.attached));
        for q in Quantity::ALL {
            w.small(a[q as usize] as u8);
        }
        for x in r.utilisation {
            w.sci(x);
        }
        for x in &r.strokes[..p.legs] {
            w.sci(*x);
        }
        for x in &r.leg_forces[..p.legs] {
            w.sci(*x);
        }
    }
    w.bytes(b"\n");
    w.len
}

#[cfg(test)]
mod tests {
    use super::{AtomicU32, PathBuf, RunLog, civil_utc, push_sci};

    fn sci(x: f64) -> String {
        let mut v = Vec::new();
        push_sci(&mut v, x);
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn scientific_formatting_has_seven_significant_digits() {
        assert_eq!(sci(0.0), "0");
        assert_eq!(sci(1.0), "1.000000e0");
        assert_eq!(sci(-123456.75), "-1.234568e5");
        assert_eq!(sci(9.9999996), "1.000000e1");
        assert_eq!(sci(0.001), "1.000000e-3");
        assert_eq!(sci(f64::NAN), "NaN");
        assert_eq!(sci(f64::NEG_INFINITY), "-inf");
        let mut x = 1.234_567_891e-12;
        while x < 1e30 {
            for v in [x, -x * 0.77, x * 9.999_999_4] {
                let back: f64 = sci(v).parse().unwrap();
                assert!(((back - v) / v).abs() <= 5.000_001e-7, "{v} -> {}", sci(v));
            }
            x *= 3.7;
        }
    }

    /// The formatter before the fixed-width row buffer (a `Vec` push per byte group and a
    /// division per number): the oracle the new one must match byte for byte.
    fn reference_sci(x: f64) -> String {
        if x.is_nan() {
            return "NaN".into();
        }
        if x.is_infinite() {
            return if x > 0.0 { "inf" } else { "-inf" }.into();
        }
        let a = x.abs();
        if a < 1e-290 {
            return "0".into();
        }
        let p10 = |e: i32| {
            let k = e.unsigned_abs() as usize;
            if k < 23 {
                let p = 10f64.powi(i32::try_from(k).unwrap());
                if e >= 0 { p } else { 1.0 / p }
            } else {
                10f64.powi(e)
            }
        };
        let e2 = i32::try_from((a.to_bits() >> 52) & 0x7ff).unwrap() - 1023;
        let mut e = (e2 * 78_913) >> 18;
        let scaled = |e: i32| (a * p10(6 - e) + 0.5) as u64;
        let mut m = scaled(e);
        if m >= 10_000_000 {
            e += 1;
            m = scaled(e).min(9_999_999);
        } else if m < 1_000_000 {
            e -= 1;
            m = scaled(e).clamp(1_000_000, 9_999_999);
        }
        let sign = if x < 0.0 { "-" } else { "" };
        format!("{sign}{}.{:06}e{e}", m / 1_000_000, m % 1_000_000)
    }

    /// The time column's formatter against `format!("{t}")`: a spread of bit patterns over
    /// every f32, the times of 0.01, 0.05 and 0.1 s steps over 3 hours and more, the halfway
    /// cases (zmij and core break the tie differently there), and the special values.
    #[test]
    fn time_column_is_the_shortest_f32_form_byte_for_byte() {
        let check = |t: f32| {
            let mut out = [0u8; 64];
            let n = super::format_f32(&mut out, t);
            assert_eq!(
                std::str::from_utf8(&out[..n]).unwrap(),
                format!("{t}"),
                "{:#x}",
                t.to_bits()
            );
        };
        for bits in (0..=u32::MAX).step_by(65_521) {
            check(f32::from_bits(bits));
        }
        for dt in [0.01f64, 0.05, 0.1] {
            for k in 0..120_000 {
                #[allow(clippy::cast_possible_truncation)]
                check((f64::from(k) * dt) as f32);
            }
        }
        // Halfway between two shortest candidates, e.g. 1916.28125 -> "1916.2813".
        for bits in [0x44ef_8900, 0x4529_f880, 0x468d_7420, 0x46a0_eea0] {
            check(f32::from_bits(bits));
        }
        for t in [
            0.0,
            -0.0,
            1.0,
            -2.5,
            1e-45,
            1e-7,
            1e20,
            f32::MAX,
            f32::MIN_POSITIVE,
        ] {
            check(t);
        }
        for t in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            check(t);
        }
    }

    #[test]
    fn fixed_width_formatter_matches_the_reference_byte_for_byte() {
        // Powers of ten are exact below 1e23, so the reference's table is the same.
        assert_eq!(10f64.powi(22), 1e22);
        let mut x = 1.000_000_3e-300;
        let mut n = 0;
        while x < 1e300 {
            for v in [
                x,
                -x,
                x * 9.999_999_5,
                x * 9.999_999_4,
                x * 1.000_000_05,
                x * 4.5e-7 + x,
                -x * 0.123_456_75,
            ] {
                assert_eq!(sci(v), reference_sci(v), "{v:e}");
                n += 1;
            }
            x *= 1.37;
        }
        for v in [
            0.0,
            -0.0,
            1e-291,
            f64::NAN,
            f64::INFINITY,
            f64::MIN_POSITIVE,
            f64::MAX,
        ] {
            assert_eq!(sci(v), reference_sci(v), "{v:e}");
        }
        assert!(n > 10_000);
    }

    #[test]
    fn row_writer_fields_are_a_comma_and_the_push_sci_text() {
        let mut x = 1.000_000_3e-300;
        let mut buf = vec![0u8; 64];
        while x < 1e300 {
            for v in [x, -x, x * 9.999_999_5, -x * 0.123_456_75, 0.0, f64::NAN] {
                buf.fill(b'#');
                let mut w = super::RowWriter {
                    buf: &mut buf,
                    len: 0,
                };
                w.sci(v);
                w.small(7);
                w.small(42);
                w.sci(-v);
                let n = w.len;
                let got = String::from_utf8(buf[..n].to_vec()).unwrap();
                assert_eq!(got, format!(",{},7,42,{}", sci(v), sci(-v)), "{v:e}");
            }
            x *= 1.37;
        }
    }

    #[test]
    fn one_line_escapes_control_characters() {
        let mut v = Vec::new();
        super::write_one_line(&mut v, format_args!("a\nb\r{}\u{1b}c", "\n")).unwrap();
        assert_eq!(String::from_utf8(v).unwrap(), r"a\nb\r\n\u{1b}c");
    }

    // Unix folder semantics (a regular file where a folder should be, its error text).
    #[cfg(unix)]
    #[test]
    fn logs_open_in_the_first_usable_folder_and_fail_only_when_none_is() {
        let base = std::env::temp_dir().join(format!("fm-log-folders-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        std::fs::create_dir_all(&base).unwrap();
        let file = base.join("a-file");
        std::fs::write(&file, "x").unwrap();
        let counter = AtomicU32::new(0);
        let open = |dirs: &[PathBuf]| RunLog::open_first(dirs, "t", true, 1, &[], &counter);
        let good = base.join("logs");
        let (log, failed) = open(&[file.clone(), file.join("sub"), good.clone()]).unwrap();
        assert_eq!(log.dir(), good);
        assert!(log.events_path().starts_with(&good));
        let causes: Vec<String> = failed.iter().map(ToString::to_string).collect();
        assert_eq!(causes.len(), 2, "{causes:?}");
        assert!(
            causes[0].ends_with("a-file: log file error: is a regular file, not a folder"),
            "{causes:?}"
        );
        let (log, failed) = open(std::slice::from_ref(&good)).unwrap();
        assert!(failed.is_empty() && log.dir() == good);
        let e = open(&[file.clone(), file.join("sub")])
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(&format!(
                "{}: log file error: is a regular file",
                file.display()
            )) && e.contains("no fallback log folder is usable either (")
                && e.contains(&file.join("sub").display().to_string()),
            "{e}"
        );
        std::fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn civil_dates() {
        assert_eq!(civil_utc(0), (1970, 1, 1, 0, 0, 0));
        // 2000-03-01T12:34:56Z = 951914096 (leap-year boundary).
        assert_eq!(civil_utc(951_914_096), (2000, 3, 1, 12, 34, 56));
        // 2026-12-12T13:00:00Z
        assert_eq!(civil_utc(1_797_080_400), (2026, 12, 12, 13, 0, 0));
    }
}
