//! `run_info` of summary.json: what exactly produced a run, so that a result can be traced back
//! and repeated — the harness version and commit, the command line, the case file, the plugin
//! library, every configuration and `.fis` file each plugin mode used (each with its SHA-256), and
//! the wave seeds.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The git commit the harness was built from (`git rev-parse HEAD` in the build script, with
/// `-dirty` appended when tracked files of the harness, the library `src/` or the shipped `fis/`
/// differed from it; or the `AQWA_HARNESS_GIT_COMMIT` variable at build time); `None` when neither
/// was available.
pub fn git_commit() -> Option<&'static str> {
    option_env!("AQWA_HARNESS_GIT_COMMIT").filter(|c| !c.is_empty())
}

/// A file and the SHA-256 of its bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HashedFile {
    /// The path as the run used it.
    pub path: String,
    /// SHA-256 of the content, lower-case hex.
    pub sha256: String,
}

impl HashedFile {
    /// Reads and hashes `path`; an unreadable file is an error naming it.
    pub fn of(path: &Path) -> anyhow::Result<Self> {
        let bytes = std::fs::read(path)
            .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
        Ok(Self {
            path: path.display().to_string(),
            sha256: sha256_hex(&bytes),
        })
    }
}

/// SHA-256 of `bytes` in lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The plugin files of one mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeFiles {
    /// `FUZZYMOOR_CONFIG` (`null` for a library without one).
    pub config: Option<HashedFile>,
    /// The `.fis` files that configuration loads.
    pub fis: Vec<HashedFile>,
}

/// The provenance of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunInfo {
    /// `aqwa-harness` version.
    pub harness_version: &'static str,
    /// Git commit of the harness build, when known.
    pub git_commit: Option<&'static str>,
    /// The command line (`null` when the run did not come from the command line).
    pub command_line: Option<Vec<String>>,
    /// The case file (`null` = the built-in default or a case without a file).
    pub case_file: Option<HashedFile>,
    /// The `USER_FORCE` library (`null` when no mode used one).
    pub plugin: Option<HashedFile>,
    /// Per plugin mode, its configuration and `.fis` files.
    pub modes: BTreeMap<String, ModeFiles>,
    /// Per sea state, the seed of its wave phases.
    pub seeds: BTreeMap<String, u64>,
    /// The hydrodynamic database and vessel used (source, file hash, structure, COG, mass, GM).
    pub hydro_database: Option<serde_json::Value>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `git <args>` in this package's folder: stdout, or `None` when git or a repository is not
    /// there.
    fn git(args: &[&str]) -> Option<String> {
        let o = std::process::Command::new("git")
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .ok()?;
        o.status
            .success()
            .then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
    }

    #[test]
    fn the_commit_is_marked_dirty_when_tracked_files_differ() {
        let (Some(commit), Some(head)) = (git_commit(), git(&["rev-parse", "HEAD"])) else {
            return; // not built in a git checkout
        };
        let Some(sha) = commit.strip_prefix(head.as_str()) else {
            return; // given by AQWA_HARNESS_GIT_COMMIT at build time
        };
        let status = git(&[
            "status",
            "--porcelain",
            "--untracked-files=no",
            "--",
            ".",
            "../../src",
            "../../fis",
        ])
        .unwrap();
        let want = if status.is_empty() { "" } else { "-dirty" };
        assert_eq!(sha, want, "git status:\n{status}");
    }

    #[test]
    fn sha256_of_known_inputs() {
        // FIPS 180-2 test vectors.
        assert_eq!(
            sha256_hex(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
