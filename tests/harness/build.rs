//! Records the git commit the harness is built from as `AQWA_HARNESS_GIT_COMMIT` (for summary.json's
//! `run_info`): the variable of the same name when set at build time, else `git rev-parse HEAD`
//! when git and a repository are there, with `-dirty` appended when tracked files of this package,
//! of the library (`src/`) or of the shipped `fis/` folder (the files that make a run's numbers)
//! differ from that commit (`git status --porcelain --untracked-files=no`, as
//! `git describe --dirty`); nothing otherwise. Reruns when HEAD moves, when the index changes and
//! when a file in those folders changes, so the marker follows edits.

use std::process::Command;

/// `git <args>` in the package folder, trimmed stdout on success.
fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
        .filter(|s| !s.is_empty())
}

/// The folders (from this package) whose tracked files make the dirty marker.
const WATCHED: [&str; 3] = [".", "../../src", "../../fis"];

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=AQWA_HARNESS_GIT_COMMIT");
    if let Some(c) = std::env::var("AQWA_HARNESS_GIT_COMMIT")
        .ok()
        .filter(|c| !c.is_empty())
    {
        println!("cargo:rustc-env=AQWA_HARNESS_GIT_COMMIT={c}");
        return;
    }
    let Some(commit) = git(&["rev-parse", "HEAD"]) else {
        return;
    };
    // `git` prints nothing for a clean tree (`None` here): a non-empty status is a dirty tree.
    let mut status = vec!["status", "--porcelain", "--untracked-files=no", "--"];
    status.extend(WATCHED);
    let marker = if git(&status).is_some() { "-dirty" } else { "" };
    println!("cargo:rustc-env=AQWA_HARNESS_GIT_COMMIT={commit}{marker}");
    for dir in WATCHED {
        if std::path::Path::new(dir).exists() {
            println!("cargo:rerun-if-changed={dir}");
        }
    }
    // HEAD itself, the branch it points to, packed refs (a ref may live there), and the index
    // (staging or committing changes the dirty state).
    let mut watch = vec![
        "HEAD".to_string(),
        "packed-refs".to_string(),
        "index".to_string(),
    ];
    if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watch.push(r);
    }
    for w in watch {
        // Only existing files: a missing one would rerun this script on every build.
        if let Some(p) = git(&["rev-parse", "--path-format=absolute", "--git-path", &w])
            .filter(|p| std::path::Path::new(p).exists())
        {
            println!("cargo:rerun-if-changed={p}");
        }
    }
}
