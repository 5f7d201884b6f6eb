//! MODE 1 allocates nothing (issue #3): a counting global allocator around `USER_FORCE`
//! calls with 2 platforms, the shipped 5x5 FIS and the default logging (per-step CSV every
//! step, event log). The allocator of a dlopen'ed cdylib is its own, so this test links the
//! crate's rlib and calls the same exported `USER_FORCE` symbol directly.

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

fn call(c: &mut abi_support::Call) -> i32 {
    c.invoke(USER_FORCE)
}

#[test]
fn mode1_allocates_nothing() {
    let d = abi_support::temp_dir("alloc");
    abi_support::set_env("FUZZYMOOR_LOG_DIR", &d);
    let cfg = abi_support::lng_berth_config(&d, "lng_berth_2units_vacuum.json");
    abi_support::set_env("FUZZYMOOR_CONFIG", &cfg);
    let cogs = [abi_support::LNG_COG];
    let mut c = abi_support::Call::new(0, &cogs);
    assert_eq!(call(&mut c), 0);
    let text = std::fs::read_to_string(abi_support::newest(&d, ".events.log").unwrap()).unwrap();
    assert!(
        text.contains("controller: FIS") && text.contains("active_mooring_5x5.fis"),
        "{text}"
    );
    assert!(
        text.contains("unit u2 = platform '#2'"),
        "2 platforms: {text}"
    );
    // The coefficient mapping in use: the 5x5 centroid's attained span onto c_min..c_max.
    assert!(
        text.contains(
            "output 'Damp' (range [0.0, 1.0], output_scaling \"attained\"): 0.0800 .. 0.9200 \
             maps linearly to 5000 .. 100000 N·s/m per leg"
        ),
        "{text}"
    );
    let mut m = abi_support::Call::new(1, &cogs);
    let mut errors = 0;
    let ((), used) = alloc_support::track(|| {
        for n in 0..2000u32 {
            // 100 s of sway and surge motion: SD and rate sweep the FIS, the ramp completes,
            // alarms change (events are written), CSV rows are flushed every 50 rows.
            m.set_sweep(u64::from(n), 0.3, -0.5);
            if call(&mut m) != 0 {
                errors += 1;
            }
        }
    });
    let allocs = used.allocations;
    assert_eq!(errors, 0);
    assert!(m.force.iter().any(|f| *f != 0.0), "forces were produced");
    let mut e = abi_support::Call::new(99, &cogs);
    assert_eq!(call(&mut e), 0);
    let csv = std::fs::read_to_string(abi_support::newest(&d, ".csv").unwrap()).unwrap();
    assert_eq!(
        csv.lines().count(),
        1001,
        "header + 1000 committed steps logged"
    );
    let events = std::fs::read_to_string(abi_support::newest(&d, ".events.log").unwrap()).unwrap();
    assert!(
        events.contains("ALARM"),
        "alarm events were written during MODE 1: {events}"
    );
    assert_eq!(allocs, 0, "MODE 1 allocated {allocs} times in 2000 calls");
}
