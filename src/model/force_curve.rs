//! The tabulated force-deflection curve that ligaments share (toe region included).

/// Force against deflection on a uniform grid, linearly interpolated and extrapolated
/// with the last segment's slope. Pure: no state.
#[derive(Debug, Clone)]
pub struct ForceCurve {
    /// Grid step (m).
    step_m: f64,
    /// Force at each grid point (N).
    force_n: Vec<f64>,
    /// Strain energy ∫F dδ from 0 to each grid point (J).
    energy_j: Vec<f64>,
}

impl ForceCurve {
    pub fn new(step_m: f64, force_n: Vec<f64>) -> Self {
        let mut energy_j = vec![0.0; force_n.len()];
        for i in 1..force_n.len() {
            energy_j[i] = energy_j[i - 1] + 0.5 * (force_n[i] + force_n[i - 1]) * step_m;
        }
        ForceCurve {
            step_m,
            force_n,
            energy_j,
        }
    }

    /// Segment index and fraction within it; the last segment continues past the table.
    #[inline]
    fn locate(&self, deflection_m: f64) -> (usize, f64) {
        let s = deflection_m / self.step_m;
        let i = (s as usize).min(self.force_n.len() - 2);
        (i, s - i as f64)
    }

    /// Force (N) at a deflection (m); zero when slack.
    #[inline]
    pub fn force(&self, deflection_m: f64) -> f64 {
        if deflection_m <= 0.0 {
            return 0.0;
        }
        let (i, frac) = self.locate(deflection_m);
        self.force_n[i] + frac * (self.force_n[i + 1] - self.force_n[i])
    }

    /// Stiffness dF/dδ (N/m) at a deflection (m); zero when slack.
    #[inline]
    pub fn slope(&self, deflection_m: f64) -> f64 {
        if deflection_m <= 0.0 {
            return 0.0;
        }
        let (i, _) = self.locate(deflection_m);
        (self.force_n[i + 1] - self.force_n[i]) / self.step_m
    }

    /// Strain energy (J) stored at a deflection (m).
    pub fn energy(&self, deflection_m: f64) -> f64 {
        if deflection_m <= 0.0 {
            return 0.0;
        }
        let (i, frac) = self.locate(deflection_m);
        let dx = frac * self.step_m;
        let slope = (self.force_n[i + 1] - self.force_n[i]) / self.step_m;
        self.energy_j[i] + self.force_n[i] * dx + 0.5 * slope * dx * dx
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // hand-computed: grid 1 mm, forces 0, 10, 30 N
    fn curve() -> ForceCurve {
        ForceCurve::new(1e-3, vec![0.0, 10.0, 30.0])
    }

    #[test]
    fn force_is_zero_when_slack_and_interpolates_when_taut() {
        let c = curve();
        assert_eq!(c.force(-1e-3), 0.0);
        assert_eq!(c.force(0.0), 0.0);
        assert!((c.force(0.5e-3) - 5.0).abs() < 1e-12);
        assert!((c.force(1.5e-3) - 20.0).abs() < 1e-12);
        // past the table the last slope (20 N/mm) continues
        assert!((c.force(3e-3) - 50.0).abs() < 1e-9);
    }

    #[test]
    fn energy_is_the_integral_of_force() {
        let c = curve();
        // 0..1 mm: ½·10 N·1 mm = 5 mJ; 1..2 mm: ½(10+30)·1 mm = 20 mJ
        assert!((c.energy(1e-3) - 5e-3).abs() < 1e-12);
        assert!((c.energy(2e-3) - 25e-3).abs() < 1e-12);
        // the slope is the segment's: 10 then 20 N/mm, zero when slack
        assert_eq!(c.slope(-1e-3), 0.0);
        assert!((c.slope(0.5e-3) - 1e4).abs() < 1e-6 && (c.slope(2.5e-3) - 2e4).abs() < 1e-6);
        // numerical derivative of energy equals force
        let d = 1.3e-3;
        let h = 1e-7;
        let de = (c.energy(d + h) - c.energy(d - h)) / (2.0 * h);
        assert!((de - c.force(d)).abs() < 1e-6);
    }
}
