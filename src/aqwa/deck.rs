//! An AQWA input deck (`.DAT`), read for what the plugin depends on: the Deck 0 `JOB`,
//! `OPTIONS` (is `FDLL` or `SUFC` on?) and `RESTART` records, the structures of Deck 2 and
//! their centres of gravity (the node of each structure's `PMAS` element, with its Deck 1
//! coordinates), the IUFC/RUFC records of Deck 10 in the fixed columns of the AQWA Reference
//! Manual (§14.7), the time step of Deck 16 (`TIME`) and the Deck 18 `PRNT` requests.
//!
//! Column rules (AQWA Reference Manual, "Format Requirements" and the IUFC/RUFC page; the
//! layout of the other records as AQWA Workbench writes them):
//! * a line with `*` in column 1 is a comment; columns are 1-based characters;
//! * a data category starts with a header record: its keyword (`COOR`, `ELM1`, `HLD1`, …) in
//!   columns 11–14, columns 1–4 and 7–10 blank (columns 5–6 may hold a user identifier);
//! * every data category except `NONE` and the series terminator `FINI` ends with `END` in
//!   columns 2–4 (on its last data record, or alone);
//! * a data record has its keyword in columns 7–10.
//!
//! Nothing here interprets the hydrodynamics: records the plugin does not depend on are only
//! checked for the category structure (headers and `END`s).

use std::path::{Path, PathBuf};

/// Largest deck read (bytes): a Workbench deck with a fine mesh is tens of megabytes.
pub const MAX_DECK_BYTES: u64 = 512 * 1024 * 1024;

/// Number of IUFC and of RUFC parameters AQWA passes (`I_CONTROL(100)`, `R_CONTROL(100)`).
pub const CONTROL_PARAMETERS: usize = 100;

/// Columns of the first and last parameter numbers and of the six 10-column values of an
/// IUFC/RUFC record (1-based, inclusive), as in the AQWA Reference Manual §14.7.
const FIRST_COLS: (usize, usize) = (11, 15);
const LAST_COLS: (usize, usize) = (16, 20);
const VALUE_START: usize = 21;
const VALUE_WIDTH: usize = 10;
const VALUES_PER_RECORD: usize = 6;

/// One finding in a deck, at a line and column (both 1-based).
#[derive(Debug, Clone, PartialEq)]
pub struct DeckMessage {
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What is wrong or worth knowing.
    pub message: String,
}

/// An IUFC/RUFC record of Deck 10 as read.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlRecord {
    /// 1-based line.
    pub line: usize,
    /// `true` for IUFC (integers, `I_CONTROL`), `false` for RUFC (reals, `R_CONTROL`).
    pub integer: bool,
    /// First and last parameter number (1-based, inclusive).
    pub first: usize,
    /// Last parameter number.
    pub last: usize,
    /// The values, one per parameter from `first` to `last`, with the column each starts at.
    pub values: Vec<(f64, usize)>,
}

/// One structure of the deck: a Deck 2 `ELMn` data category.
#[derive(Debug, Clone, PartialEq)]
pub struct DeckStructure {
    /// Structure number n of `ELMn`.
    pub number: usize,
    /// Line of the `ELMn` header.
    pub line: usize,
    /// Node of the structure's first `PMAS` element (the centre of gravity) and its line.
    pub cog_node: Option<(u32, usize)>,
    /// Coordinates of that node in Deck 1 (definition axes, m).
    pub cog: Option<[f64; 3]>,
}

/// Where an `I_CONTROL`/`R_CONTROL` entry was set in the deck: line and column of its value.
pub type ControlOrigin = Option<(usize, usize)>;

/// What the reader found in a deck.
#[derive(Debug, Clone)]
pub struct Deck {
    /// The file.
    pub path: PathBuf,
    /// Program of the `JOB` record (`DRIF`, `NAUT`, `LINE`, `LIBR`, `FER`), with its line.
    pub program: Option<(String, usize)>,
    /// Every option of the Deck 0 `OPTIONS` records with its line and column (`END` excluded).
    pub options: Vec<(String, usize, usize)>,
    /// `RESTART` record: start stage, end stage, line.
    pub restart: Option<(u32, u32, usize)>,
    /// The structures (Deck 2 `ELMn` categories) in deck order.
    pub structures: Vec<DeckStructure>,
    /// The IUFC/RUFC records in deck order.
    pub controls: Vec<ControlRecord>,
    /// `I_CONTROL(1..=100)` as AQWA passes it: 0 where undefined, the later record winning.
    pub i_control: [i32; CONTROL_PARAMETERS],
    /// `R_CONTROL(1..=100)` as AQWA passes it (single precision).
    pub r_control: [f32; CONTROL_PARAMETERS],
    /// Line and column of the value that set each `I_CONTROL` entry.
    pub i_origin: [ControlOrigin; CONTROL_PARAMETERS],
    /// Line and column of the value that set each `R_CONTROL` entry.
    pub r_origin: [ControlOrigin; CONTROL_PARAMETERS],
    /// Deck 16 `TIME` record: number of steps, time step (s), start time (s), line.
    pub time: Option<(i64, f64, f64, usize)>,
    /// Deck 18 `PRNT` records: structure, parameter numbers, line.
    pub prints: Vec<(usize, Vec<u32>, usize)>,
    /// Problems: the deck will not do what the plugin needs, or AQWA will refuse it.
    pub errors: Vec<DeckMessage>,
    /// Things to check.
    pub warnings: Vec<DeckMessage>,
}

/// The characters of `line` in columns `from..=to` (1-based; shorter lines give less).
fn cols(line: &[char], from: usize, to: usize) -> String {
    line.iter().skip(from - 1).take(to + 1 - from).collect()
}

/// Whether columns `from..=to` hold only blanks.
fn blank(line: &[char], from: usize, to: usize) -> bool {
    cols(line, from, to).trim().is_empty()
}

/// The Deck number a data category keyword belongs to.
fn deck_of(keyword: &str) -> Option<u8> {
    let prefixed = |p: &str| keyword.starts_with(p);
    Some(match keyword {
        "COOR" => 1,
        _ if prefixed("ELM") => 2,
        "MATE" => 3,
        "GEOM" => 4,
        "GLOB" => 5,
        _ if prefixed("FDR") => 6,
        _ if prefixed("WFS") => 7,
        _ if prefixed("DRC") => 8,
        _ if prefixed("DRM") => 9,
        _ if prefixed("HLD") => 10,
        "ENVR" => 11,
        "CONS" => 12,
        "SPEC" => 13,
        "MOOR" => 14,
        "STRT" => 15,
        "TINT" | "LMTS" => 16,
        "HYDC" => 17,
        "PROP" => 18,
        _ => return None,
    })
}

/// The keyword of a data category header record, if `line` is one.
fn header_keyword(line: &[char]) -> Option<String> {
    if !(blank(line, 1, 4) && blank(line, 7, 10)) {
        return None;
    }
    let id = cols(line, 5, 6);
    if !id.trim().chars().all(|c| c.is_ascii_digit()) {
        return None;
    }
    let kw = cols(line, 11, 14);
    let mut chars = kw.chars();
    let first_ok = chars.next().is_some_and(|c| c.is_ascii_uppercase());
    (first_ok && kw.len() == 4 && chars.all(|c| c.is_ascii_uppercase() || c.is_ascii_digit()))
        .then_some(kw)
}

/// A Fortran integer field: blank reads as 0 (AQWA's fixed-format fields).
fn int_field(text: &str) -> Result<i64, String> {
    let t = text.trim();
    if t.is_empty() {
        return Ok(0);
    }
    t.parse::<i64>()
        .map_err(|_| format!("'{t}' is not an integer"))
}

/// A Fortran real field (`F10.0`): `1.5`, `1.5e3`, `1.5D3`, `24`; blank reads as 0.
fn real_field(text: &str) -> Result<f64, String> {
    let t = text.trim();
    if t.is_empty() {
        return Ok(0.0);
    }
    let v = t
        .replace(['D', 'd'], "e")
        .parse::<f64>()
        .map_err(|_| format!("'{t}' is not a real number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("'{t}' is not a finite number"))
    }
}

/// The open data category while reading.
struct Category {
    keyword: String,
    deck: u8,
    line: usize,
    ended: bool,
}

impl Deck {
    /// Reads and checks the deck at `path`.
    ///
    /// # Errors
    /// The I/O error when the file cannot be read (a directory, FIFO or device is refused
    /// without being opened); everything about its content is in [`Deck::errors`] and
    /// [`Deck::warnings`].
    pub fn read(path: &Path) -> std::io::Result<Self> {
        let bytes = crate::mooring::files::read_regular(path, MAX_DECK_BYTES)?;
        Ok(Self::parse(&String::from_utf8_lossy(&bytes), path))
    }

    /// Reads a deck from its text; `path` names it.
    #[must_use]
    pub fn parse(text: &str, path: &Path) -> Self {
        let mut d = Self {
            path: path.to_path_buf(),
            program: None,
            options: Vec::new(),
            restart: None,
            structures: Vec::new(),
            controls: Vec::new(),
            i_control: [0; CONTROL_PARAMETERS],
            r_control: [0.0; CONTROL_PARAMETERS],
            i_origin: [None; CONTROL_PARAMETERS],
            r_origin: [None; CONTROL_PARAMETERS],
            time: None,
            prints: Vec::new(),
            errors: Vec::new(),
            warnings: Vec::new(),
        };
        // Deck 1 nodes: (structure of the STRC record in force, 0 before any, node) -> coordinates.
        let mut nodes: std::collections::HashMap<(usize, u32), [f64; 3]> = Default::default();
        let mut strc = 0usize;
        let mut current: Option<Category> = None;
        let mut last_deck = 0u8;
        let mut line_count = 0;
        for (k, raw) in text.lines().enumerate() {
            let n = k + 1;
            line_count = n;
            let raw = raw.strip_suffix('\r').unwrap_or(raw);
            if raw.starts_with('*') || raw.trim().is_empty() {
                continue;
            }
            let line: Vec<char> = raw.chars().collect();
            if let Some(kw) = header_keyword(&line) {
                d.close_category(current.take(), n, false);
                let deck = match kw.as_str() {
                    "NONE" | "FINI" => {
                        if kw == "NONE" {
                            last_deck += 1;
                        }
                        continue;
                    }
                    _ => deck_of(&kw).unwrap_or(last_deck),
                };
                last_deck = deck;
                if deck == 2
                    && let Ok(s) = kw[3..].parse::<usize>()
                {
                    d.structures.push(DeckStructure {
                        number: s,
                        line: n,
                        cog_node: None,
                        cog: None,
                    });
                }
                if deck == 1 {
                    strc = 0;
                }
                current = Some(Category {
                    keyword: kw,
                    deck,
                    line: n,
                    ended: false,
                });
                continue;
            }
            let Some(cat) = current.as_mut() else {
                d.deck0_record(&line, n);
                continue;
            };
            if cat.ended {
                d.warnings.push(DeckMessage {
                    line: n,
                    column: 1,
                    message: format!(
                        "record after the END of data category {} (line {}) and before the next category header",
                        cat.keyword, cat.line
                    ),
                });
                continue;
            }
            if cols(&line, 2, 4) == "END" {
                cat.ended = true;
            }
            let record = cols(&line, 7, 10);
            match (cat.deck, record.as_str()) {
                (1, "STRC") => strc = int_field(&cols(&line, 11, 20)).unwrap_or(0).max(0) as usize,
                (1, _) => {
                    if let Some((node, xyz)) = node_record(&line) {
                        nodes.insert((strc, node), xyz);
                    }
                }
                (2, "PMAS") => {
                    if let Some(s) = d.structures.last_mut()
                        && s.cog_node.is_none()
                    {
                        s.cog_node = pmas_node(&line).map(|node| (node, n));
                    }
                }
                (10, "IUFC" | "RUFC") => d.control_record(&line, n, record == "IUFC"),
                (16, "TIME") => d.time_record(&line, n),
                (18, "PRNT") => d.print_record(&line, n),
                _ => {}
            }
        }
        d.close_category(current.take(), line_count, true);
        for s in &mut d.structures {
            if let Some((node, _)) = s.cog_node {
                s.cog = nodes
                    .get(&(s.number, node))
                    .or_else(|| nodes.get(&(0, node)))
                    .copied();
            }
        }
        d.assemble_controls();
        d.check_deck0();
        d
    }

    fn error(&mut self, line: usize, column: usize, message: String) {
        self.errors.push(DeckMessage {
            line,
            column,
            message,
        });
    }

    fn warn(&mut self, line: usize, column: usize, message: String) {
        self.warnings.push(DeckMessage {
            line,
            column,
            message,
        });
    }

    /// Reports a category that ends without `END` (at the next header, line `next`, or at the
    /// end of the file).
    fn close_category(&mut self, cat: Option<Category>, next: usize, eof: bool) {
        let Some(c) = cat else { return };
        if c.ended {
            return;
        }
        let where_ = if eof {
            "at the end of the file".to_string()
        } else {
            format!("before the next category header (line {next})")
        };
        self.error(
            if eof { c.line } else { next },
            2,
            format!(
                "Deck {} data category {} (line {}) has no END record (END in columns 2-4) {where_}",
                c.deck, c.keyword, c.line
            ),
        );
    }

    /// A Deck 0 record: `JOB`, `OPTIONS`, `RESTART` (others are not needed here).
    fn deck0_record(&mut self, line: &[char], n: usize) {
        let text: String = line.iter().collect();
        let word = text.split_whitespace().next().unwrap_or("");
        match word {
            "JOB" => {
                let fixed = cols(line, 11, 14).trim().to_string();
                let known = |p: &str| ["DRIF", "NAUT", "LINE", "LIBR", "FER"].contains(&p);
                if known(&fixed) {
                    self.program = Some((fixed, n));
                } else if let Some(p) = text.split_whitespace().skip(1).find(|w| known(w)) {
                    let col = text.find(&format!(" {p}")).map_or(11, |i| i + 2);
                    self.warn(
                        n,
                        col,
                        format!(
                            "JOB: the program name {p} is in column {col}, not in columns 11-14 where the AQWA Reference Manual puts it"
                        ),
                    );
                    self.program = Some((p.to_string(), n));
                } else {
                    self.error(
                        n,
                        11,
                        "JOB: no program name (DRIF, NAUT, LINE, LIBR, FER) in columns 11-14"
                            .into(),
                    );
                }
            }
            "OPTIONS" => {
                let mut col = 1;
                for (i, w) in text.split(' ').enumerate() {
                    if i > 0 && !w.is_empty() && w != "END" {
                        self.options.push((w.to_string(), n, col));
                    }
                    col += w.chars().count() + 1;
                }
            }
            "RESTART" => {
                let nums: Vec<u32> = text
                    .split_whitespace()
                    .skip(1)
                    .take(2)
                    .filter_map(|w| w.parse().ok())
                    .collect();
                match nums[..] {
                    [a, b] if (1..=6).contains(&a) && a <= b && b <= 6 => {
                        self.restart = Some((a, b, n));
                    }
                    _ => self.error(
                        n,
                        9,
                        "RESTART: expected a start and an end stage in 1..6 (start <= end)".into(),
                    ),
                }
            }
            _ => {}
        }
    }

    /// Whether option `name` (`FDLL`, `SUFC`, …) is on.
    #[must_use]
    pub fn has_option(&self, name: &str) -> bool {
        self.options.iter().any(|(o, _, _)| o == name)
    }

    fn check_deck0(&mut self) {
        match &self.program {
            Some((p, n)) if !["DRIF", "NAUT"].contains(&p.as_str()) => {
                let n = *n;
                let p = p.clone();
                self.warn(
                    n,
                    11,
                    format!(
                        "JOB program {p}: only Aqwa-Drift (DRIF) and Aqwa-Naut (NAUT) time-domain runs call the external force"
                    ),
                );
            }
            None => self.error(1, 1, "no JOB record in Deck 0".into()),
            _ => {}
        }
        if self.has_option("REST") && self.restart.is_none() {
            let (line, col) = self
                .options
                .iter()
                .find(|o| o.0 == "REST")
                .map_or((1, 1), |o| (o.1, o.2));
            self.error(
                line,
                col,
                "option REST needs a RESTART record after the OPTIONS records".into(),
            );
        }
        for (o, line, col) in self.options.clone() {
            if o.chars().count() != 4 || !o.chars().all(|c| c.is_ascii_alphanumeric()) {
                self.warn(
                    line,
                    col,
                    format!("OPTIONS: '{o}' is not a 4-character option code"),
                );
            }
        }
    }

    /// An IUFC/RUFC record (AQWA Reference Manual §14.7): columns 11-15 first and 16-20 last
    /// parameter number (I5), then up to 6 values of 10 columns from column 21.
    fn control_record(&mut self, line: &[char], n: usize, integer: bool) {
        let kw = if integer { "IUFC" } else { "RUFC" };
        let num = |d: &mut Self, (a, b): (usize, usize), what: &str| -> Option<usize> {
            match int_field(&cols(line, a, b)) {
                Ok(v) if (1..=CONTROL_PARAMETERS as i64).contains(&v) => Some(v as usize),
                Ok(v) => {
                    d.error(
                        n,
                        a,
                        format!(
                            "{kw}: {what} parameter number {v} (columns {a}-{b}) is not in 1..{CONTROL_PARAMETERS}"
                        ),
                    );
                    None
                }
                Err(e) => {
                    d.error(
                        n,
                        a,
                        format!("{kw}: {what} parameter number (columns {a}-{b}): {e}"),
                    );
                    None
                }
            }
        };
        let (Some(first), Some(last)) =
            (num(self, FIRST_COLS, "first"), num(self, LAST_COLS, "last"))
        else {
            return;
        };
        if last < first || last - first + 1 > VALUES_PER_RECORD {
            self.error(
                n,
                LAST_COLS.0,
                format!(
                        "{kw}: parameters {first} to {last}: one record holds 1 to {VALUES_PER_RECORD} consecutive parameters (last >= first)"
                ),
            );
            return;
        }
        let count = last - first + 1;
        let mut values = Vec::with_capacity(count);
        for i in 0..VALUES_PER_RECORD {
            let a = VALUE_START + i * VALUE_WIDTH;
            let b = a + VALUE_WIDTH - 1;
            let text = cols(line, a, b);
            if i >= count {
                if !text.trim().is_empty() {
                    self.error(
                        n,
                        a,
                        format!(
                            "{kw}: a value in columns {a}-{b} beyond the {count} parameter(s) {first}..{last} of the record: AQWA ignores it"
                        ),
                    );
                }
                continue;
            }
            if text.trim().is_empty() {
                self.warn(
                    n,
                    a,
                    format!(
                        "{kw}: parameter {} (columns {a}-{b}) is blank and reads as 0 (= use the configuration)",
                        first + i
                    ),
                );
            }
            let v = if integer {
                int_field(&text).and_then(|v| {
                    i32::try_from(v)
                        .map(f64::from)
                        .map_err(|_| format!("{v} does not fit a 32-bit integer"))
                })
            } else {
                real_field(&text).and_then(|v| {
                    if (v as f32).is_finite() {
                        Ok(v)
                    } else {
                        Err(format!(
                            "{v} overflows single precision (R_CONTROL is REAL*4)"
                        ))
                    }
                })
            };
            match v {
                Ok(v) => values.push((v, a)),
                Err(e) => {
                    self.error(
                        n,
                        a,
                        format!("{kw}: parameter {} (columns {a}-{b}): {e}", first + i),
                    );
                    return;
                }
            }
        }
        if line.len() > 80 && !blank(line, 81, line.len()) {
            self.warn(
                n,
                81,
                format!("{kw}: text beyond column 80 is not part of the record"),
            );
        }
        self.controls.push(ControlRecord {
            line: n,
            integer,
            first,
            last,
            values,
        });
    }

    /// Builds `I_CONTROL`/`R_CONTROL` from the records in deck order (the later one wins, as
    /// in AQWA) and reports every overlap.
    fn assemble_controls(&mut self) {
        for rec in self.controls.clone() {
            for (i, (v, col)) in rec.values.iter().enumerate() {
                let p = rec.first + i;
                let (origin, name) = if rec.integer {
                    (&mut self.i_origin[p - 1], "IUFC")
                } else {
                    (&mut self.r_origin[p - 1], "RUFC")
                };
                let earlier = origin.replace((rec.line, *col));
                if rec.integer {
                    self.i_control[p - 1] = *v as i32;
                } else {
                    self.r_control[p - 1] = *v as f32;
                }
                if let Some((l, _)) = earlier {
                    self.warn(
                        rec.line,
                        *col,
                        format!(
                            "{name} parameter {p} is also set on line {l}: records overlap; AQWA uses this later value"
                        ),
                    );
                }
            }
        }
    }

    /// Deck 16 `TIME` record: number of steps (columns 11-20), time step (21-30), start time
    /// (31-40).
    fn time_record(&mut self, line: &[char], n: usize) {
        let steps = int_field(&cols(line, 11, 20));
        let dt = real_field(&cols(line, 21, 30));
        let t0 = real_field(&cols(line, 31, 40));
        match (steps, dt, t0) {
            (Ok(s), Ok(dt), Ok(t0)) => {
                if dt <= 0.0 {
                    self.error(
                        n,
                        21,
                        format!("TIME: time step {dt} s (columns 21-30) is not > 0"),
                    );
                }
                self.time = Some((s, dt, t0, n));
            }
            (s, dt, t0) => {
                for (r, col) in [(s.err(), 11), (dt.err(), 21), (t0.err(), 31)] {
                    if let Some(e) = r {
                        self.error(n, col, format!("TIME: {e}"));
                    }
                }
            }
        }
    }

    /// Deck 18 `PRNT` record: structure (columns 11-15), up to 12 parameter numbers (I5 from
    /// column 16).
    fn print_record(&mut self, line: &[char], n: usize) {
        let s = int_field(&cols(line, 11, 15)).unwrap_or(0);
        let params: Vec<u32> = (0..12)
            .filter_map(|i| {
                let a = 16 + 5 * i;
                int_field(&cols(line, a, a + 4))
                    .ok()
                    .and_then(|v| u32::try_from(v).ok())
                    .filter(|&v| v > 0)
            })
            .collect();
        self.prints.push((s.max(0) as usize, params, n));
    }

    /// The number of structures AQWA will pass as NSTRUC, when the deck defines them (Decks
    /// 1-5 are in the deck, not in a restart file).
    #[must_use]
    pub fn structure_count(&self) -> Option<usize> {
        let geometry_here = self.restart.is_none_or(|(start, _, _)| start <= 1);
        (geometry_here && !self.structures.is_empty()).then(|| {
            self.structures
                .iter()
                .map(|s| s.number)
                .max()
                .unwrap_or(0)
                .max(self.structures.len())
        })
    }

    /// The centre of gravity of structure `s` (1-based) in definition axes (m), when known.
    #[must_use]
    pub fn cog(&self, s: usize) -> Option<[f64; 3]> {
        self.structures
            .iter()
            .find(|x| x.number == s)
            .and_then(|x| x.cog)
    }

    /// `FILE:LINE:COLUMN: message`.
    #[must_use]
    pub fn describe(&self, m: &DeckMessage) -> String {
        format!(
            "{}:{}:{}: {}",
            self.path.display(),
            m.line,
            m.column,
            m.message
        )
    }
}

/// A plain Deck 1 coordinate record: node number in columns 7-11 (I5), no generation fields
/// (columns 12-20 blank), X, Y, Z in columns 21-30, 31-40, 41-50 (F10.0).
fn node_record(line: &[char]) -> Option<(u32, [f64; 3])> {
    let node = cols(line, 7, 11).trim().parse::<u32>().ok()?;
    if !blank(line, 12, 20) {
        return None;
    }
    let x = real_field(&cols(line, 21, 30)).ok()?;
    let y = real_field(&cols(line, 31, 40)).ok()?;
    let z = real_field(&cols(line, 41, 50)).ok()?;
    Some((node, [x, y, z]))
}

/// The node of a `PMAS` element record: the first node in parentheses after the element count
/// (`     1PMAS        27(1)(98000)(98000)(98000)` gives 98000).
fn pmas_node(line: &[char]) -> Option<u32> {
    let text: String = line.iter().skip(20).collect();
    let mut parts = text
        .split('(')
        .skip(1)
        .filter_map(|p| p.split(')').next())
        .map(|p| p.trim().parse::<u32>());
    let _count = parts.next()?;
    parts.next()?.ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-structure deck with every record the reader uses.
    const DECK: &str = "\
*********1*********2*********3*********4*********5*********6*********7*********8
JOB AQWA  DRIF WFRQ
TITLE               test
OPTIONS CONV FDLL REST END
RESTART  1  5       line_run
          COOR
      NOD5
      STRC        1
     1   11          10.       0.5       -1.
     198000          1.5       2.5        3.
      STRC        2
     298000         100.       30.        0.
 END
          ELM1
     1QPPL DIFF   14(1)(   11)(   11)(   11)(   11)
     1PMAS        27(1)(98000)(98000)(98000)
 END
          ELM2
     2PMAS        28(1)(98000)(98000)(98000)
 END
          FINI
    10    HLD1
      DDEP                  0.
    10IUFC    1    2         2         5
    10RUFC    1    1      30.0
 END10RUFC    4    4       0.5
          NONE
          TINT
      TIME      2401       0.1        0.
 END
          PROP
 END  PRNT    1   34
";

    fn deck(text: &str) -> Deck {
        Deck::parse(text, Path::new("run.dat"))
    }

    #[test]
    fn reads_options_structures_cogs_controls_and_time() {
        let d = deck(DECK);
        assert!(d.errors.is_empty(), "{:?}", d.errors);
        assert!(d.warnings.is_empty(), "{:?}", d.warnings);
        assert_eq!(d.program.as_ref().map(|p| p.0.as_str()), Some("DRIF"));
        assert!(d.has_option("FDLL") && !d.has_option("SUFC") && !d.has_option("END"));
        assert_eq!(d.restart, Some((1, 5, 5)));
        assert_eq!(d.structure_count(), Some(2));
        assert_eq!(d.cog(1), Some([1.5, 2.5, 3.0]));
        assert_eq!(
            d.cog(2),
            Some([100.0, 30.0, 0.0]),
            "STRC 2 has its own node 98000"
        );
        assert_eq!(d.structures[0].cog_node, Some((98000, 16)));
        assert_eq!(d.i_control[..3], [2, 5, 0]);
        assert_eq!(d.r_control[0], 30.0);
        assert_eq!(d.r_control[3], 0.5);
        assert_eq!(d.i_origin[1], Some((24, 31)));
        assert_eq!(d.r_origin[3], Some((26, 21)));
        assert_eq!(d.time, Some((2401, 0.1, 0.0, 29)));
        assert_eq!(d.prints, vec![(1, vec![34], 32)]);
    }

    #[test]
    fn a_missing_end_is_reported_with_line_and_column() {
        let text = DECK.replace(
            " END10RUFC    4    4       0.5\n",
            "    10RUFC    4    4       0.5\n",
        );
        let d = deck(&text);
        assert_eq!(d.errors.len(), 1, "{:?}", d.errors);
        let e = &d.errors[0];
        assert_eq!((e.line, e.column), (27, 2), "{e:?}");
        assert!(
            e.message
                .contains("Deck 10 data category HLD1 (line 22) has no END"),
            "{e:?}"
        );
        assert_eq!(
            d.describe(e),
            format!("run.dat:27:2: {}", e.message),
            "FILE:LINE:COLUMN form"
        );
        // At the end of the file.
        let d = deck(&DECK.replace(" END  PRNT", "      PRNT"));
        assert_eq!(d.errors.len(), 1, "{:?}", d.errors);
        assert!(d.errors[0].message.contains(
            "PROP (line 31) has no END record (END in columns 2-4) at the end of the file"
        ));
    }

    #[test]
    fn out_of_range_and_overfull_control_records_name_their_columns() {
        let cases = [
            (
                "    10IUFC    0    1         2",
                11,
                "first parameter number 0",
            ),
            (
                "    10IUFC    1  101         2",
                16,
                "last parameter number 101",
            ),
            ("    10RUFC    5    3       1.0", 16, "parameters 5 to 3"),
            (
                "    10RUFC    1    7       1.0",
                16,
                "one record holds 1 to 6",
            ),
            (
                "    10IUFC    1    1       2.5",
                21,
                "'2.5' is not an integer",
            ),
            (
                "    10RUFC    1    1       abc",
                21,
                "'abc' is not a real number",
            ),
            (
                "    10RUFC    1    1     1e300",
                21,
                "overflows single precision",
            ),
            (
                "    10IUFC    1    1         2         3",
                31,
                "beyond the 1 parameter(s)",
            ),
            (
                "    10IUFC   x     1         2",
                11,
                "'x' is not an integer",
            ),
        ];
        for (record, column, text) in cases {
            let d = deck(&DECK.replace("    10IUFC    1    2         2         5", record));
            assert_eq!(d.errors.len(), 1, "{record}: {:?}", d.errors);
            let e = &d.errors[0];
            assert_eq!((e.line, e.column), (24, column), "{record}: {e:?}");
            assert!(e.message.contains(text), "{record}: {e:?}");
        }
    }

    #[test]
    fn overlapping_records_warn_and_the_later_value_wins() {
        let text = DECK.replace(
            " END10RUFC    4    4       0.5",
            "    10RUFC    1    1      40.0\n END10RUFC    4    4       0.5",
        );
        let d = deck(&text);
        assert!(d.errors.is_empty(), "{:?}", d.errors);
        assert_eq!(d.r_control[0], 40.0);
        assert_eq!(d.r_origin[0], Some((26, 21)));
        assert_eq!(d.warnings.len(), 1, "{:?}", d.warnings);
        let w = &d.warnings[0];
        assert_eq!((w.line, w.column), (26, 21));
        assert!(w.message.contains("also set on line 25"), "{w:?}");
        // A blank value inside the declared range reads as 0, with a warning.
        let d = deck(&DECK.replace("         2         5", "                   5"));
        assert_eq!(d.i_control[..2], [0, 5]);
        assert!(
            d.warnings
                .iter()
                .any(|w| w.column == 21 && w.message.contains("blank"))
        );
    }

    #[test]
    fn deck0_checks() {
        // REST without RESTART; a JOB with the program out of its columns; no FDLL.
        let text = DECK
            .replace("RESTART  1  5       line_run\n", "")
            .replace("JOB AQWA  DRIF WFRQ", "JOB AQWA DRIF WFRQ");
        let d = deck(&text);
        assert_eq!(d.errors.len(), 1, "{:?}", d.errors);
        assert!(d.errors[0].message.contains("REST needs a RESTART"));
        assert_eq!((d.errors[0].line, d.errors[0].column), (4, 19));
        assert_eq!(d.program.as_ref().map(|p| p.0.as_str()), Some("DRIF"));
        assert!(
            d.warnings[0]
                .message
                .contains("column 10, not in columns 11-14"),
            "{:?}",
            d.warnings
        );
        let d = deck(&DECK.replace("JOB AQWA  DRIF", "JOB AQWA  LINE"));
        assert!(
            d.warnings
                .iter()
                .any(|w| w.message.contains("only Aqwa-Drift"))
        );
        let d = deck(&DECK.replace("JOB AQWA  DRIF WFRQ\n", ""));
        assert!(d.errors.iter().any(|e| e.message.contains("no JOB record")));
    }

    #[test]
    fn a_restart_after_stage_1_has_no_geometry_here() {
        let d = deck(&DECK.replace("RESTART  1  5", "RESTART  4  5"));
        assert_eq!(d.structure_count(), None);
        let d = deck(&DECK.replace("RESTART  1  5", "RESTART  6  2"));
        assert!(
            d.errors
                .iter()
                .any(|e| e.message.contains("RESTART: expected"))
        );
    }

    #[test]
    fn crlf_and_comments_are_accepted() {
        let d = deck(&DECK.replace('\n', "\r\n"));
        assert!(d.errors.is_empty(), "{:?}", d.errors);
        assert_eq!(d.cog(1), Some([1.5, 2.5, 3.0]));
    }
}
