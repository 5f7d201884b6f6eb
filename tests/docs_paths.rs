//! Everything the documentation names must exist.
//!
//! Scans `README.md`, `CHANGELOG.md` and `docs/*.md` and checks:
//! * every repository path in backticks or in a shell block (`src/...`, `fis/...`, `ci/...`,
//!   `tests/...`, `docs/...`, `include/...`, `benches/...`, `fuzz/...`, `.ci/...`, `.cargo/...`)
//!   exists; `*` and `<placeholder>` match any name; `{`, `…` and `...` inside a path are errors;
//! * every file name in backticks with a source or data extension exists somewhere in the
//!   repository, unless it is a placeholder (`MODEL.fis`) or listed in [`NOT_IN_REPO`];
//! * every `fis <command>`, `fuzzymoor <command>` and `aqwa-harness <command>` is a real subcommand, and every
//!   `--option` after it is one that command accepts (`fis COMMAND --help`; the harness's clap
//!   definitions);
//! * every relative Markdown link points to an existing file, and its `#anchor` to a heading;
//! * user documents (all but `docs/development.md`) name no `../shared` path.
#![cfg(not(windows))]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Top-level folders whose paths the documents may name.
const REPO_DIRS: &[&str] = &[
    "src/", "fis/", "ci/", "tests/", "docs/", "include/", "benches/", "fuzz/", ".ci/", ".cargo/",
];

/// Extensions of the file names that are checked to exist somewhere in the repository.
const FILE_EXTENSIONS: &[&str] = &[
    "rs", "fis", "json", "csv", "md", "sh", "h", "c", "f90", "py", "toml",
];

/// File names the documents name that are not repository files: files users or runs create,
/// names inside the release package, and files of the reference data beside the repository.
const NOT_IN_REPO: &[&str] = &[
    "fuzzymoor.json",    // the configuration a user writes
    "summary.json",      // written by aqwa-harness run
    "jobs.json",         // written by aqwa-harness study
    "case.json",         // a study job's case, written by aqwa-harness study
    "in.csv",            // generic example names in prose
    "trace.csv",         // `fis eval ... 2>trace.csv`
    "m.fis",             // generic example name
    "my_case.json",      // a user's case file
    "dec10.json",        // written by the benchmark commands
    "csv_off.json",      // written by the benchmark commands
    "custtip.fis",       // reference corpus file (not distributed)
    "bench5x5.fis",      // benchmark model of the reference data (not distributed)
    "in2000.csv",        // benchmark inputs of the reference data (not distributed)
    "fis.c",             // MATLAB's C reference implementation, cited
    "controller.fis",    // a configuration key, not a file
    "log.csv",           // a configuration key, not a file
    "many.fis",          // written by the parse-time benchmark's script
    "lng_berth-RUN.csv", // a plugin step log of some run (RUN = its time stamp and pid)
];

/// The user documents: every Markdown file the checks scan, and whether it may name `../shared`.
fn documents(root: &Path) -> Vec<(PathBuf, bool)> {
    let mut docs = vec![
        (root.join("README.md"), false),
        (root.join("CHANGELOG.md"), false),
    ];
    let mut files: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/ exists")
        .map(|e| e.expect("readable docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.sort();
    for f in files {
        let developer = f.file_name().is_some_and(|n| n == "development.md");
        docs.push((f, developer));
    }
    docs
}

/// Commands and options that a program accepts.
#[derive(Debug, Default)]
struct Cli {
    /// Subcommand names.
    commands: BTreeSet<String>,
    /// Options (without `--`) per subcommand; the empty key holds the top-level ones.
    options: std::collections::BTreeMap<String, BTreeSet<String>>,
}

impl Cli {
    fn accepts_option(&self, command: &str, option: &str) -> bool {
        ["help", "version"].contains(&option)
            || self
                .options
                .get(command)
                .is_some_and(|o| o.contains(option))
            || self.options.get("").is_some_and(|o| o.contains(option))
    }
}

/// What the checks compare the documents with.
struct Context {
    root: PathBuf,
    /// Every file name in the repository (outside `target/` and `.git/`).
    file_names: BTreeSet<String>,
    /// Anchored folders of `.gitignore` (`/fuzz/corpus` → `fuzz/corpus`): made by runs, so a
    /// path under one need not exist.
    generated: Vec<String>,
    fis: Cli,
    harness: Cli,
    fuzzymoor: Cli,
}

/// `--long` options in a help text.
fn help_options(help: &str) -> BTreeSet<String> {
    help.split(|c: char| c.is_whitespace() || c == '[' || c == ']' || c == '|' || c == ',')
        .filter_map(|w| w.strip_prefix("--"))
        .map(|w| w.split('=').next().unwrap_or(w).to_string())
        .filter(|w| !w.is_empty())
        .collect()
}

/// A command line read from its own `--help` texts: the subcommands listed under `header`
/// (`commands:` for `fis`, clap's `Commands:`), each one's options from `NAME SUB --help`, and
/// the top-level options under the empty key.
fn cli_from_help(exe: &str, name: &str, header: &str) -> Cli {
    let run = |args: &[&str]| -> String {
        let out = Command::new(exe)
            .args(args)
            .output()
            .unwrap_or_else(|e| panic!("{name} runs: {e}"));
        assert!(out.status.success(), "{name} {args:?} failed");
        String::from_utf8(out.stdout).expect("UTF-8 help")
    };
    let top = run(&["--help"]);
    let mut cli = Cli::default();
    let mut in_commands = false;
    for line in top.lines() {
        if line.starts_with(header) {
            in_commands = true;
        } else if in_commands && line.starts_with("  ") {
            if let Some(name) = line.split_whitespace().next() {
                cli.commands.insert(name.to_string());
            }
        } else {
            in_commands = false;
        }
    }
    cli.options.insert(String::new(), help_options(&top));
    for c in cli.commands.clone() {
        if c != "help" {
            cli.options
                .insert(c.clone(), help_options(&run(&[&c, "--help"])));
        }
    }
    cli
}

/// The `fis` command line, read from its own `--help` texts.
fn fis_cli() -> Cli {
    let mut cli = cli_from_help(env!("CARGO_BIN_EXE_fis"), "fis", "commands:");
    assert!(!cli.commands.is_empty(), "no commands in `fis --help`");
    cli.commands.insert("help".into());
    cli
}

/// The `fuzzymoor` command line, read from its own clap `--help` texts (`Commands:` list).
fn fuzzymoor_cli() -> Cli {
    let cli = cli_from_help(env!("CARGO_BIN_EXE_fuzzymoor"), "fuzzymoor", "Commands:");
    assert!(
        cli.commands.contains("validate"),
        "no validate in `fuzzymoor --help`"
    );
    cli
}

/// `CamelCase` → `kebab-case`, as clap names subcommands and options.
fn kebab(ident: &str) -> String {
    let mut s = String::new();
    for (i, c) in ident.chars().enumerate() {
        if c.is_ascii_uppercase() {
            if i > 0 {
                s.push('-');
            }
            s.push(c.to_ascii_lowercase());
        } else if c == '_' {
            s.push('-');
        } else {
            s.push(c);
        }
    }
    s
}

/// The `aqwa-harness` command line, read from its clap definitions: the variants of every
/// `#[derive(Subcommand)]` enum under `tests/harness/src` are subcommands, and the named fields
/// of a variant are its options.
fn harness_cli(root: &Path) -> Cli {
    let mut cli = Cli::default();
    let mut stack = vec![root.join("tests/harness/src")];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).expect("readable harness sources") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let text = std::fs::read_to_string(&p).expect("readable source");
                parse_subcommand_enums(&text, &mut cli);
            }
        }
    }
    assert!(
        !cli.commands.is_empty(),
        "no #[derive(Subcommand)] enum found under tests/harness/src"
    );
    cli.commands.insert("help".into());
    cli
}

/// Adds the variants (and their fields) of the `#[derive(... Subcommand ...)]` enums in `text`.
fn parse_subcommand_enums(text: &str, cli: &mut Cli) {
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if !(line.contains("derive(") && line.contains("Subcommand")) {
            continue;
        }
        // Skip to the enum's opening line, then read its body up to the closing brace.
        for l in lines.by_ref() {
            if l.trim_start().starts_with("enum ") || l.contains(" enum ") {
                break;
            }
        }
        let mut current = String::new();
        for l in lines.by_ref() {
            if l.starts_with('}') {
                break;
            }
            let t = l.trim_start();
            let indent = l.len() - t.len();
            if indent == 4 && t.starts_with(|c: char| c.is_ascii_uppercase()) {
                let ident: String = t
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                current = kebab(&ident);
                cli.commands.insert(current.clone());
            } else if indent == 8
                && !current.is_empty()
                && let Some((field, _)) = t.split_once(':')
                && field.chars().all(|c| c.is_ascii_lowercase() || c == '_')
            {
                cli.options
                    .entry(current.clone())
                    .or_default()
                    .insert(kebab(field));
            }
        }
    }
}

impl Context {
    fn new() -> Self {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let mut file_names = BTreeSet::new();
        let mut stack = vec![root.clone()];
        while let Some(dir) = stack.pop() {
            for e in std::fs::read_dir(&dir).expect("readable folder") {
                let e = e.expect("entry");
                let name = e.file_name().to_string_lossy().into_owned();
                let p = e.path();
                if p.is_dir() {
                    if !["target", ".git", "out", "dist"].contains(&name.as_str()) {
                        stack.push(p);
                    }
                } else {
                    file_names.insert(name);
                }
            }
        }
        let harness = harness_cli(&root);
        let fuzzymoor = fuzzymoor_cli();
        let generated = std::fs::read_to_string(root.join(".gitignore"))
            .unwrap_or_default()
            .lines()
            .filter_map(|l| l.trim().strip_prefix('/'))
            .map(|l| l.trim_end_matches('/').to_string())
            .collect();
        Self {
            root,
            file_names,
            generated,
            fis: fis_cli(),
            harness,
            fuzzymoor,
        }
    }
}

/// One fenced code block or inline code span of a document, with its line number.
struct Snippet {
    line: usize,
    text: String,
    /// A line of a shell block (`sh`, `bash`, `console`, `bat`), not an inline span.
    shell: bool,
    /// A console command shown failing on purpose (`? 2` below it): its command is not checked.
    shown_failing: bool,
}

/// Headings, inline code spans, shell-block lines and links of a Markdown text.
#[derive(Default)]
struct Scanned {
    snippets: Vec<Snippet>,
    /// (line, target) of every `[text](target)` link outside code.
    links: Vec<(usize, String)>,
    /// GitHub-style anchors of the headings.
    anchors: BTreeSet<String>,
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens.
fn anchor_of(heading: &str) -> String {
    heading
        .trim()
        .chars()
        .filter_map(|c| {
            if c.is_alphanumeric() {
                Some(c.to_lowercase().next().unwrap_or(c))
            } else if c == ' ' || c == '-' {
                Some('-')
            } else if c == '_' {
                Some('_')
            } else {
                None
            }
        })
        .collect()
}

/// Inline code spans of one line (`` `x` `` and ``` ``x`` ```).
fn code_spans(line: &str) -> Vec<String> {
    let b = line.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'`' {
            i += 1;
            continue;
        }
        let n = b[i..].iter().take_while(|&&c| c == b'`').count();
        let start = i + n;
        let mut j = start;
        let mut end = None;
        while j < b.len() {
            if b[j] == b'`' {
                let m = b[j..].iter().take_while(|&&c| c == b'`').count();
                if m == n {
                    end = Some(j);
                    break;
                }
                j += m;
            } else {
                j += 1;
            }
        }
        match end {
            Some(e) => {
                spans.push(line[start..e].trim().to_string());
                i = e + n;
            }
            None => break,
        }
    }
    spans
}

/// The line without its inline code spans (for finding links in prose).
fn without_code(line: &str) -> String {
    let mut out = String::new();
    let mut in_code = false;
    for c in line.chars() {
        if c == '`' {
            in_code = !in_code;
        } else if !in_code {
            out.push(c);
        }
    }
    out
}

/// `[text](target)` link targets of a line.
fn link_targets(line: &str) -> Vec<String> {
    let mut v = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find("](") {
        let after = &rest[i + 2..];
        match after.find(')') {
            Some(j) => {
                v.push(after[..j].to_string());
                rest = &after[j..];
            }
            None => break,
        }
    }
    v
}

fn scan(md: &str) -> Scanned {
    let mut s = Scanned::default();
    let mut fence: Option<(String, bool)> = None; // (backticks, shell block)
    let mut seen: std::collections::BTreeMap<String, usize> = Default::default();
    for (k, line) in md.lines().enumerate() {
        let n = k + 1;
        let t = line.trim_start();
        if t.starts_with("```") {
            let ticks: String = t.chars().take_while(|&c| c == '`').collect();
            match &fence {
                Some((open, _)) if t.trim_end() == open.as_str() => fence = None,
                Some(_) => {}
                None => {
                    let lang = t[ticks.len()..].trim().split(',').next().unwrap_or("");
                    let shell = matches!(lang, "sh" | "bash" | "console" | "bat");
                    fence = Some((ticks, shell));
                }
            }
            continue;
        }
        if let Some((_, shell)) = &fence {
            if let Some(status) = line.trim().strip_prefix("? ") {
                if !["success", "0"].contains(&status.trim())
                    && let Some(last) = s.snippets.last_mut()
                {
                    last.shown_failing = true;
                }
                continue;
            }
            if *shell {
                let text = line.trim().strip_prefix("$ ").unwrap_or(line.trim());
                let text = text.split(" #").next().unwrap_or(text);
                s.snippets.push(Snippet {
                    line: n,
                    text: text.to_string(),
                    shell: true,
                    shown_failing: false,
                });
            }
            continue;
        }
        if let Some(h) = t.strip_prefix('#') {
            let h = h.trim_start_matches('#');
            let base = anchor_of(&h.replace('`', ""));
            let count = seen.entry(base.clone()).or_insert(0);
            let a = if *count == 0 {
                base.clone()
            } else {
                format!("{base}-{count}")
            };
            *count += 1;
            s.anchors.insert(a);
        }
        for span in code_spans(line) {
            s.snippets.push(Snippet {
                line: n,
                text: span,
                shell: false,
                shown_failing: false,
            });
        }
        for target in link_targets(&without_code(line)) {
            s.links.push((n, target));
        }
    }
    s
}

/// Strips quotes, brackets and sentence punctuation around a token.
fn clean(token: &str) -> &str {
    let t = token.trim_start_matches(['(', '[', '"', '\'', '<']);
    let t = t.trim_end_matches([',', '.', ';', ':', ')', ']', '"', '\'', '>']);
    // `FILE:LINE` and `FILE:LINE:COLUMN` (error messages) name FILE.
    let mut t = t;
    while let Some((file, n)) = t.rsplit_once(':')
        && !n.is_empty()
        && n.chars().all(|c| c.is_ascii_digit())
    {
        t = file;
    }
    // `NAME=path` (environment assignments) names the path.
    t.rsplit_once('=').map_or(t, |(_, v)| v)
}

/// Whether `name` matches the wildcard `pattern` (`*` = any run of characters).
fn wildcard(pattern: &str, name: &str) -> bool {
    match pattern.split_once('*') {
        None => pattern == name,
        Some((head, tail)) => {
            name.starts_with(head)
                && (0..=name.len() - head.len()).any(|i| {
                    name.is_char_boundary(head.len() + i) && wildcard(tail, &name[head.len() + i..])
                })
        }
    }
}

/// Whether the repository path `path` (relative to `root`; `*` wildcards) exists.
fn path_exists(root: &Path, path: &str) -> bool {
    let mut current = vec![root.to_path_buf()];
    for comp in path.trim_end_matches('/').split('/') {
        let mut next = Vec::new();
        for dir in &current {
            if comp.contains('*') {
                if let Ok(rd) = std::fs::read_dir(dir) {
                    for e in rd.flatten() {
                        if wildcard(comp, &e.file_name().to_string_lossy()) {
                            next.push(e.path());
                        }
                    }
                }
            } else if dir.join(comp).exists() {
                next.push(dir.join(comp));
            }
        }
        current = next;
    }
    !current.is_empty()
}

/// `<placeholder>` → `*`.
fn placeholders_to_wildcards(path: &str) -> String {
    let mut out = String::new();
    let mut in_ph = false;
    for c in path.chars() {
        match c {
            '<' => {
                in_ph = true;
                out.push('*');
            }
            '>' => in_ph = false,
            _ if !in_ph => out.push(c),
            _ => {}
        }
    }
    out
}

/// A name made of capitals, digits, `_` and `-` before its extension: a placeholder.
fn is_placeholder_name(name: &str) -> bool {
    let stem = name.split('.').next().unwrap_or(name);
    !stem.is_empty()
        && stem
            .chars()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_' || c == '-')
}

impl Context {
    fn check_path(&self, token: &str, out: &mut Vec<String>) {
        if token.contains('{') || token.contains('…') || token.contains("...") {
            out.push(format!("`{token}` is not a path (garbled or elided)"));
            return;
        }
        let generated = |g: &String| token == g || token.starts_with(&format!("{g}/"));
        if self.generated.iter().any(generated) {
            return;
        }
        let pattern = placeholders_to_wildcards(token);
        if !path_exists(&self.root, &pattern) {
            out.push(format!("path `{token}` does not exist"));
        }
    }

    fn check_file_name(&self, token: &str, out: &mut Vec<String>) {
        let Some((_, ext)) = token.rsplit_once('.') else {
            return;
        };
        // `.fis`, `.ref.csv`: an extension, not a file.
        if token.starts_with('.') {
            return;
        }
        if !FILE_EXTENSIONS.contains(&ext)
            || token.contains('/')
            || token.contains('*')
            || token.contains('<')
            || is_placeholder_name(token)
            || NOT_IN_REPO.contains(&token)
        {
            return;
        }
        if !token
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._-".contains(c))
        {
            return;
        }
        if !self.file_names.contains(token) {
            out.push(format!(
                "file `{token}` is not in the repository (if users or runs create it, add it to NOT_IN_REPO)"
            ));
        }
    }

    /// Checks `program SUBCOMMAND --options` in the tokens of one snippet.
    fn check_commands(&self, tokens: &[&str], out: &mut Vec<String>) {
        for (i, t) in tokens.iter().enumerate() {
            let program = t.rsplit('/').next().unwrap_or(t);
            let cli = match program {
                "fis" => &self.fis,
                "aqwa-harness" => &self.harness,
                "fuzzymoor" | "fuzzymoor.exe" => &self.fuzzymoor,
                _ => continue,
            };
            // `cargo run ... -p aqwa-harness -- run` and `--bin fis -- bench`: skip one `--`.
            let mut j = i + 1;
            if tokens.get(j) == Some(&"--") {
                j += 1;
            }
            let Some(sub) = tokens.get(j) else { continue };
            let is_word = sub.starts_with(|c: char| c.is_ascii_lowercase())
                && sub.chars().all(|c| c.is_ascii_lowercase() || c == '-');
            if !is_word {
                continue;
            }
            if !cli.commands.contains(*sub) {
                out.push(format!("`{program} {sub}`: no such subcommand"));
                continue;
            }
            // A subcommand group (`aqwa-harness hydro export --format`): the options belong to
            // the nested subcommand.
            let (sub, j) = match tokens.get(j + 1) {
                Some(nested) if *nested != *sub && cli.commands.contains(*nested) => {
                    (nested, j + 1)
                }
                _ => (sub, j),
            };
            for opt in tokens[j + 1..].iter().filter_map(|o| o.strip_prefix("--")) {
                let opt = opt.split('=').next().unwrap_or(opt);
                if opt.is_empty() || !opt.chars().all(|c| c.is_ascii_lowercase() || c == '-') {
                    continue;
                }
                if !cli.accepts_option(sub, opt) {
                    out.push(format!("`{program} {sub} --{opt}`: no such option"));
                }
            }
        }
    }

    fn check_links(&self, doc: &Path, scanned: &Scanned, out: &mut Vec<(usize, String)>) {
        let dir = doc.parent().expect("document folder");
        for (line, target) in &scanned.links {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (file, anchor) = target.split_once('#').unwrap_or((target, ""));
            if file.is_empty() {
                if !scanned.anchors.contains(anchor) {
                    out.push((
                        *line,
                        format!("link `{target}`: no heading with that anchor"),
                    ));
                }
                continue;
            }
            let path = dir.join(file);
            if !path.exists() {
                out.push((*line, format!("link target `{target}` does not exist")));
                continue;
            }
            if !anchor.is_empty() && path.extension().is_some_and(|e| e == "md") {
                let text = std::fs::read_to_string(&path).expect("readable link target");
                if !scan(&text).anchors.contains(anchor) {
                    out.push((
                        *line,
                        format!("link `{target}`: no heading with that anchor"),
                    ));
                }
            }
        }
    }

    /// Every problem of one document, as `line: message`.
    fn problems(&self, doc: &Path, text: &str, may_name_shared: bool) -> Vec<String> {
        let scanned = scan(text);
        let mut found: Vec<(usize, String)> = Vec::new();
        for s in &scanned.snippets {
            let mut out = Vec::new();
            if !may_name_shared && s.text.contains("../shared") {
                out.push(format!(
                    "`{}`: user docs do not name ../shared paths",
                    s.text
                ));
            }
            let tokens: Vec<&str> = s.text.split_whitespace().collect();
            for raw in &tokens {
                let token = clean(raw);
                let garbled = token.contains('/')
                    && (token.contains('{') || token.contains('…') || token.contains("..."));
                if garbled || REPO_DIRS.iter().any(|d| token.starts_with(d)) {
                    self.check_path(token, &mut out);
                } else if !s.shell || !token.contains('/') {
                    self.check_file_name(token, &mut out);
                }
            }
            if !s.shown_failing {
                self.check_commands(&tokens, &mut out);
            }
            found.extend(out.into_iter().map(|m| (s.line, m)));
        }
        self.check_links(doc, &scanned, &mut found);
        found
            .into_iter()
            .map(|(l, m)| format!("{}:{l}: {m}", doc.display()))
            .collect()
    }
}

#[test]
fn every_path_file_and_command_named_in_the_docs_exists() {
    let ctx = Context::new();
    let mut all = Vec::new();
    for (doc, may_name_shared) in documents(&ctx.root) {
        let text = std::fs::read_to_string(&doc).expect("readable document");
        let rel = doc.strip_prefix(&ctx.root).unwrap_or(&doc).to_path_buf();
        all.extend(ctx.problems(&ctx.root.join(&rel), &text, may_name_shared));
    }
    assert!(
        all.is_empty(),
        "documentation problems:\n{}",
        all.join("\n")
    );
}

#[test]
fn the_scanner_finds_the_errors_it_is_meant_to_catch() {
    let ctx = Context::new();
    let doc = ctx.root.join("docs/example.md");
    let bad = "\
# Title

Run `fis trace fis/active_mooring_5x5.fis` and read `fis/lng_berth_6units*.json{passive,active}.json`.
The default is `tests/harness/cases/nonexistent.json`, `…/active.json` and `lng_berth_7units.json`.
See [the plugin](plugin.md#no-such-heading) and [missing](nothing.md), and `../shared/specs/x.md`.

```sh
cargo run --release -p aqwa-harness -- frobnicate
fis eval fis/active_mooring_5x5.fis in.csv --no-such-option
```
";
    let p = ctx.problems(&doc, bad, false);
    let text = p.join("\n");
    for expected in [
        "`fis trace`: no such subcommand",
        "`fis/lng_berth_6units*.json{passive,active}.json` is not a path",
        "path `tests/harness/cases/nonexistent.json` does not exist",
        "`…/active.json` is not a path",
        "file `lng_berth_7units.json` is not in the repository",
        "link `plugin.md#no-such-heading`: no heading with that anchor",
        "link target `nothing.md` does not exist",
        "user docs do not name ../shared paths",
        "`aqwa-harness frobnicate`: no such subcommand",
        "`fis eval --no-such-option`: no such option",
    ] {
        assert!(text.contains(expected), "missing {expected:?} in:\n{text}");
    }
    assert_eq!(p.len(), 10, "unexpected problems:\n{text}");

    let good = "\
# Title

Run `fis eval --trace`, `fis check fis/active_mooring_5x5.fis` and read `fis/lng_berth_6units*.json`,
`tests/harness/baselines/<mode>.csv`, `MODEL.fis` and `lng_berth.json`; see
[the plugin](plugin.md#threads) and [a heading](#title).

```sh
cargo run --release -p aqwa-harness -- run --modes active --duration 60
```
";
    let p = ctx.problems(&doc, good, false);
    assert!(p.is_empty(), "false alarms:\n{}", p.join("\n"));
}

#[test]
fn anchors_follow_github() {
    assert_eq!(
        anchor_of("Configuration (`fuzzymoor.json`)".replace('`', "").as_str()),
        "configuration-fuzzymoorjson"
    );
    assert_eq!(anchor_of("IUFC / RUFC overrides"), "iufc--rufc-overrides");
    assert_eq!(anchor_of("Outputs (in --out DIR)"), "outputs-in---out-dir");
    assert_eq!(
        anchor_of("5. IUFC / RUFC parameters (Data Category 10)"),
        "5-iufc--rufc-parameters-data-category-10"
    );
}

#[test]
fn the_changelog_names_this_version() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("CHANGELOG.md")).expect("CHANGELOG.md");
    assert!(text.contains("## [Unreleased]"), "no [Unreleased] section");
    let version = env!("CARGO_PKG_VERSION");
    assert!(
        text.contains(&format!("## [{version}]")),
        "CHANGELOG.md has no section for version {version}"
    );
}
