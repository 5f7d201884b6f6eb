//! Reading the CLI's input CSV: no header, one row per sample, one column per FIS input.
//!
//! Accepted: fields separated by `,` (spaces or tabs around a field are ignored), LF or CRLF line
//! ends, blank lines (skipped; they still count for line numbers), any number `f64::from_str`
//! reads plus MATLAB's spellings `NaN`, `Inf`, `-Inf`. Everything else is an error naming the file,
//! the 1-based line and the cause.

use std::fmt;
use std::path::Path;

/// One sample: its 1-based line in the file and its values in FIS input order.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// 1-based line number in the CSV file.
    pub line: usize,
    /// Input values, one per FIS input.
    pub values: Vec<f64>,
}

/// A CSV reading failure: file, optional line, cause. Displays as `FILE:LINE: cause`.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvError {
    /// The file name as given on the command line.
    pub origin: String,
    /// 1-based line, when one applies.
    pub line: Option<usize>,
    /// Human-readable cause.
    pub cause: String,
}

impl fmt::Display for CsvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(l) => write!(f, "{}:{}: {}", self.origin, l, self.cause),
            None => write!(f, "{}: {}", self.origin, self.cause),
        }
    }
}

/// How an inputs path is named in messages: `-` is `<stdin>`.
pub fn display_name(path: &str) -> String {
    if path == "-" {
        "<stdin>".to_string()
    } else {
        path.to_string()
    }
}

/// Reads `path` (`-` = standard input, named `<stdin>` in messages) and parses it with
/// [`parse_rows`].
pub fn read_rows(path: &Path, columns: usize, names: &[String]) -> Result<Vec<Row>, CsvError> {
    let stdin = path.as_os_str() == "-";
    let origin = display_name(&path.display().to_string());
    let read = if stdin {
        let mut b = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin().lock(), &mut b).map(|_| b)
    } else {
        std::fs::read(path)
    };
    let bytes = read.map_err(|e| CsvError {
        origin: origin.clone(),
        line: None,
        cause: format!("cannot read inputs: {e}"),
    })?;
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
            return Err(CsvError {
                origin,
                line: Some(line),
                cause: "not a text CSV file (invalid UTF-8)".to_string(),
            });
        }
    };
    parse_rows(&text, &origin, columns, names)
}

/// Parses CSV `text` (from `origin`) into rows of exactly `columns` numbers. `names` are the FIS
/// input names, used in the column-count message.
pub fn parse_rows(
    text: &str,
    origin: &str,
    columns: usize,
    names: &[String],
) -> Result<Vec<Row>, CsvError> {
    let err = |line: usize, cause: String| CsvError {
        origin: origin.to_string(),
        line: Some(line),
        cause,
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut rows = Vec::new();
    for (i, raw) in text.split('\n').enumerate() {
        let line_no = i + 1;
        let line = raw.strip_suffix('\r').unwrap_or(raw);
        if line.trim().is_empty() {
            continue;
        }
        if let Some(c) = line
            .chars()
            .find(|c| c.is_control() && *c != '\t' && *c != '\r')
        {
            return Err(err(
                line_no,
                format!("control character U+{:04X} in a CSV row", c as u32),
            ));
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != columns {
            let list = if names.is_empty() {
                String::new()
            } else {
                format!(": {}", names.join(", "))
            };
            return Err(err(
                line_no,
                format!(
                    "expected {columns} column{} (one per FIS input{list}), found {}",
                    if columns == 1 { "" } else { "s" },
                    fields.len()
                ),
            ));
        }
        let mut values = Vec::with_capacity(columns);
        for (j, f) in fields.iter().enumerate() {
            match parse_number(f) {
                Some(v) => values.push(v),
                None => {
                    let what = if f.is_empty() {
                        "is empty".to_string()
                    } else {
                        format!("'{}' is not a number", shorten(f))
                    };
                    let hint = if rows.is_empty() && f.starts_with(|c: char| c.is_alphabetic()) {
                        " (the inputs file must have no header row)"
                    } else {
                        ""
                    };
                    return Err(err(line_no, format!("column {}: {what}{hint}", j + 1)));
                }
            }
        }
        rows.push(Row {
            line: line_no,
            values,
        });
    }
    Ok(rows)
}

/// Parses one CSV field as `f64`: Rust float syntax (`1`, `-2.5e-3`, `.5`), and `NaN`/`Inf`/`-Inf`
/// in any case. Hex, `1,5` decimal commas and thousands separators are rejected.
fn parse_number(s: &str) -> Option<f64> {
    if s.is_empty() {
        return None;
    }
    let ok = s
        .bytes()
        .all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-'));
    if ok {
        return s.parse().ok();
    }
    match s.to_ascii_lowercase().as_str() {
        "nan" | "+nan" | "-nan" => Some(f64::NAN),
        "inf" | "+inf" | "infinity" | "+infinity" => Some(f64::INFINITY),
        "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
        _ => None,
    }
}

/// Truncates a long field for an error message.
fn shorten(s: &str) -> String {
    if s.chars().count() > 40 {
        let t: String = s.chars().take(37).collect();
        format!("{t}...")
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names() -> Vec<String> {
        vec!["SD".to_string(), "rate".to_string()]
    }

    #[test]
    fn reads_rows_with_blank_lines_crlf_and_spaces() {
        let rows = parse_rows(
            "0.5,1\r\n\r\n 2 , -3e-1 \nNaN,-Inf\n",
            "in.csv",
            2,
            &names(),
        )
        .unwrap();
        assert_eq!(rows.len(), 3);
        assert_eq!(
            rows[0],
            Row {
                line: 1,
                values: vec![0.5, 1.0]
            }
        );
        assert_eq!(
            rows[1],
            Row {
                line: 3,
                values: vec![2.0, -0.3]
            }
        );
        assert_eq!(rows[2].line, 4);
        assert!(rows[2].values[0].is_nan());
        assert_eq!(rows[2].values[1], f64::NEG_INFINITY);
    }

    #[test]
    fn empty_file_is_zero_rows() {
        assert!(parse_rows("", "in.csv", 2, &names()).unwrap().is_empty());
        assert!(
            parse_rows("\n\n", "in.csv", 2, &names())
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn errors_name_file_line_and_cause() {
        let cases: &[(&str, &str)] = &[
            (
                "1,2\n1,2,3\n",
                "in.csv:2: expected 2 columns (one per FIS input: SD, rate), found 3",
            ),
            (
                "1,2\n1\n",
                "in.csv:2: expected 2 columns (one per FIS input: SD, rate), found 1",
            ),
            (
                "SD,rate\n1,2\n",
                "in.csv:1: column 1: 'SD' is not a number (the inputs file must have no header row)",
            ),
            ("1,2\n1,x\n", "in.csv:2: column 2: 'x' is not a number"),
            ("1,2\n\n1,\n", "in.csv:3: column 2: is empty"),
            ("0x10,1\n", "in.csv:1: column 1: '0x10' is not a number"),
            (
                "1,2\u{7}\n",
                "in.csv:1: control character U+0007 in a CSV row",
            ),
            (
                "1;2\n",
                "in.csv:1: expected 2 columns (one per FIS input: SD, rate), found 1",
            ),
        ];
        for (text, want) in cases {
            let e = parse_rows(text, "in.csv", 2, &names()).unwrap_err();
            assert_eq!(e.to_string(), *want, "input {text:?}");
        }
    }

    #[test]
    fn invalid_utf8_is_an_error_with_line() {
        let dir = std::env::temp_dir().join(format!("fis-cli-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bad.csv");
        std::fs::write(&p, b"1,2\n3,\xff\n").unwrap();
        let e = read_rows(&p, 2, &names()).unwrap_err();
        assert_eq!(e.line, Some(2));
        assert!(e.cause.contains("invalid UTF-8"), "{e}");
        let e = read_rows(&dir.join("missing.csv"), 2, &names()).unwrap_err();
        assert!(
            e.to_string().contains("missing.csv: cannot read inputs:"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
