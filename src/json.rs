//! JSON input with errors that name where they are: the key path (e.g. `bodies[3].mass_kg`)
//! as well as serde's line and column, so a type error deep in a file points at its field.

use serde::de::DeserializeOwned;

/// Parse `text` as one `T`, trailing characters refused.
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    // tracking the key path costs half as much again (the embedded model's parse: 3.1 M
    // instructions against 2.1 M), and only an error needs it: parse again to name where it is
    serde_json::from_str(text).or_else(|_| from_str_tracking_the_path(text))
}

fn from_str_tracking_the_path<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        // serde_path_to_error writes `?` for a key it could not read
        let path = e.path().to_string();
        let path = path.trim_end_matches('?').trim_end_matches('.');
        if path.is_empty() || path == "." {
            e.into_inner().to_string()
        } else {
            format!("{path}: {}", e.into_inner())
        }
    })?;
    de.end().map_err(|e| e.to_string())?;
    Ok(value)
}

/// Parse `text` as one `T` and check it with `validate`; either error reads `invalid {what}: …`.
pub fn from_str_checked<T: DeserializeOwned>(
    text: &str,
    what: &str,
    validate: impl FnOnce(&T) -> Result<(), String>,
) -> Result<T, String> {
    let value = from_str(text).map_err(|e| format!("invalid {what}: {e}"))?;
    validate(&value).map_err(|e| format!("invalid {what}: {e}"))?;
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Outer {
        inner: Vec<Inner>,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        mass_kg: f64,
    }

    #[test]
    fn errors_name_the_key_path_and_position() {
        let e = from_str::<Outer>(r#"{"inner": [{"mass_kg": 1}, {"mass_kg": "x"}]}"#).unwrap_err();
        assert!(e.starts_with("inner[1].mass_kg: invalid type"), "{e}");
        assert!(e.contains("line 1 column"), "{e}");
        let e = from_str::<Outer>(r#"{"inner": []} x"#).unwrap_err();
        assert!(e.contains("trailing characters at line 1 column 15"), "{e}");
        let e = from_str::<Outer>("\"x\"").unwrap_err();
        assert!(
            e.starts_with("invalid type: string \"x\", expected struct Outer"),
            "{e}"
        );
    }
}
