//! The shell examples of the user documentation are run and must print what they show.
//!
//! Every ```` ```console ```` block of `README.md` and `docs/cli.md` is a trycmd case: each
//! `$ fis ...` line is run from the repository root with the `fis` binary of this build, and its
//! stdout and stderr together must match the lines below it (`...` skips lines, `[..]` part of a
//! line, `? N` states the exit status). `TRYCMD=overwrite cargo test --test docs_cmds` rewrites
//! the blocks after a deliberate change of the output.
#![cfg(not(windows))]

#[test]
fn readme_and_cli_examples_print_what_they_show() {
    trycmd::TestCases::new()
        .register_bin("fis", std::path::Path::new(env!("CARGO_BIN_EXE_fis")))
        .register_bin(
            "fuzzymoor",
            std::path::Path::new(env!("CARGO_BIN_EXE_fuzzymoor")),
        )
        .case("README.md")
        .case("docs/cli.md");
}
