//! Controller specs: `name` or `name:key=value,key=value`, each parameter taken by name with
//! its default and range, and every refusal a [`ControllerError`] that names the parameter.

use std::collections::BTreeMap;
use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub struct ControllerError(pub String);

impl fmt::Display for ControllerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ControllerError {}

/// Split `name:key=value,...` into the name and its parameters.
pub(super) fn split_spec(spec: &str) -> Result<(&str, BTreeMap<String, f64>), ControllerError> {
    let (name, rest) = spec.split_once(':').unwrap_or((spec, ""));
    let mut params = BTreeMap::new();
    for pair in rest.split(',').filter(|p| !p.trim().is_empty()) {
        let (k, v) = pair.split_once('=').ok_or_else(|| {
            ControllerError(format!(
                "controller \"{spec}\": parameter \"{pair}\" must read key=value"
            ))
        })?;
        let value: f64 = v.trim().parse().map_err(|_| {
            ControllerError(format!(
                "controller \"{spec}\": parameter {k} = \"{v}\" is not a number"
            ))
        })?;
        if !value.is_finite() {
            return Err(ControllerError(format!(
                "controller \"{spec}\": parameter {k} must be finite"
            )));
        }
        params.insert(k.trim().to_string(), value);
    }
    Ok((name.trim(), params))
}

/// Parameters of one controller: take each by name with its default, then reject leftovers.
pub(super) struct Params<'a> {
    pub(super) name: &'a str,
    pub(super) values: BTreeMap<String, f64>,
}

impl Params<'_> {
    pub(super) fn take(
        &mut self,
        key: &str,
        default: f64,
        range: std::ops::RangeInclusive<f64>,
    ) -> Result<f64, ControllerError> {
        let v = self.values.remove(key).unwrap_or(default);
        if range.contains(&v) {
            Ok(v)
        } else {
            Err(ControllerError(format!(
                "controller {}: {key} = {v} must lie in [{}, {}]",
                self.name,
                range.start(),
                range.end()
            )))
        }
    }

    pub(super) fn finish(self) -> Result<(), ControllerError> {
        match self.values.keys().next() {
            None => Ok(()),
            Some(k) => Err(ControllerError(format!(
                "controller {} has no parameter \"{k}\"; see `neckgym simulate --help`",
                self.name
            ))),
        }
    }
}
