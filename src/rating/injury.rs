//! Injury criteria as pure functions of uniformly sampled signals.

use serde::Serialize;

/// Head Injury Criterion: max over windows t1 < t2 with t2 − t1 ≤ `max_window_s` of
/// (t2 − t1)·[mean resultant acceleration over the window (g)]^2.5.
pub fn hic(resultant_accel_g: &[f64], step_s: f64, max_window_s: f64) -> f64 {
    // running integral (g·s) by the trapezoidal rule
    let mut integral = vec![0.0; resultant_accel_g.len()];
    for i in 1..resultant_accel_g.len() {
        integral[i] =
            integral[i - 1] + 0.5 * step_s * (resultant_accel_g[i] + resultant_accel_g[i - 1]);
    }
    let max_span = (max_window_s / step_s).round() as usize;
    let mut best: f64 = 0.0;
    for i in 0..integral.len() {
        for j in (i + 1)..integral.len().min(i + max_span + 1) {
            let dt = (j - i) as f64 * step_s;
            let mean = ((integral[j] - integral[i]) / dt).max(0.0);
            best = best.max(dt * mean.powf(2.5));
        }
    }
    best
}

/// AIS level (1–5) of a peak head angular acceleration (rad/s²): AIS1 < 1700, AIS2 < 3000,
/// AIS3 < 3900, AIS4 < 4500, AIS5 above.
pub fn head_angular_ais(peak_rad_s2: f64) -> u8 {
    match peak_rad_s2.abs() {
        a if a < 1700.0 => 1,
        a if a < 3000.0 => 2,
        a if a < 3900.0 => 3,
        a if a < 4500.0 => 4,
        _ => 5,
    }
}

/// Nij critical intercepts; the default is the 50th-percentile male.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NijIntercepts {
    pub tension_n: f64,
    pub compression_n: f64,
    pub flexion_nm: f64,
    pub extension_nm: f64,
}

impl Default for NijIntercepts {
    fn default() -> Self {
        NijIntercepts {
            tension_n: 6806.0,
            compression_n: 6160.0,
            flexion_nm: 310.0,
            extension_nm: 135.0,
        }
    }
}

/// Peak Nij and its load mode: NTF, NTE, NCF or NCE (tension/compression, flexion/extension).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Nij {
    pub value: f64,
    pub mode: &'static str,
}

/// Nij = Fz/Fint + My/Mint at every sample, upper-neck axial force `fz_n` (tension +) and
/// flexion moment `my_nm` (flexion +) at the occipital condyles.
pub fn nij(fz_n: &[f64], my_nm: &[f64], c: &NijIntercepts) -> Nij {
    let mut best = Nij {
        value: 0.0,
        mode: "NTF",
    };
    for (&f, &m) in fz_n.iter().zip(my_nm) {
        let (axial, tension) = if f >= 0.0 {
            (f / c.tension_n, true)
        } else {
            (-f / c.compression_n, false)
        };
        let (bending, flexion) = if m >= 0.0 {
            (m / c.flexion_nm, true)
        } else {
            (-m / c.extension_nm, false)
        };
        if axial + bending > best.value {
            let mode = match (tension, flexion) {
                (true, true) => "NTF",
                (true, false) => "NTE",
                (false, true) => "NCF",
                (false, false) => "NCE",
            };
            best = Nij {
                value: axial + bending,
                mode,
            };
        }
    }
    best
}

/// Peak Neck Injury Criterion (m²/s²): NIC = 0.2·a_rel + v_rel², with a_rel the x acceleration of
/// T1 relative to the head (m/s²) and v_rel its time integral from rest. Threshold 15 m²/s².
pub fn nic(t1_x_accel_m_s2: &[f64], head_x_accel_m_s2: &[f64], step_s: f64) -> f64 {
    let mut velocity = 0.0;
    let mut previous: Option<f64> = None;
    let mut best = f64::NEG_INFINITY;
    for (&t1, &head) in t1_x_accel_m_s2.iter().zip(head_x_accel_m_s2) {
        let a = t1 - head;
        if let Some(p) = previous {
            velocity += 0.5 * step_s * (a + p);
        }
        previous = Some(a);
        best = best.max(0.2 * a + velocity * velocity);
    }
    best.max(0.0)
}

/// Ratio of dynamic to quasi-static ligament failure force.
pub const DYNAMIC_FAILURE_FACTOR: f64 = 2.7;

/// Peak ligament force as a percentage of its dynamic failure force (2.7 × static).
pub fn percent_of_dynamic_failure(peak_force_n: f64, static_failure_n: f64) -> f64 {
    100.0 * peak_force_n / (DYNAMIC_FAILURE_FACTOR * static_failure_n)
}

/// Representative in-vivo range of motion per level (deg): flexion + extension, lateral bending
/// to one side, axial rotation to one side (White & Panjabi 1990, Clinical Biomechanics of the
/// Spine, table of representative values, as commonly quoted).
pub const RANGE_OF_MOTION_DEG: [(&str, [f64; 3]); 8] = [
    ("C0_C1", [25.0, 5.0, 5.0]),
    ("C1_C2", [20.0, 5.0, 40.0]),
    ("C2_C3", [10.0, 10.0, 3.0]),
    ("C3_C4", [15.0, 11.0, 7.0]),
    ("C4_C5", [20.0, 11.0, 7.0]),
    ("C5_C6", [20.0, 8.0, 7.0]),
    ("C6_C7", [17.0, 7.0, 6.0]),
    ("C7_T1", [9.0, 4.0, 2.0]),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hic_of_a_square_pulse_matches_the_hand_value() {
        // 60 g for 20 ms at 1 ms: HIC15 = 0.015·60^2.5 = 418.28; HIC36 = 0.020·60^2.5 = 557.71
        let mut a = vec![0.0; 100];
        a[30..=50].iter_mut().for_each(|x| *x = 60.0);
        let expected = |t: f64| t * 60f64.powf(2.5);
        assert!((hic(&a, 1e-3, 0.015) - expected(0.015)).abs() < 1e-6 * expected(0.015));
        assert!((hic(&a, 1e-3, 0.036) - expected(0.020)).abs() < 1e-6 * expected(0.020));
        assert_eq!(hic(&[0.0; 50], 1e-3, 0.015), 0.0);
    }

    #[test]
    fn ais_levels_follow_the_thresholds() {
        assert_eq!(
            [1000.0, 1700.0, 2999.0, 3000.0, 4000.0, 4600.0, -5000.0].map(head_angular_ais),
            [1, 2, 2, 3, 4, 5, 5]
        );
    }

    #[test]
    fn nij_combines_axial_force_and_moment_by_mode() {
        let c = NijIntercepts::default();
        // half the tension intercept alone: 0.5 (NTF with no moment)
        assert_eq!(
            nij(&[3403.0], &[0.0], &c),
            Nij {
                value: 0.5,
                mode: "NTF"
            }
        );
        // compression 616 N and extension 67.5 N·m: 0.1 + 0.5 = 0.6, NCE
        let n = nij(&[3403.0, -616.0], &[0.0, -67.5], &c);
        assert!((n.value - 0.6).abs() < 1e-12 && n.mode == "NCE");
    }

    #[test]
    fn nic_of_a_constant_relative_acceleration_matches_the_hand_value() {
        // a_rel = 10 m/s² for 100 ms: at the end 0.2·10 + (10·0.1)² = 3.0 m²/s²
        let t1 = vec![10.0; 101];
        let head = vec![0.0; 101];
        assert!((nic(&t1, &head, 1e-3) - 3.0).abs() < 1e-9);
    }

    #[test]
    fn ligament_load_is_a_share_of_the_dynamic_failure_force() {
        assert!((percent_of_dynamic_failure(270.0, 100.0) - 100.0).abs() < 1e-12);
    }
}
