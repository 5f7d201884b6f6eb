//! Reader for AQWA-LINE `.AH1` hydrodynamic database files (ASCII), as written by AQWA 16.0 to
//! 2025 R2, one or several structures.
//!
//! [`Ah1File`] holds the file as written (AQWA's units, fixed reference axes, phases in degrees as
//! printed): [`Ah1File::to_json`] is the document of `aqwa-harness hydro inspect --json`, and
//! [`Ah1File::hydro_db`] builds the single-body [`HydroDb`] of one structure for the time-domain
//! model.
//!
//! Layout (the traps of real files are handled as listed):
//! * the file is read as **bytes**: comment lines copy the Windows path of the run and may hold
//!   non-UTF-8 bytes (a GBK path); one trailing `\r` is stripped from every line (CRLF files);
//!   blank lines are skipped; there is no end marker;
//! * `*` lines are comments, wherever they are;
//! * the header is `a NHEAD NFREQ` followed by NHEAD headings (deg) and NFREQ frequencies (rad/s),
//!   six per line, ending at the end of a line. Either **one block** (`a` = number of structures
//!   N, AQWA 16.0 and 2020 R2) or **one block per structure** numbered `1, 2, …` (2020 R1,
//!   2024 R1 and later), all with the same headings and frequencies; the layout is detected from
//!   the lines, not from the file version;
//! * a line whose first character is a letter is a section header; its first word is the keyword.
//!   Records are placed by their indices, never by their position; a keyword given twice, an index
//!   out of range, a record key given twice, a wrong field count or missing coverage is an error;
//!   unknown keywords are skipped (a warning is collected in [`Ah1File::warnings`]);
//! * `GENERAL` is one 4-field row `depth ρ g k` (16.0) or one 6-field row
//!   `i depth ρ g k1 k2` per structure (19.1 and later, equal sea for all);
//! * `COG DRAFT COB DISPLACEMENT MASS HYDSTIFFNESS FIDD` hold one record per structure (COB,
//!   DISPLACEMENT and FIDD optional); `DISPLACEMENT` is a volume (m³);
//! * `ADDEDMASS`, `DAMPING` hold 6×6 blocks `i j f` placed at rows `6(i−1)+r`, columns `6(j−1)+c`
//!   of a 6N×6N matrix; a coupling block (i ≠ j) is present at every frequency or absent (zeros);
//!   `ADDEDMASS_LF`, `DAMPING_LF`, `ADDEDMASS_HF` (ω = 100 rad/s) the same without `f`;
//! * `FORCERAO` holds two lines per (structure, heading, frequency): 6 amplitudes, then 6 phases
//!   (deg, lag: `F_j(t) = a A_j cos(ωt − φ_j)` for the wave `η = a cos ωt` at the structure's
//!   COG); `FARFIELD` one line per record (Fx Fy 0 0 0 Mz per unit amplitude squared).
//!
//! Numbers are strict decimals (`-0.00000`, `1025.000`, `1.2345E+03`): `NaN`, `inf`, `D`
//! exponents and values that overflow a double are rejected with the line they are on.

use super::{HydroDb, HydroError};
use nalgebra::{Complex, DMatrix, Matrix6, Vector3};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::Path;

/// Values per `[heading][frequency]` of one structure.
pub type PerWave<T> = Vec<Vec<T>>;
/// Which `(i, j)` blocks of a coupled section are present, `[i][j]` 0-based.
pub type Presence = Vec<Vec<bool>>;

/// One structure's per-structure records (fixed reference axes, SI as written by the run).
#[derive(Debug, Clone, PartialEq)]
pub struct Ah1Structure {
    /// Centre of gravity (m), `COG`.
    pub cog: [f64; 3],
    /// Depth of the lowest point below still water (m), `DRAFT`.
    pub draft: f64,
    /// Centre of buoyancy (m), `COB`, when present.
    pub cob: Option<[f64; 3]>,
    /// Displaced volume (m³), `DISPLACEMENT`, when present.
    pub displaced_volume: Option<f64>,
    /// Structural mass matrix about the COG (kg, kg·m²), `MASS`, rows as in the file.
    pub mass: Matrix6<f64>,
    /// Total hydrostatic stiffness about the COG (N/m, N/rad, N·m/rad), `HYDSTIFFNESS`.
    pub hydrostatic_stiffness: Matrix6<f64>,
    /// The six `FIDD` values, when present (zero in every known file; meaning unverified).
    pub fidd: Option<[f64; 6]>,
}

/// An `.AH1` file as written: N structures, NH headings, NF frequencies.
#[derive(Debug, Clone, PartialEq)]
pub struct Ah1File {
    /// The file as named by the caller (used in messages and as the database source).
    pub file: String,
    /// The `FILE VERSION NO` integer, `None` when no comment carries it (AQWA 16.0).
    pub file_version: Option<i64>,
    /// The `CREATED BY AQWA-LINE VERSION` text, when a comment carries it.
    pub aqwa_version: Option<String>,
    /// Water depth (m), `GENERAL`.
    pub water_depth: f64,
    /// Water density (kg/m³), `GENERAL`.
    pub density: f64,
    /// Gravity (m/s²), `GENERAL`.
    pub gravity: f64,
    /// Wave frequencies (rad/s), file order (strictly increasing).
    pub frequencies: Vec<f64>,
    /// Wave headings (deg, direction of travel from +x toward +y), file order, as parsed.
    pub headings: Vec<f64>,
    /// Per-structure records, structure i at index i − 1.
    pub structures: Vec<Ah1Structure>,
    /// Added mass A(ω), one 6N×6N matrix per frequency (zeros where a coupling block is absent).
    pub added_mass: Vec<DMatrix<f64>>,
    /// Radiation damping B(ω), as `added_mass`.
    pub damping: Vec<DMatrix<f64>>,
    /// `ADDEDMASS_LF` (6N×6N), when present.
    pub added_mass_low_frequency: Option<DMatrix<f64>>,
    /// `DAMPING_LF` (6N×6N), when present.
    pub damping_low_frequency: Option<DMatrix<f64>>,
    /// `ADDEDMASS_HF` at ω = 100 rad/s (6N×6N), used as A∞, when present.
    pub added_mass_infinite: Option<DMatrix<f64>>,
    /// `FORCERAO` amplitudes (N/m, N·m/m), `[structure][heading][frequency][dof]`.
    pub excitation_amplitude: Vec<Vec<Vec<[f64; 6]>>>,
    /// `FORCERAO` phases (deg, lag, as written), same indexing.
    pub excitation_phase_deg: Vec<Vec<Vec<[f64; 6]>>>,
    /// `FARFIELD` rows (all six columns as written), same indexing, when present.
    pub mean_drift: Option<Vec<Vec<Vec<[f64; 6]>>>>,
    /// Which `(i, j)` blocks of `ADDEDMASS` are present (`[i][j]`, 0-based).
    pub coupling_present: Vec<Vec<bool>>,
    /// Section keywords in file order (unknown ones included).
    pub sections: Vec<String>,
    /// Non-fatal remarks (skipped unknown sections).
    pub warnings: Vec<String>,
}

/// One physical line: its 1-based number and its bytes without the line ending.
#[derive(Debug, Clone, Copy)]
struct Line<'a> {
    no: usize,
    bytes: &'a [u8],
}

impl Line<'_> {
    fn is_blank(&self) -> bool {
        self.bytes.iter().all(|b| b.is_ascii_whitespace())
    }
    fn is_comment(&self) -> bool {
        self.bytes
            .iter()
            .find(|b| !b.is_ascii_whitespace())
            .is_some_and(|&b| b == b'*')
    }
    fn is_section_header(&self) -> bool {
        self.bytes.first().is_some_and(|b| b.is_ascii_alphabetic())
    }
    /// The whitespace-separated fields (a non-ASCII byte stays inside its field, so it fails as a
    /// number with the line it is on).
    fn fields(&self) -> Vec<String> {
        latin1(self.bytes)
            .split_ascii_whitespace()
            .map(str::to_string)
            .collect()
    }
}

/// Decodes bytes as Latin-1 (every byte one character): never fails.
fn latin1(bytes: &[u8]) -> String {
    bytes.iter().map(|&b| char::from(b)).collect()
}

/// Splits the file into physical lines (LF or CRLF; one trailing `\r` stripped).
fn physical_lines(bytes: &[u8]) -> Vec<Line<'_>> {
    let mut body = bytes;
    if let Some(stripped) = body.strip_suffix(b"\n") {
        body = stripped;
    }
    if bytes.is_empty() {
        return Vec::new();
    }
    body.split(|&b| b == b'\n')
        .enumerate()
        .map(|(i, l)| Line {
            no: i + 1,
            bytes: l.strip_suffix(b"\r").unwrap_or(l),
        })
        .collect()
}

/// True for a strict decimal number: optional sign, digits with an optional point (at least one
/// digit), optional `E`/`e` exponent with optional sign and at least one digit.
fn is_decimal(t: &str) -> bool {
    let b = t.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let digits = |i: &mut usize| {
        let s = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - s
    };
    let mut n = digits(&mut i);
    if i < b.len() && b[i] == b'.' {
        i += 1;
        n += digits(&mut i);
    }
    if n == 0 {
        return false;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        i += 1;
        if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
            i += 1;
        }
        if digits(&mut i) == 0 {
            return false;
        }
    }
    i == b.len()
}

/// The cursor over one section's (or the header's) lines, with the messages' file name.
struct Reader<'a> {
    file: &'a str,
}

impl Reader<'_> {
    fn err(&self, line: usize, msg: impl Into<String>) -> HydroError {
        HydroError::new(self.file, line, msg)
    }

    /// A real: a strict finite decimal.
    fn real(&self, line: usize, t: &str) -> Result<f64, HydroError> {
        let v = if is_decimal(t) {
            t.parse::<f64>().ok()
        } else {
            None
        };
        match v {
            Some(v) if v.is_finite() => Ok(v),
            Some(_) => Err(self.err(line, format!("number out of range: {t}"))),
            None => Err(self.err(line, format!("not a number: {t}"))),
        }
    }

    /// An integer written without a point or exponent.
    fn integer(&self, line: usize, t: &str, what: &str) -> Result<i64, HydroError> {
        let b = t.strip_prefix(['+', '-']).unwrap_or(t);
        if b.is_empty() || !b.bytes().all(|c| c.is_ascii_digit()) {
            return Err(self.err(line, format!("{what}: not an integer: {t}")));
        }
        t.parse::<i64>()
            .map_err(|_| self.err(line, format!("{what}: integer out of range: {t}")))
    }

    /// A 1-based index in `1..=n`, returned 0-based.
    fn index(&self, line: usize, t: &str, n: usize, what: &str) -> Result<usize, HydroError> {
        let v = self.integer(line, t, what)?;
        if v < 1 || v as u64 > n as u64 {
            return Err(self.err(line, format!("{what} {v} is not in 1..={n}")));
        }
        Ok(v as usize - 1)
    }

    fn reals(&self, line: usize, fields: &[String]) -> Result<Vec<f64>, HydroError> {
        fields.iter().map(|t| self.real(line, t)).collect()
    }
}

/// A section: keyword, header line, data lines.
struct Section<'a> {
    keyword: String,
    line: usize,
    data: Vec<Line<'a>>,
}

/// One record of a section: its leading indices (0-based) and its 6-value rows.
struct Record {
    line: usize,
    index: Vec<usize>,
    rows: Vec<[f64; 6]>,
}

/// Labels of the record indices in messages.
const STRUCTURE: &str = "structure";

/// Reads the records of `sec`: each is a line of `bounds.len()` indices plus 6 reals, followed by
/// `extra_rows` lines of exactly 6 reals.
fn records(
    r: &Reader<'_>,
    sec: &Section<'_>,
    bounds: &[(usize, &str)],
    extra_rows: usize,
    layout: &str,
) -> Result<Vec<Record>, HydroError> {
    let mut out = Vec::new();
    let mut lines = sec.data.iter();
    while let Some(first) = lines.next() {
        let f = first.fields();
        if f.len() != bounds.len() + 6 {
            return Err(r.err(
                first.no,
                format!(
                    "{}: expected {} fields ({layout}), found {}",
                    sec.keyword,
                    bounds.len() + 6,
                    f.len()
                ),
            ));
        }
        let mut index = Vec::with_capacity(bounds.len());
        for (t, &(n, what)) in f.iter().zip(bounds) {
            index.push(r.index(first.no, t, n, &format!("{}: {what}", sec.keyword))?);
        }
        let mut rows = vec![row6(&r.reals(first.no, &f[bounds.len()..])?)];
        for k in 0..extra_rows {
            let Some(l) = lines.next() else {
                return Err(r.err(
                    first.no,
                    format!(
                        "{}: record ends after {} of its {} lines (truncated)",
                        sec.keyword,
                        k + 1,
                        extra_rows + 1
                    ),
                ));
            };
            let f = l.fields();
            if f.len() != 6 {
                return Err(r.err(
                    l.no,
                    format!(
                        "{}: expected 6 values on a continuation line, found {}",
                        sec.keyword,
                        f.len()
                    ),
                ));
            }
            rows.push(row6(&r.reals(l.no, &f)?));
        }
        out.push(Record {
            line: first.no,
            index,
            rows,
        });
    }
    Ok(out)
}

fn row6(v: &[f64]) -> [f64; 6] {
    let mut a = [0.0; 6];
    a.copy_from_slice(&v[..6]);
    a
}

fn matrix6(rows: &[[f64; 6]]) -> Matrix6<f64> {
    Matrix6::from_fn(|r, c| rows[r][c])
}

/// Describes a record key for messages (1-based).
fn key_text(kind: &[&str], index: &[usize]) -> String {
    kind.iter()
        .zip(index)
        .map(|(k, i)| format!("{k} {}", i + 1))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Puts every record in a map by its indices, rejecting a key given twice.
fn by_key(
    r: &Reader<'_>,
    keyword: &str,
    kind: &[&str],
    recs: Vec<Record>,
) -> Result<BTreeMap<Vec<usize>, Record>, HydroError> {
    let mut map = BTreeMap::new();
    for rec in recs {
        if map.contains_key(&rec.index) {
            return Err(r.err(
                rec.line,
                format!("{keyword}: {} given twice", key_text(kind, &rec.index)),
            ));
        }
        map.insert(rec.index.clone(), rec);
    }
    Ok(map)
}

/// The header: number of structures, headings, frequencies.
struct Header {
    n: usize,
    headings: Vec<f64>,
    frequencies: Vec<f64>,
}

/// Reads one header block starting at `lines[*pos]`: `a NHEAD NFREQ` then the NHEAD + NFREQ values,
/// ending at the end of a line.
fn header_block(
    r: &Reader<'_>,
    lines: &[Line<'_>],
    pos: &mut usize,
) -> Result<(usize, i64, Vec<f64>, Vec<f64>), HydroError> {
    let first = lines[*pos];
    *pos += 1;
    let f = first.fields();
    if f.len() < 3 {
        return Err(r.err(
            first.no,
            format!(
                "header: expected `NSTRUCT NHEAD NFREQ` and headings, found {} fields",
                f.len()
            ),
        ));
    }
    let a = r.integer(first.no, &f[0], "header: structure count/index")?;
    let nh = r.integer(first.no, &f[1], "header: NHEAD")?;
    let nf = r.integer(first.no, &f[2], "header: NFREQ")?;
    if a < 1 || nh < 1 || nf < 1 {
        return Err(r.err(
            first.no,
            format!("header: structure count {a}, NHEAD {nh} and NFREQ {nf} must all be ≥ 1"),
        ));
    }
    let (nh, nf) = (nh as usize, nf as usize);
    let want = nh + nf;
    let mut values = r.reals(first.no, &f[3..])?;
    let mut last = first.no;
    while values.len() < want {
        let Some(l) = lines.get(*pos).copied() else {
            return Err(r.err(
                last,
                format!(
                    "header: file ends after {} of {want} headings and frequencies",
                    values.len()
                ),
            ));
        };
        if l.is_section_header() {
            return Err(r.err(
                l.no,
                format!(
                    "header: {} of {want} headings and frequencies before section {}",
                    values.len(),
                    l.fields().first().map(String::as_str).unwrap_or("")
                ),
            ));
        }
        *pos += 1;
        values.extend(r.reals(l.no, &l.fields())?);
        last = l.no;
    }
    if values.len() > want {
        return Err(r.err(
            last,
            format!(
                "header: {} values where NHEAD + NFREQ = {nh} + {nf} = {want} were expected",
                values.len()
            ),
        ));
    }
    let freqs = values.split_off(nh);
    Ok((first.no, a, values, freqs))
}

/// Reads the header blocks (one block, or one per structure) from the non-comment lines up to the
/// first section header; `pos` ends on it.
fn header(r: &Reader<'_>, lines: &[Line<'_>], pos: &mut usize) -> Result<Header, HydroError> {
    let Some(first) = lines.first() else {
        return Err(r.err(0, "empty file: no header `NSTRUCT NHEAD NFREQ`"));
    };
    if first.is_section_header() {
        return Err(r.err(
            first.no,
            "expected the header `NSTRUCT NHEAD NFREQ` before the first section",
        ));
    }
    let (line1, a, headings, frequencies) = header_block(r, lines, pos)?;
    let mut blocks = 1usize;
    while lines.get(*pos).is_some_and(|l| !l.is_section_header()) {
        let (no, b, h, f) = header_block(r, lines, pos)?;
        blocks += 1;
        if a != 1 || b != blocks as i64 {
            return Err(r.err(
                no,
                format!(
                    "header: block {blocks} is numbered {b}; one block per structure must be \
numbered 1, 2, … (the first is {a})"
                ),
            ));
        }
        if h != headings || f != frequencies {
            return Err(r.err(
                no,
                format!(
                    "header: structure {b} has other headings or frequencies than structure 1 \
(structures with different frequency sets are not supported)"
                ),
            ));
        }
    }
    let n = if blocks == 1 { a as usize } else { blocks };
    if headings.windows(2).any(|w| w[1] <= w[0]) {
        return Err(r.err(line1, "header: headings must be strictly increasing"));
    }
    if frequencies[0] <= 0.0 || frequencies.windows(2).any(|w| w[1] <= w[0]) {
        return Err(r.err(
            line1,
            "header: frequencies must be positive and strictly increasing",
        ));
    }
    Ok(Header {
        n,
        headings,
        frequencies,
    })
}

/// `FILE VERSION NO k` and `CREATED BY AQWA-LINE VERSION x` from the comment lines.
fn version_comments(lines: &[Line<'_>]) -> (Option<i64>, Option<String>) {
    let mut version = None;
    let mut aqwa = None;
    for l in lines.iter().filter(|l| l.is_comment()) {
        let text = latin1(l.bytes);
        if let Some(rest) = text.split("FILE VERSION NO").nth(1)
            && version.is_none()
        {
            version = rest
                .split_whitespace()
                .next()
                .and_then(|t| t.parse::<i64>().ok());
        }
        if let Some(rest) = text.split("AQWA-LINE VERSION").nth(1)
            && aqwa.is_none()
        {
            let v = rest.trim().trim_end_matches('.').trim();
            if !v.is_empty() {
                aqwa = Some(v.to_string());
            }
        }
    }
    (version, aqwa)
}

/// The section keywords this reader knows (others are skipped with a warning).
const KNOWN: [&str; 15] = [
    "GENERAL",
    "COG",
    "DRAFT",
    "COB",
    "DISPLACEMENT",
    "MASS",
    "HYDSTIFFNESS",
    "ADDEDMASS",
    "DAMPING",
    "ADDEDMASS_LF",
    "DAMPING_LF",
    "ADDEDMASS_HF",
    "FIDD",
    "FORCERAO",
    "FARFIELD",
];

/// Reads a per-structure section of short records (`i` + `width` reals on one line).
fn per_structure_short(
    r: &Reader<'_>,
    sec: &Section<'_>,
    n: usize,
    width: usize,
    layout: &str,
) -> Result<Vec<Vec<f64>>, HydroError> {
    let mut out: Vec<Option<Vec<f64>>> = vec![None; n];
    for l in &sec.data {
        let f = l.fields();
        if f.len() != width + 1 {
            return Err(r.err(
                l.no,
                format!(
                    "{}: expected {} fields ({layout}), found {}",
                    sec.keyword,
                    width + 1,
                    f.len()
                ),
            ));
        }
        let i = r.index(l.no, &f[0], n, &format!("{}: {STRUCTURE}", sec.keyword))?;
        if out[i].is_some() {
            return Err(r.err(
                l.no,
                format!("{}: structure {} given twice", sec.keyword, i + 1),
            ));
        }
        out[i] = Some(r.reals(l.no, &f[1..])?);
    }
    out.into_iter()
        .enumerate()
        .map(|(i, v)| {
            v.ok_or_else(|| {
                r.err(
                    sec.line,
                    format!("{}: no record for structure {}", sec.keyword, i + 1),
                )
            })
        })
        .collect()
}

/// Reads a per-structure 6×6 block section (`MASS`, `HYDSTIFFNESS`) or `FIDD` (one line).
fn per_structure_blocks(
    r: &Reader<'_>,
    sec: &Section<'_>,
    n: usize,
    extra_rows: usize,
) -> Result<Vec<Vec<[f64; 6]>>, HydroError> {
    let recs = records(
        r,
        sec,
        &[(n, STRUCTURE)],
        extra_rows,
        "structure + 6 values",
    )?;
    let mut map = by_key(r, &sec.keyword, &[STRUCTURE], recs)?;
    (0..n)
        .map(|i| {
            map.remove(&vec![i]).map(|rec| rec.rows).ok_or_else(|| {
                r.err(
                    sec.line,
                    format!("{}: no record for structure {}", sec.keyword, i + 1),
                )
            })
        })
        .collect()
}

/// Reads `ADDEDMASS`/`DAMPING` (with frequency index, `nf` = Some) or their `_LF`/`_HF` forms
/// (`nf` = None) into 6N×6N matrices, checking the coverage rules; returns the matrices (one per
/// frequency, or one) and which blocks are present.
fn coupled_blocks(
    r: &Reader<'_>,
    sec: &Section<'_>,
    n: usize,
    nf: Option<usize>,
) -> Result<(Vec<DMatrix<f64>>, Presence), HydroError> {
    let mut bounds = vec![(n, "structure"), (n, "structure")];
    if let Some(nf) = nf {
        bounds.push((nf, "frequency"));
    }
    let layout = if nf.is_some() {
        "structure structure frequency + 6 values"
    } else {
        "structure structure + 6 values"
    };
    let recs = records(r, sec, &bounds, 5, layout)?;
    let describe = |idx: &[usize]| {
        let mut s = format!("block {} {}", idx[0] + 1, idx[1] + 1);
        if idx.len() > 2 {
            s += &format!(" at frequency {}", idx[2] + 1);
        }
        s
    };
    let mut map: BTreeMap<Vec<usize>, Record> = BTreeMap::new();
    for rec in recs {
        if map.contains_key(&rec.index) {
            return Err(r.err(
                rec.line,
                format!("{}: {} given twice", sec.keyword, describe(&rec.index)),
            ));
        }
        map.insert(rec.index.clone(), rec);
    }
    let count = nf.unwrap_or(1);
    let mut out = vec![DMatrix::zeros(6 * n, 6 * n); count];
    let mut present = vec![vec![false; n]; n];
    for i in 0..n {
        for j in 0..n {
            let key = |f: usize| {
                let mut k = vec![i, j];
                if nf.is_some() {
                    k.push(f);
                }
                k
            };
            let have: Vec<bool> = (0..count).map(|f| map.contains_key(&key(f))).collect();
            let any = have.iter().any(|&h| h);
            if (i == j || any)
                && let Some(f) = have.iter().position(|&h| !h)
            {
                return Err(r.err(
                    sec.line,
                    format!("{}: no record for {}", sec.keyword, describe(&key(f))),
                ));
            }
            present[i][j] = any;
            if !any {
                continue;
            }
            for (f, m) in out.iter_mut().enumerate() {
                let rec = &map[&key(f)];
                for (row, vals) in rec.rows.iter().enumerate() {
                    for (c, v) in vals.iter().enumerate() {
                        m[(6 * i + row, 6 * j + c)] = *v;
                    }
                }
            }
        }
    }
    Ok((out, present))
}

/// Reads `FORCERAO` (2 lines per record) or `FARFIELD` (1 line) into
/// `[structure][heading][frequency]` rows; with FORCERAO, also the phases.
fn wave_records(
    r: &Reader<'_>,
    sec: &Section<'_>,
    n: usize,
    nh: usize,
    nf: usize,
    extra_rows: usize,
) -> Result<Vec<PerWave<Vec<[f64; 6]>>>, HydroError> {
    let kind = ["structure", "heading", "frequency"];
    let recs = records(
        r,
        sec,
        &[(n, "structure"), (nh, "heading"), (nf, "frequency")],
        extra_rows,
        "structure heading frequency + 6 values",
    )?;
    let mut map = by_key(r, &sec.keyword, &kind, recs)?;
    let mut out = vec![vec![vec![Vec::new(); nf]; nh]; n];
    for (i, per_h) in out.iter_mut().enumerate() {
        for (h, per_f) in per_h.iter_mut().enumerate() {
            for (f, slot) in per_f.iter_mut().enumerate() {
                let rec = map.remove(&vec![i, h, f]).ok_or_else(|| {
                    r.err(
                        sec.line,
                        format!(
                            "{}: no record for structure {} heading {} frequency {}",
                            sec.keyword,
                            i + 1,
                            h + 1,
                            f + 1
                        ),
                    )
                })?;
                *slot = rec.rows;
            }
        }
    }
    Ok(out)
}

/// The sea: depth, density, gravity from `GENERAL`.
fn general(r: &Reader<'_>, sec: &Section<'_>, n: usize) -> Result<[f64; 3], HydroError> {
    let Some(first) = sec.data.first() else {
        return Err(r.err(sec.line, "GENERAL: no record"));
    };
    if first.fields().len() == 4 {
        if let Some(extra) = sec.data.get(1) {
            return Err(r.err(
                extra.no,
                "GENERAL: a second row after the single 4-field row (depth density gravity k)",
            ));
        }
        let v = r.reals(first.no, &first.fields())?;
        return Ok([v[0], v[1], v[2]]);
    }
    let rows = per_structure_short(r, sec, n, 5, "structure depth density gravity k1 k2")?;
    let sea = [rows[0][0], rows[0][1], rows[0][2]];
    if let Some(i) = rows.iter().position(|v| v[..3] != sea[..]) {
        return Err(r.err(
            sec.line,
            format!(
                "GENERAL: structure {} has another depth, density or gravity than structure 1 \
(AQWA has one sea)",
                i + 1
            ),
        ));
    }
    Ok(sea)
}

impl Ah1File {
    /// Parses the bytes of an `.AH1` file; `file` names it in errors.
    pub fn parse(file: &str, bytes: &[u8]) -> Result<Ah1File, HydroError> {
        let r = Reader { file };
        let all = physical_lines(bytes);
        let (file_version, aqwa_version) = version_comments(&all);
        let lines: Vec<Line<'_>> = all
            .into_iter()
            .filter(|l| !l.is_blank() && !l.is_comment())
            .collect();
        let mut pos = 0;
        let hdr = header(&r, &lines, &mut pos)?;
        let (n, nh, nf) = (hdr.n, hdr.headings.len(), hdr.frequencies.len());
        // Split into sections.
        let mut sections: Vec<Section<'_>> = Vec::new();
        for l in &lines[pos..] {
            if l.is_section_header() {
                let keyword = l.fields().first().cloned().unwrap_or_default();
                if let Some(prev) = sections.iter().find(|s| s.keyword == keyword) {
                    return Err(r.err(
                        l.no,
                        format!(
                            "section {keyword} given twice (first on line {})",
                            prev.line
                        ),
                    ));
                }
                sections.push(Section {
                    keyword,
                    line: l.no,
                    data: Vec::new(),
                });
            } else if let Some(s) = sections.last_mut() {
                s.data.push(*l);
            }
        }
        let find = |k: &str| sections.iter().find(|s| s.keyword == k);
        let required =
            |k: &str| find(k).ok_or_else(|| r.err(0, format!("missing section {k} (required)")));
        let mut warnings = Vec::new();
        for s in sections
            .iter()
            .filter(|s| !KNOWN.contains(&s.keyword.as_str()))
        {
            warnings.push(format!(
                "{file}:{}: unknown section {} skipped ({} lines)",
                s.line,
                s.keyword,
                s.data.len()
            ));
        }
        let [water_depth, density, gravity] = general(&r, required("GENERAL")?, n)?;
        let cog = per_structure_short(&r, required("COG")?, n, 3, "structure x y z")?;
        let draft = per_structure_short(&r, required("DRAFT")?, n, 1, "structure draft")?;
        let cob = find("COB")
            .map(|s| per_structure_short(&r, s, n, 3, "structure x y z"))
            .transpose()?;
        let volume = find("DISPLACEMENT")
            .map(|s| per_structure_short(&r, s, n, 1, "structure volume"))
            .transpose()?;
        let mass = per_structure_blocks(&r, required("MASS")?, n, 5)?;
        let stiffness = per_structure_blocks(&r, required("HYDSTIFFNESS")?, n, 5)?;
        let fidd = find("FIDD")
            .map(|s| per_structure_blocks(&r, s, n, 0))
            .transpose()?;
        let (added_mass, coupling_present) =
            coupled_blocks(&r, required("ADDEDMASS")?, n, Some(nf))?;
        let (damping, _) = coupled_blocks(&r, required("DAMPING")?, n, Some(nf))?;
        let single = |k: &str| {
            find(k)
                .map(|s| coupled_blocks(&r, s, n, None).map(|(mut m, _)| m.remove(0)))
                .transpose()
        };
        let added_mass_low_frequency = single("ADDEDMASS_LF")?;
        let damping_low_frequency = single("DAMPING_LF")?;
        let added_mass_infinite = single("ADDEDMASS_HF")?;
        let force = wave_records(&r, required("FORCERAO")?, n, nh, nf, 1)?;
        let pick = |row: usize| -> Vec<Vec<Vec<[f64; 6]>>> {
            force
                .iter()
                .map(|h| {
                    h.iter()
                        .map(|f| f.iter().map(|rows| rows[row]).collect())
                        .collect()
                })
                .collect()
        };
        let (excitation_amplitude, excitation_phase_deg) = (pick(0), pick(1));
        let mean_drift = find("FARFIELD")
            .map(|s| wave_records(&r, s, n, nh, nf, 0))
            .transpose()?
            .map(|d| {
                d.into_iter()
                    .map(|h| {
                        h.into_iter()
                            .map(|f| f.into_iter().map(|rows| rows[0]).collect())
                            .collect()
                    })
                    .collect()
            });
        let structures = (0..n)
            .map(|i| Ah1Structure {
                cog: [cog[i][0], cog[i][1], cog[i][2]],
                draft: draft[i][0],
                cob: cob.as_ref().map(|c| [c[i][0], c[i][1], c[i][2]]),
                displaced_volume: volume.as_ref().map(|v| v[i][0]),
                mass: matrix6(&mass[i]),
                hydrostatic_stiffness: matrix6(&stiffness[i]),
                fidd: fidd.as_ref().map(|f| f[i][0]),
            })
            .collect();
        Ok(Ah1File {
            file: file.to_string(),
            file_version,
            aqwa_version,
            water_depth,
            density,
            gravity,
            frequencies: hdr.frequencies,
            headings: hdr.headings,
            structures,
            added_mass,
            damping,
            added_mass_low_frequency,
            damping_low_frequency,
            added_mass_infinite,
            excitation_amplitude,
            excitation_phase_deg,
            mean_drift,
            coupling_present,
            sections: sections.iter().map(|s| s.keyword.clone()).collect(),
            warnings,
        })
    }

    /// Reads and parses `path` (named in errors as given).
    pub fn read(path: &Path) -> Result<Ah1File, HydroError> {
        let bytes = std::fs::read(path)
            .map_err(|e| HydroError::new(path, 0, format!("cannot read: {e}")))?;
        Self::parse(&path.display().to_string(), &bytes)
    }

    /// Number of structures N.
    pub fn num_structures(&self) -> usize {
        self.structures.len()
    }

    /// The `hydro inspect --json` document: every number as parsed, `null` for absent sections.
    pub fn to_json(&self) -> Value {
        let mat = |m: &DMatrix<f64>| -> Value {
            Value::from(
                (0..m.nrows())
                    .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect::<Vec<f64>>())
                    .collect::<Vec<_>>(),
            )
        };
        let mat6 = |m: &Matrix6<f64>| -> Value {
            Value::from(
                (0..6)
                    .map(|r| (0..6).map(|c| m[(r, c)]).collect::<Vec<f64>>())
                    .collect::<Vec<_>>(),
            )
        };
        let wave = |w: &Vec<Vec<Vec<[f64; 6]>>>| -> Value {
            json!(
                w.iter()
                    .map(|h| h
                        .iter()
                        .map(|f| f.iter().map(|v| v.to_vec()).collect::<Vec<_>>())
                        .collect::<Vec<_>>())
                    .collect::<Vec<_>>()
            )
        };
        let structures: Vec<Value> = self
            .structures
            .iter()
            .map(|s| {
                json!({
                    "cog_m": s.cog,
                    "draft_m": s.draft,
                    "cob_m": s.cob,
                    "displaced_volume_m3": s.displaced_volume,
                    "mass": mat6(&s.mass),
                    "hydrostatic_stiffness": mat6(&s.hydrostatic_stiffness),
                    "fidd": s.fidd,
                })
            })
            .collect();
        json!({
            "format": "aqwa-ah1",
            "file_version": self.file_version,
            "aqwa_version": self.aqwa_version,
            "source": self.file,
            "num_structures": self.num_structures(),
            "water_depth_m": self.water_depth,
            "density_kg_m3": self.density,
            "gravity_m_s2": self.gravity,
            "frequencies_rad_s": self.frequencies,
            "headings_deg": self.headings,
            "structures": structures,
            "added_mass": self.added_mass.iter().map(mat).collect::<Vec<_>>(),
            "damping": self.damping.iter().map(mat).collect::<Vec<_>>(),
            "added_mass_low_frequency": self.added_mass_low_frequency.as_ref().map(mat),
            "damping_low_frequency": self.damping_low_frequency.as_ref().map(mat),
            "added_mass_infinite": self.added_mass_infinite.as_ref().map(mat),
            "excitation_amplitude": wave(&self.excitation_amplitude),
            "excitation_phase_deg": wave(&self.excitation_phase_deg),
            "mean_drift": self.mean_drift.as_ref().map(wave),
        })
    }

    /// A human-readable summary (the `hydro inspect` output without `--json`).
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let nf = self.frequencies.len();
        s += &format!("file           {}\n", self.file);
        s += &format!(
            "version        {} (AQWA-LINE {})\n",
            self.file_version
                .map_or("none".to_string(), |v| format!("FILE VERSION NO {v}")),
            self.aqwa_version.as_deref().unwrap_or("unknown")
        );
        s += &format!(
            "sea            depth {} m, density {} kg/m3, gravity {} m/s2\n",
            self.water_depth, self.density, self.gravity
        );
        s += &format!(
            "frequencies    {nf}, {} … {} rad/s\n",
            self.frequencies[0],
            self.frequencies[nf - 1]
        );
        s += &format!("headings       {:?} deg\n", self.headings);
        s += &format!("sections       {}\n", self.sections.join(" "));
        s += &format!("structures     {}\n", self.num_structures());
        for (i, st) in self.structures.iter().enumerate() {
            let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| v.to_string());
            s += &format!(
                "  {}: mass {} kg, COG {:?} m, draft {} m, displaced volume {} m3{}\n",
                i + 1,
                st.mass[(0, 0)],
                st.cog,
                st.draft,
                opt(st.displaced_volume),
                if self.has_coupling(i) {
                    ", coupled to other structures"
                } else {
                    ""
                }
            );
        }
        s
    }

    /// True when structure `s` (0-based) has a present and non-zero coupling block with another
    /// structure in `ADDEDMASS` or `DAMPING`.
    pub fn has_coupling(&self, s: usize) -> bool {
        let n = self.num_structures();
        (0..n).filter(|&j| j != s).any(|j| {
            self.added_mass.iter().chain(&self.damping).any(|m| {
                (0..6).any(|r| {
                    (0..6).any(|c| {
                        m[(6 * s + r, 6 * j + c)] != 0.0 || m[(6 * j + r, 6 * s + c)] != 0.0
                    })
                })
            })
        })
    }

    /// The single-body database of structure `s` (0-based) for the time-domain model: its
    /// diagonal 6×6 blocks (A(ω), B(ω), A∞ from `ADDEDMASS_HF` when present), its `HYDSTIFFNESS`
    /// and `MASS`, the excitation `X = A e^{−iφ}` (the lag phase of the file turned into the
    /// `e^{+iωt}` convention of [`HydroDb`]), the far-field drift (Fx, Fy, Mz), the file's sea and
    /// the structure's COG as reference point. Coupling with other structures is left out.
    pub fn hydro_db(&self, s: usize) -> Result<HydroDb, HydroError> {
        let n = self.num_structures();
        if s >= n {
            return Err(HydroError::new(
                &self.file,
                0,
                format!("structure {} is not in 1..={n}", s + 1),
            ));
        }
        let diag = |m: &DMatrix<f64>| Matrix6::from_fn(|r, c| m[(6 * s + r, 6 * s + c)]);
        let st = &self.structures[s];
        let excitation = self.excitation_amplitude[s]
            .iter()
            .zip(&self.excitation_phase_deg[s])
            .map(|(ah, ph)| {
                ah.iter()
                    .zip(ph)
                    .map(|(a, p)| {
                        let mut x = [Complex::new(0.0, 0.0); 6];
                        for d in 0..6 {
                            x[d] = Complex::from_polar(a[d], -p[d].to_radians());
                        }
                        x
                    })
                    .collect()
            })
            .collect();
        let drift = self.mean_drift.as_ref().map(|d| {
            d[s].iter()
                .map(|h| h.iter().map(|v| [v[0], v[1], v[5]]).collect())
                .collect()
        });
        let db = HydroDb {
            source: if n > 1 {
                format!("{} (structure {})", self.file, s + 1)
            } else {
                self.file.clone()
            },
            rho: self.density,
            g: self.gravity,
            depth: if self.water_depth > 0.0 {
                self.water_depth
            } else {
                f64::INFINITY
            },
            omega: self.frequencies.clone(),
            headings: self.headings.clone(),
            added_mass: self.added_mass.iter().map(diag).collect(),
            damping: self.damping.iter().map(diag).collect(),
            added_mass_inf: self.added_mass_infinite.as_ref().map(diag),
            stiffness: st.hydrostatic_stiffness,
            excitation,
            drift,
            reference_point: Vector3::from(st.cog),
            mass: Some(st.mass),
        };
        db.validate()?;
        Ok(db)
    }
}

/// Parses the text of an `.AH1` file and builds the database of structure 1 ([`Ah1File::hydro_db`]).
pub fn parse(file: &str, text: &str) -> Result<HydroDb, HydroError> {
    Ah1File::parse(file, text.as_bytes())?.hydro_db(0)
}

/// Reads an `.AH1` file from disk and builds the database of structure 1.
pub fn read(path: &Path) -> Result<HydroDb, HydroError> {
    Ah1File::read(path)?.hydro_db(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What a built test file contains.
    #[derive(Clone, Copy)]
    struct Spec {
        /// Number of structures.
        n: usize,
        /// One header block per structure (else one block `N NHEAD NFREQ`).
        per_structure_header: bool,
        /// AQWA 16.0: no version line, 4-field GENERAL, no optional sections.
        v16: bool,
        /// Coupling blocks present in ADDEDMASS/DAMPING/_LF/_HF.
        coupling: bool,
        /// FARFIELD present.
        farfield: bool,
    }

    const ONE: Spec = Spec {
        n: 1,
        per_structure_header: false,
        v16: false,
        coupling: false,
        farfield: true,
    };

    fn e(v: f64) -> String {
        format!("{v:12.4E}")
    }

    /// A 6×6 block record: `prefix` on the first line, value `f(r, c)`.
    fn block(prefix: &str, f: impl Fn(usize, usize) -> f64) -> String {
        let mut s = String::new();
        for r in 0..6 {
            let lead = if r == 0 {
                prefix.to_string()
            } else {
                " ".repeat(prefix.len())
            };
            let vals: String = (0..6).map(|c| e(f(r, c))).collect();
            s += &format!("{lead}{vals}\n");
        }
        s
    }

    /// A small file: 2 headings (-90, 90), 2 frequencies (0.5, 1.0); entries encode their indices
    /// so that misplacement is detected.
    fn build(sp: Spec) -> String {
        let n = sp.n;
        let mut s = String::new();
        s += "* DATE:01/01/25      TIME:00:00:00      RUN:C:\\RUNS\\TEST\n";
        if !sp.v16 {
            s += "* FILE VERSION NO 6  CREATED BY AQWA-LINE VERSION 2025 R1.\n";
        }
        s += "*\n";
        let hdr = |a: usize| {
            format!("{a:3} 2   2   -90.00000    90.00000\n              0.5000000   1.0000000\n")
        };
        if sp.per_structure_header {
            for i in 1..=n {
                s += &hdr(i);
            }
        } else {
            s += &hdr(n);
        }
        s += "GENERAL\n";
        if sp.v16 {
            s += "              15.000    1025.000       9.810     0\n";
        } else {
            for i in 1..=n {
                s += &format!("{i:3}              15.000    1025.000       9.810     0     0\n");
            }
        }
        s += "COG\n";
        for i in 1..=n {
            s += &format!(
                "{i:3}       {:.3}       0.000       1.000\n",
                10.0 * i as f64
            );
        }
        s += "DRAFT\n";
        for i in 1..=n {
            s += &format!("{i:3}       {:.3}\n", 2.0 + i as f64);
        }
        if !sp.v16 {
            s += "COB\n";
            for i in 1..=n {
                s += &format!("{i:3}       0.000       0.000      -1.500\n");
            }
            s += "DISPLACEMENT\n";
            for i in 1..=n {
                s += &format!("{i:3}  {}\n", e(100.0 * i as f64));
            }
        }
        s += "MASS\n";
        for i in 1..=n {
            s += &block(&format!("{i:3}        "), |r, c| {
                if r == c {
                    1000.0 * i as f64 * (r + 1) as f64
                } else {
                    0.0
                }
            });
        }
        s += "HYDSTIFFNESS\n";
        for i in 1..=n {
            s += &block(&format!("{i:3}        "), |r, c| {
                if r == c && (2..5).contains(&r) {
                    if r == 3 { -500.0 } else { 2000.0 * i as f64 }
                } else {
                    0.0
                }
            });
        }
        let coupled = |kw: &str, base: f64, freq: bool| {
            let mut s = format!("{kw}\n");
            for i in 1..=n {
                for j in 1..=n {
                    if i != j && !sp.coupling {
                        continue;
                    }
                    for f in 1..=(if freq { 2 } else { 1 }) {
                        let prefix = if freq {
                            format!("{i:3}{j:3}{f:4}   ")
                        } else {
                            format!("{i:3}{j:3}       ")
                        };
                        s += &block(&prefix, |r, c| {
                            base * (1000 * i + 100 * j + 10 * f) as f64 + (6 * r + c) as f64
                        });
                    }
                }
            }
            s
        };
        s += &coupled("ADDEDMASS", 1.0, true);
        s += &coupled("DAMPING", 2.0, true);
        if !sp.v16 {
            s += &coupled("ADDEDMASS_LF", 3.0, false);
            s += &coupled("DAMPING_LF", 4.0, false);
            s += &coupled("ADDEDMASS_HF", 5.0, false);
            s += "FIDD\n";
            for i in 1..=n {
                s += &format!(
                    "{i:3}        {}\n",
                    (0..6).map(|_| e(0.0)).collect::<String>()
                );
            }
        }
        s += "FORCERAO\n";
        for i in 1..=n {
            for h in 1..=2 {
                for f in 1..=2 {
                    let amp: String = (0..6)
                        .map(|d| e((100 * i + 10 * h + f) as f64 + d as f64 * 0.1))
                        .collect();
                    s += &format!("{i:3}{h:3}{f:4}   {amp}\n");
                    s += "                  30.00      -45.00       90.00       -0.00     -180.00       10.00\n";
                }
            }
        }
        if sp.farfield && !sp.v16 {
            s += "FARFIELD\n";
            for i in 1..=n {
                for h in 1..=2 {
                    for f in 1..=2 {
                        s += &format!(
                            "{i:3}{h:3}{f:4}   {}{}{}{}{}{}\n",
                            e(-(h as f64)),
                            e(2.0 * f as f64),
                            e(0.0),
                            e(0.0),
                            e(0.0),
                            e(3.0 * i as f64)
                        );
                    }
                }
            }
        }
        s
    }

    fn parse_str(s: &str) -> Result<Ah1File, HydroError> {
        Ah1File::parse("t.AH1", s.as_bytes())
    }

    fn err_of(s: &str) -> HydroError {
        parse_str(s).expect_err("must be rejected")
    }

    #[test]
    fn one_structure_file_reads_every_section() {
        let a = parse_str(&build(ONE)).unwrap();
        assert_eq!(a.file_version, Some(6));
        assert_eq!(a.aqwa_version.as_deref(), Some("2025 R1"));
        assert_eq!((a.water_depth, a.density, a.gravity), (15.0, 1025.0, 9.81));
        assert_eq!(a.headings, [-90.0, 90.0]);
        assert_eq!(a.frequencies, [0.5, 1.0]);
        let s = &a.structures[0];
        assert_eq!((s.cog, s.draft), ([10.0, 0.0, 1.0], 3.0));
        assert_eq!(
            (s.cob, s.displaced_volume),
            (Some([0.0, 0.0, -1.5]), Some(100.0))
        );
        assert_eq!(s.mass[(4, 4)], 5000.0);
        // C44 negative kept as written.
        assert_eq!(s.hydrostatic_stiffness[(3, 3)], -500.0);
        // Row r, column c of the block land at [r][c]; frequency 2 at index 1.
        assert_eq!(a.added_mass[1][(2, 5)], 1120.0 + 17.0);
        assert_eq!(a.damping[0][(5, 0)], 2.0 * 1110.0 + 30.0);
        assert_eq!(
            a.added_mass_infinite.as_ref().unwrap()[(0, 1)],
            5.0 * 1110.0 + 1.0
        );
        assert_eq!(a.excitation_amplitude[0][1][0][2], 121.2);
        assert_eq!(
            a.excitation_phase_deg[0][1][0],
            [30.0, -45.0, 90.0, -0.0, -180.0, 10.0]
        );
        assert_eq!(
            a.mean_drift.as_ref().unwrap()[0][1][1],
            [-2.0, 4.0, 0.0, 0.0, 0.0, 3.0]
        );
        let j = a.to_json();
        assert_eq!(j["format"], "aqwa-ah1");
        assert_eq!(j["added_mass"][1][2][5], 1137.0);
        assert_eq!(j["excitation_amplitude"][0][1][0][2], 121.2);
    }

    #[test]
    fn crlf_and_non_utf8_comment_bytes_are_read() {
        let lf = build(ONE);
        let mut bytes = lf.replace('\n', "\r\n").into_bytes();
        // A GBK path in the first comment.
        let at = bytes.windows(4).position(|w| w == b"RUNS").unwrap();
        bytes.splice(at..at + 4, [0xD1, 0xD0, 0xBE, 0xBF]);
        assert!(std::str::from_utf8(&bytes).is_err());
        let a = Ah1File::parse("t.AH1", &bytes).unwrap();
        assert_eq!(a, Ah1File::parse("t.AH1", lf.as_bytes()).unwrap());
        // Line numbers count physical lines, a CRLF pair as one.
        let bad = lf.replacen("  15.000", "  1X.000", 1).replace('\n', "\r\n");
        let e = err_of(&bad);
        assert_eq!(
            (e.line, e.message.as_str()),
            (7, "not a number: 1X.000"),
            "{e}"
        );
    }

    #[test]
    fn header_layouts_one_block_or_one_per_structure() {
        for per in [false, true] {
            let sp = Spec {
                n: 3,
                per_structure_header: per,
                coupling: true,
                ..ONE
            };
            let a = parse_str(&build(sp)).unwrap();
            assert_eq!(a.num_structures(), 3, "per-structure header {per}");
            assert_eq!(a.added_mass[0].shape(), (18, 18));
        }
        // Blocks must be numbered 1, 2, ….
        let s = build(Spec {
            n: 2,
            per_structure_header: true,
            ..ONE
        });
        let e = err_of(&s.replacen("  2 2   2 ", "  3 2   2 ", 1));
        assert!(e.message.contains("numbered"), "{e}");
        // Different frequency sets are refused.
        let s = s.replacen(
            "  2 2   2   -90.00000    90.00000\n              0.5000000   1.0000000",
            "  2 2   2   -90.00000    90.00000\n              0.5000000   1.1000000",
            1,
        );
        assert!(err_of(&s).message.contains("different frequency sets"));
    }

    #[test]
    fn version_16_layout_unindexed_general_and_absent_sections() {
        let a = parse_str(&build(Spec {
            n: 2,
            v16: true,
            ..ONE
        }))
        .unwrap();
        assert_eq!(a.file_version, None);
        assert_eq!(a.water_depth, 15.0);
        assert_eq!(a.structures[1].cob, None);
        assert_eq!(a.structures[1].displaced_volume, None);
        assert!(a.added_mass_infinite.is_none() && a.added_mass_low_frequency.is_none());
        assert!(a.mean_drift.is_none());
        let j = a.to_json();
        for k in [
            "file_version",
            "added_mass_infinite",
            "damping_low_frequency",
            "mean_drift",
        ] {
            assert!(j[k].is_null(), "{k}");
        }
        assert!(j["structures"][0]["cob_m"].is_null());
    }

    #[test]
    fn general_field_count_is_checked() {
        let s = build(ONE).replace(
            "  1              15.000    1025.000       9.810     0     0",
            "  1              15.000    1025.000       9.810     0",
        );
        let e = err_of(&s);
        assert_eq!(e.line, 7);
        assert!(
            e.message.contains(
                "GENERAL: expected 6 fields (structure depth density gravity k1 k2), found 5"
            ),
            "{e}"
        );
    }

    #[test]
    fn missing_coupling_blocks_are_zeros_and_present_ones_are_placed() {
        let a = parse_str(&build(Spec { n: 2, ..ONE })).unwrap();
        assert_eq!(a.added_mass[0][(0, 6)], 0.0);
        assert_eq!(a.added_mass[0][(6, 7)], 2210.0 + 1.0);
        assert!(!a.has_coupling(0));
        let a = parse_str(&build(Spec {
            n: 2,
            coupling: true,
            ..ONE
        }))
        .unwrap();
        // Block (1, 2) at rows 0..6, columns 6..12; never symmetrised.
        assert_eq!(a.added_mass[1][(1, 6)], 1220.0 + 6.0);
        assert_eq!(a.added_mass[1][(6, 1)], 2120.0 + 1.0);
        assert!(a.has_coupling(0) && a.has_coupling(1));
        assert_eq!(a.coupling_present, vec![vec![true; 2]; 2]);
        // The database of structure 2 takes its diagonal blocks and its own COG.
        let db = a.hydro_db(1).unwrap();
        assert_eq!(db.added_mass[0][(0, 0)], 2210.0);
        assert_eq!(db.reference_point, Vector3::new(20.0, 0.0, 1.0));
        assert_eq!(db.drift.as_ref().unwrap()[0][0], [-1.0, 2.0, 6.0]);
        // A coupling block present at one frequency only is partial coverage.
        let s = build(Spec {
            n: 2,
            coupling: true,
            ..ONE
        });
        let cut = s.find("  1  2   2").unwrap();
        let end = cut + s[cut..].find("  2  1   1").unwrap();
        let s = format!("{}{}", &s[..cut], &s[end..]);
        let e = err_of(&s);
        assert!(
            e.message
                .contains("ADDEDMASS: no record for block 1 2 at frequency 2"),
            "{e}"
        );
    }

    #[test]
    fn phases_are_kept_as_written_and_turned_into_the_db_convention() {
        let a = parse_str(&build(ONE)).unwrap();
        assert_eq!(a.excitation_phase_deg[0][0][0][4], -180.0);
        let db = a.hydro_db(0).unwrap();
        let x = db.excitation[0][0][0];
        assert!((x.norm() - 111.0).abs() < 1e-9);
        // Lag of 30° → arg X = −30°.
        assert!((x.arg() + 30f64.to_radians()).abs() < 1e-12, "{x}");
        assert_eq!(db.added_mass_inf.unwrap()[(0, 0)], 5550.0);
    }

    #[test]
    fn malformed_numbers_counts_and_duplicates_are_rejected_with_their_line() {
        let s = build(ONE);
        for bad in ["NaN", "inf", "1.0D+03", "1e400", "1_0", "3.1934E-O5"] {
            let t = s.replacen("1025.000", bad, 1);
            let e = err_of(&t);
            assert!(e.line > 0 && e.message.contains(bad), "{bad}: {e}");
        }
        // A record given twice.
        let i = s.find("DAMPING\n").unwrap();
        let am = &s[s.find("ADDEDMASS\n").unwrap() + 10..i];
        let first = am.lines().take(6).collect::<Vec<_>>().join("\n") + "\n";
        let t = format!("{}{first}{}", &s[..i], &s[i..]);
        let e = err_of(&t);
        assert!(
            e.message
                .contains("ADDEDMASS: block 1 1 at frequency 1 given twice"),
            "{e}"
        );
        // A section given twice.
        let t = format!("{s}COG\n  1  0.0 0.0 0.0\n");
        assert!(err_of(&t).message.contains("section COG given twice"));
        // Index out of range.
        let t = s.replacen("  1  2   1   ", "  1  3   1   ", 1);
        assert!(err_of(&t).message.contains("heading 3 is not in 1..=2"));
        // Spare values at the end of the header.
        let t = s.replacen("0.5000000   1.0000000", "0.5000000   1.0000000   2.0", 1);
        assert!(err_of(&t).message.contains("header: 5 values"));
    }

    #[test]
    fn truncated_or_missing_sections_are_reported() {
        let s = build(ONE);
        // Truncated at a record boundary inside FORCERAO.
        let cut = s.find("  1  2   2   ").unwrap();
        let t = &s[..cut];
        let e = err_of(t);
        assert_eq!(
            e.message,
            "FORCERAO: no record for structure 1 heading 2 frequency 2"
        );
        // Truncated inside a record.
        let t = &s[..cut + s[cut..].find('\n').unwrap() + 1];
        assert!(err_of(t).message.contains("truncated"));
        // A deleted section header: DAMPING's records run into ADDEDMASS.
        let t = s.replacen("DAMPING\n", "", 1);
        assert!(err_of(&t).message.contains("given twice"));
        // A required section missing.
        let t = s.replacen("DRAFT\n  1       3.000\n", "", 1);
        assert!(err_of(&t).message.contains("missing section DRAFT"));
        // A file with FINISH / unknown sections: skipped with a warning.
        let a = parse_str(&format!("{s}NEWTHING\n  1 2 3\nFINISH\n")).unwrap();
        assert_eq!(a.warnings.len(), 2);
        assert!(parse_str("").is_err());
        assert!(parse_str("* only comments\n").is_err());
    }

    #[test]
    fn headings_and_frequencies_must_increase() {
        let s = build(ONE);
        let t = s.replacen("-90.00000    90.00000", "90.00000    -90.00000", 1);
        assert!(
            err_of(&t)
                .message
                .contains("headings must be strictly increasing")
        );
        let t = s.replacen("0.5000000   1.0000000", "0.0000000   1.0000000", 1);
        assert!(err_of(&t).message.contains("frequencies must be positive"));
        let t = s.replacen("  1 2   2 ", "  1 0   2 ", 1);
        assert!(err_of(&t).message.contains("must all be ≥ 1"));
    }
}
