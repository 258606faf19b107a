//! ISO/TS 18571 parity: the Rust rating matches the open reference implementation (objective-rating-metrics) on 35 varied signal pairs.
//!
//! The fixture comes from `scripts/make_iso18571_fixtures.py` (its docstring says how to rerun
//! it): inputs rounded to 6 significant digits, scores computed by the package from the rounded
//! inputs. The port follows the package step by step (same shift search order and tie rule,
//! same DTW band, step pattern and tie-breaking, same derivative and smoothing), so the scores
//! agree to rounding (worst ~1e-15). Only the order of floating-point sums differs (numpy sums
//! pairwise and through BLAS). That matters only where two candidate shifts have the same
//! correlation up to rounding, e.g. a reference that is constant to ~1e-15 over the cropped
//! overlap, whose correlations are pure rounding noise: then either implementation's choice of
//! shift is arbitrary. Real signals (and the fixture's) have no such ties.

use neckgym::rating::iso18571::{rate, IsoScores};
use serde::Deserialize;

/// Largest accepted difference of any score from the package's. The port agrees to rounding
/// (measured worst 1.3e-15, EM of "gaussian offset +10%"): 1e-9 leaves room for the order of
/// sums alone, not for a step of the method done differently.
const TOL: f64 = 1e-9;

/// Pairs the fixture holds: every one of them is rated, none may go missing.
const PAIRS: usize = 35;

#[derive(Deserialize)]
struct Fixture {
    package: String,
    step_s: f64,
    pairs: Vec<Pair>,
}

#[derive(Deserialize)]
struct Pair {
    name: String,
    expected: Expected,
    reference: Vec<f64>,
    model: Vec<f64>,
}

#[derive(Deserialize)]
#[allow(non_snake_case)]
struct Expected {
    R: f64,
    Z: f64,
    EP: f64,
    EM: f64,
    ES: f64,
}

/// The scores in the order R, Z, EP, EM, ES.
fn ours(s: &IsoScores) -> [f64; 5] {
    [s.r, s.z, s.ep, s.em, s.es]
}

#[test]
fn rust_rating_matches_the_reference_implementation() {
    let fixture: Fixture =
        serde_json::from_str(include_str!("../fixtures/iso18571_parity.json")).expect("fixture");
    assert_eq!(fixture.pairs.len(), PAIRS, "pairs in the fixture");
    let labels = ["R", "Z", "EP", "EM", "ES"];
    let mut worst = [(0.0_f64, ""); 5];
    for pair in &fixture.pairs {
        let scores = rate(&pair.reference, &pair.model, fixture.step_s)
            .unwrap_or_else(|e| panic!("{}: {e}", pair.name));
        let e = &pair.expected;
        let expected = [e.R, e.Z, e.EP, e.EM, e.ES];
        for (k, (got, want)) in ours(&scores).into_iter().zip(expected).enumerate() {
            let diff = (got - want).abs();
            let (name, label, package) = (&pair.name, labels[k], &fixture.package);
            assert!(
                diff <= TOL,
                "{name}: {label} = {got}, {package} says {want}"
            );
            if diff >= worst[k].0 {
                worst[k] = (diff, &pair.name);
            }
        }
    }
    println!(
        "worst differences from {} over {} pairs:",
        fixture.package,
        fixture.pairs.len()
    );
    for (label, (diff, name)) in labels.iter().zip(worst) {
        println!("  {label:>2}: {diff:.3e}  ({name})");
    }
}
