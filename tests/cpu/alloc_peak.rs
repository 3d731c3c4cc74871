//! A counting global allocator for this test binary, so that the hostile-input tests can assert
//! that a refusal allocated nothing large first (what a timing would only suggest, and would
//! measure the machine's load as well). Counts are per thread, since tests run in parallel
//! and the loader does not spawn threads.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static LIVE: Cell<usize> = const { Cell::new(0) };
    static PEAK: Cell<usize> = const { Cell::new(0) };
}

fn add(n: usize) {
    // `try_with`: the counters may be gone while the thread is being torn down.
    let _ = LIVE.try_with(|l| {
        let v = l.get().saturating_add(n);
        l.set(v);
        let _ = PEAK.try_with(|p| p.set(p.get().max(v)));
    });
}

fn sub(n: usize) {
    // A block freed on another thread than the one that allocated it saturates at 0.
    let _ = LIVE.try_with(|l| l.set(l.get().saturating_sub(n)));
}

pub struct Counting;

// SAFETY: every method forwards to `System` with the caller's pointer and layout unchanged,
// so `System`'s guarantees are this allocator's; the bookkeeping only touches thread-local
// `Cell`s with const initialisers, which neither allocate nor unwind.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc`, passed on.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            add(layout.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc_zeroed`, passed on.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            add(layout.size());
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract for `dealloc`, passed on.
        unsafe { System.dealloc(ptr, layout) };
        sub(layout.size());
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: the caller's contract for `realloc`, passed on.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            sub(layout.size());
            add(new_size);
        }
        p
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// Runs `f` and returns its result with the most bytes this thread held during it above what
/// it held before.
pub fn peak_during<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let start = LIVE.with(Cell::get);
    PEAK.with(|p| p.set(start));
    let r = f();
    (r, PEAK.with(Cell::get).saturating_sub(start))
}

#[test]
fn the_counter_sees_a_large_allocation_and_not_a_small_one() {
    let (v, peak) = peak_during(|| vec![0u8; 8 << 20]);
    assert!(peak >= 8 << 20, "{peak}");
    drop(v);
    let ((), peak) = peak_during(|| {
        std::hint::black_box(vec![0u8; 100]);
    });
    assert!(peak < 4096, "{peak}");
}
