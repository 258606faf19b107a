//! The verdict on one run: ISO/TS 18571 rating of every reference channel (the NBDL head
//! channels, or a PMHS case's angles and loads) against the scenario's reference, the time
//! inside its corridor, peak responses, and injury criteria.

use super::effort::{run_effort, Effort};
use super::injury::{self, NijIntercepts, RANGE_OF_MOTION_DEG};
use super::injury_index::{IndexColumns, IndexTerms, InjuryIndex};
use super::iso18571::{self, IsoScores};
use super::iv_nic::{self, LevelIvNic, PastThreshold};
use crate::model::{Model, ROTATION_DIRECTIONS};
use crate::responses::ResponseTable;
use crate::scenario::{ReferenceResponse, Scenario};
use crate::signal::cfc_filter;
use crate::units::G_M_PER_S2;
use serde::Serialize;
use std::collections::BTreeMap;

/// The channel frequency class a channel is filtered with before rating, model and reference
/// alike (SAE J211): CFC 180 on accelerations; on the load cell, CFC 60 on forces and 180 on
/// moments, as the SAFER catalogue filters the Kang cell's. Other channels are not filtered.
pub fn rating_cfc(channel: &str) -> Option<f64> {
    if channel.contains("accel") || channel.starts_with("load_cell_m") {
        Some(180.0)
    } else if channel.starts_with("load_cell_f") {
        Some(60.0)
    } else {
        None
    }
}

/// RewardColumns whose peaks are reported (signed value of largest magnitude).
const PEAK_COLUMNS: [&str; 14] = [
    "head_y_rot_deg",
    "head_rel_t1_y_rot_deg",
    "head_rel_t1_x_rot_deg",
    "neck_y_rot_deg",
    "neck_x_rot_deg",
    "head_x_accel_g",
    "head_y_accel_g",
    "head_z_accel_g",
    "head_y_rot_accel_rad_s2",
    "head_x_disp_mm",
    "head_z_disp_mm",
    "oc_x_t1_mm",
    "upper_neck_fz_n",
    "upper_neck_my_nm",
];

#[derive(Debug, Clone, Serialize)]
pub struct RunRating {
    pub scenario: String,
    pub controller: String,
    /// ISO/TS 18571 scores per rated channel; empty without a reference.
    pub channels: BTreeMap<String, IsoScores>,
    /// Fraction (0..1) of the rated 1 ms samples with |model − reference| ≤ band (the
    /// corridor reference ± SD or half-width), per rated channel that has a band.
    pub inside_corridor: BTreeMap<String, f64>,
    /// Mean R over the rated channels; `None` without a reference.
    pub overall: Option<f64>,
    /// Why nothing was rated, or which head channels were left out because the reference
    /// lacks them (e.g. a channel that is wrong in the source record).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    pub peaks: BTreeMap<String, f64>,
    pub injury: InjuryReport,
    /// The controller's effort over the run (mean u², and its time integral).
    pub effort: Effort,
}

#[derive(Debug, Clone, Serialize)]
pub struct InjuryReport {
    pub hic15: f64,
    pub hic36: f64,
    pub head_angular_accel_peak_rad_s2: f64,
    pub head_angular_accel_ais: u8,
    pub nij: f64,
    pub nij_mode: &'static str,
    /// Peak NIC (m²/s²); the rear-impact threshold is 15.
    pub nic_m2_s2: f64,
    pub upper_neck_tension_peak_n: f64,
    pub upper_neck_compression_peak_n: f64,
    pub upper_neck_flexion_peak_nm: f64,
    pub upper_neck_extension_peak_nm: f64,
    /// Peak ligament force, % of its dynamic failure force (2.7 × static), per ligament.
    pub ligament_percent_of_dynamic_failure: BTreeMap<String, f64>,
    pub ligament_worst: (String, f64),
    /// Peak disc/articulation loads per level: axial compression (N), shear (N), bending moment (N·m).
    pub disc_peaks: BTreeMap<String, DiscPeaks>,
    pub facet_peak_n: BTreeMap<String, f64>,
    /// Peak intervertebral rotation as % of the representative range of motion, per level.
    pub rotation_percent_of_rom: BTreeMap<String, RomShare>,
    /// Per level, the peak IV-NIC in each direction: rotation over the level's physiological
    /// limit in that direction ([`super::iv_nic`]).
    pub iv_nic: BTreeMap<String, LevelIvNic>,
    /// Every level and direction whose peak IV-NIC passed its cited threshold's mean.
    pub iv_nic_past_threshold: Vec<PastThreshold>,
    /// The neck injury index of an impact from any direction and its five terms (each 1 at
    /// its threshold; see [`super::injury_index`]).
    pub injury_index: IndexTerms,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct DiscPeaks {
    pub compression_n: f64,
    pub shear_n: f64,
    pub moment_nm: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct RomShare {
    /// (max flexion − max extension) over the flexion-extension range.
    pub flexion_extension: f64,
    pub lateral_bending: f64,
    pub axial_rotation: f64,
}

fn col(table: &ResponseTable, name: &str) -> Vec<f64> {
    table
        .column(name)
        .unwrap_or_else(|| panic!("responses lack {name}"))
}

fn max_of(v: &[f64]) -> f64 {
    v.iter().fold(f64::NEG_INFINITY, |m, x| m.max(*x))
}

fn min_of(v: &[f64]) -> f64 {
    v.iter().fold(f64::INFINITY, |m, x| m.min(*x))
}

/// A reference channel resampled (linearly) onto the run's sample times, cut to the shorter.
pub(crate) fn on_run_times(reference: &[f64], reference_step_s: f64, times_s: &[f64]) -> Vec<f64> {
    let last = (reference.len() - 1) as f64 * reference_step_s;
    times_s
        .iter()
        .take_while(|&&t| t <= last + 1e-9)
        .map(|&t| {
            let s = t / reference_step_s;
            let i = (s as usize).min(reference.len() - 2);
            reference[i] + (s - i as f64) * (reference[i + 1] - reference[i])
        })
        .collect()
}

/// Fraction of samples with |simulated − target| ≤ band.
fn fraction_inside(target: &[f64], simulated: &[f64], band: &[f64]) -> f64 {
    let n = target.len().min(simulated.len()).min(band.len());
    let inside = (0..n)
        .filter(|&i| (simulated[i] - target[i]).abs() <= band[i])
        .count();
    inside as f64 / n.max(1) as f64
}

/// Per channel: ISO/TS 18571 scores, and the fraction of time inside the band.
type ChannelRatings = (BTreeMap<String, IsoScores>, BTreeMap<String, f64>);

/// Rate every reference channel; each is named after the response column it is rated against.
fn rate_channels(
    table: &ResponseTable,
    reference: &ReferenceResponse,
) -> Result<ChannelRatings, String> {
    let times: Vec<f64> = col(table, "time_ms").iter().map(|t| t * 1e-3).collect();
    let step_s = times[1] - times[0];
    let mut scores = BTreeMap::new();
    let mut inside = BTreeMap::new();
    for (name, measured) in &reference.channels {
        let mut target = on_run_times(measured, reference.step_s, &times);
        let mut simulated = table
            .column(name)
            .ok_or_else(|| format!("{name}: the reference channel is not a response column"))?;
        simulated.truncate(target.len());
        if let Some(cfc) = rating_cfc(name) {
            target = cfc_filter(&target, step_s, cfc);
            simulated = cfc_filter(&simulated, step_s, cfc);
        }
        // the rated part: filtered first, as a whole record is, then cut
        if let Some(end_s) = reference.rated_until_s(name) {
            let n = times.iter().take_while(|&&t| t <= end_s + 1e-9).count();
            target.truncate(n);
            simulated.truncate(n);
        }
        if let Some(sd) = reference.sd(name) {
            let band = on_run_times(sd, reference.step_s, &times);
            inside.insert(name.clone(), fraction_inside(&target, &simulated, &band));
        }
        scores.insert(
            name.clone(),
            iso18571::rate(&target, &simulated, step_s).map_err(|e| format!("{name}: {e}"))?,
        );
    }
    Ok((scores, inside))
}

fn injury_report(
    model: &Model,
    table: &ResponseTable,
    pdof_deg: f64,
) -> Result<InjuryReport, String> {
    let step_s = (col(table, "time_ms")[1] - col(table, "time_ms")[0]) * 1e-3;
    let resultant = |names: [&str; 3]| -> Vec<f64> {
        let c = names.map(|n| col(table, n));
        (0..c[0].len())
            .map(|i| (c[0][i].powi(2) + c[1][i].powi(2) + c[2][i].powi(2)).sqrt())
            .collect()
    };
    let head_accel_g = resultant(["head_x_accel_g", "head_y_accel_g", "head_z_accel_g"]);
    let angular = resultant([
        "head_x_rot_accel_rad_s2",
        "head_y_rot_accel_rad_s2",
        "head_z_rot_accel_rad_s2",
    ]);
    let (fz, my) = (
        col(table, "upper_neck_fz_n"),
        col(table, "upper_neck_my_nm"),
    );
    let nij = injury::nij(&fz, &my, &NijIntercepts::default());
    let in_m_s2 = |n: &str| {
        col(table, n)
            .iter()
            .map(|a| a * G_M_PER_S2)
            .collect::<Vec<f64>>()
    };

    let ligament_percent: BTreeMap<String, f64> = model
        .ligaments
        .iter()
        .map(|l| {
            (
                l.name.clone(),
                injury::percent_of_dynamic_failure(
                    max_of(&col(table, &format!("ligament_{}_n", l.name))),
                    l.failure_force_n,
                ),
            )
        })
        .collect();
    let worst = ligament_percent
        .iter()
        .fold(("".to_string(), 0.0), |w, (n, &p)| {
            if p > w.1 {
                (n.clone(), p)
            } else {
                w
            }
        });
    let disc_peaks = model
        .bushings
        .iter()
        .map(|b| {
            let c = |w: &str| col(table, &format!("bushing_{}_{w}", b.name));
            let (fx, fy, fz, mx, my, mz) = (
                c("fx_n"),
                c("fy_n"),
                c("fz_n"),
                c("mx_nm"),
                c("my_nm"),
                c("mz_nm"),
            );
            let peak =
                |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max(x.hypot(*y)));
            let moment = (0..mx.len()).fold(0.0f64, |m, i| {
                m.max((mx[i].powi(2) + my[i].powi(2) + mz[i].powi(2)).sqrt())
            });
            // the force on the upper body points up (+z) when the disc is compressed
            (
                b.name.clone(),
                DiscPeaks {
                    compression_n: max_of(&fz).max(0.0),
                    shear_n: peak(&fx, &fy),
                    moment_nm: moment,
                },
            )
        })
        .collect();
    let facet_peak_n = model
        .facets
        .iter()
        .map(|f| {
            (
                f.name.clone(),
                max_of(&col(table, &format!("facet_{}_n", f.name))),
            )
        })
        .collect();
    let rotation_percent_of_rom = RANGE_OF_MOTION_DEG
        .iter()
        .filter(|(level, _)| model.levels.iter().any(|l| l.name == *level))
        .map(|(level, [fe, lb, ar])| {
            let c = |axis: &str| col(table, &format!("level_{level}_{axis}_rot_deg"));
            let (x, y, z) = (c("x"), c("y"), c("z"));
            let peak_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, a| m.max(a.abs()));
            let share = RomShare {
                flexion_extension: 100.0 * (max_of(&y).max(0.0) - min_of(&y).min(0.0)) / fe,
                lateral_bending: 100.0 * peak_abs(&x) / lb,
                axial_rotation: 100.0 * peak_abs(&z) / ar,
            };
            (level.to_string(), share)
        })
        .collect();

    let columns = IndexColumns::new(model)?;
    let (iv_nic, iv_nic_past_threshold) = iv_nic::run_peaks(model, &columns.limits(), table);
    Ok(InjuryReport {
        hic15: injury::hic(&head_accel_g, step_s, 0.015),
        hic36: injury::hic(&head_accel_g, step_s, 0.036),
        head_angular_accel_peak_rad_s2: max_of(&angular),
        head_angular_accel_ais: injury::head_angular_ais(max_of(&angular)),
        nij: nij.value,
        nij_mode: nij.mode,
        nic_m2_s2: injury::nic(&in_m_s2("t1_x_accel_g"), &in_m_s2("head_x_accel_g"), step_s),
        upper_neck_tension_peak_n: max_of(&fz).max(0.0),
        upper_neck_compression_peak_n: (-min_of(&fz)).max(0.0),
        upper_neck_flexion_peak_nm: max_of(&my).max(0.0),
        upper_neck_extension_peak_nm: (-min_of(&my)).max(0.0),
        ligament_percent_of_dynamic_failure: ligament_percent,
        ligament_worst: worst,
        disc_peaks,
        facet_peak_n,
        rotation_percent_of_rom,
        iv_nic,
        iv_nic_past_threshold,
        injury_index: injury_index(&columns, table, pdof_deg),
    })
}

/// The injury index of a whole run, fed row by row as the env feeds it.
fn injury_index(columns: &IndexColumns, table: &ResponseTable, pdof_deg: f64) -> IndexTerms {
    let mut index = InjuryIndex::new(pdof_deg);
    for row in table.rows() {
        index.add(columns, row);
    }
    index.terms()
}

/// Rate one run of `controller` on `scenario`.
pub fn rate_run(
    model: &Model,
    scenario: &Scenario,
    controller: &str,
    table: &ResponseTable,
) -> Result<RunRating, String> {
    if table.len() < 10 {
        return Err(format!(
            "the run has {} samples; rating needs at least 10",
            table.len()
        ));
    }
    let ((channels, inside_corridor), note) = match &scenario.reference {
        Some(reference) => {
            let lacking = reference.lacking();
            let note = (!lacking.is_empty()).then(|| {
                format!(
                    "not rated, the reference of {} lacks {}: {}",
                    scenario.name,
                    if lacking.len() == 1 { "it" } else { "them" },
                    lacking.join(", ")
                )
            });
            (rate_channels(table, reference)?, note)
        }
        None => (
            (BTreeMap::new(), BTreeMap::new()),
            Some(format!(
                "no reference corridor exists for {}: only injury criteria are rated",
                scenario.name
            )),
        ),
    };
    let overall = (!channels.is_empty())
        .then(|| channels.values().map(|s| s.r).sum::<f64>() / channels.len() as f64);
    // the standard peaks and those of every rated channel (e.g. the PMHS level angles)
    let peaks = PEAK_COLUMNS
        .iter()
        .copied()
        .chain(channels.keys().map(String::as_str))
        .filter_map(|c| Some((c.to_string(), table.signed_peak(c)?)))
        .collect();
    Ok(RunRating {
        scenario: scenario.name.clone(),
        controller: controller.to_string(),
        channels,
        inside_corridor,
        overall,
        note,
        peaks,
        injury: injury_report(model, table, scenario.pdof_deg)?,
        effort: run_effort(model, table)?,
    })
}

/// Verbal grade of a rating on the scale a published FE neck study used with CORA:
/// excellent ≥ 0.86, good ≥ 0.65, fair ≥ 0.44, marginal ≥ 0.26, else unacceptable.
pub fn grade(r: f64) -> &'static str {
    match r {
        r if r >= 0.86 => "excellent",
        r if r >= 0.65 => "good",
        r if r >= 0.44 => "fair",
        r if r >= 0.26 => "marginal",
        _ => "unacceptable",
    }
}

/// A readable report of a rating.
pub fn describe(r: &RunRating) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(s, "{} / {}", r.scenario, r.controller);
    match (&r.overall, &r.note) {
        (Some(overall), _) => {
            let _ = writeln!(
                s,
                "\nISO/TS 18571                 R      Z     EP     EM     ES  inside corridor"
            );
            for (name, c) in &r.channels {
                let inside = r
                    .inside_corridor
                    .get(name)
                    .map_or("-".to_string(), |f| format!("{:.0} %", 100.0 * f));
                let _ = writeln!(
                    s,
                    "  {name:<27}{:5.3}  {:5.3}  {:5.3}  {:5.3}  {:5.3}  {inside:>6}",
                    c.r, c.z, c.ep, c.em, c.es
                );
            }
            let _ = writeln!(
                s,
                "  overall (mean R)           {overall:5.3}  {}",
                grade(*overall)
            );
            if let Some(note) = &r.note {
                let _ = writeln!(s, "  {note}");
            }
        }
        (None, note) => {
            let _ = writeln!(s, "\n{}", note.as_deref().unwrap_or("not rated"));
        }
    }
    let _ = writeln!(s, "\npeaks");
    for (name, v) in &r.peaks {
        let _ = writeln!(s, "  {name:<24}{v:10.1}");
    }
    let i = &r.injury;
    let _ = writeln!(s, "\ninjury criteria");
    let _ = writeln!(s, "  HIC15 {:.0}, HIC36 {:.0}", i.hic15, i.hic36);
    let _ = writeln!(
        s,
        "  head angular acceleration {:.0} rad/s² (AIS {})",
        i.head_angular_accel_peak_rad_s2, i.head_angular_accel_ais
    );
    let _ = writeln!(
        s,
        "  Nij {:.2} ({}), NIC {:.1} m²/s²",
        i.nij, i.nij_mode, i.nic_m2_s2
    );
    let _ = writeln!(
        s,
        "  upper neck: tension {:.0} N, compression {:.0} N, flexion {:.1} N·m, extension {:.1} N·m",
        i.upper_neck_tension_peak_n, i.upper_neck_compression_peak_n, i.upper_neck_flexion_peak_nm, i.upper_neck_extension_peak_nm
    );
    let _ = writeln!(
        s,
        "  most loaded ligament {} at {:.0} % of its dynamic failure force",
        i.ligament_worst.0, i.ligament_worst.1
    );
    let (level, share) = i
        .rotation_percent_of_rom
        .iter()
        .fold(("", 0.0), |w, (l, r)| {
            if r.flexion_extension > w.1 {
                (l.as_str(), r.flexion_extension)
            } else {
                w
            }
        });
    let _ = writeln!(
        s,
        "  largest flexion-extension excursion {level} at {share:.0} % of its range of motion"
    );
    let _ = writeln!(
        s,
        "\nIV-NIC: peak rotation over the level's 1.5 N·m limit (`neckgym flexibility`)\n  level   {}",
        ROTATION_DIRECTIONS.map(|d| format!("{:>13}", d.0)).join(" ")
    );
    for (level, by_direction) in i.iv_nic.iter().rev() {
        let row: Vec<String> = ROTATION_DIRECTIONS
            .iter()
            .map(|d| format!("{:13.2}", by_direction[d.0]))
            .collect();
        let _ = writeln!(s, "  {level:<7} {}", row.join(" "));
    }
    if i.iv_nic_past_threshold.is_empty() {
        let _ = writeln!(s, "  no level past its threshold");
    }
    for p in &i.iv_nic_past_threshold {
        let bounds = p
            .threshold
            .bounds
            .map_or(String::new(), |(lo, hi)| format!(" ({lo:.1}–{hi:.1})"));
        let _ = writeln!(
            s,
            "  {} {} {:.2} past its threshold {:.1}{bounds}{}: {}",
            p.level,
            p.direction,
            p.iv_nic,
            p.threshold.mean,
            if p.past_upper_bound {
                ", past the upper bound"
            } else {
                ""
            },
            p.threshold.source
        );
    }
    let _ = writeln!(
        s,
        "\neffort: mean u² {:.3} over muscles and time, ∫ u² dt {:.4} s",
        r.effort.mean_u2, r.effort.integral_u2_s
    );
    s
}
