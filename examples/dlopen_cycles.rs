//! Measures the resident memory (RSS) of a process that loads and unloads the plugin library
//! repeatedly, as a host that `dlopen`s the library per analysis would: each cycle `dlopen`s
//! the library, calls `USER_FORCE` with MODE 0 and MODE 99, and `dlclose`s it.
//!
//! ```text
//! cargo build --release && cargo run --release --example dlopen_cycles -- [CYCLES] [LIBRARY]
//! ```
//!
//! CYCLES defaults to 500; LIBRARY to `libuser_force64.so` of the same build profile. It
//! prints the RSS after a warm-up and at the end, the growth per cycle, and whether `dlclose`
//! really unloads the library (glibc keeps a library mapped while it has thread-local
//! destructors registered). Linux only (`/proc/self/statm`, `dlopen`).

#[cfg(target_os = "linux")]
fn main() {
    linux::main();
}

#[cfg(not(target_os = "linux"))]
fn main() {
    eprintln!("dlopen_cycles: Linux only");
}

#[cfg(target_os = "linux")]
mod linux {
    use std::ffi::CString;
    use std::path::{Path, PathBuf};

    type UserForce = unsafe extern "system" fn(
        *const i32,
        *const i32,
        *const f32,
        *const i32,
        *const f32,
        *const f32,
        *const i32,
        *const f32,
        *const f32,
        *const f32,
        *mut f32,
        *mut f32,
        *mut i32,
    );

    /// Resident set size of this process (bytes).
    fn rss() -> u64 {
        let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
        let pages: u64 = statm
            .split_whitespace()
            .nth(1)
            .and_then(|p| p.parse().ok())
            .unwrap_or(0);
        // SAFETY: sysconf has no preconditions.
        let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
        pages * u64::try_from(page).unwrap_or(4096)
    }

    /// Bytes of the C heap in use (glibc `mallinfo2().uordblks`): the plugin allocates through
    /// the C allocator, so anything it leaves allocated shows here, unlike in RSS page counts.
    fn heap_in_use() -> u64 {
        // SAFETY: mallinfo2 has no preconditions.
        let m = unsafe { libc::mallinfo2() };
        u64::try_from(m.uordblks).unwrap_or(0)
    }

    /// True while a library whose file name is `name` is mapped into this process.
    fn mapped(name: &str) -> bool {
        std::fs::read_to_string("/proc/self/maps")
            .unwrap_or_default()
            .lines()
            .any(|l| l.ends_with(name))
    }

    /// One MODE call for one structure at rest; returns ERRORFLAG.
    fn call(f: UserForce, mode: i32) -> i32 {
        let (ic, rc) = ([0i32; 100], [0f32; 100]);
        let (nstruc, time, dt, stage) = (1i32, 0f32, 0.1f32, 1i32);
        let position = [0f32, 0.0, 5.96, 0.0, 0.0, 0.0];
        let velocity = [0f32; 6];
        let cog = [0f32, 0.0, 5.96];
        let mut force = [0f32; 6];
        let mut addmass = [0f32; 36];
        let mut err = -1i32;
        // SAFETY: every array has the size the ABI documents for NSTRUC = 1.
        unsafe {
            f(
                &mode,
                ic.as_ptr(),
                rc.as_ptr(),
                &nstruc,
                &time,
                &dt,
                &stage,
                position.as_ptr(),
                velocity.as_ptr(),
                cog.as_ptr(),
                force.as_mut_ptr(),
                addmass.as_mut_ptr(),
                &mut err,
            );
        }
        err
    }

    /// One cycle: dlopen, MODE 0, MODE 99, dlclose. Returns whether the library was still
    /// mapped after `dlclose`.
    fn cycle(lib: &Path) -> bool {
        let c = CString::new(lib.to_str().expect("UTF-8 path")).unwrap();
        // SAFETY: loading the plugin; RTLD_NOW resolves every symbol up front.
        let h = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        assert!(!h.is_null(), "dlopen({}) failed", lib.display());
        let sym = CString::new("USER_FORCE").unwrap();
        // SAFETY: h is a valid handle.
        let f = unsafe { libc::dlsym(h, sym.as_ptr()) };
        assert!(!f.is_null(), "USER_FORCE not exported");
        // SAFETY: the symbol has exactly this signature (include/user_force.h).
        let f = unsafe { std::mem::transmute::<*mut libc::c_void, UserForce>(f) };
        assert_eq!(call(f, 0), 0, "MODE 0 failed: see the fallback log");
        assert_eq!(call(f, 99), 0, "MODE 99 failed");
        // SAFETY: no pointer into the library outlives this call.
        assert_eq!(unsafe { libc::dlclose(h) }, 0);
        mapped(lib.file_name().and_then(|n| n.to_str()).unwrap_or(""))
    }

    pub fn main() {
        let mut args = std::env::args().skip(1);
        let cycles: u32 = args.next().map_or(500, |a| a.parse().expect("CYCLES"));
        let built = args.next().map_or_else(
            || {
                let exe = std::env::current_exe().unwrap();
                // target/<profile>/examples/dlopen_cycles → target/<profile>/
                exe.parent()
                    .and_then(Path::parent)
                    .unwrap()
                    .join("libuser_force64.so")
            },
            PathBuf::from,
        );
        let dir = std::env::temp_dir().join(format!("fuzzymoor-dlopen-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // A private copy, so a rebuild cannot change the file under the measurement.
        let lib = dir.join("libuser_force64.so");
        std::fs::copy(&built, &lib).unwrap_or_else(|e| panic!("{}: {e}", built.display()));
        let cfg = dir.join("fuzzymoor.json");
        std::fs::write(
            &cfg,
            r##"{"controller":{"mode":"constant"},"log":{"csv":false},
"platforms":[{"name":"#1","pad_centre":[50,25,3],"pad_normal":[0,1,0]}]}"##,
        )
        .unwrap();
        // SAFETY: single-threaded here; the plugin reads the environment inside calls only.
        unsafe {
            std::env::set_var("FUZZYMOOR_CONFIG", &cfg);
            std::env::set_var("FUZZYMOOR_LOG_DIR", &dir);
        }
        let warm = 20.min(cycles);
        for _ in 0..warm {
            cycle(&lib);
        }
        let (start, heap_start) = (rss(), heap_in_use());
        let mut still_mapped = 0;
        for _ in warm..cycles {
            still_mapped += u32::from(cycle(&lib));
        }
        let (end, heap_end) = (rss(), heap_in_use());
        let measured = cycles - warm;
        #[allow(clippy::cast_precision_loss)]
        let per_cycle = (end as f64 - start as f64) / f64::from(measured.max(1));
        println!("library            {}", built.display());
        println!("cycles             {cycles} ({warm} warm-up, {measured} measured)");
        println!("RSS after warm-up  {:.1} MiB", start as f64 / 1048576.0);
        println!("RSS at the end     {:.1} MiB", end as f64 / 1048576.0);
        println!("growth per cycle   {per_cycle:.0} bytes");
        #[allow(clippy::cast_precision_loss)]
        let heap_per_cycle = (heap_end as f64 - heap_start as f64) / f64::from(measured.max(1));
        println!(
            "C heap in use      {heap_start} -> {heap_end} bytes ({heap_per_cycle:.1} bytes per cycle)"
        );
        println!("still mapped after dlclose: {still_mapped} of {measured} cycles");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
