//! The exported `USER_FORCE` symbol: the only `unsafe` code of the crate, the process's one
//! global run, and the DLL's panic boundary (one of the two places where `catch_unwind`
//! appears; the socket server's is the other).
//!
//! Contract (see `include/user_force.h` and the README): 13 pointers, `INTEGER*4`/`REAL*4`,
//! Fortran column-major arrays, `extern "system"` (x64: the Microsoft/SysV C convention).
//! Every call writes ERRORFLAG (unless its pointer is NULL) and fully overwrites the 6·NSTRUC
//! FORCE and 36·NSTRUC ADDMASS entries (zeros on error), once NSTRUC, FORCE and ADDMASS are
//! themselves valid. A panic is caught, logged and reported as code 900 with zeroed outputs.
//! This file only turns the pointers into slices; [`super::run::Run`] does the rest.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, Once, OnceLock};

use super::codes;
use super::fallback::fallback_line;
use super::run::{CallArgs, CallOutputs, Host, MAX_STRUCTURES, Run};
use crate::mooring::config::ConfigSearch;

/// The process's one run: AQWA loads the DLL once per analysis.
static RUN: Mutex<Run> = Mutex::new(Run::new());
static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);
static HOOK: Once = Once::new();
/// The panic hook that was installed before ours (std's default one), called after ours.
static PREVIOUS_HOOK: OnceLock<PanicHook> = OnceLock::new();

/// A panic hook as std stores it.
type PanicHook = Box<dyn Fn(&std::panic::PanicHookInfo<'_>) + Sync + Send + 'static>;

fn lock_run() -> MutexGuard<'static, Run> {
    RUN.lock().unwrap_or_else(|e| {
        RUN.clear_poison();
        e.into_inner()
    })
}

/// Installs [`panic_hook`] once, keeping the previous hook in [`PREVIOUS_HOOK`].
///
/// Nothing here allocates: the hook is a plain function (a zero-sized `Box`) and the previous
/// hook is moved into a static, not captured by a boxed closure. A hook that owned heap memory
/// would leak it at every `dlclose`: std keeps the hook in the library's own statics, which
/// are unmapped with the library without running any destructor.
fn install_panic_hook() {
    HOOK.call_once(|| {
        let _ = PREVIOUS_HOOK.set(std::panic::take_hook());
        std::panic::set_hook(Box::new(panic_hook));
    });
}

/// Records the panic message and location for the event log, then runs the previous hook.
fn panic_hook(info: &std::panic::PanicHookInfo<'_>) {
    if let Ok(mut g) = LAST_PANIC.try_lock() {
        // One line in the event log: "panicked at FILE:LINE:COL: message".
        *g = Some(info.to_string().replace('\n', " "));
    }
    if let Some(previous) = PREVIOUS_HOOK.get() {
        previous(info);
    }
}

/// The DLL as a [`Host`]: the configuration search of the process, the fallback log file.
struct Dll;

impl Host for Dll {
    fn config_search(&self) -> ConfigSearch {
        ConfigSearch::from_process(library_dir())
    }

    fn fallback(&self, time: f64, level: &str, message: std::fmt::Arguments<'_>) {
        let _ = fallback_line(time, level, message);
    }
}

/// The raw argument pointers of one call.
#[derive(Clone, Copy)]
struct Args {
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
}

fn valid<T>(p: *const T) -> bool {
    !p.is_null() && p.is_aligned()
}

/// Reads a scalar argument; `None` when NULL or misaligned.
///
/// # Safety
/// `p` must be valid for reads if it is non-NULL and aligned.
unsafe fn scalar<T: Copy>(p: *const T) -> Option<T> {
    // SAFETY: non-NULL and aligned (checked); the caller guarantees it points to a T.
    valid(p).then(|| unsafe { p.read() })
}

/// Borrows an array argument of `n` elements; `None` when NULL or misaligned.
///
/// # Safety
/// `p` must point to `n` readable elements if it is non-NULL and aligned.
unsafe fn array<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    // SAFETY: non-NULL and aligned; AQWA passes arrays of the documented size (spec §1.1).
    valid(p).then(|| unsafe { std::slice::from_raw_parts(p, n) })
}

/// Borrows an output array of `n` elements; `None` when NULL or misaligned.
///
/// # Safety
/// `p` must point to `n` writable elements if it is non-NULL and aligned, not aliased by any
/// other argument.
unsafe fn array_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    // SAFETY: as above, and writable by contract.
    valid(p.cast_const()).then(|| unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// The call's arguments as slices of the sizes AQWA documents for its NSTRUC (empty arrays
/// when NSTRUC is invalid: they are then never read).
///
/// # Safety
/// The pointers of `a` must be valid as AQWA documents them when non-NULL.
unsafe fn views<'a>(a: &Args) -> (CallArgs<'a>, CallOutputs<'a>) {
    // SAFETY: forwarded contract.
    let nstruc = unsafe { scalar(a.nstruc) };
    let n = nstruc
        .and_then(|v| usize::try_from(v).ok())
        .filter(|v| (1..=MAX_STRUCTURES).contains(v))
        .unwrap_or(0);
    // SAFETY: forwarded contract (every array has the size AQWA documents for NSTRUC = n;
    // I_CONTROL and R_CONTROL always hold 100 elements).
    unsafe {
        let args = CallArgs {
            mode: scalar(a.mode),
            i_control: array(a.i_control, 100).and_then(|s| s.try_into().ok()),
            r_control: array(a.r_control, 100).and_then(|s| s.try_into().ok()),
            nstruc,
            time: scalar(a.time),
            timestep: scalar(a.timestep),
            stage: scalar(a.stage),
            position: array(a.position, 6 * n),
            velocity: array(a.velocity, 6 * n),
            cog: array(a.cog, 3 * n),
            errorflag_in: scalar(a.errorflag.cast_const()).unwrap_or(i32::MIN),
        };
        let out = CallOutputs {
            force: array_mut(a.force, 6 * n),
            addmass: array_mut(a.addmass, 36 * n),
        };
        (args, out)
    }
}

/// One call under the run's lock. Returns the ERRORFLAG value.
///
/// # Safety
/// The pointers of `a` must be valid as AQWA documents them when non-NULL.
unsafe fn dispatch(a: &Args) -> i32 {
    install_panic_hook();
    let mut run = lock_run();
    // SAFETY: forwarded contract.
    let (args, mut out) = unsafe { views(a) };
    run.call(&Dll, &args, &mut out)
}

/// Handles a caught panic: zeroed outputs, code 900, message in the event log.
///
/// # Safety
/// The pointers of `a` must be valid as AQWA documents them when non-NULL.
unsafe fn on_panic(a: &Args, payload: &(dyn std::any::Any + Send)) -> i32 {
    let msg = LAST_PANIC
        .lock()
        .ok()
        .and_then(|mut g| g.take())
        .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_string()))
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".into());
    let mut run = lock_run();
    // SAFETY: forwarded contract.
    let (args, mut out) = unsafe { views(a) };
    run.panicked(&Dll, &args, &mut out, &msg)
}

/// The folder of this library (for the configuration search).
#[cfg(unix)]
fn library_dir() -> Option<PathBuf> {
    use std::os::unix::ffi::OsStrExt;
    let mut info: libc::Dl_info = libc::Dl_info {
        dli_fname: std::ptr::null(),
        dli_fbase: std::ptr::null_mut(),
        dli_sname: std::ptr::null(),
        dli_saddr: std::ptr::null_mut(),
    };
    let addr = USER_FORCE as *const libc::c_void;
    // SAFETY: dladdr only reads the address and fills `info`; `addr` is a function of this
    // library.
    let ok = unsafe { libc::dladdr(addr, &mut info) };
    if ok == 0 || info.dli_fname.is_null() {
        return None;
    }
    // SAFETY: dladdr returned a NUL-terminated path that lives as long as the library.
    let name = unsafe { std::ffi::CStr::from_ptr(info.dli_fname) };
    let p = PathBuf::from(std::ffi::OsStr::from_bytes(name.to_bytes()));
    p.parent().map(std::path::Path::to_path_buf)
}

#[cfg(windows)]
#[link(name = "kernel32")]
unsafe extern "system" {
    fn GetModuleHandleExW(
        flags: u32,
        module_name: *const u16,
        module: *mut *mut core::ffi::c_void,
    ) -> i32;
    fn GetModuleFileNameW(module: *mut core::ffi::c_void, filename: *mut u16, size: u32) -> u32;
}

/// The folder of this DLL (for the configuration search).
#[cfg(windows)]
fn library_dir() -> Option<PathBuf> {
    use std::os::windows::ffi::OsStringExt;
    const FROM_ADDRESS: u32 = 0x4; // GET_MODULE_HANDLE_EX_FLAG_FROM_ADDRESS
    const UNCHANGED_REFCOUNT: u32 = 0x2; // GET_MODULE_HANDLE_EX_FLAG_UNCHANGED_REFCOUNT
    let mut module: *mut core::ffi::c_void = std::ptr::null_mut();
    let addr = USER_FORCE as *const u16;
    // SAFETY: with FROM_ADDRESS the "name" is an address inside this module; `module` is a
    // valid out-pointer.
    let ok = unsafe { GetModuleHandleExW(FROM_ADDRESS | UNCHANGED_REFCOUNT, addr, &mut module) };
    if ok == 0 {
        return None;
    }
    let mut buf = vec![0u16; 32_768];
    let len = u32::try_from(buf.len()).unwrap_or(u32::MAX);
    // SAFETY: `buf` holds `len` u16s; `module` came from GetModuleHandleExW.
    let n = unsafe { GetModuleFileNameW(module, buf.as_mut_ptr(), len) } as usize;
    if n == 0 || n >= buf.len() {
        return None;
    }
    let p = PathBuf::from(std::ffi::OsString::from_wide(&buf[..n]));
    p.parent().map(std::path::Path::to_path_buf)
}

#[cfg(not(any(unix, windows)))]
fn library_dir() -> Option<PathBuf> {
    None
}

/// AQWA's external-force routine (spec aqwa-user-force.md §1).
///
/// Every argument is a pointer (Fortran by reference): `INTEGER*4` for MODE, I_CONTROL(100),
/// NSTRUC, STAGE, ERRORFLAG; `REAL*4` for R_CONTROL(100), TIME, TIMESTEP, POSITION(6,NSTRUC),
/// VELOCITY(6,NSTRUC), COG(3,NSTRUC), FORCE(6,NSTRUC), ADDMASS(6,6,NSTRUC). FORCE is the force
/// (N) and moment (N·m) at each COG in FRA.
///
/// # Safety
/// Each non-NULL pointer must point to the number of elements AQWA documents (given NSTRUC),
/// properly aligned, and FORCE/ADDMASS/ERRORFLAG must be writable. NULL pointers are detected
/// and reported (code 301); if ERRORFLAG itself is NULL the call does nothing.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "system" fn USER_FORCE(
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
) {
    if !valid(errorflag.cast_const()) {
        return;
    }
    let a = Args {
        mode,
        i_control,
        r_control,
        nstruc,
        time,
        timestep,
        stage,
        position,
        velocity,
        cog,
        force,
        addmass,
        errorflag,
    };
    // SAFETY: the caller's contract (documented above) is forwarded to dispatch.
    let code = match catch_unwind(AssertUnwindSafe(|| unsafe { dispatch(&a) })) {
        Ok(code) => code,
        // SAFETY: as above; on_panic only re-validates and zeroes the outputs.
        Err(payload) => match catch_unwind(AssertUnwindSafe(|| unsafe { on_panic(&a, &*payload) }))
        {
            Ok(code) => code,
            Err(_) => codes::PANIC,
        },
    };
    // SAFETY: ERRORFLAG is non-NULL and aligned (checked above) and writable by contract.
    unsafe { errorflag.write(code) };
}
