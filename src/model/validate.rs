//! Model file validation: every error names the field and the problem.

use super::file::*;
use std::collections::HashSet;
use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The file could not be read.
    Io(String),
    /// The JSON is malformed or does not match the schema (serde names the field and position).
    Parse(String),
    /// A field holds an invalid value.
    Invalid { field: String, problem: String },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Io(m) => write!(f, "cannot read model file: {m}"),
            ModelError::Parse(m) => write!(f, "invalid model file: {m}"),
            ModelError::Invalid { field, problem } => {
                write!(f, "invalid model file: {field}: {problem}")
            }
        }
    }
}

impl std::error::Error for ModelError {}

fn invalid(field: impl Into<String>, problem: impl Into<String>) -> ModelError {
    ModelError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

fn positive(field: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be a positive finite number, got {v}"),
        ))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must be a non-negative finite number, got {v}"),
        ))
    }
}

fn non_negative3(field: &str, v: &[f64; 3]) -> Result<(), ModelError> {
    for (axis, x) in ["x", "y", "z"].iter().zip(v) {
        non_negative(&format!("{field}.{axis}"), *x)?;
    }
    Ok(())
}

fn finite3(field: &str, v: &[f64; 3]) -> Result<(), ModelError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must hold three finite numbers, got {v:?}"),
        ))
    }
}

struct BodyNames<'a>(Vec<&'a str>);

impl BodyNames<'_> {
    fn check(&self, field: &str, name: &str) -> Result<(), ModelError> {
        if self.0.contains(&name) {
            Ok(())
        } else {
            Err(invalid(
                field,
                format!("unknown body \"{name}\" (bodies are {})", self.0.join(", ")),
            ))
        }
    }

    fn check_pair(
        &self,
        prefix: &str,
        (fa, a): (&str, &str),
        (fb, b): (&str, &str),
    ) -> Result<(), ModelError> {
        self.check(&format!("{prefix}.{fa}"), a)?;
        self.check(&format!("{prefix}.{fb}"), b)?;
        if a == b {
            return Err(invalid(
                format!("{prefix}.{fb}"),
                format!("must differ from {fa} (both are \"{a}\")"),
            ));
        }
        Ok(())
    }
}

fn unique_names<'a>(field: &str, names: impl Iterator<Item = &'a str>) -> Result<(), ModelError> {
    let mut seen = HashSet::new();
    for (i, n) in names.enumerate() {
        if n.is_empty() {
            return Err(invalid(format!("{field}[{i}].name"), "must not be empty"));
        }
        if !seen.insert(n) {
            return Err(invalid(
                format!("{field}[{i}].name"),
                format!("duplicate name \"{n}\""),
            ));
        }
    }
    Ok(())
}

/// Shortest physics step (s): 1000 steps per 1 ms sample, 100 times finer than the default;
/// finer steps would only make a run crawl.
pub const MIN_TIMESTEP_S: f64 = 1e-6;
/// Longest physics step (s): one per 1 ms response sample.
pub const MAX_TIMESTEP_S: f64 = 1e-3;
/// Most bodies: a whole spine with the head (the default model has 9).
pub const MAX_BODIES: usize = 64;
/// Most steps the implicit step may keep one matrix (50 ms at its 0.5 ms step).
pub const MAX_MATRIX_REFRESH_STEPS: u32 = 100;
/// Most conjugate-gradient refinements a step may take ([`ModelFile::solve_refinements`]).
pub const MAX_SOLVE_REFINEMENTS: u32 = 8;
/// Most bushings, ligaments, facets, muscles or ligament curves: each is simulated every
/// step and recorded every 1 ms, and 1000 is over ten times the default model's largest list.
pub const MAX_ELEMENTS: usize = 1000;
/// Most points of one muscle path (the default's longest has 9).
pub const MAX_PATH_POINTS: usize = 64;
/// Most entries of one ligament force curve (the default's longest has 41).
pub const MAX_CURVE_POINTS: usize = 100_000;

fn at_most(field: &str, len: usize, max: usize) -> Result<(), ModelError> {
    if len <= max {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must hold at most {max} entries, got {len}"),
        ))
    }
}

/// Largest physiological limit a file may give (deg): past a quarter turn no level is at rest
/// under a 1.5 N·m flexibility test.
pub const MAX_PHYSIOLOGICAL_LIMIT_DEG: f64 = 90.0;

/// The file's physiological limits in the order of `levels` (the model's level names), or
/// `None` if it gives none; an error unless it names every level once, each limit in (0, 90] deg.
pub(super) fn physiological_limits(
    m: &ModelFile,
    levels: &[&str],
) -> Result<Option<Vec<RotationLimits>>, ModelError> {
    if m.physiological_limits.is_empty() {
        return Ok(None);
    }
    let field = "physiological_limits";
    if let Some(extra) = m
        .physiological_limits
        .keys()
        .find(|k| !levels.contains(&k.as_str()))
    {
        return Err(invalid(
            field,
            format!(
                "names no level of the model: {extra:?} (levels: {})",
                levels.join(", ")
            ),
        ));
    }
    let mut out = Vec::with_capacity(levels.len());
    for level in levels {
        let limits = m.physiological_limits.get(*level).ok_or_else(|| {
            invalid(
                field,
                format!("lacks level {level}: give every level or none"),
            )
        })?;
        for ((direction, _, _), v) in ROTATION_DIRECTIONS.iter().zip(limits.values()) {
            if !(v > 0.0 && v <= MAX_PHYSIOLOGICAL_LIMIT_DEG) {
                return Err(invalid(
                    format!("{field}.{level}.{direction}_deg"),
                    format!("must lie in (0, {MAX_PHYSIOLOGICAL_LIMIT_DEG}] deg, got {v}"),
                ));
            }
        }
        out.push(*limits);
    }
    Ok(Some(out))
}

pub(super) fn validate(m: &ModelFile) -> Result<(), ModelError> {
    if !(m.timestep_s >= MIN_TIMESTEP_S && m.timestep_s <= MAX_TIMESTEP_S) {
        return Err(invalid(
            "timestep_s",
            format!(
                "must lie in [{MIN_TIMESTEP_S}, {MAX_TIMESTEP_S}] s, got {}",
                m.timestep_s
            ),
        ));
    }
    if !(1..=MAX_MATRIX_REFRESH_STEPS).contains(&m.matrix_refresh_steps) {
        return Err(invalid(
            "matrix_refresh_steps",
            format!(
                "must lie in [1, {MAX_MATRIX_REFRESH_STEPS}] steps, got {}",
                m.matrix_refresh_steps
            ),
        ));
    }
    if let Some(n) = m.solve_refinements {
        if n > MAX_SOLVE_REFINEMENTS {
            return Err(invalid(
                "solve_refinements",
                format!("must lie in [0, {MAX_SOLVE_REFINEMENTS}] iterations, got {n}"),
            ));
        }
    }
    at_most("bodies", m.bodies.len(), MAX_BODIES)?;
    at_most("bushings", m.bushings.len(), MAX_ELEMENTS)?;
    at_most("ligament_curves", m.ligament_curves.len(), MAX_ELEMENTS)?;
    at_most("ligaments", m.ligaments.len(), MAX_ELEMENTS)?;
    at_most("facets", m.facets.len(), MAX_ELEMENTS)?;
    at_most("muscles", m.muscles.len(), MAX_ELEMENTS)?;
    let per_ms = 1e-3 / m.timestep_s;
    if (per_ms - per_ms.round()).abs() > 1e-9 * per_ms {
        return Err(invalid(
            "timestep_s",
            format!(
                "must divide 1 ms (the output and control interval), got {} s",
                m.timestep_s
            ),
        ));
    }
    if m.bodies.len() < 2 {
        return Err(invalid(
            "bodies",
            "needs the driven T1 and at least one free body",
        ));
    }
    unique_names("bodies", m.bodies.iter().map(|b| b.name.as_str()))?;
    for (i, b) in m.bodies.iter().enumerate() {
        let f = format!("bodies[{i}]");
        finite3(&format!("{f}.com_m"), &b.com_m)?;
        if i == 0 {
            continue; // the driven body's mass and inertia are unused
        }
        positive(&format!("{f}.mass_kg"), b.mass_kg)?;
        for (axis, v) in ["x", "y", "z"].iter().zip(&b.inertia_kg_m2) {
            positive(&format!("{f}.inertia_kg_m2.{axis}"), *v)?;
        }
        let [a, bb, c] = b.inertia_kg_m2;
        if a > bb + c || bb > a + c || c > a + bb {
            return Err(invalid(
                format!("{f}.inertia_kg_m2"),
                format!("violates the triangle inequality: {:?}", b.inertia_kg_m2),
            ));
        }
    }
    let names = BodyNames(m.bodies.iter().map(|b| b.name.as_str()).collect());

    names.check("landmarks.head_body", &m.landmarks.head_body)?;
    if m.landmarks.head_body == m.bodies[0].name {
        return Err(invalid(
            "landmarks.head_body",
            format!(
                "must be a free body, not the driven \"{}\"",
                m.bodies[0].name
            ),
        ));
    }
    finite3(
        "landmarks.occipital_condyle_m",
        &m.landmarks.occipital_condyle_m,
    )?;
    finite3("landmarks.t1_origin_m", &m.landmarks.t1_origin_m)?;
    finite3("landmarks.load_cell_m", &m.landmarks.load_cell_m)?;

    unique_names("bushings", m.bushings.iter().map(|b| b.name.as_str()))?;
    for (i, b) in m.bushings.iter().enumerate() {
        let f = format!("bushings[{i}]");
        names.check_pair(&f, ("lower", &b.lower), ("upper", &b.upper))?;
        finite3(&format!("{f}.centre_m"), &b.centre_m)?;
        non_negative3(
            &format!("{f}.translational_stiffness_n_per_m"),
            &b.translational_stiffness_n_per_m,
        )?;
        non_negative3(
            &format!("{f}.rotational_stiffness_nm_per_rad"),
            &b.rotational_stiffness_nm_per_rad,
        )?;
        non_negative3(
            &format!("{f}.translational_damping_n_s_per_m"),
            &b.translational_damping_n_s_per_m,
        )?;
        non_negative3(
            &format!("{f}.rotational_damping_nm_s_per_rad"),
            &b.rotational_damping_nm_s_per_rad,
        )?;
        for (axis, limit) in ["x", "y", "z"].iter().zip(&b.rotation_limit_rad) {
            if let Some(limit) = limit {
                positive(&format!("{f}.rotation_limit_rad.{axis}"), *limit)?;
            }
        }
        non_negative3(
            &format!("{f}.stop_stiffness_nm_per_rad"),
            &b.stop_stiffness_nm_per_rad,
        )?;
    }

    for (name, c) in &m.ligament_curves {
        let f = format!("ligament_curves.{name}");
        positive(&format!("{f}.deflection_step_m"), c.deflection_step_m)?;
        at_most(&format!("{f}.force_n"), c.force_n.len(), MAX_CURVE_POINTS)?;
        if c.force_n.len() < 2 {
            return Err(invalid(
                format!("{f}.force_n"),
                "needs at least two entries",
            ));
        }
        if c.force_n[0] != 0.0 {
            return Err(invalid(
                format!("{f}.force_n[0]"),
                format!(
                    "must be 0 (no force at zero deflection), got {}",
                    c.force_n[0]
                ),
            ));
        }
        for (j, w) in c.force_n.windows(2).enumerate() {
            if !w[1].is_finite() || w[1] < w[0] {
                return Err(invalid(
                    format!("{f}.force_n[{}]", j + 1),
                    format!(
                        "must be finite and non-decreasing, got {} after {}",
                        w[1], w[0]
                    ),
                ));
            }
        }
    }

    unique_names("ligaments", m.ligaments.iter().map(|l| l.name.as_str()))?;
    for (i, l) in m.ligaments.iter().enumerate() {
        let f = format!("ligaments[{i}]");
        names.check_pair(&f, ("body_a", &l.body_a), ("body_b", &l.body_b))?;
        finite3(&format!("{f}.point_a_m"), &l.point_a_m)?;
        finite3(&format!("{f}.point_b_m"), &l.point_b_m)?;
        if !m.ligament_curves.contains_key(&l.curve) {
            let known: Vec<&str> = m.ligament_curves.keys().map(|k| k.as_str()).collect();
            return Err(invalid(
                format!("{f}.curve"),
                format!(
                    "unknown curve \"{}\" (curves are {})",
                    l.curve,
                    known.join(", ")
                ),
            ));
        }
        non_negative(&format!("{f}.force_scale"), l.force_scale)?;
        non_negative(&format!("{f}.damping_n_s_per_m"), l.damping_n_s_per_m)?;
        positive(&format!("{f}.failure_force_n"), l.failure_force_n)?;
        let length: f64 = l
            .point_a_m
            .iter()
            .zip(&l.point_b_m)
            .map(|(a, b)| (b - a) * (b - a))
            .sum::<f64>()
            .sqrt();
        if length < 1e-4 {
            return Err(invalid(
                format!("{f}.point_b_m"),
                format!(
                    "must be at least 0.1 mm from point_a_m, got {:.2e} m",
                    length
                ),
            ));
        }
        if let Some(s) = l.slack_length_m {
            positive(&format!("{f}.slack_length_m"), s)?;
        }
    }

    validate_muscles(m, &names)?;

    unique_names("facets", m.facets.iter().map(|x| x.name.as_str()))?;
    for (i, x) in m.facets.iter().enumerate() {
        let f = format!("facets[{i}]");
        names.check_pair(&f, ("lower", &x.lower), ("upper", &x.upper))?;
        finite3(&format!("{f}.centre_m"), &x.centre_m)?;
        finite3(&format!("{f}.normal"), &x.normal)?;
        let n: f64 = x.normal.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (n - 1.0).abs() > 1e-3 {
            return Err(invalid(
                format!("{f}.normal"),
                format!("must be a unit vector, got length {n:.3}"),
            ));
        }
        non_negative(&format!("{f}.gap_m"), x.gap_m)?;
        non_negative(&format!("{f}.stiffness_n_per_m"), x.stiffness_n_per_m)?;
        non_negative(&format!("{f}.damping_n_s_per_m"), x.damping_n_s_per_m)?;
    }
    Ok(())
}

fn validate_muscles(m: &ModelFile, names: &BodyNames) -> Result<(), ModelError> {
    let h = &m.muscle_parameters;
    let positives = [
        ("optimum_length_factor", h.optimum_length_factor),
        ("pe_rest_length_factor", h.pe_rest_length_factor),
        (
            "max_shortening_velocity_lopt_per_s",
            h.max_shortening_velocity_lopt_per_s,
        ),
        ("shortening_shape", h.shortening_shape),
        ("lengthening_shape", h.lengthening_shape),
        ("max_lengthening_force", h.max_lengthening_force),
        ("force_length_width", h.force_length_width),
        ("pe_strain_at_fmax", h.pe_strain_at_fmax),
        ("pe_shape", h.pe_shape),
        ("neural_time_constant_s", h.neural_time_constant_s),
        ("activation_time_constant_s", h.activation_time_constant_s),
        (
            "deactivation_time_constant_s",
            h.deactivation_time_constant_s,
        ),
        (
            "velocity_filter_time_constant_s",
            h.velocity_filter_time_constant_s,
        ),
    ];
    for (field, v) in positives {
        positive(&format!("muscle_parameters.{field}"), v)?;
    }
    if h.max_lengthening_force < 1.0 {
        return Err(invalid(
            "muscle_parameters.max_lengthening_force",
            format!("must be at least 1, got {}", h.max_lengthening_force),
        ));
    }
    positive("muscle_force_scale.flexors", m.muscle_force_scale.flexors)?;
    positive(
        "muscle_force_scale.extensors",
        m.muscle_force_scale.extensors,
    )?;
    unique_names("muscles", m.muscles.iter().map(|x| x.name.as_str()))?;
    for (i, mu) in m.muscles.iter().enumerate() {
        let f = format!("muscles[{i}]");
        positive(
            &format!("{f}.max_isometric_force_n"),
            mu.max_isometric_force_n,
        )?;
        positive(
            &format!("{f}.optimal_fiber_length_m"),
            mu.optimal_fiber_length_m,
        )?;
        non_negative(
            &format!("{f}.tendon_slack_length_m"),
            mu.tendon_slack_length_m,
        )?;
        at_most(&format!("{f}.path"), mu.path.len(), MAX_PATH_POINTS)?;
        if mu.path.len() < 2 {
            return Err(invalid(
                format!("{f}.path"),
                format!(
                    "needs an origin and an insertion, got {} point(s)",
                    mu.path.len()
                ),
            ));
        }
        let mut length = 0.0;
        for (j, p) in mu.path.iter().enumerate() {
            names.check(&format!("{f}.path[{j}].body"), &p.body)?;
            finite3(&format!("{f}.path[{j}].point_m"), &p.point_m)?;
            if j > 0 {
                let q = &mu.path[j - 1].point_m;
                let d: f64 = p
                    .point_m
                    .iter()
                    .zip(q)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt();
                if d < 1e-5 {
                    return Err(invalid(
                        format!("{f}.path[{j}].point_m"),
                        "coincides with the previous point",
                    ));
                }
                length += d;
            }
        }
        if mu.path.iter().all(|p| p.body == mu.path[0].body) {
            return Err(invalid(
                format!("{f}.path"),
                format!(
                    "lies on one body (\"{}\"): it could never act",
                    mu.path[0].body
                ),
            ));
        }
        if mu.tendon_slack_length_m >= length {
            return Err(invalid(
                format!("{f}.tendon_slack_length_m"),
                format!(
                    "must be shorter than the neutral path length {length:.4} m, got {}",
                    mu.tendon_slack_length_m
                ),
            ));
        }
    }
    Ok(())
}
