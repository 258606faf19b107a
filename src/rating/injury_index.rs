//! The neck injury index: one number for an impact from any direction, the mean of five
//! criteria, each the episode's peak over its injury threshold (1 at the threshold):
//!
//! | term | peak of | threshold |
//! |---|---|---|
//! | `nij` | Nij, upper-neck axial force and flexion-extension moment | 1 (Eppinger et al. 1999, NHTSA; 50th-percentile male) |
//! | `nic` | NIC × the impact's rearward share max(0, −cos PDOF) | 15 m²/s² (Boström et al. 1996) |
//! | `head_angular_accel` | resultant head angular acceleration | 1700 rad/s², AIS 2 onset |
//! | `ligament` | the most loaded ligament's force over its dynamic failure force | 2.7 × static failure |
//! | `iv_nic` | the largest IV-NIC of any level and direction over that level and direction's threshold mean | Ivancic et al. 2005; Panjabi et al. 2005 ([`super::iv_nic`]) |
//!
//! NIC is a rear-impact criterion, so only the rearward part of a pulse counts it; the
//! ligament and IV-NIC terms see bending and twisting in every direction, which Nij does not.
//! Each term is capped at [`TERM_CAP`], far past any injury, so that one wild sample cannot
//! swamp the mean. The index is built sample by sample ([`InjuryIndex::add`]) so that
//! the env's reward, paid as each peak grows, sums to exactly the index the report states.

use super::injury::{nij, NijIntercepts, DYNAMIC_FAILURE_FACTOR};
use super::iv_nic::{self, iv_nic};
use crate::model::{Model, RotationLimits, ROTATION_DIRECTIONS};
use crate::scenario::pdof_push_direction;
use crate::units::G_M_PER_S2;
use serde::Serialize;

/// The terms, in the order of [`IndexTerms::values`].
pub const TERM_NAMES: [&str; 5] = ["nij", "nic", "head_angular_accel", "ligament", "iv_nic"];
/// NIC threshold (m²/s², Boström et al. 1996).
pub const NIC_THRESHOLD_M2_S2: f64 = 15.0;
/// Head angular acceleration at the onset of AIS 2 (rad/s²).
pub const ANGULAR_ACCEL_THRESHOLD_RAD_S2: f64 = 1700.0;
/// Most a term counts: five times its threshold.
pub const TERM_CAP: f64 = 5.0;

/// Each term of the index (dimensionless, 1 at its threshold) and their mean.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct IndexTerms {
    pub nij: f64,
    pub nic: f64,
    pub head_angular_accel: f64,
    pub ligament: f64,
    pub iv_nic: f64,
    /// The mean of the five terms: the injury index.
    pub index: f64,
}

impl IndexTerms {
    pub fn values(&self) -> [f64; 5] {
        [
            self.nij,
            self.nic,
            self.head_angular_accel,
            self.ligament,
            self.iv_nic,
        ]
    }
}

/// One level's rotation columns (x, y, z), its physiological limits and, per direction of
/// [`ROTATION_DIRECTIONS`], its IV-NIC threshold mean.
#[derive(Debug, Clone)]
struct LevelColumns {
    rotation: [usize; 3],
    limits: RotationLimits,
    threshold_mean: [f64; 6],
}

/// Where the index reads a response row, for one model.
#[derive(Debug, Clone)]
pub struct IndexColumns {
    time_ms: usize,
    upper_neck_fz: usize,
    upper_neck_my: usize,
    t1_x_accel: usize,
    head_x_accel: usize,
    head_rot_accel: [usize; 3],
    /// (column, dynamic failure force (N)) per ligament.
    ligaments: Vec<(usize, f64)>,
    levels: Vec<LevelColumns>,
}

impl IndexColumns {
    /// An error if the model gives no physiological limits and its flexibility test fails.
    pub fn new(model: &Model) -> Result<Self, String> {
        let at = crate::responses::column_positions(model);
        let xyz = |f: &dyn Fn(&str) -> String| ["x", "y", "z"].map(|a| at(&f(a)));
        let limits = iv_nic::limits(model)?;
        Ok(IndexColumns {
            time_ms: at("time_ms"),
            upper_neck_fz: at("upper_neck_fz_n"),
            upper_neck_my: at("upper_neck_my_nm"),
            t1_x_accel: at("t1_x_accel_g"),
            head_x_accel: at("head_x_accel_g"),
            head_rot_accel: xyz(&|a| format!("head_{a}_rot_accel_rad_s2")),
            ligaments: model
                .ligaments
                .iter()
                .map(|l| {
                    (
                        at(&format!("ligament_{}_n", l.name)),
                        DYNAMIC_FAILURE_FACTOR * l.failure_force_n,
                    )
                })
                .collect(),
            levels: model
                .levels
                .iter()
                .zip(limits)
                .map(|(level, limits)| LevelColumns {
                    rotation: xyz(&|a| format!("level_{}_{a}_rot_deg", level.name)),
                    limits,
                    threshold_mean: ROTATION_DIRECTIONS
                        .map(|(direction, ..)| iv_nic::threshold(direction, &level.name).mean),
                })
                .collect(),
        })
    }

    /// The physiological limits per level, in the order of `model.levels`.
    pub fn limits(&self) -> Vec<RotationLimits> {
        self.levels.iter().map(|l| l.limits).collect()
    }
}

/// The index of one run so far, fed one response row at a time.
#[derive(Debug, Clone)]
pub struct InjuryIndex {
    /// The rearward share of the impact, max(0, −cos PDOF), that NIC counts with.
    rear_share: f64,
    intercepts: NijIntercepts,
    /// (time (ms), relative x acceleration (m/s²)) of the previous row, for NIC's integral.
    previous: Option<(f64, f64)>,
    nic_velocity_m_s: f64,
    terms: IndexTerms,
}

impl InjuryIndex {
    /// A run of an impact from principal direction of force `pdof_deg`.
    pub fn new(pdof_deg: f64) -> Self {
        InjuryIndex {
            rear_share: pdof_push_direction(pdof_deg)[0].max(0.0),
            intercepts: NijIntercepts::default(),
            previous: None,
            nic_velocity_m_s: 0.0,
            terms: IndexTerms::default(),
        }
    }

    /// The terms and the index over the rows added so far.
    pub fn terms(&self) -> IndexTerms {
        self.terms
    }

    /// Take one response row in.
    pub fn add(&mut self, columns: &IndexColumns, row: &[f64]) {
        let t = &mut self.terms;
        let grow = |term: &mut f64, value: f64| *term = term.max(value.min(TERM_CAP));
        let n = nij(
            &[row[columns.upper_neck_fz]],
            &[row[columns.upper_neck_my]],
            &self.intercepts,
        );
        grow(&mut t.nij, n.value);

        // NIC = 0.2·a_rel + v_rel², v_rel the trapezoid integral of a_rel from rest
        let time_ms = row[columns.time_ms];
        let a_rel = (row[columns.t1_x_accel] - row[columns.head_x_accel]) * G_M_PER_S2;
        if let Some((t0, a0)) = self.previous {
            self.nic_velocity_m_s += 0.5 * (time_ms - t0) * 1e-3 * (a_rel + a0);
        }
        self.previous = Some((time_ms, a_rel));
        if self.rear_share > 0.0 {
            let nic = 0.2 * a_rel + self.nic_velocity_m_s.powi(2);
            grow(&mut t.nic, self.rear_share * nic / NIC_THRESHOLD_M2_S2);
        }

        let [ax, ay, az] = columns.head_rot_accel.map(|c| row[c]);
        let angular = (ax * ax + ay * ay + az * az).sqrt();
        grow(
            &mut t.head_angular_accel,
            angular / ANGULAR_ACCEL_THRESHOLD_RAD_S2,
        );

        for &(c, failure_n) in &columns.ligaments {
            grow(&mut t.ligament, row[c] / failure_n);
        }

        for level in &columns.levels {
            let values = iv_nic(level.rotation.map(|c| row[c]), &level.limits);
            for (v, threshold) in values.iter().zip(level.threshold_mean) {
                grow(&mut t.iv_nic, v / threshold);
            }
        }
        t.index = t.values().iter().sum::<f64>() / TERM_NAMES.len() as f64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A response row of zeros but for the named columns.
    fn row_with(model: &Model, set: &[(&str, f64)]) -> Vec<f64> {
        let names = crate::responses::columns(model);
        let mut row = vec![0.0; names.len()];
        for (n, v) in set {
            row[names.iter().position(|c| c == n).unwrap()] = *v;
        }
        row
    }

    /// Each term is its peak over its threshold: a ligament at half its dynamic failure force,
    /// C7–T1 bent left to IV-NIC 2 (half its side-impact threshold of 4.0, Panjabi et al.
    /// 2005), Nij 0.5, 850 rad/s² (half of AIS 2 onset).
    #[test]
    fn each_term_is_the_peak_over_its_threshold_and_the_index_their_mean() {
        let model = Model::default_model();
        let c = IndexColumns::new(&model).unwrap();
        let lig = &model.ligaments[0];
        let half_failure = 0.5 * DYNAMIC_FAILURE_FACTOR * lig.failure_force_n;
        let c7_t1 = model.levels.iter().position(|l| l.name == "C7_T1").unwrap();
        let limits = model.physiological_limits.as_ref().unwrap()[c7_t1];
        let half_threshold_deg = -0.5 * 4.0 * limits.lateral_left_deg;
        let mut index = InjuryIndex::new(0.0);
        let lig_col = format!("ligament_{}_n", lig.name);
        index.add(
            &c,
            &row_with(
                &model,
                &[
                    ("time_ms", 0.0),
                    (&lig_col, half_failure),
                    ("level_C7_T1_x_rot_deg", half_threshold_deg),
                    ("upper_neck_fz_n", 3403.0),
                    ("head_y_rot_accel_rad_s2", 850.0),
                ],
            ),
        );
        // a later, smaller sample lowers nothing
        index.add(&c, &row_with(&model, &[("time_ms", 1.0), (&lig_col, 1.0)]));
        let t = index.terms();
        for (name, v) in [
            ("nij", t.nij),
            ("ligament", t.ligament),
            ("iv_nic", t.iv_nic),
            ("head_angular_accel", t.head_angular_accel),
        ] {
            assert!((v - 0.5).abs() < 1e-12, "{name} = {v}");
        }
        assert_eq!(t.nic, 0.0, "a frontal impact counts no NIC");
        assert!((t.index - 2.0 / 5.0).abs() < 1e-12);
    }

    /// NIC counts with the rearward share: in full at 180°, not at all at 90° or 0°, and it
    /// matches the hand value of a constant relative acceleration (0.2·10 + (10·0.1)² = 3 m²/s²).
    #[test]
    fn nic_counts_in_rear_impacts_only() {
        let model = Model::default_model();
        let c = IndexColumns::new(&model).unwrap();
        let nic_term = |pdof: f64| {
            let mut index = InjuryIndex::new(pdof);
            for ms in 0..=100 {
                let row = row_with(
                    &model,
                    &[("time_ms", ms as f64), ("t1_x_accel_g", 10.0 / G_M_PER_S2)],
                );
                index.add(&c, &row);
            }
            index.terms().nic
        };
        assert!((nic_term(180.0) - 3.0 / 15.0).abs() < 1e-9);
        assert!((nic_term(135.0) - 0.5f64.sqrt() * 3.0 / 15.0).abs() < 1e-9);
        assert_eq!(nic_term(90.0), 0.0);
        assert_eq!(nic_term(0.0), 0.0);
    }

    #[test]
    fn a_term_is_capped() {
        let model = Model::default_model();
        let c = IndexColumns::new(&model).unwrap();
        let mut index = InjuryIndex::new(0.0);
        index.add(&c, &row_with(&model, &[("upper_neck_fz_n", 1e9)]));
        assert_eq!(index.terms().nij, TERM_CAP);
    }
}
