//! Activation dynamics: two first-order stages in series (MADYMO set): neural excitation
//! u → excitation state E (τne), then E → active state A (τac rising, τda falling).
//! Integrated exactly over a step (exponential update), so any step is stable.

use super::file::HillParameters;

/// Per-step decay factors 1 − exp(−dt/τ) for a given step, computed once per model.
#[derive(Debug, Clone, Copy)]
pub struct ActivationRates {
    neural: f64,
    rising: f64,
    falling: f64,
    velocity_filter: f64,
    /// ∫ over the step of the filter's impulse response times the ramp s/dt: 1 − (τ/dt)(1 − e^(−dt/τ)).
    velocity_filter_ramp_end: f64,
}

impl ActivationRates {
    pub fn new(p: &HillParameters, timestep_s: f64) -> Self {
        let gain = |tau: f64| 1.0 - (-timestep_s / tau).exp();
        ActivationRates {
            neural: gain(p.neural_time_constant_s),
            rising: gain(p.activation_time_constant_s),
            falling: gain(p.deactivation_time_constant_s),
            velocity_filter: gain(p.velocity_filter_time_constant_s),
            velocity_filter_ramp_end: 1.0
                - p.velocity_filter_time_constant_s / timestep_s
                    * gain(p.velocity_filter_time_constant_s),
        }
    }

    /// Advance excitation state and active state by one step for neural excitation `u`.
    #[inline]
    pub fn advance(&self, u: f64, excitation_state: &mut f64, active_state: &mut f64) {
        *excitation_state += (u - *excitation_state) * self.neural;
        let rate = if *excitation_state > *active_state {
            self.rising
        } else {
            self.falling
        };
        *active_state += (*excitation_state - *active_state) * rate;
    }

    /// The velocity filter's exact weights over one step for an input that ramps linearly from
    /// its start value to its end value: filtered += (w_start·start + w_end·end) − (1 − e^(−dt/τ))·filtered.
    pub fn velocity_filter_ramp_weights(&self) -> (f64, f64) {
        (
            self.velocity_filter - self.velocity_filter_ramp_end,
            self.velocity_filter_ramp_end,
        )
    }

    /// Advance a low-passed velocity by one step whose input ramps from `start` to `end`.
    #[inline]
    pub fn filter_velocity_ramp(&self, start: f64, end: f64, filtered: &mut f64) {
        let (w_start, w_end) = self.velocity_filter_ramp_weights();
        *filtered += w_start * start + w_end * end - self.velocity_filter * *filtered;
    }

    /// Advance a low-passed velocity towards `velocity` by one step.
    #[inline]
    pub fn filter_velocity(&self, velocity: f64, filtered: &mut f64) {
        *filtered += (velocity - *filtered) * self.velocity_filter;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Active state after `t` s of a unit step in u from rest.
    fn step_response(t: f64, dt: f64) -> f64 {
        let rates = ActivationRates::new(&HillParameters::default(), dt);
        let (mut e, mut a) = (0.0, 0.0);
        for _ in 0..(t / dt).round() as usize {
            rates.advance(1.0, &mut e, &mut a);
        }
        a
    }

    #[test]
    fn step_response_is_that_of_two_first_order_lags() {
        // A(t) = 1 − (τ1 e^(−t/τ1) − τ2 e^(−t/τ2))/(τ1 − τ2), τ1 = 45 ms, τ2 = 10 ms
        let exact =
            |t: f64| 1.0 - (0.045 * (-t / 0.045).exp() - 0.010 * (-t / 0.010).exp()) / 0.035;
        for t in [0.01, 0.055, 0.1, 0.2] {
            assert!((step_response(t, 2e-4) - exact(t)).abs() < 2e-3, "t = {t}");
        }
    }

    #[test]
    fn a_step_in_u_brings_a_to_63_percent_55_ms_after_onset() {
        // a step in u brings A near its maximum about 55 ms after onset: with the MADYMO set's
        // constants that is one effective time constant, τne + τac = 55 ms (1 − 1/e)
        let a = step_response(0.055, 2e-4);
        assert!((a - (1.0 - (-1.0f64).exp())).abs() < 0.03, "A(55 ms) = {a}");
        // and A is at 95 % of its final value within 150 ms
        assert!(step_response(0.150, 2e-4) >= 0.95);
        assert!(step_response(0.120, 2e-4) < 0.95);
    }

    #[test]
    fn deactivation_is_slower_than_activation() {
        let rates = ActivationRates::new(&HillParameters::default(), 2e-4);
        // from full activation, with E already at 0: A falls with τda = 40 ms
        let (mut e, mut a) = (0.0, 1.0);
        for _ in 0..200 {
            rates.advance(0.0, &mut e, &mut a);
        }
        assert!(
            (a - (-0.04f64 / 0.040).exp()).abs() < 1e-3,
            "A after 40 ms of decay: {a}"
        );
    }

    #[test]
    fn the_ramp_filter_step_is_exact_for_a_ramp() {
        // τ = 2 ms, one 1 ms step from rest with the input ramping 0 → 1: y = t/h − (τ/h)(1 − e^(−t/τ)) at t = h
        let rates = ActivationRates::new(&HillParameters::default(), 1e-3);
        let mut y = 0.0;
        rates.filter_velocity_ramp(0.0, 1.0, &mut y);
        let exact = 1.0 - 2.0 * (1.0 - (-0.5f64).exp());
        assert!((y - exact).abs() < 1e-12, "{y} vs {exact}");
        // and for a constant input it is the step filter
        let (mut a, mut b) = (0.3, 0.3);
        rates.filter_velocity_ramp(1.0, 1.0, &mut a);
        rates.filter_velocity(1.0, &mut b);
        assert!((a - b).abs() < 1e-15);
    }

    #[test]
    fn the_velocity_filter_is_a_first_order_lag() {
        let rates = ActivationRates::new(&HillParameters::default(), 2e-4);
        let mut v = 0.0;
        for _ in 0..10 {
            rates.filter_velocity(1.0, &mut v);
        }
        assert!(
            (v - (1.0 - (-1.0f64).exp())).abs() < 1e-9,
            "after one time constant: {v}"
        );
    }
}
