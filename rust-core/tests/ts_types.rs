//! The page's TypeScript types for the graph report are generated from the core's structs
//! (issue 12 §6), so they cannot drift: this test fails when web/src/core/generated/graph.ts
//! is not what ts-rs makes of them. `WALKREACH_WRITE_TS=1` rewrites the file.

#[test]
fn the_pages_graph_types_are_generated_from_the_core() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../web/src/core/generated/graph.ts");
    let want = walkreach::graph::report::typescript();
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
