//! The distance pass works in strips and never holds the N × N matrix (issue 12 §5): the
//! heap's peak during the analysis of N frames stays far below what N² distances take.
//! One test in this file: the counting allocator sees every thread of the process.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use walkreach::graph::{self, GraphParams, Silent};

struct Counting;

static NOW: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let now = NOW.fetch_add(bytes, Relaxed) + bytes;
    PEAK.fetch_max(now, Relaxed);
}

// SAFETY: every call goes straight to the system allocator; only the counters are added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        NOW.fetch_sub(layout.size(), Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn the_distance_pass_never_holds_the_whole_matrix() {
    // Five minutes at 30 fps: 9,000 frames, 81 million entries of D (324 MB as f32).
    let lib = walkreach::synth::long_library(300.0, 2);
    let clips: Vec<_> = lib
        .clips
        .iter()
        .map(|c| (&lib.skeleton, &c.motion))
        .collect();
    let before = NOW.load(Relaxed);
    PEAK.store(before, Relaxed);
    let an = graph::analyse(&clips, &GraphParams::default(), &mut Silent).unwrap();
    let peak = PEAK.load(Relaxed) - before;
    let n = an.frames();
    assert!(n > 8_900, "{n} frames");
    let matrix = n * n * std::mem::size_of::<f32>();
    let minima = an.minima.capacity() * std::mem::size_of::<graph::Candidate>();
    eprintln!(
        "{n} frames: peak heap {:.1} MB during the analysis (its {} minima take {:.1} MB); \
         the whole matrix would take {:.0} MB",
        peak as f64 / 1e6,
        an.minima.len(),
        minima as f64 / 1e6,
        matrix as f64 / 1e6
    );
    // Clouds, poses, strips in flight and the minima found: well under N² entries.
    assert!(
        peak < matrix / 2,
        "peak {peak} B is over half of the {matrix} B the matrix takes"
    );
    // Beyond its output (the minima, whose vector may hold twice its final size while it
    // grows), the analysis needs O(N): clouds and poses, a few kilobytes a frame, and the
    // strips in flight, a few megabytes whatever N.
    let output = 2 * minima;
    assert!(
        peak.saturating_sub(output) < n * 8_192,
        "peak {peak} B less the minima's {output} B is over 8 KiB a frame"
    );
}
