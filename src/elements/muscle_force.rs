//! Hill-type muscle force, CE + PE with a rigid tendon (the MADYMO curved-muscle set):
//! F = Fmax · (A · fL(l) · fV(v) + fPE(l)). The curves are pure functions.

use crate::model::HillParameters;

/// Per-muscle state: path geometry, activation and force.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MuscleState {
    /// Neural excitation u ∈ [0, 1] set by the controller.
    pub excitation: f64,
    /// Excitation state (first activation stage), in [0, 1].
    pub excitation_state: f64,
    /// Active state A, in [0, 1].
    pub activation: f64,
    /// Path length (m).
    pub length_m: f64,
    /// Rate of change of the path length (m/s).
    pub lengthening_velocity_m_per_s: f64,
    /// Lengthening velocity low-passed for the force-velocity relation (m/s).
    pub filtered_velocity_m_per_s: f64,
    /// Tension (N).
    pub force_n: f64,
}

/// Active force-length relation: a Gaussian of width `width` about the optimum.
/// `relative_length` = CE length / optimum length.
#[inline]
pub fn force_length(relative_length: f64, width: f64) -> f64 {
    let x = (relative_length - 1.0) / width;
    (-x * x).exp()
}

/// Force-velocity relation, MADYMO form. `relative_velocity` = CE lengthening velocity /
/// maximum shortening velocity (negative while shortening). 0 at −1 and below, 1 at rest,
/// rising towards `p.max_lengthening_force` while lengthening.
#[inline]
pub fn force_velocity(relative_velocity: f64, p: &HillParameters) -> f64 {
    let v = relative_velocity;
    if v <= -1.0 {
        0.0
    } else if v <= 0.0 {
        (1.0 + v) / (1.0 - v / p.shortening_shape)
    } else {
        (1.0 + v * p.max_lengthening_force / p.lengthening_shape) / (1.0 + v / p.lengthening_shape)
    }
}

/// d[`force_length`]/d(relative length).
#[inline]
pub fn force_length_slope(relative_length: f64, width: f64) -> f64 {
    -2.0 * (relative_length - 1.0) / (width * width) * force_length(relative_length, width)
}

/// d[`force_velocity`]/d(relative velocity), never negative.
#[inline]
pub fn force_velocity_slope(relative_velocity: f64, p: &HillParameters) -> f64 {
    let v = relative_velocity;
    if v <= -1.0 {
        0.0
    } else if v <= 0.0 {
        let d = 1.0 - v / p.shortening_shape;
        (1.0 + 1.0 / p.shortening_shape) / (d * d)
    } else {
        let d = 1.0 + v / p.lengthening_shape;
        (p.max_lengthening_force - 1.0) / p.lengthening_shape / (d * d)
    }
}

/// The PE's length over its rest length, per CE length over the CE optimum (1 in the MADYMO
/// set, where the two coincide).
#[inline]
fn pe_stretch_per_relative_length(p: &HillParameters) -> f64 {
    p.optimum_length_factor / p.pe_rest_length_factor
}

/// Parallel elastic force relative to Fmax, of the CE length over its optimum: zero up to the
/// PE rest length, exponential up to 1 at strain `p.pe_strain_at_fmax`, then linear with the
/// slope it has there (as Millard et al. 2013 extend their curves), so that the short
/// suboccipital muscles, stretched far past that strain in large flexion, stay a finite stiffness.
#[inline]
pub fn parallel_elastic(relative_length: f64, p: &HillParameters) -> f64 {
    let strain = relative_length * pe_stretch_per_relative_length(p) - 1.0;
    let (shape, at_fmax) = (p.pe_shape, p.pe_strain_at_fmax);
    if strain <= 0.0 {
        0.0
    } else if strain <= at_fmax {
        ((shape * strain / at_fmax).exp() - 1.0) / (shape.exp() - 1.0)
    } else {
        let slope = shape / at_fmax * shape.exp() / (shape.exp() - 1.0);
        1.0 + slope * (strain - at_fmax)
    }
}

/// d[`parallel_elastic`]/d(relative length).
#[inline]
pub fn parallel_elastic_slope(relative_length: f64, p: &HillParameters) -> f64 {
    let ratio = pe_stretch_per_relative_length(p);
    let strain = relative_length * ratio - 1.0;
    let (shape, at_fmax) = (p.pe_shape, p.pe_strain_at_fmax);
    let scale = ratio * shape / at_fmax / (shape.exp() - 1.0);
    if strain <= 0.0 {
        0.0
    } else if strain <= at_fmax {
        scale * (shape * strain / at_fmax).exp()
    } else {
        scale * shape.exp()
    }
}

/// Strain energy of the parallel elastic element per Fmax·lopt (dimensionless): the integral
/// of [`parallel_elastic`] over strain.
pub fn parallel_elastic_energy(relative_length: f64, p: &HillParameters) -> f64 {
    let ratio = pe_stretch_per_relative_length(p);
    let strain = relative_length * ratio - 1.0;
    let (shape, at_fmax) = (p.pe_shape, p.pe_strain_at_fmax);
    let exponential =
        |e: f64| (at_fmax / shape * ((shape * e / at_fmax).exp() - 1.0) - e) / (shape.exp() - 1.0);
    // the integral over the PE's own strain, per unit of relative CE length
    let per_pe_rest = if strain <= 0.0 {
        0.0
    } else if strain <= at_fmax {
        exponential(strain)
    } else {
        let slope = shape / at_fmax * shape.exp() / (shape.exp() - 1.0);
        let over = strain - at_fmax;
        exponential(at_fmax) + over + 0.5 * slope * over * over
    };
    per_pe_rest / ratio
}

/// Elastic energy stored in all muscles' parallel elements (J).
pub fn potential_energy(model: &crate::model::Model, states: &[MuscleState]) -> f64 {
    model
        .muscles
        .iter()
        .zip(states)
        .map(|(m, s)| {
            let relative_length = m.relative_length(s.length_m);
            m.max_isometric_force_n
                * m.optimum_length_m
                * parallel_elastic_energy(relative_length, &model.muscle_parameters)
        })
        .sum()
}

/// Muscle tension (N), never negative.
#[inline]
pub fn tension(
    max_force_n: f64,
    activation: f64,
    relative_length: f64,
    relative_velocity: f64,
    p: &HillParameters,
) -> f64 {
    let active = if activation > 0.0 {
        activation
            * force_length(relative_length, p.force_length_width)
            * force_velocity(relative_velocity, p)
    } else {
        0.0
    };
    (max_force_n * (active + parallel_elastic(relative_length, p))).max(0.0)
}

/// Tension derivatives of one muscle: with respect to its path length (N/m), and to its filtered
/// lengthening velocity (N·s/m). The length derivative keeps only its stiffening part, as the
/// implicit step needs (the descending force-length limb is left to the explicit force).
#[inline]
pub fn tension_slopes(
    muscle: &crate::model::Muscle,
    activation: f64,
    relative_length: f64,
    relative_velocity: f64,
    p: &HillParameters,
) -> (f64, f64) {
    let fmax = muscle.max_isometric_force_n;
    let passive = parallel_elastic_slope(relative_length, p);
    if activation <= 0.0 {
        return (fmax * passive / muscle.optimum_length_m, 0.0);
    }
    let fl = force_length(relative_length, p.force_length_width);
    let fv = force_velocity(relative_velocity, p);
    let length =
        activation * force_length_slope(relative_length, p.force_length_width) * fv + passive;
    let velocity = activation * fl * force_velocity_slope(relative_velocity, p);
    (
        fmax * length.max(0.0) / muscle.optimum_length_m,
        fmax * velocity / muscle.max_velocity_m_per_s,
    )
}

/// Tension of every muscle from its activation, CE length and filtered lengthening velocity.
pub fn update(model: &crate::model::Model, states: &mut [MuscleState]) {
    let p = &model.muscle_parameters;
    for (m, s) in model.muscles.iter().zip(states.iter_mut()) {
        let relative_length = m.relative_length(s.length_m);
        let relative_velocity = s.filtered_velocity_m_per_s / m.max_velocity_m_per_s;
        s.force_n = tension(
            m.max_isometric_force_n,
            s.activation,
            relative_length,
            relative_velocity,
            p,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default parameters: the curve tests below use them.
    const P: HillParameters = HillParameters::MADYMO;

    #[test]
    fn default_parameters_are_the_madymo_set() {
        // MADYMO set: 1.2 lopt, 5 lopt/s, shapes 0.5 / 0.05, 1.5, width 0.54, PE 0.8 and 10;
        // 45 / 10 / 40 ms
        let d = HillParameters::default();
        let curves = (
            d.optimum_length_factor,
            d.max_shortening_velocity_lopt_per_s,
            d.shortening_shape,
            d.lengthening_shape,
        );
        assert_eq!(curves, (1.2, 5.0, 0.5, 0.05));
        assert_eq!(
            (
                d.max_lengthening_force,
                d.force_length_width,
                d.pe_strain_at_fmax,
                d.pe_shape
            ),
            (1.5, 0.54, 0.8, 10.0)
        );
        assert_eq!(
            (
                d.neural_time_constant_s,
                d.activation_time_constant_s,
                d.deactivation_time_constant_s
            ),
            (0.045, 0.010, 0.040)
        );
    }

    #[test]
    fn force_length_matches_hand_values() {
        assert_eq!(force_length(1.0, 0.54), 1.0);
        // neutral CE length is 1/1.2 of the optimum: exp(−((1/1.2 − 1)/0.54)²) = exp(−0.095260) = 0.909137
        assert!((force_length(1.0 / 1.2, 0.54) - 0.909_137).abs() < 1e-6);
        // one width away: e⁻¹
        assert!((force_length(1.54, 0.54) - (-1.0f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn force_velocity_matches_hand_values() {
        assert_eq!(force_velocity(0.0, &P), 1.0);
        assert_eq!(force_velocity(-1.0, &P), 0.0);
        assert_eq!(force_velocity(-2.0, &P), 0.0);
        // half speed shortening: 0.5 / (1 + 0.5/0.5) = 0.25
        assert!((force_velocity(-0.5, &P) - 0.25).abs() < 1e-12);
        // lengthening at 0.05 vmax: (1 + 1.5) / (1 + 1) = 1.25; far out it tends to 1.5
        assert!((force_velocity(0.05, &P) - 1.25).abs() < 1e-12);
        assert!((force_velocity(100.0, &P) - 1.5).abs() < 1e-3);
        // continuous at zero
        assert!(
            (force_velocity(1e-9, &P) - 1.0).abs() < 1e-6
                && (force_velocity(-1e-9, &P) - 1.0).abs() < 1e-6
        );
    }

    #[test]
    fn parallel_elastic_matches_hand_values() {
        assert_eq!(parallel_elastic(1.0, &P), 0.0);
        assert_eq!(parallel_elastic(0.8, &P), 0.0);
        assert!((parallel_elastic(1.8, &P) - 1.0).abs() < 1e-12);
        // strain 0.4: (e⁵ − 1)/(e¹⁰ − 1) = 0.0067
        assert!(
            (parallel_elastic(1.4, &P) - (5f64.exp() - 1.0) / (10f64.exp() - 1.0)).abs() < 1e-12
        );
        // past strain 0.8 it continues with the slope at 0.8: 12.5·e¹⁰/(e¹⁰ − 1) = 12.5006 per unit strain
        let slope = 12.5 * 10f64.exp() / (10f64.exp() - 1.0);
        assert!((parallel_elastic(2.0, &P) - (1.0 + 0.2 * slope)).abs() < 1e-9);
        let e = 1e-7;
        let left = (parallel_elastic(1.8, &P) - parallel_elastic(1.8 - e, &P)) / e;
        let right = (parallel_elastic(1.8 + e, &P) - parallel_elastic(1.8, &P)) / e;
        assert!(
            (left - right).abs() < 1e-3 * slope,
            "slope continuous at 0.8: {left} vs {right}"
        );
    }

    #[test]
    fn parallel_elastic_energy_is_the_integral_of_its_force() {
        let h = 1e-6;
        for l in [1.1, 1.5, 1.79, 1.9, 2.4] {
            let de = (parallel_elastic_energy(l + h, &P) - parallel_elastic_energy(l - h, &P))
                / (2.0 * h);
            assert!(
                (de - parallel_elastic(l, &P)).abs() < 1e-5 * parallel_elastic(l, &P).max(1e-3),
                "at {l}"
            );
        }
        assert_eq!(parallel_elastic_energy(0.9, &P), 0.0);
    }

    #[test]
    fn a_pe_resting_at_the_neutral_length_pulls_from_neutral_with_consistent_slope_and_energy() {
        // PE rest 1.0 × neutral with the CE optimum at 1.2 × neutral (the FE study's PE law, C = 3,
        // εmax = 0.6): zero at neutral (relative length 1/1.2), and at 30 % stretch past neutral
        // (relative length 1.3/1.2) F/Fmax = (e^1.5 − 1)/(e³ − 1) = 0.1826
        let fe = HillParameters {
            pe_rest_length_factor: 1.0,
            pe_strain_at_fmax: 0.6,
            pe_shape: 3.0,
            ..P
        };
        assert_eq!(parallel_elastic(1.0 / 1.2, &fe), 0.0);
        let expected = (1.5f64.exp() - 1.0) / (3f64.exp() - 1.0);
        assert!((parallel_elastic(1.3 / 1.2, &fe) - expected).abs() < 1e-12);
        let h = 1e-7;
        for l in [0.9, 1.1, 1.3, 1.5] {
            let force = parallel_elastic(l, &fe);
            let slope = (parallel_elastic(l + h, &fe) - parallel_elastic(l - h, &fe)) / (2.0 * h);
            assert!(
                (parallel_elastic_slope(l, &fe) - slope).abs() < 1e-5 * slope.max(1.0),
                "slope at {l}"
            );
            let work = (parallel_elastic_energy(l + h, &fe) - parallel_elastic_energy(l - h, &fe))
                / (2.0 * h);
            assert!(
                (work - force).abs() < 1e-5 * force.max(1e-3),
                "energy at {l}"
            );
        }
    }

    #[test]
    fn the_slopes_are_the_curves_derivatives() {
        let h = 1e-7;
        let central = |f: &dyn Fn(f64) -> f64, x: f64| (f(x + h) - f(x - h)) / (2.0 * h);
        for x in [0.6, 0.9, 1.0 + 1e-3, 1.3, 1.79, 1.85, 2.3] {
            let fl = central(&|x| force_length(x, 0.54), x);
            assert!(
                (force_length_slope(x, 0.54) - fl).abs() < 1e-6,
                "fL' at {x}"
            );
            let pe = central(&|x| parallel_elastic(x, &P), x);
            assert!(
                (parallel_elastic_slope(x, &P) - pe).abs() < 1e-5 * pe.max(1.0),
                "fPE' at {x}"
            );
        }
        for v in [-1.5, -0.7, -0.2, -1e-3, 1e-3, 0.03, 0.4, 3.0] {
            let fv = central(&|v| force_velocity(v, &P), v);
            assert!(
                (force_velocity_slope(v, &P) - fv).abs() < 1e-5 * fv.max(1.0),
                "fV' at {v}"
            );
        }
        // the lengthening side is the steep one: (1.5 − 1)/0.05 = 10 at rest, 3 when shortening
        assert!((force_velocity_slope(1e-12, &P) - 10.0).abs() < 1e-6);
        assert!((force_velocity_slope(-1e-12, &P) - 3.0).abs() < 1e-6);
    }

    #[test]
    fn without_activation_only_the_passive_force_remains() {
        for l in [0.7, 1.0, 1.2, 1.5] {
            for v in [-0.5, 0.0, 0.3] {
                assert_eq!(
                    tension(100.0, 0.0, l, v, &P),
                    100.0 * parallel_elastic(l, &P)
                );
            }
        }
        assert!((tension(100.0, 1.0, 1.0, 0.0, &P) - 100.0).abs() < 1e-12);
    }
}
