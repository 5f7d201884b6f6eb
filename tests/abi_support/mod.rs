//! Shared helpers of the `abi_*` integration tests: load the REAL built cdylib
//! (`target/<profile>/deps/libuser_force64.so`, built by `cargo test`) with `dlopen` and call
//! `USER_FORCE` by symbol, exactly as AQWA does (13 pointers, i32/f32, column-major).
#![allow(dead_code)]

use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, OnceLock};

/// The exported routine's type.
pub type UserForceFn = unsafe extern "system" fn(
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

/// The library's file name next to the test executable.
pub fn library_path() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    let dir = exe.parent().expect("exe dir");
    let name = if cfg!(windows) {
        "user_force64.dll"
    } else if cfg!(target_os = "macos") {
        "libuser_force64.dylib"
    } else {
        "libuser_force64.so"
    };
    dir.join(name)
}

struct Lib(UserForceFn);

static LIB: OnceLock<Lib> = OnceLock::new();
static SERIAL: Mutex<()> = Mutex::new(());

/// The plugin keeps global state: every test of a binary takes this lock first.
pub fn serial() -> MutexGuard<'static, ()> {
    SERIAL
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// The folder of the loaded copy of the cdylib (the plugin's "beside the library").
pub fn loaded_library_dir() -> PathBuf {
    std::env::temp_dir().join(format!("fuzzymoor-lib-{}", std::process::id()))
}

/// dlopen's the real artifact once and resolves `USER_FORCE`.
pub fn user_force() -> UserForceFn {
    LIB.get_or_init(|| {
        let built = library_path();
        // Another cargo process sharing target/ may be relinking the file right now: wait for
        // it, then load a byte-identical private copy so a relink cannot change it under us.
        let mut waited = 0;
        while !built.is_file() && waited < 120 {
            std::thread::sleep(std::time::Duration::from_secs(1));
            waited += 1;
        }
        assert!(
            built.is_file(),
            "cdylib not found at {} (cargo test builds it)",
            built.display()
        );
        let path = loaded_library_dir().join(built.file_name().unwrap());
        std::fs::create_dir_all(loaded_library_dir()).unwrap();
        std::fs::copy(&built, &path).expect("copy the cdylib");
        let c = CString::new(path.to_str().unwrap()).unwrap();
        // SAFETY: loading our own library; RTLD_NOW resolves everything up front.
        let h = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
        assert!(!h.is_null(), "dlopen({}) failed", path.display());
        let sym = CString::new("USER_FORCE").unwrap();
        // SAFETY: h is a valid handle.
        let f = unsafe { libc::dlsym(h, sym.as_ptr()) };
        assert!(!f.is_null(), "USER_FORCE not exported");
        // SAFETY: the symbol has exactly this signature (include/user_force.h).
        Lib(unsafe { std::mem::transmute::<*mut libc::c_void, UserForceFn>(f) })
    })
    .0
}

/// One call's arguments and outputs (outputs pre-filled with garbage to prove overwriting).
#[derive(Debug, Clone)]
pub struct Call {
    pub mode: i32,
    pub i_control: [i32; 100],
    pub r_control: [f32; 100],
    pub nstruc: i32,
    pub time: f32,
    pub timestep: f32,
    pub stage: i32,
    pub position: Vec<f32>,
    pub velocity: Vec<f32>,
    pub cog: Vec<f32>,
    pub force: Vec<f32>,
    pub addmass: Vec<f32>,
    pub errorflag: i32,
}

/// Garbage pre-filled into outputs.
pub const GARBAGE: f32 = 123.0;

impl Call {
    /// Sets call `k` of a MODE 1 sequence as AQWA makes it: STAGE 1 and 2 alternating, TIME
    /// advancing 0.1 s every second call, and structure 1's x and y (m, FRA) set to a 12 s
    /// surge and sway motion of amplitudes `surge` and `sway` about 0 (the LNG carrier's COG),
    /// with its velocity, which sweeps the controller's SD and rate.
    pub fn set_sweep(&mut self, k: u64, surge: f32, sway: f32) {
        let t = (k / 2) as f32 * 0.1;
        let w = 2.0 * std::f32::consts::PI / 12.0;
        self.time = t;
        self.stage = 1 + (k % 2) as i32;
        self.position[0] = surge * (w * t).sin();
        self.position[1] = sway * (w * t).sin();
        self.velocity[0] = surge * w * (w * t).cos();
        self.velocity[1] = sway * w * (w * t).cos();
    }

    /// A call for `n` structures at their definition position (COG of structure s at
    /// `cogs[s]`), zero velocity.
    pub fn new(mode: i32, cogs: &[[f32; 3]]) -> Self {
        let n = cogs.len();
        let mut position = vec![0.0; 6 * n];
        for (s, c) in cogs.iter().enumerate() {
            position[6 * s..6 * s + 3].copy_from_slice(c);
        }
        Self {
            mode,
            i_control: [0; 100],
            r_control: [0.0; 100],
            nstruc: i32::try_from(n).unwrap(),
            time: 0.0,
            timestep: 0.1,
            stage: 1,
            position,
            velocity: vec![0.0; 6 * n],
            cog: cogs.iter().flatten().copied().collect(),
            force: vec![GARBAGE; 6 * n],
            addmass: vec![GARBAGE; 36 * n],
            errorflag: -7,
        }
    }

    /// Calls USER_FORCE through the real artifact; returns ERRORFLAG.
    pub fn run(&mut self) -> i32 {
        self.force.fill(GARBAGE);
        self.addmass.fill(GARBAGE);
        self.errorflag = -7;
        self.invoke(user_force())
    }

    /// Calls `f` with these arguments as they are (no garbage refill); returns ERRORFLAG.
    /// Also serves the tests and benches that link the rlib's `USER_FORCE` statically.
    pub fn invoke(&mut self, f: UserForceFn) -> i32 {
        // SAFETY: every array has the size AQWA documents for NSTRUC.
        unsafe {
            f(
                &self.mode,
                self.i_control.as_ptr(),
                self.r_control.as_ptr(),
                &self.nstruc,
                &self.time,
                &self.timestep,
                &self.stage,
                self.position.as_ptr(),
                self.velocity.as_ptr(),
                self.cog.as_ptr(),
                self.force.as_mut_ptr(),
                self.addmass.as_mut_ptr(),
                &mut self.errorflag,
            );
        }
        self.errorflag
    }

    /// True when FORCE and ADDMASS are all exactly zero.
    pub fn outputs_zero(&self) -> bool {
        self.force.iter().chain(&self.addmass).all(|x| *x == 0.0)
    }
}

/// A fresh empty folder for one test.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fuzzymoor-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Sets an environment variable (tests hold [`serial`], so no other thread reads it).
pub fn set_env(key: &str, value: &Path) {
    // SAFETY: all tests of the binary are serialised by `serial()`; the plugin reads the
    // environment only inside calls made under that lock.
    unsafe { std::env::set_var(key, value) };
}

/// Removes an environment variable (tests hold [`serial`]).
pub fn remove_env(key: &str) {
    // SAFETY: as in `set_env`.
    unsafe { std::env::remove_var(key) };
}

/// Changes the working directory until dropped (tests hold [`serial`]).
pub struct CwdGuard(PathBuf);

impl CwdGuard {
    /// Enters `dir`.
    pub fn enter(dir: &Path) -> Self {
        let old = std::env::current_dir().unwrap();
        std::env::set_current_dir(dir).unwrap();
        Self(old)
    }
}

impl Drop for CwdGuard {
    fn drop(&mut self) {
        let _ = std::env::set_current_dir(&self.0);
    }
}

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The run number `n` of a log file `<prefix>-<UTC>-p<pid>-<n>.<ext>` (0 if none).
fn run_number(p: &Path) -> u64 {
    let name = p.file_name().unwrap_or_default().to_string_lossy();
    let stem = name.split('.').next().unwrap_or("");
    stem.rsplit('-')
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

/// The newest file in `dir` whose name ends with `suffix`: the highest run number (runs of
/// this process count up), then the latest modification time.
pub fn newest(dir: &Path, suffix: &str) -> Option<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .collect();
    v.sort_by_key(|p| {
        (
            run_number(p),
            std::fs::metadata(p).and_then(|m| m.modified()).ok(),
        )
    });
    v.pop()
}

/// The last line of a text file.
pub fn last_line(p: &Path) -> String {
    std::fs::read_to_string(p)
        .unwrap_or_default()
        .lines()
        .last()
        .unwrap_or("")
        .to_string()
}

/// A Mamdani FIS whose outputs are constant: one rule fires with strength 1 everywhere, and
/// the output MFs are triangles symmetric about `damp` and `res` (centroid = centre).
pub fn constant_fis(damp: f64, res: f64) -> String {
    format!(
        "[System]\nName='constant'\nType='mamdani'\nVersion=2.0\nNumInputs=2\nNumOutputs=2\nNumRules=1\n\
AndMethod='min'\nOrMethod='max'\nImpMethod='min'\nAggMethod='max'\nDefuzzMethod='centroid'\n\n\
[Input1]\nName='SD'\nRange=[0 1.5]\nNumMFs=1\nMF1='any':'trapmf',[-1e6 -1e5 1e5 1e6]\n\n\
[Input2]\nName='rate'\nRange=[-1 1]\nNumMFs=1\nMF1='any':'trapmf',[-1e6 -1e5 1e5 1e6]\n\n\
[Output1]\nName='Damp'\nRange=[0 1]\nNumMFs=1\nMF1='c':'trimf',[{} {} {}]\n\n\
[Output2]\nName='Resilience'\nRange=[0 1]\nNumMFs=1\nMF1='c':'trimf',[{} {} {}]\n\n\
[Rules]\n1 1, 1 1 (1) : 1\n",
        damp - 0.2,
        damp,
        damp + 0.2,
        res - 0.2,
        res,
        res + 0.2
    )
}

/// The shipped LNG berth configuration rewritten for a test: absolute FIS path, logs in `dir`.
pub fn lng_berth_config(dir: &Path, file: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("fis").join(file)).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    if v["controller"]["mode"] == "fis" {
        let fis = repo()
            .join("fis")
            .join(v["controller"]["fis"].as_str().unwrap());
        v["controller"]["fis"] = serde_json::Value::String(fis.to_string_lossy().into());
    }
    v["log"]["dir"] = serde_json::Value::String(dir.to_string_lossy().into());
    let out = dir.join("fuzzymoor.json");
    std::fs::write(&out, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    out
}

/// The LNG carrier's COG (m): (0, 0, KG − T) with KG 17.96 m, T 12 m (hydro-model.md §2.1).
pub const LNG_COG: [f32; 3] = [0.0, 0.0, 5.96];

/// A sway motion of the LNG carrier whose amplitude grows linearly in time, with proportional
/// surge and a small yaw at half the frequency, and its analytic velocities: the pads warn, go
/// critical, release and re-attach. Returns (POSITION, VELOCITY) of structure 1 at `t` (s):
/// sway y = −(a0 + growth·t)·sin ωt (m), surge = `surge_ratio`·y, yaw = `yaw`·sin(ωt/2) (rad),
/// ω = 2π/`period`.
pub fn growing_sway(
    t: f64,
    period: f64,
    growth: f64,
    surge_ratio: f64,
    yaw: f64,
) -> ([f32; 6], [f32; 6]) {
    let w = 2.0 * std::f64::consts::PI / period;
    let a = 0.1 + growth * t;
    let y = -a * (w * t).sin();
    let vy = -growth * (w * t).sin() - a * w * (w * t).cos();
    let psi = yaw * (0.5 * w * t).sin();
    let vpsi = 0.5 * yaw * w * (0.5 * w * t).cos();
    let c = LNG_COG;
    (
        [
            c[0] + surge_ratio as f32 * y as f32,
            c[1] + y as f32,
            c[2],
            0.0,
            0.0,
            psi as f32,
        ],
        [
            surge_ratio as f32 * vy as f32,
            vy as f32,
            0.0,
            0.0,
            0.0,
            vpsi as f32,
        ],
    )
}
