//! The distance pass run elsewhere (issue 12 §5: the page's workers share it): batches run by
//! passes made again from the bytes another worker receives, fed back in any order, give the
//! analysis of one worker alone, to the bit; bad or missing results are refused in words.

use walkreach::graph::{analyse, BatchResult, DistancePass, GraphParams, Prepared, Silent};

/// Two and a half minutes of the synthesizer's walking (many clips, so pairs of clips and clips
/// against themselves both occur; about ten batches).
fn library() -> (walkreach::Skeleton, Vec<walkreach::Motion>) {
    let lib = walkreach::synth::long_library(150.0, 7);
    let ms = lib.clips.into_iter().map(|c| c.motion).collect();
    (lib.skeleton, ms)
}

/// Every minimum (bit for bit), the overview image (bit for bit) and the graph's census agree.
fn same_analysis(a: &walkreach::graph::Analysis, b: &walkreach::graph::Analysis) {
    assert_eq!(a.minima.len(), b.minima.len());
    for (x, y) in a.minima.iter().zip(&b.minima) {
        assert_eq!((x.from, x.i, x.to, x.j), (y.from, y.i, y.to, y.j));
        assert_eq!(x.rms.to_bits(), y.rms.to_bits());
        assert_eq!(x.transform.theta.to_bits(), y.transform.theta.to_bits());
        assert_eq!(x.transform.x0.to_bits(), y.transform.x0.to_bits());
        assert_eq!(x.transform.z0.to_bits(), y.transform.z0.to_bits());
    }
    assert_eq!(a.overview.size, b.overview.size);
    let bits = |v: &[f32]| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.overview.cells), bits(&b.overview.cells));
    let (ga, gb) = (
        a.graph(5.0, &mut Silent).unwrap(),
        b.graph(5.0, &mut Silent).unwrap(),
    );
    assert_eq!(ga.stats, gb.stats);
}

#[test]
fn batches_run_elsewhere_in_any_order_give_the_same_analysis() {
    let (s, ms) = library();
    let clips: Vec<_> = ms.iter().map(|m| (&s, m)).collect();
    for p in [
        GraphParams::default(),
        GraphParams {
            window: 6,
            min_jump_s: 0.2,
            ..GraphParams::default()
        },
    ] {
        let alone = analyse(&clips, &p, &mut Silent).unwrap();
        let prepared = Prepared::new(&clips, &p, &mut Silent).unwrap();
        let n = prepared.pass().batches();
        assert!(n >= 3, "two and a half minutes make several batches ({n})");
        // Two "workers" made from the bytes, taking alternate batches; results fed in reverse.
        let bytes = prepared.pass_bytes().unwrap();
        let workers = [
            DistancePass::from_bytes(&bytes).unwrap(),
            DistancePass::from_bytes(&bytes).unwrap(),
        ];
        let mut results: Vec<BatchResult> = (0..n)
            .map(|b| {
                let r = workers[b % 2].run_batch(b, &mut Silent);
                // Each result crosses as bytes too.
                BatchResult::from_bytes(&r.to_bytes().unwrap()).unwrap()
            })
            .collect();
        results.reverse();
        assert_eq!(results[0].batch(), n - 1);
        let split = prepared.finish(results, 0.0, &mut Silent).unwrap();
        same_analysis(&alone, &split);
    }
}

#[test]
fn missing_repeated_or_foreign_batches_are_refused() {
    let (s, ms) = library();
    let clips: Vec<_> = ms.iter().map(|m| (&s, m)).collect();
    let p = GraphParams::default();
    let run = |skip: Option<usize>, twice: Option<usize>| {
        let prepared = Prepared::new(&clips, &p, &mut Silent).unwrap();
        let n = prepared.pass().batches();
        let mut results: Vec<BatchResult> = (0..n)
            .filter(|&b| Some(b) != skip)
            .map(|b| prepared.pass().run_batch(b, &mut Silent))
            .collect();
        if let Some(b) = twice {
            results.push(prepared.pass().run_batch(b, &mut Silent));
        }
        prepared
            .finish(results, 0.0, &mut Silent)
            .err()
            .map(|e| e.to_string())
    };
    assert_eq!(run(None, None), None);
    let missing = run(Some(1), None).expect("a missing batch is refused");
    assert!(missing.contains("batch 1 has no result"), "{missing}");
    let twice = run(None, Some(2)).expect("a batch given twice is refused");
    assert!(
        twice.contains("batch 2") && twice.contains("twice"),
        "{twice}"
    );
    // Bytes that are not a pass or a result.
    let garbage = [0xffu8; 7];
    let e = DistancePass::from_bytes(&garbage)
        .err()
        .expect("garbage refused");
    assert!(
        e.to_string().contains("distance pass could not be read"),
        "{e}"
    );
    let e = BatchResult::from_bytes(&garbage)
        .err()
        .expect("garbage refused");
    assert!(
        e.to_string().contains("distance batch could not be read"),
        "{e}"
    );
}

/// A batch result that decodes but does not fit the pass (bytes from another worker, changed
/// on the way: found by scripts/fuzz-wasm.mjs) is refused in words, not merged into a panic.
#[test]
fn a_batch_result_that_does_not_fit_the_pass_is_refused() {
    let (s, ms) = library();
    let clips: Vec<_> = ms.iter().map(|m| (&s, m)).collect();
    let p = GraphParams::default();
    let prepared = Prepared::new(&clips, &p, &mut Silent).unwrap();
    let n = prepared.pass().batches();
    // Batch 0 with no minima and one block of cells of no columns, then with a block whose
    // first row lies far past the overview (postcard: varints, f32 little-endian).
    let no_columns = [
        0u8, 0, 1, 0, 0, 0, 1, 0, 0, 0x80, 0x3f, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    ];
    let far_row = [
        0u8, 0, 1, 0x80, 0xd1, 0xe9, 0x55, 0, 1, 1, 0, 0, 0x80, 0x3f, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
        0, 0, 0, 0, 0, 0,
    ];
    for (what, bytes) in [
        ("no columns", &no_columns[..]),
        ("a row far past", &far_row[..]),
    ] {
        let Ok(bad) = BatchResult::from_bytes(bytes) else {
            panic!("{what}: the bytes should decode as a batch result");
        };
        assert_eq!(bad.batch(), 0, "{what}");
        let prepared = Prepared::new(&clips, &p, &mut Silent).unwrap();
        let mut results = vec![bad];
        results.extend((1..n).map(|b| prepared.pass().run_batch(b, &mut Silent)));
        let e = prepared
            .finish(results, 0.0, &mut Silent)
            .err()
            .unwrap_or_else(|| panic!("{what}: refused"))
            .to_string();
        assert!(e.contains("does not fit"), "{what}: {e}");
    }
    drop(prepared);
}
