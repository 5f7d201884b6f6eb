//! How many threads one run may use: the wave-load synthesis splits its record over them, and
//! with two or more the radiation-memory history of each step is computed beside the STAGE 1
//! call of the external force ([`crate::solver`]). `aqwa-harness run --threads N` sets it; a
//! study gives each of its `--jobs` child processes its share of the machine's cores, so jobs
//! running side by side do not compete for them. Every setting gives the same numbers bit for
//! bit: only the wall time changes.

use std::sync::atomic::{AtomicUsize, Ordering};

/// 0: not set (the machine's cores).
static THREADS: AtomicUsize = AtomicUsize::new(0);

/// Sets the threads of this process's runs (≥ 1).
pub fn set(n: usize) {
    THREADS.store(n.max(1), Ordering::Relaxed);
}

/// The threads of this process's runs: as [`set`], else the machine's cores (1 when unknown).
pub fn available() -> usize {
    match THREADS.load(Ordering::Relaxed) {
        0 => machine_cores(),
        n => n,
    }
}

/// The machine's cores (1 when unknown).
pub fn machine_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Each of `jobs` processes' share of the machine's cores (≥ 1).
pub fn share(jobs: usize) -> usize {
    (machine_cores() / jobs.max(1)).max(1)
}

#[cfg(test)]
mod tests {
    #[test]
    fn shares_never_drop_below_one() {
        assert!(super::share(1) >= 1);
        assert_eq!(super::share(10_000), 1);
        assert_eq!(super::share(0), super::share(1));
    }
}
