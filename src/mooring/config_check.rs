//! Every problem of a configuration at once, for a checking tool: MODE 0 stops at the first
//! problem ([`LoadedConfig::parse`]); [`check`] reports them all, each with the same text
//! MODE 0 would give for it.
//!
//! Method: the file is parsed and validated by the plugin's own code. After each problem the
//! offending key is dropped from the JSON document (so its default applies), or, when the key
//! cannot be dropped, the part holding it (a whole platform is replaced by a neutral one and
//! its further problems are not reported), and the document is checked again, until it
//! passes. A JSON syntax error ends the search: nothing after it can be read.
//!
//! Also here: [`placement_problems`], the checks of the pad placement that need the centres of
//! gravity of the structures (known only from the host's model).

use std::path::Path;

use serde_json::Value;

use super::config::{Config, ConfigSource, LoadedConfig};
use super::error::CoreError;

/// Most problems collected (a file with more has more to fix than a list helps with).
pub const MAX_PROBLEMS: usize = 100;

/// What [`check`] found.
#[derive(Debug)]
pub struct ConfigCheck {
    /// Every problem, in the order the plugin's validation meets them (empty when valid).
    pub problems: Vec<CoreError>,
    /// The configuration: as loaded when there are no problems, else with the offending keys
    /// at their defaults (`None` when the JSON cannot be read at all). Use a repaired one only
    /// to check further parts that did not fail (the `.fis` file, for example).
    pub config: Option<LoadedConfig>,
}

/// One step of a JSON path: an object key or an array index.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// `platforms[1].pad.normal_capacity` → steps (a key with a blank, like `leg 3`, is kept as
/// it is: it names no JSON key, and dropping it fails, which is handled).
fn steps(key: &str) -> Vec<Step> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let mut rest = part;
        if let Some(i) = rest.find('[') {
            if i > 0 {
                out.push(Step::Key(rest[..i].to_string()));
            }
            rest = &rest[i..];
            while let Some(stripped) = rest.strip_prefix('[') {
                let Some(j) = stripped.find(']') else { break };
                if let Ok(n) = stripped[..j].parse() {
                    out.push(Step::Index(n));
                }
                rest = &stripped[j + 1..];
            }
        } else if !rest.is_empty() {
            out.push(Step::Key(rest.to_string()));
        }
    }
    out
}

/// Removes the value at `path`; `true` when something was removed.
fn remove(doc: &mut Value, path: &[Step]) -> bool {
    let Some((last, parents)) = path.split_last() else {
        return false;
    };
    let mut v = doc;
    for s in parents {
        v = match (s, v) {
            (Step::Key(k), Value::Object(m)) => match m.get_mut(k) {
                Some(x) => x,
                None => return false,
            },
            (Step::Index(i), Value::Array(a)) => match a.get_mut(*i) {
                Some(x) => x,
                None => return false,
            },
            _ => return false,
        };
    }
    match (last, v) {
        (Step::Key(k), Value::Object(m)) => m.remove(k).is_some(),
        _ => false,
    }
}

/// A platform every check accepts (the plugin's defaults on a plain side hull), standing in
/// for one whose problems cannot be dropped key by key.
fn neutral_platform(name: &str) -> Value {
    serde_json::json!({"name": name, "pad_centre": [0.0, 25.0, 3.0], "pad_normal": [0.0, 1.0, 0.0]})
}

/// The index of the platform a key belongs to (`platforms[2]...` → 2).
fn platform_of(path: &[Step]) -> Option<usize> {
    match path {
        [Step::Key(k), Step::Index(i), ..] if k == "platforms" => Some(*i),
        _ => None,
    }
}

/// Replaces platform `i` by a neutral one; `false` when there is no such platform.
fn neutralise_platform(doc: &mut Value, i: usize) -> bool {
    let Some(p) = doc.get_mut("platforms").and_then(|a| a.get_mut(i)) else {
        return false;
    };
    let name = p
        .get("name")
        .and_then(Value::as_str)
        .unwrap_or("?")
        .to_string();
    let neutral = neutral_platform(&name);
    if *p == neutral {
        return false;
    }
    *p = neutral;
    true
}

/// Whether a problem found while collecting is the first one, already recorded by the
/// plugin's own parse: the same key and message, or the same message of a parse error.
fn same_problem(first: &CoreError, message: &str, key: &str) -> bool {
    match first {
        CoreError::ConfigParse { message: m, .. } => m == message,
        CoreError::ConfigInvalid {
            key: k, message: m, ..
        } => k == key && m == message,
        other => other.to_string() == message,
    }
}

/// The problem at `key`, with the text and type MODE 0 uses for a value problem.
fn invalid(path: &Path, key: String, message: String) -> CoreError {
    CoreError::ConfigInvalid {
        path: path.to_path_buf(),
        key,
        message,
    }
}

/// Checks configuration text as MODE 0 does, but reports every problem (see the module
/// documentation). `path` names the file in messages and gives the base folder of relative
/// paths.
#[must_use]
pub fn check(text: &str, path: &Path, source: ConfigSource) -> ConfigCheck {
    let first = match LoadedConfig::parse(text, path, source) {
        Ok(c) => {
            return ConfigCheck {
                problems: Vec::new(),
                config: Some(c),
            };
        }
        Err(e) => e,
    };
    let mut problems = vec![first];
    let Ok(mut doc) = serde_json::from_str::<Value>(text) else {
        return ConfigCheck {
            problems,
            config: None,
        };
    };
    // Platforms replaced by a neutral one: their further problems are not theirs.
    let mut neutral: Vec<usize> = Vec::new();
    // The key dropped last: if the schema then misses it, it was required (not a new problem).
    let mut dropped: Option<String> = None;
    while problems.len() < MAX_PROBLEMS {
        let (key, message, missing) =
            match serde_path_to_error::deserialize::<_, Config>(doc.clone()) {
                Err(e) => {
                    let message = e.inner().to_string();
                    let missing = message
                        .strip_prefix("missing field `")
                        .and_then(|m| m.split('`').next())
                        .map(str::to_string);
                    let mut key = e.path().to_string();
                    if key == "." {
                        key = missing.clone().unwrap_or_default();
                    } else if let Some(m) = &missing {
                        key = format!("{key}.{m}");
                    }
                    (key, message, missing)
                }
                Ok(config) => match config.validate(path) {
                    Ok(()) => break,
                    Err(CoreError::ConfigInvalid { key, message, .. }) => (key, message, None),
                    Err(other) => {
                        if !same_problem(&problems[0], &other.to_string(), "") {
                            problems.push(other);
                        }
                        break;
                    }
                },
            };
        let at = steps(&key);
        let in_neutral = platform_of(&at).is_some_and(|i| neutral.contains(&i));
        let consequence = missing.is_some() && dropped.as_deref() == Some(key.as_str());
        if !in_neutral && !consequence && !same_problem(&problems[0], &message, &key) {
            problems.push(invalid(path, key.clone(), message));
        }
        // Repair: drop the key (its default applies); else neutralise its platform; else
        // supply a missing list of platforms; else give up.
        let drop_ok = missing.is_none() && remove(&mut doc, &at);
        dropped = drop_ok.then(|| key.clone());
        let repaired = drop_ok
            || platform_of(&at).is_some_and(|i| {
                neutral.push(i);
                neutralise_platform(&mut doc, i)
            })
            || key == "platforms" && {
                let fresh = Value::Array(vec![neutral_platform("?")]);
                let changed = doc.get("platforms") != Some(&fresh);
                if let Value::Object(m) = &mut doc {
                    m.insert("platforms".into(), fresh);
                }
                neutral.push(0);
                changed
            };
        if !repaired {
            break;
        }
    }
    let config = LoadedConfig::parse(&doc.to_string(), path, source).ok();
    ConfigCheck { problems, config }
}

/// Checks of the pad placement that need each structure's centre of gravity `cogs[s - 1]`
/// (definition axes, m; `None` when unknown): the pad centre must lie on the side of the COG its normal points to
/// (the normal points from the hull toward the quay, so a pad whose normal points back
/// across the COG is on the far side of the hull or has its normal reversed). Platforms on a
/// structure outside `cogs` or with an unknown COG are skipped (MODE 0 reports the structure
/// number itself).
#[must_use]
pub fn placement_problems(loaded: &LoadedConfig, cogs: &[Option<[f64; 3]>]) -> Vec<CoreError> {
    let mut out = Vec::new();
    for (i, p) in loaded.config.platforms.iter().enumerate() {
        let Some(cog) = usize::try_from(p.structure - 1)
            .ok()
            .and_then(|s| cogs.get(s).copied().flatten())
        else {
            continue;
        };
        let r = [
            p.pad_centre[0] - cog[0],
            p.pad_centre[1] - cog[1],
            p.pad_centre[2] - cog[2],
        ];
        let n = p.pad_normal;
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let along = (r[0] * n[0] + r[1] * n[1] + r[2] * n[2]) / len;
        if along <= 0.0 {
            out.push(invalid(
                &loaded.path,
                format!("platforms[{i}].pad_normal"),
                format!(
                    "the pad centre lies {:.2} m behind the COG of structure {} along pad_normal {:?}: the normal must point from the hull toward the quay, away from the COG (pad on the other side of the hull, or normal reversed?)",
                    -along, p.structure, p.pad_normal
                ),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r##"{"platforms":[
        {"name":"#1","pad_centre":[50,25,3],"pad_normal":[0,1,0]},
        {"name":"#2","pad_centre":[-50,25,3],"pad_normal":[0,1,0]}]}"##;

    fn run(text: &str) -> ConfigCheck {
        check(text, Path::new("c.json"), ConfigSource::Explicit)
    }

    fn texts(c: &ConfigCheck) -> Vec<String> {
        c.problems.iter().map(ToString::to_string).collect()
    }

    #[test]
    fn a_valid_file_has_no_problems() {
        let c = run(GOOD);
        assert!(c.problems.is_empty());
        assert_eq!(c.config.unwrap().config.platforms.len(), 2);
    }

    #[test]
    fn every_problem_is_listed_and_the_first_is_mode_0s() {
        let text = r##"{"ramp_time": -1, "controller": {"damping_range": [5, 1]},
            "alarms": {"warning": 0.95, "critical": 0.9},
            "platforms":[
            {"name":"#1","pad_centre":[50,25,3],"pad_normal":[0,0,0],"stroke_limit":-1},
            {"name":"#2","pad_centre":[-50,25,3],"pad_normal":[0,1,0],"leg_capacity":0}]}"##;
        let mode0 = LoadedConfig::parse(text, Path::new("c.json"), ConfigSource::Explicit)
            .unwrap_err()
            .to_string();
        let c = run(text);
        let t = texts(&c);
        assert_eq!(t[0], mode0, "the first problem is the one MODE 0 reports");
        for key in [
            "controller.damping_range",
            "ramp_time",
            "alarms",
            "platforms[0].pad_normal",
            "platforms[1].leg_capacity",
        ] {
            assert!(
                t.iter().any(|p| p.contains(&format!(": {key}: "))),
                "{key} missing from {t:#?}"
            );
        }
        // platforms[0] is neutralised after its first problem (the normal cannot be
        // dropped), so its stroke is not reported: 5 problems, each once.
        assert_eq!(t.len(), 5, "{t:#?}");
        assert!(c.config.is_some(), "the repaired configuration loads");
    }

    #[test]
    fn schema_problems_are_collected_with_their_paths() {
        let text = r##"{"bogus": 1, "ramp_time": "long", "controller": {"mode": "fuzzy"},
            "platforms":[{"name":"#1","pad_centre":[50,25,3]},
                         {"name":"#2","pad_centre":[0,25,3],"pad_normal":[0,1,0],"colour":"red"}]}"##;
        let c = run(text);
        let t = texts(&c);
        assert!(
            t[0].starts_with("c.json:1:"),
            "first with line and column: {t:#?}"
        );
        assert!(t[0].contains("unknown field `bogus`"), "{t:#?}");
        for needle in [
            ": ramp_time: invalid type",
            ": controller.mode: unknown variant `fuzzy`",
            ": platforms[0].pad_normal: missing field `pad_normal`",
            ": platforms[1].colour: unknown field `colour`",
        ] {
            assert!(
                t.iter().any(|p| p.contains(needle)),
                "{needle} missing from {t:#?}"
            );
        }
        assert_eq!(t.len(), 5, "{t:#?}");
    }

    #[test]
    fn a_syntax_error_stops_the_search() {
        let c = run("{\"platforms\": [,]}");
        assert_eq!(c.problems.len(), 1);
        assert!(matches!(
            c.problems[0],
            CoreError::ConfigParse { line: 1, .. }
        ));
        assert!(c.config.is_none());
        let c = run(r#"{"platforms": []}"#);
        assert_eq!(
            texts(&c),
            vec!["c.json: platforms: at least one platform needed"]
        );
    }

    #[test]
    fn the_pad_must_face_away_from_the_cog() {
        let c = run(GOOD).config.unwrap();
        assert!(placement_problems(&c, &[Some([0.0, 0.0, 5.96])]).is_empty());
        // COG beyond the pads (the hull side at y = 25 m, COG at y = 30 m): both face inward.
        let p = placement_problems(&c, &[Some([0.0, 30.0, 0.0])]);
        assert_eq!(p.len(), 2);
        assert!(
            p[0].to_string()
                .contains("platforms[0].pad_normal: the pad centre lies 5.00 m behind")
        );
        // A structure the COG list does not have is left to MODE 0.
        assert!(placement_problems(&c, &[]).is_empty());
        assert!(placement_problems(&c, &[None]).is_empty());
    }
}
