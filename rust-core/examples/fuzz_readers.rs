//! The readers' fuzz run (issue 14 §3): `cargo run --release --example fuzz_readers -- [--inputs
//! N] [--seed S] [--target asf|amc|bvh|path|scene]…` feeds N seeded, structure-aware mutations of real
//! files (`fuzz/harness.rs`) to each reader and checks every answer; it also measures each
//! input's time and the memory it allocates at its peak (a counting allocator), so a hang or an
//! amplification is a finding as a panic is. Findings are written to `target/fuzz-findings/`
//! and the run exits non-zero. `scripts/fuzz.sh` runs it; its numbers go into the README.

#[path = "../fuzz/harness.rs"]
mod harness;

use harness::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::time::Instant;

/// The system allocator, counting the bytes held now and their peak since the last reset.
struct Counting;
static NOW: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            let now = NOW.fetch_add(l.size(), Relaxed) + l.size();
            PEAK.fetch_max(now, Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        NOW.fetch_sub(l.size(), Relaxed);
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// An input that takes longer than this, or allocates more at its peak than this (plus 64 times
/// its own size), is a finding.
const SLOW_S: f64 = 1.0;
const MEMORY_BYTES: usize = 64 << 20;

fn main() {
    let mut inputs: u64 = 1_000_000;
    let mut seed: u64 = 1;
    let mut targets = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || {
            args.next()
                .unwrap_or_else(|| usage(&format!("{a} needs a value")))
        };
        match a.as_str() {
            "--inputs" => inputs = value().parse().unwrap_or_else(|_| usage("--inputs N")),
            "--seed" => seed = value().parse().unwrap_or_else(|_| usage("--seed S")),
            "--target" => {
                let t = value();
                targets
                    .push(Target::parse(&t).unwrap_or_else(|| usage(&format!("no target '{t}'"))));
            }
            _ => usage(&format!("unknown argument '{a}'")),
        }
    }
    if targets.is_empty() {
        targets = Target::ALL.to_vec();
    }
    std::panic::set_hook(Box::new(|_| {}));
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let seeds = Seeds::load(root);
    let out = root.join("../target/fuzz-findings");
    let mut failed = false;
    println!("target  inputs     seconds  inputs/s  slowest (ms)  peak memory  findings");
    for target in targets {
        let start = Instant::now();
        let (mut findings, mut slowest, mut peak) = (0usize, 0.0f64, 0usize);
        for i in 0..inputs {
            let (text, skeleton) = input(&mut rng(seed, target, i), &seeds, target);
            let base = NOW.load(Relaxed);
            PEAK.store(base, Relaxed);
            let t = Instant::now();
            let result = run_caught(&seeds, target, &text, skeleton);
            let took = t.elapsed().as_secs_f64();
            let used = PEAK.load(Relaxed).saturating_sub(base);
            slowest = slowest.max(took);
            peak = peak.max(used);
            let why = match result {
                Err(why) => Some(why),
                Ok(()) if took > SLOW_S => Some(format!("took {took:.2} s")),
                Ok(()) if used > MEMORY_BYTES + 64 * text.len() => Some(format!(
                    "allocated {} at its peak",
                    walkreach::limits::bytes(used)
                )),
                Ok(()) => None,
            };
            if let Some(why) = why {
                findings += 1;
                if findings <= 20 {
                    let _ = std::fs::create_dir_all(&out);
                    let name = format!("{}-{seed}-{i}.{}", target.name(), target.name());
                    let _ = std::fs::write(out.join(&name), &text);
                    eprintln!("{}: input {i} ({name}): {why}", target.name());
                }
            }
        }
        let secs = start.elapsed().as_secs_f64();
        println!(
            "{:<7} {:<10} {:<8.1} {:<9.0} {:<13.2} {:<12} {}",
            target.name(),
            inputs,
            secs,
            inputs as f64 / secs,
            slowest * 1000.0,
            walkreach::limits::bytes(peak),
            findings
        );
        failed |= findings > 0;
    }
    if failed {
        eprintln!("findings written to {}", out.display());
        std::process::exit(1);
    }
}

fn usage(why: &str) -> ! {
    eprintln!("fuzz_readers: {why}\nusage: fuzz_readers [--inputs N] [--seed S] [--target asf|amc|bvh|path|scene]…");
    std::process::exit(2);
}
