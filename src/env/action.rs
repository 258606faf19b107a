//! From an action vector to one neural excitation per muscle, and back (for recipes).

use super::config::{ActionGroups, ActionScale};
use crate::model::{Muscle, Side};

/// Functional groups by muscle-name stem (Mortensen 2018 names), in action order.
const FUNCTIONAL_GROUPS: [(&str, &[&str]); 10] = [
    (
        "hyoid",
        &[
            "digastric",
            "geniohyoid",
            "mylohyoid",
            "stylohyoid",
            "sterno_hyoid",
            "sternothyroid",
            "omo_hyoid",
        ],
    ),
    (
        "sternocleidomastoid",
        &["stern_mast", "cleid_mast", "cleid_occ"],
    ),
    ("scalenes", &["scalenus"]),
    ("longus", &["long_cap", "long_col"]),
    ("trapezius", &["trap_"]),
    ("splenius", &["splen_"]),
    ("semispinalis", &["semi_"]),
    ("levator_scapulae", &["levator"]),
    ("erector", &["longissi", "iliocost"]),
    ("suboccipital", &["rectcap", "obl_cap"]),
];

fn functional_group(name: &str) -> Option<&'static str> {
    let lower = name.to_lowercase();
    FUNCTIONAL_GROUPS
        .iter()
        .find(|(_, stems)| stems.iter().any(|s| lower.starts_with(s)))
        .map(|(g, _)| *g)
}

fn side_suffix(side: Side) -> &'static str {
    match side {
        Side::Left => "_L",
        Side::Right => "_R",
    }
}

/// The pair name of a muscle: its name without the left-side suffix.
fn pair_name(m: &Muscle) -> &str {
    m.name.strip_suffix("_L").unwrap_or(&m.name)
}

#[derive(Debug, Clone)]
pub struct ActionMap {
    pub scale: ActionScale,
    /// Name of each action component.
    pub names: Vec<String>,
    /// Action component driving each muscle.
    pub component_of_muscle: Vec<usize>,
}

impl ActionMap {
    pub fn new(
        muscles: &[Muscle],
        groups: ActionGroups,
        scale: ActionScale,
    ) -> Result<Self, String> {
        let mut names: Vec<String> = Vec::new();
        let mut component_of_muscle = Vec::with_capacity(muscles.len());
        for m in muscles {
            let key = match groups {
                ActionGroups::Muscles => m.name.clone(),
                ActionGroups::Pairs => pair_name(m).to_string(),
                ActionGroups::Groups | ActionGroups::SymmetricGroups => {
                    let g = functional_group(&m.name).ok_or_else(|| {
                        format!(
                            "action_groups: muscle {} belongs to no functional group (known stems: {})",
                            m.name,
                            FUNCTIONAL_GROUPS
                                .iter()
                                .flat_map(|(_, s)| s.iter())
                                .copied()
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    })?;
                    if groups == ActionGroups::Groups {
                        format!("{g}{}", side_suffix(m.side))
                    } else {
                        g.to_string()
                    }
                }
            };
            let index = names.iter().position(|n| *n == key).unwrap_or_else(|| {
                names.push(key);
                names.len() - 1
            });
            component_of_muscle.push(index);
        }
        Ok(ActionMap {
            scale,
            names,
            component_of_muscle,
        })
    }

    pub fn len(&self) -> usize {
        self.names.len()
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Bounds of each action component.
    pub fn bounds(&self) -> (f32, f32) {
        match self.scale {
            ActionScale::Unit => (0.0, 1.0),
            ActionScale::Symmetric => (-1.0, 1.0),
        }
    }

    /// Reject a wrong length or a non-finite component, naming it.
    pub fn check(&self, action: &[f32]) -> Result<(), String> {
        if action.len() != self.len() {
            return Err(format!(
                "action has {} components; this env expects {} ({})",
                action.len(),
                self.len(),
                if self.len() == self.component_of_muscle.len() {
                    "one excitation per muscle".to_string()
                } else {
                    "one per action group, see action_names".to_string()
                }
            ));
        }
        if let Some((i, a)) = action.iter().enumerate().find(|(_, a)| !a.is_finite()) {
            return Err(format!(
                "action component {i} ({}) is {a}: actions must be finite",
                self.names[i]
            ));
        }
        Ok(())
    }

    /// Action components outside the bounds (they are clipped).
    pub fn out_of_bounds(&self, action: &[f32]) -> u32 {
        let (lo, hi) = self.bounds();
        action.iter().filter(|&&a| a < lo || a > hi).count() as u32
    }

    /// Write each muscle's excitation; components outside the bounds are clipped.
    pub fn excitations(&self, action: &[f32], excitations: &mut [f64]) {
        let (lo, hi) = self.bounds();
        for (u, &c) in excitations.iter_mut().zip(&self.component_of_muscle) {
            let a = action[c].clamp(lo, hi) as f64;
            *u = match self.scale {
                ActionScale::Unit => a,
                ActionScale::Symmetric => 0.5 * (a + 1.0),
            };
        }
    }

    /// Write each muscle's excitation as a correction of `baseline` (one u per muscle):
    /// u = baseline + scale·a, clipped to [0, 1]; components outside [−1, 1] are clipped.
    pub fn corrected_excitations(
        &self,
        action: &[f32],
        baseline: &[f64],
        scale: f64,
        excitations: &mut [f64],
    ) {
        for ((u, &c), &b) in excitations
            .iter_mut()
            .zip(&self.component_of_muscle)
            .zip(baseline)
        {
            *u = (b + scale * action[c].clamp(-1.0, 1.0) as f64).clamp(0.0, 1.0);
        }
    }

    /// The action that sets these excitations; fails if muscles sharing a component differ.
    pub fn action_for(&self, excitations: &[f64], muscles: &[Muscle]) -> Result<Vec<f32>, String> {
        let mut action: Vec<Option<f64>> = vec![None; self.len()];
        for (i, (&u, &c)) in excitations
            .iter()
            .zip(&self.component_of_muscle)
            .enumerate()
        {
            match action[c] {
                Some(v) if (v - u).abs() > 1e-12 => {
                    return Err(format!(
                        "muscles {} and others in action group {} need different excitations ({v} and {u}); use finer action_groups",
                        muscles[i].name, self.names[c]
                    ))
                }
                _ => action[c] = Some(u),
            }
        }
        Ok(action
            .into_iter()
            .map(|u| {
                let u = u.unwrap_or(0.0);
                (match self.scale {
                    ActionScale::Unit => u,
                    ActionScale::Symmetric => 2.0 * u - 1.0,
                }) as f32
            })
            .collect())
    }
}
