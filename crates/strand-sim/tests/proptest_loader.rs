//! Property tests of the model loader: random byte strings, and the repository's model files
//! mutated at the byte, token and structure level, never panic `Model::from_json_str`; an
//! error has a one-line message, and a mutant that loads has a finite initial state and steps
//! without panicking (finite or a clean error).
//!
//! `PROPTEST_CASES` sets the number of cases (default 256 per property here), `PROPTEST_RNG_SEED`
//! the seed (default: a fixed one, so every run checks the same cases). The cargo-fuzz
//! target `fuzz/fuzz_targets/model_loader.rs` runs the same checks coverage-guided.

use proptest::prelude::*;
use serde_json::Value;
use strand_sim::{step, Model, ModelError, Workspace};

const MODELS: &[&str] = &[
    include_str!("../../../models/human-calibrated.json"),
    include_str!("../../../models/ostrich.json"),
    include_str!("../../../models/fish.json"),
    // A translating knee, a moving node and conditional nodes.
    include_str!("fixtures/knee.json"),
];

/// Values that tend to break validation: zero, negative, tiny, huge, out of range, other types.
const NASTY: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1e-320",
    "1e-9",
    "1e9",
    "1e308",
    "-1e308",
    "1e999",
    "NaN",
    "\"x\"",
    "\"\"",
    "null",
    "true",
    "[]",
    "[0]",
    "[0, 0, 0]",
    "{}",
    "0.5",
    "2",
    "-3.3",
    "18446744073709551616",
    "\"foot\"",
    "\"sliding\"",
    "\"free\"",
];

/// Load `text`; check the error message or, for a model that loads, a few steps.
fn check_load(text: &str) -> Result<(), TestCaseError> {
    match Model::from_json_str(text) {
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(!msg.is_empty());
            prop_assert!(!msg.contains('\n'), "one-line message: {msg}");
            prop_assert!(msg.starts_with("<model>"), "the message names the origin: {msg}");
            if let ModelError::Json { failure, .. } = &e {
                prop_assert!(!failure.message.contains(" at line "), "position twice: {msg}");
            }
        }
        Ok(model) => {
            let mut state = model.initial_state();
            prop_assert!(state.is_finite(), "a loaded model starts non-finite");
            let mut ws = Workspace::new(&model);
            let exc = vec![1.0; model.muscles.len()];
            for _ in 0..3 {
                let before = state.clone();
                match step(&model, &mut state, &mut ws, &exc) {
                    Ok(_) => prop_assert!(state.is_finite()),
                    Err(_) => {
                        prop_assert_eq!(&state, &before);
                        break;
                    }
                }
            }
        }
    }
    Ok(())
}

/// Byte offsets of the starts and ends of number literals in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut in_str = false;
    while i < b.len() {
        let c = b[i];
        if in_str {
            if c == b'\\' {
                i += 1;
            } else if c == b'"' {
                in_str = false;
            }
            i += 1;
            continue;
        }
        if c == b'"' {
            in_str = true;
            i += 1;
        } else if c == b'-' || c.is_ascii_digit() {
            let s = i;
            while i < b.len() && (b[i].is_ascii_digit() || b"+-.eE".contains(&b[i])) {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// A byte-level edit of a text.
#[derive(Debug, Clone)]
enum Edit {
    Delete(prop::sample::Index, usize),
    Insert(prop::sample::Index, Vec<u8>),
    Flip(prop::sample::Index, u8),
    Truncate(prop::sample::Index),
    Duplicate(prop::sample::Index, usize),
    /// Replace a number literal by a nasty value.
    Number(prop::sample::Index, prop::sample::Index),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<prop::sample::Index>(), 1usize..20).prop_map(|(i, n)| Edit::Delete(i, n)),
        (
            any::<prop::sample::Index>(),
            prop::collection::vec(
                prop_oneof![any::<u8>(), Just(b'"'), Just(b','), Just(b'{'), Just(b']')],
                1..6
            )
        )
            .prop_map(|(i, v)| Edit::Insert(i, v)),
        (any::<prop::sample::Index>(), any::<u8>()).prop_map(|(i, b)| Edit::Flip(i, b)),
        any::<prop::sample::Index>().prop_map(Edit::Truncate),
        (any::<prop::sample::Index>(), 1usize..200).prop_map(|(i, n)| Edit::Duplicate(i, n)),
        (any::<prop::sample::Index>(), any::<prop::sample::Index>()).prop_map(|(i, v)| Edit::Number(i, v)),
    ]
}

fn apply(bytes: &mut Vec<u8>, e: &Edit) {
    if bytes.is_empty() {
        return;
    }
    match e {
        Edit::Delete(i, n) => {
            let s = i.index(bytes.len());
            let end = (s + n).min(bytes.len());
            bytes.drain(s..end);
        }
        Edit::Insert(i, v) => {
            let s = i.index(bytes.len() + 1);
            bytes.splice(s..s, v.iter().copied());
        }
        Edit::Flip(i, b) => {
            let s = i.index(bytes.len());
            bytes[s] = *b;
        }
        Edit::Truncate(i) => bytes.truncate(i.index(bytes.len())),
        Edit::Duplicate(i, n) => {
            let s = i.index(bytes.len());
            let end = (s + n).min(bytes.len());
            let copy = bytes[s..end].to_vec();
            bytes.splice(end..end, copy);
        }
        Edit::Number(i, v) => {
            let text = String::from_utf8_lossy(bytes).into_owned();
            let nums = numbers(&text);
            if nums.is_empty() {
                return;
            }
            let (s, end) = nums[i.index(nums.len())];
            let nasty = NASTY[v.index(NASTY.len())];
            bytes.splice(s..end, nasty.bytes());
        }
    }
}

/// Every value position of a JSON document, as a path of keys and indices.
fn paths(v: &Value, here: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    out.push(here.clone());
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                here.push(Value::String(k.clone()));
                paths(x, here, out);
                here.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                here.push(Value::from(i));
                paths(x, here, out);
                here.pop();
            }
        }
        _ => {}
    }
}

fn get<'a>(v: &'a Value, path: &[Value]) -> &'a Value {
    path.iter().fold(v, |cur, seg| match seg {
        Value::String(k) => &cur[k.as_str()],
        Value::Number(i) => &cur[i.as_u64().unwrap() as usize],
        _ => unreachable!(),
    })
}

fn at<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |cur, seg| match seg {
        Value::String(k) => &mut cur[k.as_str()],
        Value::Number(i) => &mut cur[i.as_u64().unwrap() as usize],
        _ => unreachable!(),
    })
}

/// A structural edit: set, remove or duplicate the value at a random position.
#[derive(Debug, Clone)]
enum Tweak {
    Set(prop::sample::Index, prop::sample::Index),
    Remove(prop::sample::Index),
    Scale(prop::sample::Index, f64),
    SwapNames(prop::sample::Index, prop::sample::Index),
}

fn tweak() -> impl Strategy<Value = Tweak> {
    prop_oneof![
        (any::<prop::sample::Index>(), any::<prop::sample::Index>()).prop_map(|(p, v)| Tweak::Set(p, v)),
        any::<prop::sample::Index>().prop_map(Tweak::Remove),
        (
            any::<prop::sample::Index>(),
            prop_oneof![Just(0.0), Just(-1.0), Just(1e6), Just(1e-6), -3.0..3.0f64]
        )
            .prop_map(|(p, f)| Tweak::Scale(p, f)),
        (any::<prop::sample::Index>(), any::<prop::sample::Index>())
            .prop_map(|(a, b)| Tweak::SwapNames(a, b)),
    ]
}

fn apply_tweak(doc: &mut Value, t: &Tweak) {
    let mut all = Vec::new();
    paths(doc, &mut Vec::new(), &mut all);
    match t {
        Tweak::Set(p, v) => {
            let path = &all[p.index(all.len())];
            let nasty: Value = serde_json::from_str(NASTY[v.index(NASTY.len())]).unwrap_or(Value::Null);
            *at(doc, path) = nasty;
        }
        Tweak::Remove(p) => {
            let path = all[p.index(all.len())].clone();
            if let Some((last, parent)) = path.split_last() {
                match (at(doc, parent), last) {
                    (Value::Object(m), Value::String(k)) => {
                        m.remove(k);
                    }
                    (Value::Array(a), Value::Number(i)) => {
                        a.remove(i.as_u64().unwrap() as usize);
                    }
                    _ => {}
                }
            }
        }
        Tweak::Scale(p, f) => {
            let nums: Vec<&Vec<Value>> = all.iter().filter(|p| get(doc, p).is_number()).collect();
            if nums.is_empty() {
                return;
            }
            let path = nums[p.index(nums.len())].clone();
            let x = at(doc, &path);
            let y = x.as_f64().unwrap_or(0.0) * f;
            if let Some(n) = serde_json::Number::from_f64(y) {
                *x = Value::Number(n);
            }
        }
        Tweak::SwapNames(a, b) => {
            let strs: Vec<Vec<Value>> = all.iter().filter(|p| get(doc, p).is_string()).cloned().collect();
            if strs.len() < 2 {
                return;
            }
            let (pa, pb) = (&strs[a.index(strs.len())], &strs[b.index(strs.len())]);
            let va = at(doc, pa).clone();
            let vb = std::mem::replace(at(doc, pb), va);
            *at(doc, pa) = vb;
        }
    }
}

fn cases(default: u32) -> ProptestConfig {
    let n = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default);
    let base = ProptestConfig::default();
    ProptestConfig {
        cases: n,
        max_shrink_iters: 500,
        // The same cases on every run (CI included) unless PROPTEST_RNG_SEED asks for others;
        // the cargo-fuzz targets explore beyond them.
        rng_seed: if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
            base.rng_seed
        } else {
            proptest::test_runner::RngSeed::Fixed(1)
        },
        ..base
    }
}

#[test]
fn the_repository_models_load() {
    for m in MODELS {
        check_load(m).unwrap();
        assert!(Model::from_json_str(m).is_ok());
    }
}

proptest! {
    #![proptest_config(cases(256))]

    #[test]
    fn random_bytes_never_panic_the_loader(bytes in prop::collection::vec(any::<u8>(), 0..512)) {
        check_load(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn random_json_shaped_text_never_panics_the_loader(
        parts in prop::collection::vec(
            prop_oneof![
                Just("{"), Just("}"), Just("["), Just("]"), Just(","), Just(":"), Just("\"name\""),
                Just("\"bodies\""), Just("\"muscles\""), Just("\"mass\""), Just("\"nodes\""), Just("1"),
                Just("-2.5e3"), Just("null"), Just("\"b\""), Just(" "),
            ],
            0..80,
        )
    ) {
        check_load(&parts.concat())?;
    }

    #[test]
    fn mutated_model_bytes_never_panic_the_loader(
        which in 0..MODELS.len(),
        edits in prop::collection::vec(edit(), 1..4),
    ) {
        let mut bytes = MODELS[which].as_bytes().to_vec();
        for e in &edits {
            apply(&mut bytes, e);
        }
        check_load(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn structurally_mutated_models_never_panic_the_loader(
        which in 0..MODELS.len(),
        tweaks in prop::collection::vec(tweak(), 1..4),
    ) {
        let mut doc: Value = serde_json::from_str(MODELS[which]).unwrap();
        for t in &tweaks {
            apply_tweak(&mut doc, t);
        }
        check_load(&doc.to_string())?;
    }
}
