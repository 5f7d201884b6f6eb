//! `fis`: MATLAB `evalfis` on the command line.
fn main() {
    eprintln!("fis: not built yet");
    std::process::exit(2);
}
