//! `fuzzymoor validate`: the sample decks of `fis/aqwa/` against the AQWA Reference Manual's
//! column layout, and the command's verdicts (exit 0 valid, 1 with every problem listed, 2
//! for a bad command line).
#![cfg(not(windows))]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use user_force64::aqwa::deck::Deck;

const DECKS: [&str; 2] = ["fis/aqwa/lng_berth_fdll.dat", "fis/aqwa/lng_berth_sufc.dat"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn validate(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuzzymoor"))
        .arg("validate")
        .args(args)
        .current_dir(dir)
        .env_remove("FUZZYMOOR_CONFIG")
        .env_remove("FUZZYMOOR_LOG_DIR")
        .output()
        .expect("fuzzymoor runs")
}

fn output_text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Columns `a..=b` (1-based) of a line.
fn cols(line: &str, a: usize, b: usize) -> String {
    line.chars().skip(a - 1).take(b + 1 - a).collect()
}

fn real(field: &str) -> bool {
    let t = field.trim();
    !t.is_empty() && t.parse::<f64>().is_ok()
}

fn int(field: &str) -> bool {
    let t = field.trim();
    !t.is_empty() && t.parse::<i64>().is_ok()
}

/// Every record of a deck against the fixed columns: `Err(line: why)` for the first that
/// does not fit. A commented IUFC/RUFC record (`*   10IUFC…`) is checked as if uncommented.
fn check_columns(text: &str) -> Result<usize, String> {
    let mut checked = 0;
    for (k, raw) in text.lines().enumerate() {
        let n = k + 1;
        let line = match raw.strip_prefix("*   10") {
            Some(rest) if rest.starts_with("IUFC") || rest.starts_with("RUFC") => {
                format!("    10{rest}")
            }
            _ if raw.starts_with('*') => continue,
            _ => raw.to_string(),
        };
        let bad = |why: &str| Err(format!("line {n}: {why}: {line:?}"));
        if line.chars().count() > 80 {
            return bad("longer than 80 columns");
        }
        checked += 1;
        let first = line.split_whitespace().next().unwrap_or("");
        if ["JOB", "TITLE", "OPTIONS", "RESTART"].contains(&first) {
            let ok = match first {
                "JOB" => {
                    ["DRIF", "NAUT"].contains(&cols(&line, 11, 14).as_str())
                        && cols(&line, 17, 20) == "WFRQ"
                }
                "OPTIONS" => line[8..].split(' ').all(|o| o.len() == 4 || o == "END"),
                "RESTART" => {
                    int(&cols(&line, 9, 10))
                        && int(&cols(&line, 12, 13))
                        && !cols(&line, 21, 80).trim().is_empty()
                }
                _ => true,
            };
            if !ok {
                return bad("Deck 0 record out of its columns");
            }
            continue;
        }
        let blank_keyword = cols(&line, 7, 10).trim().is_empty();
        if cols(&line, 1, 4).trim().is_empty()
            && blank_keyword
            && cols(&line, 11, 11).chars().all(|c| c.is_ascii_uppercase())
        {
            let kw = cols(&line, 11, 14);
            if kw.len() != 4
                || !kw.chars().all(|c| c.is_ascii_alphanumeric())
                || !cols(&line, 15, 80).trim().is_empty()
            {
                return bad("category header: keyword in columns 11-14, nothing after");
            }
            continue;
        }
        if cols(&line, 2, 4) == "END" && cols(&line, 5, 80).trim().is_empty() {
            continue;
        }
        let kw = cols(&line, 7, 10);
        let ok = match kw.as_str() {
            // Deck 3 material record: group number in 16-20, mass in 21-30.
            "    " => int(&cols(&line, 16, 20)) && real(&cols(&line, 21, 30)),
            "NOD5" | "CPDB" => cols(&line, 11, 80).trim().is_empty(),
            "STRC" => int(&cols(&line, 11, 20)),
            "PMAS" if line.contains('(') => cols(&line, 16, 20).trim().parse::<u32>().is_ok(),
            // Deck 4 geometry: group number in 16-20, the 6 inertia terms from 21.
            "PMAS" => {
                int(&cols(&line, 16, 20))
                    && (0..6).all(|i| real(&cols(&line, 21 + 10 * i, 30 + 10 * i)))
            }
            "DPTH" | "DENS" | "ACCG" => real(&cols(&line, 11, 20)),
            "FILE" => !cols(&line, 21, 80).trim().is_empty(),
            "CSTR" => int(&cols(&line, 11, 15)),
            "IUFC" | "RUFC" => {
                let (a, b) = (cols(&line, 11, 15), cols(&line, 16, 20));
                int(&a) && int(&b) && {
                    let (a, b): (usize, usize) =
                        (a.trim().parse().unwrap(), b.trim().parse().unwrap());
                    (1..=100).contains(&a)
                        && a <= b
                        && b - a < 6
                        && (0..=b - a).all(|i| {
                            let f = cols(&line, 21 + 10 * i, 30 + 10 * i);
                            if kw == "IUFC" { int(&f) } else { real(&f) }
                        })
                        && cols(&line, 31 + 10 * (b - a), 80).trim().is_empty()
                }
            }
            "SPDN" => real(&cols(&line, 21, 30)),
            "PSMZ" => real(&cols(&line, 41, 50)) && real(&cols(&line, 51, 60)),
            "TIME" => {
                int(&cols(&line, 11, 20))
                    && real(&cols(&line, 21, 30))
                    && real(&cols(&line, 31, 40))
            }
            "PRNT" => int(&cols(&line, 11, 15)) && int(&cols(&line, 16, 20)),
            _ => {
                // A Deck 1 coordinate record: node in 7-11, X Y Z in 21-30, 31-40, 41-50.
                int(&cols(&line, 7, 11))
                    && cols(&line, 12, 20).trim().is_empty()
                    && (0..3).all(|i| real(&cols(&line, 21 + 10 * i, 30 + 10 * i)))
            }
        };
        if !ok {
            return bad("record out of its columns");
        }
    }
    Ok(checked)
}

#[test]
fn every_record_of_the_sample_decks_is_in_the_manuals_columns() {
    for d in DECKS {
        let text = std::fs::read_to_string(root().join(d)).unwrap();
        let n = check_columns(&text).unwrap_or_else(|e| panic!("{d}: {e}"));
        assert!(n > 40, "{d}: only {n} records checked");
        // The checker catches a shifted field.
        let shifted = text.replace(
            "      TIME     24001       0.1",
            "      TIME      24001      0.1",
        );
        assert_ne!(shifted, text);
        assert!(
            check_columns(&shifted).is_err(),
            "{d}: shifted TIME accepted"
        );
        let deck = Deck::parse(&text, Path::new(d));
        assert!(deck.errors.is_empty(), "{d}: {:?}", deck.errors);
        assert_eq!(deck.structure_count(), Some(1));
        assert_eq!(deck.cog(1), Some([0.0, 0.0, 5.96]));
        assert_eq!(deck.time.map(|t| t.1), Some(0.1));
        assert!(
            deck.prints
                .iter()
                .any(|(s, p, _)| *s == 1 && p.contains(&34))
        );
    }
    let fdll = Deck::read(&root().join(DECKS[0])).unwrap();
    let sufc = Deck::read(&root().join(DECKS[1])).unwrap();
    assert!(fdll.has_option("FDLL") && !fdll.has_option("SUFC"));
    assert!(sufc.has_option("SUFC") && !sufc.has_option("FDLL"));
}

#[test]
fn validate_accepts_both_sample_decks() {
    for d in DECKS {
        let o = validate(&["fis/lng_berth.json", "--dat", d], &root());
        let t = output_text(&o);
        assert_eq!(o.status.code(), Some(0), "{d}:\n{t}");
        assert!(t.contains("structure 1: COG (0, 0, 5.96) m"), "{t}");
        assert!(
            t.contains("MODE 0 dry run (NSTRUC 1, TIMESTEP 0.1 s): ERRORFLAG 0"),
            "{t}"
        );
        assert!(
            t.contains("pad centre - COG               (50.000, 25.000, -2.960) m"),
            "{t}"
        );
        assert!(
            t.ends_with("problem(s), 0 warning(s)\n") == d.ends_with("fdll.dat"),
            "{t}"
        );
    }
}

/// The commented IUFC/RUFC records of the DLL deck, uncommented, reach MODE 0 as I_CONTROL and
/// R_CONTROL; a missing END and an out-of-range value are reported with line and column.
#[test]
fn uncommented_records_apply_and_bad_ones_are_named() {
    let dir = std::env::temp_dir().join(format!("fm-validate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root().join(DECKS[0])).unwrap();
    let on = text
        .replace("*   10IUFC", "    10IUFC")
        .replace("*   10RUFC", "    10RUFC");
    let deck = dir.join("on.dat");
    std::fs::write(&deck, &on).unwrap();
    let cfg = root().join("fis/lng_berth.json");
    let o = validate(
        &[cfg.to_str().unwrap(), "--dat", deck.to_str().unwrap()],
        &dir,
    );
    let t = output_text(&o);
    assert_eq!(o.status.code(), Some(0), "{t}");
    assert!(t.contains("I_CONTROL(1) = 2 (line"), "{t}");
    assert!(t.contains("controller: constant levels"), "{t}");
    assert!(
        t.contains("SD = 1 at 0.800000011920929 m"),
        "R_CONTROL is REAL*4: {t}"
    );
    // Out of range (RUFC 2, a level above 1) and a missing END, both in one report.
    let mut lines: Vec<&str> = on.lines().collect();
    let hld = lines.iter().position(|l| *l == "    10    HLD1").unwrap();
    let end = hld + lines[hld..].iter().position(|l| *l == " END").unwrap();
    lines.remove(end);
    let bad = lines.join("\n").replace(
        "    10RUFC    1    1      30.0",
        "    10RUFC    1    2      30.0       1.5",
    );
    let line_of = |needle: &str| bad.lines().position(|l| l.contains(needle)).unwrap() + 1;
    std::fs::write(&deck, &bad).unwrap();
    let o = validate(
        &[cfg.to_str().unwrap(), "--dat", deck.to_str().unwrap()],
        &dir,
    );
    let t = output_text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    let rufc = line_of("10RUFC    1    2");
    assert!(t.contains(&format!("on.dat:{rufc}:31: R_CONTROL(2) = 1.5: level must be in (0, 1] (MODE 0 stops with ERRORFLAG 105)")), "{t}");
    assert!(t.contains("has no END record (END in columns 2-4)"), "{t}");
    assert!(t.contains("problems (2):"), "{t}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_configuration_problem_is_listed_and_bad_command_lines_exit_2() {
    let dir = std::env::temp_dir().join(format!("fm-validate-cfg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = std::fs::read_to_string(root().join("fis/lng_berth.json"))
        .unwrap()
        .replace("\"ramp_time\": 20.0", "\"ramp_time\": -20.0")
        .replace("\"stroke_limit\": 1.0", "\"stroke_limit\": 0.0")
        .replace(
            "\"fis\": \"active_mooring_5x5.fis\"",
            "\"fis\": \"missing.fis\"",
        );
    std::fs::write(dir.join("fuzzymoor.json"), cfg).unwrap();
    // Found by the DLL's search in the working directory.
    let o = validate(&[], &dir);
    let t = output_text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains("working directory: ") && t.contains("found  <- the DLL uses this one"),
        "{t}"
    );
    for needle in [
        "ramp_time: must be a finite number >= 0, got -20",
        "platforms[0].stroke_limit: must be a finite number > 0, got 0",
        "platforms[1].stroke_limit: must be a finite number > 0, got 0",
        "missing.fis",
    ] {
        assert!(t.contains(needle), "{needle}:\n{t}");
    }
    assert!(t.contains("MODE 0 dry run: not run"), "{t}");
    for args in [
        &["--structure", "0"][..],
        &["--bogus"],
        &["no-such.json"],
        &["--dat", "no-such.dat"],
    ] {
        let o = validate(args, &dir);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", output_text(&o));
        assert!(
            output_text(&o).starts_with("fuzzymoor validate: error:"),
            "{}",
            output_text(&o)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
