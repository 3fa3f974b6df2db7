//! Hostile input: whatever bytes arrive, the readers answer with a value (a skeleton, a
//! motion or an error naming a line inside the file), never a panic or a hang.

mod common;
use common::*;
use proptest::prelude::*;
use walkreach::{parse_amc, parse_asf};

fn junk() -> impl Strategy<Value = String> {
    prop_oneof![
        "[ -~]{0,20}",
        Just("nan".to_string()),
        Just("1e999".to_string()),
        Just("(".to_string()),
        Just("begin".to_string()),
        Just("end".to_string()),
        Just(":bonedata".to_string()),
        Just("limits (1 2) (3".to_string()),
        Just("999999999999999999999".to_string()),
        Just("root 1 2 3".to_string()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]
    #[test]
    fn mutated_asf_never_panics(ops in proptest::collection::vec((any::<u8>(), any::<usize>(), junk()), 1..6)) {
        let text = mutate(TINY_ASF, &ops);
        if let Err(e) = parse_asf("m.asf", &text) {
            prop_assert!(e.line >= 1 && e.line <= text.lines().count().max(1), "{e}");
        }
    }

    #[test]
    fn mutated_amc_never_panics(ops in proptest::collection::vec((any::<u8>(), any::<usize>(), junk()), 1..6)) {
        let s = parse_asf("tiny.asf", TINY_ASF).unwrap();
        let text = mutate(TINY_AMC, &ops);
        match parse_amc("m.amc", &text, &s, 120.0) {
            Ok(m) => prop_assert!(m.values.iter().all(|v| v.is_finite())),
            Err(e) => prop_assert!(e.line >= 1 && e.line <= text.lines().count().max(1), "{e}"),
        }
    }

    #[test]
    fn arbitrary_text_never_panics(text in "[ -~\n\r\t]{0,400}") {
        let _ = parse_asf("a.asf", &text);
        let s = parse_asf("tiny.asf", TINY_ASF).unwrap();
        let _ = parse_amc("a.amc", &text, &s, 120.0);
    }
}

#[test]
fn a_huge_frame_number_does_not_allocate_or_hang() {
    let s = parse_asf("tiny.asf", TINY_ASF).unwrap();
    let text = TINY_AMC.replace("\n2\n", "\n99999999999\n");
    assert!(parse_amc("h.amc", &text, &s, 120.0).is_err());
}
