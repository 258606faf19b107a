//! JSON input with errors that name where they are: the key path (e.g. `bodies[3].mass_kg`)
//! and, for a file the user wrote, serde's line and column, so a type error deep in a file
//! points at its field. A mapping built for the user (the env config, reset options) may also
//! arrive as a [`serde_json::Value`] (the Python dicts do), read by [`from_value_checked`].

use serde::de::DeserializeOwned;

/// Parse `text` as one `T`, trailing characters refused.
pub fn from_str<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    // tracking the key path costs half as much again (the embedded model's parse: 3.1 M
    // instructions against 2.1 M), and only an error needs it: parse again to name where it is
    serde_json::from_str(text).or_else(|_| from_str_tracking_the_path(text))
}

fn from_str_tracking_the_path<T: DeserializeOwned>(text: &str) -> Result<T, String> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(located)?;
    de.end().map_err(|e| e.to_string())?;
    Ok(value)
}

/// Parse `text` as one `T` and check it with `validate`; either error reads `invalid {what}: …`.
/// The text is a mapping's JSON built for the user (the env config, reset options), so the
/// error names the key path without serde's line and column, which point into text they never
/// saw.
pub fn from_str_checked<T: DeserializeOwned>(
    text: &str,
    what: &str,
    validate: impl FnOnce(&T) -> Result<(), String>,
) -> Result<T, String> {
    let value = from_str(text).map_err(|e| {
        // a syntax error, or a value that is no mapping, is located only by its position; in
        // a well-formed mapping the key path does, and serde_json's bare "expected value" is a
        // number or a list where a choice's name (a string) belongs
        let mapping = matches!(
            serde_json::from_str::<serde_json::Value>(text),
            Ok(serde_json::Value::Object(_))
        );
        if !mapping {
            return format!("invalid {what}: {e}");
        }
        let message = in_plain_words(without_position(&e));
        match message.strip_suffix("expected value") {
            Some(key) => format!("invalid {what}: {key}expected the name of a choice (a string)"),
            None => format!("invalid {what}: {message}"),
        }
    })?;
    validate(&value).map_err(|e| format!("invalid {what}: {e}"))?;
    Ok(value)
}

/// Read one `T` from the mapping `value` and check it with `validate`: [`from_str_checked`] for
/// a mapping that never was text, so every error reads `invalid {what}: <key path>: …` and none
/// has a position.
pub fn from_value_checked<T: DeserializeOwned>(
    value: serde_json::Value,
    what: &str,
    validate: impl FnOnce(&T) -> Result<(), String>,
) -> Result<T, String> {
    if !value.is_object() {
        return Err(format!(
            "invalid {what}: expected a mapping of keys to values, got {}",
            kind(&value)
        ));
    }
    let value = serde_path_to_error::deserialize(value)
        .map_err(|e| format!("invalid {what}: {}", in_plain_words(&located(e))))?;
    validate(&value).map_err(|e| format!("invalid {what}: {e}"))?;
    Ok(value)
}

/// What kind of JSON value `value` is, in serde's words (`invalid type: <kind>`).
fn kind(value: &serde_json::Value) -> &'static str {
    match value {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "a sequence",
        serde_json::Value::Object(_) => "a map",
    }
}

/// A deserialisation error prefixed with its key path, as `from_str` words it.
fn located(e: serde_path_to_error::Error<serde_json::Error>) -> String {
    // serde_path_to_error writes `?` for a key it could not read
    let path = e.path().to_string();
    let path = path.trim_end_matches('?').trim_end_matches('.');
    if path.is_empty() || path == "." {
        e.into_inner().to_string()
    } else {
        format!("{path}: {}", e.into_inner())
    }
}

/// serde's names of the types a value should have had, in the user's words.
fn in_plain_words(message: &str) -> String {
    message
        .replace("expected f64", "expected a number")
        .replace("expected u32", "expected a whole number")
        // a choice (an enum) given as anything but its name: a Value's deserialiser also takes
        // a one-key map, which no choice of a config or option has
        .replace(
            "expected string or map",
            "expected the name of a choice (a string)",
        )
}

/// `message` without serde_json's trailing ` at line <n> column <m>`.
fn without_position(message: &str) -> &str {
    let Some(at) = message.rfind(" at line ") else {
        return message;
    };
    let rest = &message[at + " at line ".len()..];
    let numbers: Vec<&str> = rest.split(" column ").collect();
    let all_digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if numbers.len() == 2 && numbers.iter().all(|n| all_digits(n)) {
        &message[..at]
    } else {
        message
    }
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

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Options {
        choice: Option<Choice>,
        #[serde(default)]
        on: bool,
        inner: Option<Vec<Inner>>,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(rename_all = "kebab-case")]
    enum Choice {
        Track,
        Protect,
    }

    #[test]
    fn a_mapping_value_is_read_with_the_key_path_and_never_a_position() {
        let read = |v: serde_json::Value| {
            from_value_checked::<Options>(v, "options", |o| match &o.inner {
                Some(inner) if inner.len() > 1 => Err("inner: at most 1, got 2".into()),
                _ => Ok(()),
            })
        };
        let o = read(serde_json::json!({"choice": "protect", "on": true})).unwrap();
        assert!(matches!(o.choice, Some(Choice::Protect)) && o.on);
        let refusals = [
            (
                serde_json::json!({"inner": [{"mass_kg": "x"}]}),
                "invalid options: inner[0].mass_kg: invalid type: string \"x\", expected a number",
            ),
            (
                serde_json::json!({"choice": 3}),
                "invalid options: choice: invalid type: integer `3`, expected the name of a choice (a string)",
            ),
            (
                serde_json::json!({"choice": "win"}),
                "invalid options: choice: unknown variant `win`, expected `track` or `protect`",
            ),
            (
                serde_json::json!({"on": 1}),
                "invalid options: on: invalid type: integer `1`, expected a boolean",
            ),
            (
                serde_json::json!({"inner": "x"}),
                "invalid options: inner: invalid type: string \"x\", expected a sequence",
            ),
            (
                serde_json::json!({"bogus": 1}),
                "invalid options: bogus: unknown field `bogus`, expected one of `choice`, `on`, `inner`",
            ),
            (
                serde_json::json!({"inner": [{"mass_kg": 1}, {"mass_kg": 2}]}),
                "invalid options: inner: at most 1, got 2",
            ),
            (
                serde_json::json!([1]),
                "invalid options: expected a mapping of keys to values, got a sequence",
            ),
        ];
        for (value, says) in refusals {
            assert_eq!(read(value).unwrap_err(), says);
        }
    }

    #[test]
    fn errors_name_the_key_path_and_position() {
        let e = from_str::<Outer>(r#"{"inner": [{"mass_kg": 1}, {"mass_kg": "x"}]}"#).unwrap_err();
        assert!(e.starts_with("inner[1].mass_kg: invalid type"), "{e}");
        assert!(e.contains("line 1 column"), "{e}");
        let e = from_str::<Outer>(r#"{"inner": []} x"#).unwrap_err();
        assert!(e.contains("trailing characters at line 1 column 15"), "{e}");
        // a mapping's JSON built for the user: the key path, no position
        let e = from_str_checked::<Outer>(r#"{"inner": [{"mass_kg": "x"}]}"#, "config", |_| Ok(()))
            .unwrap_err();
        assert_eq!(
            e,
            "invalid config: inner[0].mass_kg: invalid type: string \"x\", expected a number"
        );
        assert_eq!(without_position("a at line 1 column"), "a at line 1 column");
        // a syntax error keeps its position: nothing else locates it
        let e = from_str_checked::<Outer>(r#"{"inner": [}"#, "config", |_| Ok(())).unwrap_err();
        assert!(e.contains("at line 1 column"), "{e}");
        let e = from_str::<Outer>("\"x\"").unwrap_err();
        assert!(
            e.starts_with("invalid type: string \"x\", expected struct Outer"),
            "{e}"
        );
    }
}
