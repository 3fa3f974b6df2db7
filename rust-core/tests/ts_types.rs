//! The page's TypeScript types for what crosses the wasm boundary are generated from the core's
//! structs (issue 12 §6), so they cannot drift: these tests fail when a file under
//! web/src/core/generated/ is not what ts-rs makes of them. `WALKREACH_WRITE_TS=1` rewrites
//! the files.

fn check(file: &str, want: String) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../web/src/core/generated")
        .join(file);
    if std::env::var_os("WALKREACH_WRITE_TS").is_some() {
        std::fs::write(&path, &want).unwrap();
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == want,
        "{} is not what the core's report structs give: run WALKREACH_WRITE_TS=1 cargo test -p walkreach --test ts_types",
        path.display()
    );
}

#[test]
fn the_pages_graph_types_are_generated_from_the_core() {
    check("graph.ts", walkreach::graph::report::typescript());
}

#[test]
fn the_pages_plan_and_reach_types_are_generated_from_the_core() {
    check("plan.ts", walkreach::reach::report::typescript());
}

#[test]
fn the_pages_library_types_are_generated_from_the_core() {
    check("library.ts", walkreach::info::typescript());
}

#[test]
fn the_ik_bench_types_are_generated_from_the_core() {
    check("ik.ts", walkreach::ik::report::typescript());
}

#[test]
fn the_pages_limits_are_the_cores() {
    check("limits.ts", walkreach::limits::typescript());
}
