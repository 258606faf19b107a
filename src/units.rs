//! Physical constants shared by every layer. SI units throughout; the names carry the unit.

/// Standard gravity (m/s²): the unit of every `_g` channel, and the model's gravity when on.
pub const G_M_PER_S2: f64 = 9.80665;
