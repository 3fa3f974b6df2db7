//! The fuzz harness in every `cargo test` (issue 14 §3): a bounded run of the same seeded,
//! structure-aware mutations of real files that `scripts/fuzz.sh` runs a million times a
//! reader, so that a regression in any reader fails CI. See `fuzz/harness.rs`.

#[path = "../fuzz/harness.rs"]
mod harness;
use harness::*;

/// Inputs a reader in a test run: a few seconds in all in a debug build.
const INPUTS: u64 = 4000;

fn fuzz(target: Target) {
    let seeds = Seeds::load(std::path::Path::new(env!("CARGO_MANIFEST_DIR")));
    let mut findings = Vec::new();
    for i in 0..INPUTS {
        let (text, skeleton) = input(&mut rng(1, target, i), &seeds, target);
        if let Err(why) = run_caught(&seeds, target, &text, skeleton) {
            findings.push(format!("input {i}: {why}"));
        }
    }
    assert!(
        findings.is_empty(),
        "{} of {INPUTS} {} inputs failed; the first: {}",
        findings.len(),
        target.name(),
        findings[..findings.len().min(5)].join("\n")
    );
}

#[test]
fn mutated_asf_files_are_read_or_refused_in_words() {
    fuzz(Target::Asf);
}

#[test]
fn mutated_amc_files_are_read_or_refused_in_words() {
    fuzz(Target::Amc);
}

#[test]
fn mutated_bvh_files_are_read_or_refused_in_words() {
    fuzz(Target::Bvh);
}

#[test]
fn mutated_path_files_are_read_or_refused_in_words() {
    fuzz(Target::Path);
}

#[test]
fn mutated_scene_files_are_read_or_refused_in_words() {
    fuzz(Target::Scene);
}
