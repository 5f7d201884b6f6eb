//! One MODE 1 call of `USER_FORCE`: 2 platforms, the shipped 5x5 FIS (`fis/lng_berth.json`),
//! default logging (per-step CSV every step, event log). Issue #3 target: ≤ 2 µs.
//!
//! Calls alternate STAGE 1 (a new committed step, one CSV row) and STAGE 2 (trial), as AQWA
//! does, so the figure is the mean cost of one call in the real sequence.
//! Run: `cargo bench --bench user_force`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

extern crate user_force64;

unsafe extern "system" {
    fn USER_FORCE(
        mode: *const i32,
        i_control: *const i32,
        r_control: *const f32,
        nstruc: *const i32,
        time: *const f32,
        timestep: *const f32,
        stage: *const i32,
        position: *const f32,
        velocity: *const f32,
        cog: *const f32,
        force: *mut f32,
        addmass: *mut f32,
        errorflag: *mut i32,
    );
}

#[path = "../tests/abi_support/mod.rs"]
mod abi_support;
use abi_support::Call;

/// The shipped 5x5 berth (`fis/lng_berth.json`) with its logs in a temporary folder, and a
/// MODE 0 call at the definition position.
fn setup() -> (Call, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("fuzzymoor-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = abi_support::lng_berth_config(&dir, "lng_berth.json");
    // SAFETY: single-threaded set-up before any call.
    unsafe { std::env::set_var("FUZZYMOOR_CONFIG", &cfg) };
    (Call::new(0, &[abi_support::LNG_COG]), dir)
}

/// Runs `iters` MODE 1 calls in a fresh run (MODE 0 untimed) with the given I_CONTROL.
fn timed(a: &mut Call, dir: &std::path::Path, ic: [i32; 100], iters: u64) -> std::time::Duration {
    timed_with(a, dir, ic, iters, Clock::Wall)
}

/// Which clock times a sample.
#[derive(Clone, Copy)]
enum Clock {
    /// Wall time (criterion's default).
    Wall,
    /// CPU time of this thread (CLOCK_THREAD_CPUTIME_ID): excludes the time the thread is
    /// preempted, so it is robust on a machine shared with other jobs.
    ThreadCpu,
}

fn thread_cpu() -> std::time::Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: valid out-pointer; CLOCK_THREAD_CPUTIME_ID exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    std::time::Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

fn timed_with(
    a: &mut Call,
    dir: &std::path::Path,
    ic: [i32; 100],
    iters: u64,
    clock: Clock,
) -> std::time::Duration {
    // A fresh run per sample keeps only one sample's per-step CSV on disk.
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "csv" || x == "log") {
            let _ = std::fs::remove_file(p);
        }
    }
    a.i_control = ic;
    a.mode = 0;
    a.time = 0.0;
    assert_eq!(a.invoke(USER_FORCE), 0);
    a.mode = 1;
    let start = std::time::Instant::now();
    let cpu0 = thread_cpu();
    for k in 0..iters {
        // Sway/surge motion sweeping SD and rate; TIME advances every second call.
        a.set_sweep(k, 0.3, -0.4);
        black_box(a.invoke(USER_FORCE));
    }
    let el = match clock {
        Clock::Wall => start.elapsed(),
        Clock::ThreadCpu => thread_cpu() - cpu0,
    };
    assert_eq!(a.errorflag, 0);
    a.mode = 99;
    assert_eq!(a.invoke(USER_FORCE), 0);
    el
}

fn bench(c: &mut Criterion) {
    let (mut a, dir) = setup();
    // The configuration: shipped 5x5 FIS, default logging.
    c.bench_function("user_force_mode1_2_platforms_5x5_default_log", |b| {
        b.iter_custom(|iters| timed(&mut a, &dir, [0; 100], iters));
    });
    // The same, timed by the thread's CPU clock (robust against other jobs on the machine).
    c.bench_function(
        "user_force_mode1_2_platforms_5x5_default_log_thread_cpu",
        |b| {
            b.iter_custom(|iters| timed_with(&mut a, &dir, [0; 100], iters, Clock::ThreadCpu));
        },
    );
    // Breakdown: without the per-step CSV (I_CONTROL(4) = 2) ...
    let mut no_csv = [0; 100];
    no_csv[3] = 2;
    c.bench_function("breakdown_5x5_no_csv", |b| {
        b.iter_custom(|iters| timed(&mut a, &dir, no_csv, iters));
    });
    // ... and with constant levels instead of the FIS (I_CONTROL(1) = 2), no CSV.
    let mut constant = no_csv;
    constant[0] = 2;
    c.bench_function("breakdown_constant_no_csv", |b| {
        b.iter_custom(|iters| timed(&mut a, &dir, constant, iters));
    });
    let _ = std::fs::remove_dir_all(dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
