//! Nothing the plugin allocates outlives its run: after MODE 0 and MODE 99 every byte the
//! calls allocated is freed again, including on the very first call of the process (which
//! installs the panic hook). A host that `dlopen`s and `dlclose`s the library per analysis
//! would otherwise lose whatever the library's statics still point to at every `dlclose`
//! (they are unmapped without running destructors): this is how a boxed panic-hook closure
//! leaked 16 bytes per load. `examples/dlopen_cycles.rs` measures the real `dlopen` loop.
//!
//! The allocator of a dlopen'ed cdylib is its own, so this test links the crate's rlib and
//! calls the same exported `USER_FORCE` symbol directly, counting the live bytes allocated on
//! the calling thread. It is the only test of this binary: the first call must be its own.

mod abi_support;

mod alloc_support;

extern crate user_force64;

#[global_allocator]
static A: alloc_support::Tracking = alloc_support::Tracking;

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

/// Live bytes allocated (and not freed) on this thread by MODE 0 + a few steps + MODE 99.
fn run_leftover() -> i64 {
    let cogs = [abi_support::LNG_COG];
    let mut calls = vec![abi_support::Call::new(0, &cogs)];
    for (k, stage) in [(1, 1), (1, 2), (2, 1)] {
        let mut m = abi_support::Call::new(1, &cogs);
        m.time = k as f32 * 0.1;
        m.stage = stage;
        calls.push(m);
    }
    calls.push(abi_support::Call::new(99, &cogs));
    let mut codes = [-1; 5];
    let ((), used) = alloc_support::track(|| {
        for (c, code) in calls.iter_mut().zip(&mut codes) {
            *code = c.invoke(USER_FORCE);
        }
    });
    assert_eq!(codes, [0; 5]);
    used.live_bytes
}

#[test]
fn a_run_leaves_nothing_allocated_not_even_the_first_one() {
    let d = abi_support::temp_dir("unload");
    abi_support::set_env("FUZZYMOOR_LOG_DIR", &d);
    let cfg = abi_support::lng_berth_config(&d, "lng_berth.json");
    abi_support::set_env("FUZZYMOOR_CONFIG", &cfg);
    assert_eq!(run_leftover(), 0, "the first run of the process");
    assert_eq!(run_leftover(), 0, "a later run");
    let _ = std::fs::remove_dir_all(&d);
}
