//! `aqwa-harness` command line.
fn main() {
    eprintln!("aqwa-harness: not built yet");
    std::process::exit(2);
}
