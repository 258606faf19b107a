//! Fuzzing every text loader with proptest: mutations of valid inputs (byte flips, deletions,
//! insertions, truncation, duplicated and removed lines, numbers replaced by NaN, infinities,
//! huge and zero values, wrong types, renamed keys) and random strings. Each loader must never
//! panic, and every refusal must name its field, key or row.
//!
//! Cases per loader: `NECKGYM_FUZZ_CASES` (default 1000, a few seconds; 100000 is the long run).
//! `cargo test --release --test integration -- fuzz:: --nocapture` shows the counts; with
//! `NECKGYM_FUZZ_SHOW=1` every refusal too. A failing input is saved in proptest-regressions/
//! (ignored by git) and tried first on the next run.

use neckgym::controller::{self, CONTROLLERS};
use neckgym::env::config::EnvConfig;
use neckgym::env::{EnvSetup, ResetOptions};
use neckgym::model::{Model, ModelError, ModelFile, DEFAULT_MODEL_JSON};
use neckgym::scenario::Scenario;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, TestCaseError, TestRunner};
use serde_json::{json, Value};
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;
use std::time::Instant;

mod loaders;

const DEFAULT_CASES: u32 = 1000;

fn cases() -> u32 {
    match std::env::var("NECKGYM_FUZZ_CASES") {
        Err(_) => DEFAULT_CASES,
        Ok(v) => {
            v.trim().parse().ok().filter(|&n| n > 0).unwrap_or_else(|| {
                panic!("NECKGYM_FUZZ_CASES must be a whole number ≥ 1, got {v:?}")
            })
        }
    }
}

/// What one loader made of one input.
enum Verdict {
    Accepted,
    /// With the refusal's message.
    Refused(String),
}

/// Run `check` on `cases()` inputs of `strategy`; a panic or an `Err` (a nameless refusal or a
/// broken acceptance) fails the property with the shrunk input.
fn fuzz<S: Strategy>(
    loader: &str,
    persistence: &'static str,
    strategy: S,
    check: impl Fn(&S::Value) -> Result<Verdict, String>,
) where
    S::Value: std::fmt::Debug,
{
    let config = Config {
        cases: cases(),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(persistence))),
        max_shrink_iters: 2000,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let (tried, accepted, refused, panicked) = (
        Cell::new(0u64),
        Cell::new(0u64),
        Cell::new(0u64),
        Cell::new(0u64),
    );
    let start = Instant::now();
    let result = runner.run(&strategy, |input| {
        tried.set(tried.get() + 1);
        match catch_unwind(AssertUnwindSafe(|| check(&input))) {
            Ok(Ok(Verdict::Accepted)) => accepted.set(accepted.get() + 1),
            Ok(Ok(Verdict::Refused(why))) => {
                if std::env::var_os("NECKGYM_FUZZ_SHOW").is_some() {
                    eprintln!("refused: {}", excerpt(&why, 200));
                }
                refused.set(refused.get() + 1)
            }
            Ok(Err(why)) => return Err(TestCaseError::fail(why)),
            Err(_) => {
                panicked.set(panicked.get() + 1);
                return Err(TestCaseError::fail("the loader panicked"));
            }
        }
        Ok(())
    });
    println!(
        "fuzz {loader}: {} tried, {} accepted, {} refused, {} panicked, {:.1} s",
        tried.get(),
        accepted.get(),
        refused.get(),
        panicked.get(),
        start.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("fuzz {loader}: {e}");
    }
}

// ---- mutations -------------------------------------------------------------------------

/// Replacements for a number or a string token: non-numbers, extremes, zeros, wrong types.
const LITERALS: [&str; 30] = [
    "NaN",
    "nan",
    "inf",
    "-inf",
    "Infinity",
    "-Infinity",
    "1e308",
    "-1e308",
    "1e309",
    "0",
    "-0",
    "0.0",
    "-0.0",
    "18446744073709551616",
    "-9223372036854775809",
    "99999999999999999999999",
    "4.9e-324",
    "1e-320",
    "\"\"",
    "\"x\"",
    "null",
    "true",
    "[]",
    "{}",
    "[1,2]",
    "",
    " ",
    "1",
    "-1",
    "0.5",
];

#[derive(Debug, Clone)]
enum Mutation {
    FlipBit { pos: usize, bit: u8 },
    Delete { pos: usize, len: usize },
    Insert { pos: usize, text: String },
    Truncate { pos: usize },
    DuplicateLine { line: usize },
    RemoveLine { line: usize },
    SwapLines { a: usize, b: usize },
    ReplaceNumber { nth: usize, literal: usize },
    ReplaceString { nth: usize, literal: usize },
    RenameKey { nth: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let small_text = prop_oneof![
        proptest::sample::select(&LITERALS[..]).prop_map(String::from),
        proptest::sample::select(
            &[",", ":", "\"", "{", "}", "[", "]", "\n", "=", "#", "\u{feff}", "é"][..]
        )
        .prop_map(String::from),
        proptest::collection::vec(any::<char>(), 1..8).prop_map(|c| c.into_iter().collect()),
    ];
    prop_oneof![
        2 => (any::<usize>(), 0u8..8).prop_map(|(pos, bit)| Mutation::FlipBit { pos, bit }),
        1 => (any::<usize>(), 1usize..64).prop_map(|(pos, len)| Mutation::Delete { pos, len }),
        2 => (any::<usize>(), small_text).prop_map(|(pos, text)| Mutation::Insert { pos, text }),
        1 => any::<usize>().prop_map(|pos| Mutation::Truncate { pos }),
        1 => any::<usize>().prop_map(|line| Mutation::DuplicateLine { line }),
        1 => any::<usize>().prop_map(|line| Mutation::RemoveLine { line }),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines { a, b }),
        3 => (any::<usize>(), any::<usize>()).prop_map(|(nth, literal)| Mutation::ReplaceNumber { nth, literal }),
        2 => (any::<usize>(), any::<usize>()).prop_map(|(nth, literal)| Mutation::ReplaceString { nth, literal }),
        1 => any::<usize>().prop_map(|nth| Mutation::RenameKey { nth }),
    ]
}

/// Byte spans of the number tokens of `text` (an optional sign, then a digit, then number characters).
fn number_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let sign = text[i] == b'-' || text[i] == b'+';
        let digit_at = i + sign as usize;
        let prev_ok = i == 0 || !(text[i - 1].is_ascii_alphanumeric() || text[i - 1] == b'_');
        if prev_ok && digit_at < text.len() && text[digit_at].is_ascii_digit() {
            let mut j = digit_at;
            while j < text.len()
                && matches!(text[j], b'0'..=b'9' | b'.' | b'e' | b'E' | b'+' | b'-')
            {
                j += 1;
            }
            spans.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    spans
}

/// Byte spans of the `"…"` tokens of `text`, quotes included, and whether a `:` follows (a key).
fn string_spans(text: &[u8]) -> Vec<(usize, usize, bool)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        if text[i] == b'"' {
            let mut j = i + 1;
            while j < text.len() && text[j] != b'"' {
                j += if text[j] == b'\\' { 2 } else { 1 };
            }
            let end = (j + 1).min(text.len());
            let key = text[end..].iter().find(|c| !c.is_ascii_whitespace()) == Some(&b':');
            spans.push((i, end, key));
            i = end;
        } else {
            i += 1;
        }
    }
    spans
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut b = text.as_bytes().to_vec();
    for m in mutations {
        let at = |pos: usize, len: usize| if len == 0 { 0 } else { pos % (len + 1) };
        match m {
            Mutation::FlipBit { pos, bit } if !b.is_empty() => {
                let i = pos % b.len();
                b[i] ^= 1 << bit;
            }
            Mutation::Delete { pos, len } => {
                let i = at(*pos, b.len());
                let j = (i + len).min(b.len());
                b.drain(i..j);
            }
            Mutation::Insert { pos, text } => {
                let i = at(*pos, b.len());
                b.splice(i..i, text.bytes());
            }
            Mutation::Truncate { pos } => b.truncate(at(*pos, b.len())),
            Mutation::DuplicateLine { line } | Mutation::RemoveLine { line } => {
                let mut lines: Vec<Vec<u8>> =
                    b.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
                let i = line % lines.len();
                if matches!(m, Mutation::DuplicateLine { .. }) {
                    lines.insert(i, lines[i].clone());
                } else {
                    lines.remove(i);
                }
                b = lines.join(&b'\n');
            }
            Mutation::SwapLines { a, b: other } => {
                let mut lines: Vec<Vec<u8>> =
                    b.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
                let n = lines.len();
                lines.swap(a % n, other % n);
                b = lines.join(&b'\n');
            }
            Mutation::ReplaceNumber { nth, literal } => {
                let spans = number_spans(&b);
                if !spans.is_empty() {
                    let (i, j) = spans[nth % spans.len()];
                    b.splice(i..j, LITERALS[literal % LITERALS.len()].bytes());
                }
            }
            Mutation::ReplaceString { nth, literal } => {
                let spans: Vec<_> = string_spans(&b).into_iter().filter(|s| !s.2).collect();
                if !spans.is_empty() {
                    let (i, j, _) = spans[nth % spans.len()];
                    b.splice(i..j, LITERALS[literal % LITERALS.len()].bytes());
                }
            }
            Mutation::RenameKey { nth } => {
                let spans: Vec<_> = string_spans(&b).into_iter().filter(|s| s.2).collect();
                if !spans.is_empty() {
                    let (_, j, _) = spans[nth % spans.len()];
                    b.splice(j - 1..j - 1, b"_x".iter().copied());
                }
            }
            Mutation::FlipBit { .. } => {}
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// Structural edits of a JSON document, before the text mutations: a value replaced, a key
/// removed or renamed, an array element removed or duplicated, a number scaled.
#[derive(Debug, Clone)]
struct JsonEdit {
    node: usize,
    op: u8,
    pick: usize,
}

fn json_edit() -> impl Strategy<Value = JsonEdit> {
    (any::<usize>(), 0u8..10, any::<usize>()).prop_map(|(node, op, pick)| JsonEdit {
        node,
        op,
        pick,
    })
}

fn weird_values() -> Vec<Value> {
    vec![
        json!(f64::MAX),
        json!(-f64::MAX),
        json!(0),
        json!(-0.0),
        json!(u64::MAX),
        json!(i64::MIN),
        json!(1e-310),
        json!(1e15),
        json!(-1),
        json!(0.5),
        json!(""),
        json!("x"),
        json!([]),
        json!({}),
        Value::Null,
        json!(true),
        json!([1.0]),
        json!({"x": 1}),
    ]
}

/// JSON pointers of every node of `v`, root first.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                pointers(
                    x,
                    format!("{at}/{}", k.replace('~', "~0").replace('/', "~1")),
                    out,
                );
            }
        }
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                pointers(x, format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// Factors a number is scaled by: sign flips, zero, tiny and huge.
const FACTORS: [f64; 8] = [-1.0, 0.0, 1e-9, 1e-3, 0.5, 2.0, 1e3, 1e300];

fn edit_json(doc: &mut Value, edit: &JsonEdit) {
    let mut all = Vec::new();
    pointers(doc, String::new(), &mut all);
    if edit.op >= 6 {
        // a number scaled, its type kept: reaches the range checks past serde
        let numbers: Vec<&String> = all
            .iter()
            .filter(|p| doc.pointer(p).is_some_and(Value::is_number))
            .collect();
        if numbers.is_empty() {
            return;
        }
        let p = numbers[edit.node % numbers.len()].clone();
        let node = doc.pointer_mut(&p).expect("a number");
        let x = node.as_f64().expect("a number") * FACTORS[edit.pick % FACTORS.len()];
        *node = json!(x);
        return;
    }
    let Some(node) = doc.pointer_mut(&all[edit.node % all.len()]) else {
        return;
    };
    let weird = weird_values();
    match (edit.op, node) {
        (2, Value::Object(map)) if !map.is_empty() => {
            let k = map
                .keys()
                .nth(edit.pick % map.len())
                .cloned()
                .expect("a key");
            map.remove(&k);
        }
        (3, Value::Object(map)) if !map.is_empty() => {
            let k = map
                .keys()
                .nth(edit.pick % map.len())
                .cloned()
                .expect("a key");
            let v = map.remove(&k).expect("the key's value");
            map.insert(format!("{k}_renamed"), v);
        }
        (4, Value::Array(items)) if !items.is_empty() => {
            items.remove(edit.pick % items.len());
        }
        (5, Value::Array(items)) if !items.is_empty() => {
            let x = items[edit.pick % items.len()].clone();
            items.push(x);
        }
        (_, node) => *node = weird[edit.pick % weird.len()].clone(),
    }
}

/// A loader's input: a seed mutated (JSON-structurally, then as text), or a random string.
#[derive(Debug, Clone)]
enum Input {
    Mutated {
        seed: usize,
        json_edits: Vec<JsonEdit>,
        pretty: bool,
        mutations: Vec<Mutation>,
    },
    Random(String),
}

/// Random strings: arbitrary characters, or a soup of the tokens the loaders read.
fn random_text(tokens: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop_oneof![
        proptest::collection::vec(any::<char>(), 0..200).prop_map(|c| c.into_iter().collect()),
        proptest::collection::vec(proptest::sample::select(tokens), 0..60).prop_map(|t| t.concat()),
    ]
}

fn inputs(
    seeds: usize,
    json: bool,
    tokens: &'static [&'static str],
) -> impl Strategy<Value = Input> {
    let edits = if json { 0..4usize } else { 0..1 };
    let mutated = (
        0..seeds,
        proptest::collection::vec(json_edit(), edits),
        any::<bool>(),
        // half the inputs keep the seed's syntax (JSON edits only), to reach the range checks
        prop_oneof![
            Just(Vec::new()),
            proptest::collection::vec(mutation(), 1..5)
        ],
    )
        .prop_map(|(seed, json_edits, pretty, mutations)| Input::Mutated {
            seed,
            json_edits,
            pretty,
            mutations,
        });
    prop_oneof![9 => mutated, 1 => random_text(tokens).prop_map(Input::Random)]
}

fn render(input: &Input, seeds: &[String]) -> String {
    match input {
        Input::Random(s) => s.clone(),
        Input::Mutated {
            seed,
            json_edits,
            pretty,
            mutations,
        } => {
            let mut text = seeds[*seed].clone();
            if !json_edits.is_empty() {
                if let Ok(mut doc) = serde_json::from_str::<Value>(&text) {
                    for e in json_edits {
                        edit_json(&mut doc, e);
                    }
                    text = if *pretty {
                        serde_json::to_string_pretty(&doc)
                    } else {
                        serde_json::to_string(&doc)
                    }
                    .expect("a JSON value serialises");
                }
            }
            apply(&text, mutations)
        }
    }
}

/// `text` cut to `n` characters for a failure message.
fn excerpt(text: &str, n: usize) -> String {
    let cut: String = text.chars().take(n).collect();
    if cut.len() < text.len() {
        format!("{cut}…")
    } else {
        cut
    }
}

// ---- what a good refusal names ---------------------------------------------------------

/// serde's position: `line N column M`.
fn has_position(e: &str) -> bool {
    e.split("line ").skip(1).any(|rest| {
        let digits = rest.chars().take_while(char::is_ascii_digit).count();
        digits > 0 && rest[digits..].starts_with(" column ")
    })
}

/// A JSON refusal after `prefix` names a key: a key path starting with one of `keys`, or a
/// serde field error (`field \`x\``). Where the input is not a JSON object (or not JSON at
/// all), serde's line and column are what there is to name.
fn json_refusal_names_its_key(
    e: &str,
    prefix: &str,
    keys: &[String],
    input: &str,
) -> Result<Verdict, String> {
    let Some(rest) = e.strip_prefix(prefix) else {
        return Err(format!("the refusal does not start with {prefix:?}: {e}"));
    };
    let names_key = keys.iter().any(|k| {
        rest.strip_prefix(k.as_str()).is_some_and(|after| {
            after.starts_with(':') || after.starts_with('.') || after.starts_with('[')
        })
    }) || rest.contains("field `");
    let object = matches!(serde_json::from_str::<Value>(input), Ok(Value::Object(_)));
    if names_key || (!object && has_position(rest)) {
        Ok(Verdict::Refused(e.to_string()))
    } else {
        Err(format!("the refusal names no key: {e}"))
    }
}

fn keys_of(v: &Value) -> Vec<String> {
    v.as_object().expect("an object").keys().cloned().collect()
}

// ---- the properties --------------------------------------------------------------------
