//! Impacts from any horizontal direction: a load case's T1 motion turned about the vertical,
//! as if the occupant sat turned on the sled.

use super::load_case::{wrap_deg, LoadDirection, Scenario, ScenarioError};
use crate::motion::{MotionSamples, PrescribedMotion};
use nalgebra::{UnitQuaternion, Vector3};

/// The suffix that turns a named scenario: `<scenario>@<θ>deg`.
pub const SUFFIX: &str = "deg";

/// `samples` turned by `angle_rad` about the lab's vertical (z) axis through T1's neutral
/// origin: every displacement is rotated, and every orientation R conjugated, Rz·R·Rzᵀ (the
/// same rotation about the turned axis), then read back as Cardan angles R = Rz·Ry·Rx with
/// the yaw kept continuous.
pub fn turned_about_vertical(samples: &MotionSamples, angle_rad: f64) -> MotionSamples {
    let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle_rad);
    let mut out = samples.clone();
    let (s, c) = angle_rad.sin_cos();
    let [x, y, _] = &samples.translation_m;
    for i in 0..samples.len() {
        out.translation_m[0][i] = c * x[i] - s * y[i];
        out.translation_m[1][i] = s * x[i] + c * y[i];
    }
    let [rx, ry, rz] = &samples.rotation_rad;
    if rx.iter().chain(ry).chain(rz).all(|&a| a == 0.0) {
        return out;
    }
    let mut previous_yaw = 0.0;
    for i in 0..samples.len() {
        let r = UnitQuaternion::from_euler_angles(rx[i], ry[i], rz[i]);
        let (roll, pitch, yaw) = (turn * r * turn.inverse()).euler_angles();
        // the nearest branch to the previous yaw: a yaw near ±π does not jump by 2π
        let yaw = previous_yaw + wrap_deg((yaw - previous_yaw).to_degrees()).to_radians();
        previous_yaw = yaw;
        out.rotation_rad[0][i] = roll;
        out.rotation_rad[1][i] = pitch;
        out.rotation_rad[2][i] = yaw;
    }
    out
}

impl Scenario {
    /// This load case coming from principal direction of force `pdof_deg` instead of its own:
    /// T1's motion turned about the vertical by the difference. The reference response is
    /// dropped (nobody measured the turned case); the name is `name`.
    pub fn turned_to(&self, name: &str, pdof_deg: f64) -> Result<Scenario, ScenarioError> {
        if !(pdof_deg.is_finite() && (0.0..=360.0).contains(&pdof_deg)) {
            return Err(ScenarioError(format!(
                "scenario \"{name}\": the direction must lie in [0, 360] deg, got {pdof_deg}"
            )));
        }
        // the push (−cos θ, sin θ) turns clockwise with θ seen from above: by −Δθ about +z
        let turn_deg = -wrap_deg(pdof_deg - self.pdof_deg);
        let samples = if turn_deg == 0.0 {
            self.samples.clone()
        } else {
            turned_about_vertical(&self.samples, turn_deg.to_radians())
        };
        Ok(Scenario {
            name: name.to_string(),
            description: format!(
                "{}, turned to a principal direction of force of {pdof_deg}° (from {}°; no reference response)",
                self.description, self.pdof_deg
            ),
            load: LoadDirection::of_pdof(pdof_deg),
            pdof_deg: pdof_deg.rem_euclid(360.0),
            motion: PrescribedMotion::new(&samples),
            samples,
            reference: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::load_case::pdof_push_direction;
    use crate::units::G_M_PER_S2;

    /// Turning keeps T1's acceleration magnitude at every instant and turns its horizontal
    /// direction by the difference in direction: a rear pulse turned to 90° pushes T1 to +y
    /// as hard as it pushed it forward.
    #[test]
    fn a_turned_pulse_pushes_as_hard_in_the_new_direction() {
        for (base, to) in [
            ("rear-6.5g", 90.0),
            ("frontal-15g", 135.0),
            ("lateral-7g", 300.0),
        ] {
            let s = Scenario::by_name(base).unwrap();
            let t = s.turned_to("t", to).unwrap();
            let want = pdof_push_direction(to);
            let mut peak = 0.0f64;
            for ms in 0..200 {
                let time = ms as f64 * 1e-3;
                let (a, b) = (s.motion.eval(time), t.motion.eval(time));
                let (na, nb) = (
                    a.acceleration_m_per_s2.norm(),
                    b.acceleration_m_per_s2.norm(),
                );
                assert!(
                    (na - nb).abs() < 1e-6 * (1.0 + na),
                    "{base} at {ms} ms: {na} vs {nb}"
                );
                peak = peak.max(na);
            }
            // at the base pulse's peak the turned one points along the new direction
            let at = (0..200)
                .map(|ms| ms as f64 * 1e-3)
                .max_by(|x, y| {
                    let n = |t: f64| s.motion.eval(t).acceleration_m_per_s2.xy().norm();
                    n(*x).total_cmp(&n(*y))
                })
                .unwrap();
            let a = t.motion.eval(at).acceleration_m_per_s2;
            let along = (a.x * want[0] + a.y * want[1]) / a.xy().norm();
            assert!(along > 0.99, "{base} to {to}°: cos = {along}");
            assert!(peak > 5.0 * G_M_PER_S2, "{base}: a real pulse");
            assert_eq!(t.load, LoadDirection::of_pdof(to));
        }
    }

    /// A turned orientation is the same rotation about the turned axis: frontal T1 pitch
    /// turned to 90° becomes roll of the same angle (Rz(−90°)·Ry(θ)·Rz(90°) = Rx(θ)).
    #[test]
    fn pitch_turned_a_quarter_becomes_roll() {
        let mut s = MotionSamples::still(1e-3, 3);
        s.rotation_rad[1] = vec![0.0, 0.2, -0.4];
        let t = turned_about_vertical(&s, -std::f64::consts::FRAC_PI_2);
        for i in 0..3 {
            assert!((t.rotation_rad[0][i] - s.rotation_rad[1][i]).abs() < 1e-12);
            assert!(t.rotation_rad[1][i].abs() < 1e-12 && t.rotation_rad[2][i].abs() < 1e-12);
        }
    }

    #[test]
    fn no_turn_is_the_same_motion_and_bad_directions_are_refused() {
        let s = Scenario::by_name("frontal-12g").unwrap();
        let t = s.turned_to("frontal-12g@0deg", 0.0).unwrap();
        assert_eq!(t.samples.translation_m, s.samples.translation_m);
        assert_eq!(t.samples.rotation_rad, s.samples.rotation_rad);
        for bad in [-1.0, 361.0, f64::NAN] {
            let e = s.turned_to("x", bad).unwrap_err().0;
            assert!(e.contains("must lie in [0, 360] deg"), "{e}");
        }
    }
}
