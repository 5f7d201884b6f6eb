//! One tracking global allocator for the allocation tests: it forwards every call to the
//! system allocator and, on the threads that asked for it, counts the allocations and the net
//! bytes still allocated. A test binary installs it with
//! `#[global_allocator] static A: alloc_support::Tracking = alloc_support::Tracking;` and
//! measures a closure with [`track`]. Per thread, so that tests running in parallel in the same
//! binary do not see each other's allocations.

#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The allocator (forwards to [`System`]).
pub struct Tracking;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
    static LIVE: Cell<i64> = const { Cell::new(0) };
}

/// What a closure allocated on this thread.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Allocated {
    /// Calls that allocated (alloc, alloc_zeroed, realloc).
    pub allocations: u64,
    /// Bytes allocated and not freed again (negative: it freed more than it allocated).
    pub live_bytes: i64,
}

/// Runs `f` and returns what it allocated on this thread.
pub fn track<R>(f: impl FnOnce() -> R) -> (R, Allocated) {
    let (a0, l0) = (ALLOCS.with(Cell::get), LIVE.with(Cell::get));
    ON.with(|c| c.set(true));
    let r = f();
    ON.with(|c| c.set(false));
    let used = Allocated {
        allocations: ALLOCS.with(Cell::get) - a0,
        live_bytes: LIVE.with(Cell::get) - l0,
    };
    (r, used)
}

/// Notes an allocation of `grow` bytes that frees `shrink` (`try_with`: the thread-locals may
/// be gone while a thread exits).
fn note(allocation: bool, grow: usize, shrink: usize) {
    if ON.try_with(Cell::get).unwrap_or(false) {
        if allocation {
            let _ = ALLOCS.try_with(|n| n.set(n.get() + 1));
        }
        let bytes = |b: usize| i64::try_from(b).unwrap_or(i64::MAX);
        let _ = LIVE.try_with(|l| l.set(l.get() + bytes(grow) - bytes(shrink)));
    }
}

// SAFETY: every method forwards to the system allocator with the caller's arguments unchanged;
// the counters are a side effect only.
unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(true, layout.size(), 0);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(true, layout.size(), 0);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(true, new_size, layout.size());
        // SAFETY: `ptr`/`layout` come from this allocator (i.e. from `System`).
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note(false, 0, layout.size());
        // SAFETY: `ptr`/`layout` come from this allocator (i.e. from `System`).
        unsafe { System.dealloc(ptr, layout) }
    }
}
