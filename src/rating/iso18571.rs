//! ISO/TS 18571 objective rating of a signal against a reference: corridor (Z), phase (EP),
//! magnitude (EM) and slope (ES) scores and their weighted overall rating R.
//!
//! A faithful port of the open reference implementation `objective-rating-metrics` 1.3
//! (VSI TU Graz, `ISO18571` with its default parameters), checked against it by
//! `tests/integration/iso18571_parity.rs`. Like that package it rates the samples as given: it neither
//! resamples (the standard assumes 10 kHz; neckgym rates 1 ms samples, so the shift, warping
//! and smoothing windows below count samples, not seconds) nor crops to an interval.

use serde::Serialize;

/// Inner corridor half-width a0, as a fraction of max |reference|.
const A0: f64 = 0.05;
/// Outer corridor half-width b0, as a fraction of max |reference|.
const B0: f64 = 0.5;
/// Progression exponent k_Z of the corridor score between the corridors.
const K_Z: i32 = 2;
/// Largest allowed time shift ε_P, as a fraction of the interval (1 − 0.8).
const EPS_P: f64 = 0.2;
/// Magnitude error ε_M at and above which EM is 0 (exponent k_M = 1).
const EPS_M: f64 = 0.5;
/// Slope error ε_S at and above which ES is 0 (exponent k_S = 1).
const EPS_S: f64 = 2.0;
/// Sakoe–Chiba band of the dynamic time warping, as a fraction of the shifted length.
const DTW_BAND: f64 = 0.1;
/// Weights of Z, EP, EM and ES in the overall rating R.
const WEIGHTS: [f64; 4] = [0.4, 0.2, 0.2, 0.2];
/// Fewest samples rated: the shifted signals keep ≥ 9 samples for the 9-point slope average.
const MIN_SAMPLES: usize = 11;

/// The ISO/TS 18571 scores of one signal, each in [0, 1] (1 = identical to the reference).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IsoScores {
    /// Overall rating R = 0.4 Z + 0.2 EP + 0.2 EM + 0.2 ES.
    #[serde(rename = "R")]
    pub r: f64,
    /// Corridor score.
    #[serde(rename = "Z")]
    pub z: f64,
    /// Phase score.
    #[serde(rename = "EP")]
    pub ep: f64,
    /// Magnitude score.
    #[serde(rename = "EM")]
    pub em: f64,
    /// Slope score.
    #[serde(rename = "ES")]
    pub es: f64,
}

/// Rate `model` against `reference`, both sampled every `step_s` from the same start; equal
/// lengths of at least 11 finite samples are required and the reference must not be all zero.
pub fn rate(reference: &[f64], model: &[f64], step_s: f64) -> Result<IsoScores, String> {
    let n = reference.len();
    if model.len() != n {
        return Err(format!(
            "ISO 18571: reference has {n} samples but model {}",
            model.len()
        ));
    }
    if n < MIN_SAMPLES {
        return Err(format!(
            "ISO 18571: {n} samples, at least {MIN_SAMPLES} needed"
        ));
    }
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(format!("ISO 18571: sample step {step_s} s is not positive"));
    }
    if reference.iter().chain(model).any(|v| !v.is_finite()) {
        return Err("ISO 18571: signals must be finite".into());
    }
    if reference.iter().all(|&v| v == 0.0) {
        return Err("ISO 18571: reference is all zero, the corridors are undefined".into());
    }
    let z = corridor_rating(reference, model);
    let (n_shift, ref_shifted, model_shifted) = best_shift(reference, model);
    let ep = phase_rating(n_shift, n);
    let em = magnitude_rating(ref_shifted, model_shifted);
    let es = slope_rating(ref_shifted, model_shifted, step_s);
    let r = WEIGHTS[0] * z + WEIGHTS[1] * ep + WEIGHTS[2] * em + WEIGHTS[3] * es;
    if !r.is_finite() {
        return Err(format!(
            "ISO 18571: rating undefined (Z {z}, EP {ep}, EM {em}, ES {es}): is the reference constant?"
        ));
    }
    Ok(IsoScores { r, z, ep, em, es })
}

/// Corridor rating Z: the mean over samples of each sample's corridor score.
fn corridor_rating(reference: &[f64], model: &[f64]) -> f64 {
    // 1 inside the inner corridor, 0 outside the outer one, ((b − |δ|)/(b − a))^k_Z between,
    // with half-widths a = a0·max|reference| and b = b0·max|reference|
    let norm = reference.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let (inner, outer) = (A0 * norm, B0 * norm);
    let mut sum = 0.0;
    for (r, m) in reference.iter().zip(model) {
        let d = (r - m).abs();
        sum += if d < inner {
            1.0
        } else if d > outer {
            0.0
        } else {
            ((outer - d) / (outer - inner)).powi(K_Z)
        };
    }
    sum / reference.len() as f64
}

/// Cross-correlation coefficient ρ of the phase rating, as numpy's corrcoef (NaN if constant).
fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    let f = 1.0 / (n - 1.0);
    ((sxy * f) / (sxx * f).sqrt() / (syy * f).sqrt()).clamp(-1.0, 1.0)
}

/// Time shift of the phase rating: (samples, cropped reference, cropped model) maximising ρ.
fn best_shift<'a>(reference: &'a [f64], model: &'a [f64]) -> (usize, &'a [f64], &'a [f64]) {
    // shifts of up to ⌊ε_P·N⌋ samples, both signals cropped to their overlap (no padding);
    // only a strictly greater ρ replaces the best, so ties keep the smallest shift
    let n = reference.len();
    let mut best = (correlation(reference, model), 0, reference, model);
    for k in 1..=(n as f64 * EPS_P).floor() as usize {
        // model moved left (ρ_L first, as the standard prioritises it), then right
        for (r, m) in [
            (&reference[..n - k], &model[k..]),
            (&reference[k..], &model[..n - k]),
        ] {
            let rho = correlation(r, m);
            if rho > best.0 {
                best = (rho, k, r, m);
            }
        }
    }
    (best.1, best.2, best.3)
}

/// Phase rating EP: 1 without shift, 0 at or beyond ε_P·N samples, linear (k_P = 1) between.
fn phase_rating(shift: usize, n: usize) -> f64 {
    let (limit, s) = (n as f64 * EPS_P, shift as f64);
    if shift == 0 {
        1.0
    } else if s >= limit {
        0.0
    } else {
        (limit - s) / limit
    }
}

/// Dynamic time warping path (index in x, index in y) of the magnitude rating, as dtwalign's.
fn dtw_path(x: &[f64], y: &[f64]) -> Vec<(usize, usize)> {
    // least summed squared difference from (0, 0) to (N−1, N−1) by unit steps (i−1, j),
    // (i, j−1), (i−1, j−1), inside the Sakoe–Chiba band |i − j| ≤ ⌈0.1·N⌉ − 1; backtracking
    // takes the first of those three steps with the least cumulative cost
    let n = x.len();
    let band = ((DTW_BAND * n as f64).ceil() as usize).saturating_sub(1);
    let width = 2 * band + 1;
    // cumulative cost, stored by rows of the band: cell (i, j) at i·width + (j + band − i)
    let mut cost = vec![f64::INFINITY; n * width];
    let at = |cost: &[f64], i: isize, j: isize| -> f64 {
        if i < 0 || j < 0 || i.abs_diff(j) > band || j as usize >= n {
            f64::INFINITY
        } else {
            cost[i as usize * width + (j as usize + band - i as usize)]
        }
    };
    for i in 0..n {
        for j in i.saturating_sub(band)..(i + band + 1).min(n) {
            let local = (x[i] - y[j]) * (x[i] - y[j]);
            let (ii, jj) = (i as isize, j as isize);
            let prev = if i == 0 && j == 0 {
                0.0
            } else {
                at(&cost, ii - 1, jj)
                    .min(at(&cost, ii, jj - 1))
                    .min(at(&cost, ii - 1, jj - 1))
            };
            cost[i * width + (j + band - i)] = prev + local;
        }
    }
    let (mut i, mut j) = (n as isize - 1, n as isize - 1);
    let mut path = vec![(i as usize, j as usize)];
    while i > 0 || j > 0 {
        let steps = [(-1, 0), (0, -1), (-1, -1)];
        let mut best = (f64::INFINITY, None);
        for (di, dj) in steps {
            let c = at(&cost, i + di, j + dj);
            if c < best.0 {
                best = (c, Some((di, dj)));
            }
        }
        let Some((di, dj)) = best.1 else { break };
        (i, j) = (i + di, j + dj);
        path.push((i as usize, j as usize));
    }
    path.reverse();
    path
}

/// Magnitude rating EM = 1 − ε/ε_M (≥ 0), ε = Σ|model − ref| / Σ|ref| along the warping path.
fn magnitude_rating(reference: &[f64], model: &[f64]) -> f64 {
    let (mut diff, mut norm) = (0.0, 0.0);
    for (i, j) in dtw_path(model, reference) {
        diff += (model[i] - reference[j]).abs();
        norm += reference[j].abs();
    }
    let error = diff / norm;
    if error == 0.0 {
        1.0
    } else if error > EPS_M {
        0.0
    } else {
        (EPS_M - error) / EPS_M
    }
}

/// Derivative by central differences (one-sided at the ends), as numpy's gradient.
fn derivative(v: &[f64], step_s: f64) -> Vec<f64> {
    let n = v.len();
    let mut d = vec![(v[1] - v[0]) / step_s; n];
    for i in 1..n - 1 {
        d[i] = (v[i + 1] - v[i - 1]) / (2.0 * step_s);
    }
    d[n - 1] = (v[n - 1] - v[n - 2]) / step_s;
    d
}

/// Centred moving average of the slope rating: 9 points, narrowing to 7, 5, 3, 1 at the ends.
fn smooth(d: &[f64]) -> Vec<f64> {
    let n = d.len();
    let mean = |s: &[f64]| 1.0 / s.len() as f64 * s.iter().sum::<f64>();
    let mut out = vec![0.0; n];
    for (k, width) in [1, 3, 5, 7].into_iter().enumerate() {
        out[k] = mean(&d[..width]);
        out[n - 1 - k] = mean(&d[n - width..]);
    }
    for k in 4..n - 4 {
        out[k] = d[k - 4..=k + 4].iter().map(|v| v * (1.0 / 9.0)).sum();
    }
    out
}

/// Slope rating ES = 1 − ε/ε_S (≥ 0), ε = Σ|s_model − s_ref| / Σ|s_ref| of smoothed slopes s.
fn slope_rating(reference: &[f64], model: &[f64], step_s: f64) -> f64 {
    let sr = smooth(&derivative(reference, step_s));
    let sm = smooth(&derivative(model, step_s));
    let diff: f64 = sm.iter().zip(&sr).map(|(m, r)| (m - r).abs()).sum();
    let error = diff / sr.iter().map(|r| r.abs()).sum::<f64>();
    if error <= 0.0 {
        1.0
    } else if error >= EPS_S {
        0.0
    } else {
        (EPS_S - error) / EPS_S
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 15-unit half-sine pulse over samples 40..140 of 300, delayed by `delay` samples.
    fn pulse(delay: f64) -> Vec<f64> {
        (0..300)
            .map(|i| {
                let x = ((i as f64 - 40.0 - delay) / 100.0).clamp(0.0, 1.0);
                15.0 * (std::f64::consts::PI * x).sin()
            })
            .collect()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    #[test]
    fn identical_signals_score_one() {
        let s = rate(&pulse(0.0), &pulse(0.0), 1e-3).unwrap();
        assert_eq!(
            s,
            IsoScores {
                r: 1.0,
                z: 1.0,
                ep: 1.0,
                em: 1.0,
                es: 1.0
            }
        );
    }

    #[test]
    fn far_outside_the_outer_corridor_gives_zero_corridor_score() {
        let model: Vec<f64> = pulse(0.0).iter().map(|v| v + 100.0).collect();
        assert_eq!(rate(&pulse(0.0), &model, 1e-3).unwrap().z, 0.0);
    }

    #[test]
    fn constant_offset_halfway_between_corridors_gives_a_quarter() {
        // |δ| = 0.275·max is midway between a = 0.05·max and b = 0.5·max: ((b − δ)/(b − a))² = 1/4
        let model: Vec<f64> = pulse(0.0).iter().map(|v| v + 0.275 * 15.0).collect();
        assert!(close(corridor_rating(&pulse(0.0), &model), 0.25));
    }

    #[test]
    fn pure_time_shift_lowers_phase_and_corridor_but_not_magnitude_or_slope() {
        // 6 of the allowed 0.2·300 = 60 samples: EP = 54/60; the overlaps then match exactly
        let s = rate(&pulse(0.0), &pulse(6.0), 1e-3).unwrap();
        assert!(close(s.ep, 0.9), "{s:?}");
        assert!(s.z < 1.0 && s.z > 0.5, "{s:?}");
        assert!(close(s.em, 1.0) && close(s.es, 1.0), "{s:?}");
        assert_eq!(best_shift(&pulse(6.0), &pulse(0.0)).0, 6);
        assert_eq!(phase_rating(60, 300), 0.0);
    }

    #[test]
    fn scaling_lowers_magnitude_and_slope_but_not_phase() {
        // slopes are 1.5 times the reference's: slope error 0.5, ES = (2 − 0.5)/2
        let model: Vec<f64> = pulse(0.0).iter().map(|v| 1.5 * v).collect();
        let s = rate(&pulse(0.0), &model, 1e-3).unwrap();
        assert_eq!(s.ep, 1.0);
        assert!(close(s.es, 0.75), "{s:?}");
        assert!(s.em < 1.0 && s.z < 1.0, "{s:?}");
    }

    #[test]
    fn warping_path_matches_dtwalign_ties_and_band() {
        // 11 samples: band ⌈1.1⌉ − 1 = 1; the path dtwalign 0.1.1 returns for these inputs
        let x = [0.0, 1.0, 1.0, 1.0, 2.0, 3.0, 3.0, 4.0, 5.0, 5.0, 5.0];
        let y = [0.0, 1.0, 2.0, 3.0, 3.0, 3.0, 4.0, 5.0, 5.0, 5.0, 5.0];
        let expected = [
            (0, 0),
            (1, 1),
            (2, 1),
            (3, 2),
            (4, 3),
            (5, 4),
            (5, 5),
            (6, 5),
        ];
        let tail = [(7, 6), (8, 7), (8, 8), (8, 9), (9, 9), (9, 10), (10, 10)];
        assert_eq!(dtw_path(&x, &y), [&expected[..], &tail[..]].concat());
    }

    #[test]
    fn bad_inputs_are_explained() {
        let p = pulse(0.0);
        assert!(rate(&p, &p[..299], 1e-3).unwrap_err().contains("299"));
        assert!(rate(&p[..10], &p[..10], 1e-3).is_err());
        assert!(rate(&p, &p, 0.0).is_err());
        let mut nan = p.clone();
        nan[5] = f64::NAN;
        assert!(rate(&p, &nan, 1e-3).is_err());
        assert!(rate(&[0.0; 50], &p[..50], 1e-3).is_err());
        assert!(rate(&[2.0; 50], &[2.0; 50], 1e-3).is_err());
    }
}
