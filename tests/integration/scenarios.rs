//! Scenarios load by name or from a sled-test CSV, with the documented inputs; bad names and CSVs are explained.

use neckgym::scenario::sled_csv::{self, COLUMNS, HEAD_CHANNELS};
use neckgym::scenario::{catalogue, LoadDirection, Scenario};
use neckgym::units::G_M_PER_S2;

fn by_name(name: &str) -> Scenario {
    Scenario::by_name(name).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// A sled-test CSV: the exact header, then one row per entry of `rows`.
fn csv(rows: &[String]) -> String {
    let mut text = COLUMNS.join(",");
    for r in rows {
        text.push('\n');
        text.push_str(r);
    }
    text
}

/// A data row at `t_ms` whose cells are all zero except `t1_x_accel_g` = 1.
fn row(t_ms: f64) -> String {
    let mut cells = vec!["0".to_string(); COLUMNS.len()];
    cells[0] = t_ms.to_string();
    cells[1] = "1".into();
    cells.join(",")
}

fn rows(times_ms: &[f64]) -> Vec<String> {
    times_ms.iter().map(|&t| row(t)).collect()
}

/// The parse error of `text`, which must start with the source name.
fn parse_error(text: &str) -> String {
    let msg = sled_csv::parse(text, "test.csv")
        .expect_err("the CSV was accepted")
        .0;
    assert!(msg.starts_with("test.csv: "), "{msg}");
    msg
}

fn assert_contains(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "expected \"{p}\" in: {msg}");
    }
}

#[test]
fn every_catalogued_scenario_loads_with_its_duration_and_reference() {
    let list = catalogue();
    assert!(list.len() >= 15, "{list:?}");
    for (name, _) in &list {
        let s = Scenario::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(&s.name, name);
        let (expected_ms, measured) = match name.as_str() {
            n if n.starts_with("nbdl-") => (299.0, true),
            n if n.starts_with("frontal-") => (299.0, false),
            n if n.starts_with("lateral-") => (200.0, false),
            n if n.starts_with("rear-") => (300.0, false),
            // PMHS cases carry their own channels: checked in tests/integration/pmhs.rs
            n if n.starts_with("stemper-") || n.starts_with("kang-") => continue,
            n => panic!("unexpected scenario {n}"),
        };
        assert!(
            (s.duration_s() * 1e3 - expected_ms).abs() < 1e-6,
            "{name}: {} ms",
            s.duration_s() * 1e3
        );
        match (&s.reference, measured) {
            (Some(r), true) => {
                let names: Vec<&str> = r.channels.iter().map(|(c, _)| c.as_str()).collect();
                // the one channel wrong in the source is left out of its record
                let expected: Vec<&str> = COLUMNS[HEAD_CHANNELS]
                    .iter()
                    .copied()
                    .filter(|c| !(name == "nbdl-12g-frontal-1613" && *c == "head_z_disp_mm"))
                    .collect();
                assert_eq!(names, expected, "{name}");
                assert!(
                    r.channels.iter().all(|(_, v)| v.len() == s.samples.len()),
                    "{name}"
                );
            }
            (None, false) => {}
            (r, _) => panic!(
                "{name}: reference present = {}, expected {measured}",
                r.is_some()
            ),
        }
    }
}

#[test]
fn frontal_6g_is_the_mean_input_scaled_by_6_over_15() {
    let mean = by_name("nbdl-15g-frontal");
    let scaled = by_name("frontal-6g");
    let (a, b) = (
        &mean.samples.translation_m[0],
        &scaled.samples.translation_m[0],
    );
    assert_eq!(a.len(), b.len());
    assert!(
        a.iter().any(|x| x.abs() > 0.1),
        "the mean input moves T1 by more than 10 cm"
    );
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (y - x * 6.0 / 15.0).abs() <= 1e-12 * x.abs().max(1.0),
            "sample {i}: {y} vs {x}"
        );
    }
    assert_eq!(scaled.load, LoadDirection::Frontal);
}

#[test]
fn rear_pulse_peaks_at_its_severity() {
    let s = by_name("rear-4.5g");
    assert_eq!(s.load, LoadDirection::Rear);
    let peak = s.motion.eval(0.02 + 0.0525).acceleration_m_per_s2.x / G_M_PER_S2;
    assert!((peak - 4.5).abs() < 0.02 * 4.5, "peak {peak} g");
    let before = s.motion.eval(0.01).acceleration_m_per_s2.x / G_M_PER_S2;
    assert!(
        before.abs() < 0.05,
        "T1 is still before the onset: {before} g"
    );
}

#[test]
fn unknown_names_list_the_known_scenarios() {
    for name in [
        "frontal-99g",
        "nbdl-15g-frontal-1234",
        "nbdl-8g-frontal-1635",
        "nbdl-12g-frontal-",
        "nbdl-10g-frontal",
        "foo",
    ] {
        let msg = Scenario::load(name)
            .err()
            .unwrap_or_else(|| panic!("{name} was accepted"))
            .0;
        assert_contains(
            &msg,
            &[
                &format!("unknown scenario \"{name}\""),
                "nbdl-15g-frontal-1635",
                "nbdl-8g-frontal-1587",
                "nbdl-12g-frontal-1613",
                "rear-8.5g",
                "lateral-7g",
            ],
        );
    }
}

#[test]
fn a_user_csv_file_loads_like_the_shipped_volunteer_run() {
    let source = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/scenarios/nbdl_15g_frontal_1637.csv"
    );
    let path = std::env::temp_dir().join(format!(
        "neckgym_scenarios_test_{}_1637.csv",
        std::process::id()
    ));
    std::fs::write(&path, std::fs::read_to_string(source).unwrap()).unwrap();
    let user = Scenario::load(path.to_str().unwrap());
    std::fs::remove_file(&path).unwrap();
    let user = user.unwrap();
    let shipped = by_name("nbdl-15g-frontal-1637");
    assert_eq!(user.samples.step_s, shipped.samples.step_s);
    for axis in 0..3 {
        assert_eq!(
            user.samples.translation_m[axis],
            shipped.samples.translation_m[axis]
        );
        assert_eq!(
            user.samples.rotation_rad[axis],
            shipped.samples.rotation_rad[axis]
        );
    }
    assert!(user.reference.is_some());

    let missing = Scenario::load("/nonexistent/neckgym_run.csv")
        .err()
        .unwrap()
        .0;
    assert_contains(
        &missing,
        &["cannot read scenario file /nonexistent/neckgym_run.csv"],
    );
}

#[test]
fn a_small_valid_csv_parses() {
    let test = sled_csv::parse(
        &format!("# comment\n{}\n", csv(&rows(&[0.0, 0.5, 1.0, 1.5]))),
        "test.csv",
    )
    .unwrap();
    assert_eq!(test.motion.len(), 4);
    assert!((test.motion.step_s - 5e-4).abs() < 1e-15);
    assert_eq!(test.reference.channels.len(), 6);
    // x is the double integral of a constant 1 g: g·t²/2 at 1.5 ms
    let x = test.motion.translation_m[0][3];
    assert!(
        (x - 0.5 * G_M_PER_S2 * 1.5e-3f64.powi(2)).abs() < 1e-12,
        "{x}"
    );
}

#[test]
fn a_wrong_header_names_the_missing_column() {
    let text = csv(&rows(&[0.0, 1.0, 2.0])).replacen("t1_x_accel_g", "t1_x_acc_g", 1);
    assert_contains(
        &parse_error(&text),
        &[
            "line 1",
            "missing: [t1_x_accel_g]",
            "unexpected: [t1_x_acc_g]",
        ],
    );
    let mut swapped = COLUMNS;
    swapped.swap(1, 2);
    let text = format!(
        "{}\n{}",
        swapped.join(","),
        rows(&[0.0, 1.0, 2.0]).join("\n")
    );
    assert_contains(&parse_error(&text), &["the order differs"]);
}

#[test]
fn bad_cells_are_located_by_line_and_column() {
    let mut r = rows(&[0.0, 1.0, 2.0]);
    r[1] = r[1].replacen(",1,", ",abc,", 1);
    assert_contains(
        &parse_error(&csv(&r)),
        &["line 3", "data row 2", "`t1_x_accel_g`", "\"abc\""],
    );
    // comment lines count in the line numbers
    assert_contains(
        &parse_error(&format!("# a comment\n{}", csv(&r))),
        &["line 4"],
    );

    let mut r = rows(&[0.0, 1.0, 2.0]);
    r[2] = r[2].replacen(",1,0,", ",1,nan,", 1);
    assert_contains(
        &parse_error(&csv(&r)),
        &["line 4", "`t1_z_accel_g`", "not finite"],
    );

    let mut r = rows(&[0.0, 1.0, 2.0]);
    r[0] = r[0].rsplit_once(',').unwrap().0.to_string();
    assert_contains(
        &parse_error(&csv(&r)),
        &["line 2", "data row 1 has 11 cells, expected 12"],
    );
}

#[test]
fn the_time_column_must_be_uniform_and_long_enough() {
    assert_contains(
        &parse_error(&csv(&rows(&[0.0, 1.0, 2.0, 4.0]))),
        &["data row 4", "`time_ms`", "uniformly spaced"],
    );
    assert_contains(
        &parse_error(&csv(&rows(&[0.0, 0.0, 1.0]))),
        &["`time_ms`", "must increase"],
    );
    assert_contains(
        &parse_error(&csv(&rows(&[0.0, 1.0]))),
        &["at least 3 data rows, found 2"],
    );
    assert_contains(
        &parse_error(&csv(&rows(&[100.0, 101.0, 102.0]))),
        &["data row 1", "`time_ms`", "start at 0 ms"],
    );
    assert_contains(&parse_error("# only a comment\n"), &["no header row"]);
}

/// `<record>@<N>g` scales the T1 input and the reference by N/15 (linearity of the scaling
/// itself, not of the neck), keeps the corridor SD proportional, and rejects what is not an
/// NBDL record or a severity.
#[test]
fn nbdl_records_scale_to_a_severity_with_their_reference() {
    let base = Scenario::load("nbdl-15g-frontal-1637").unwrap();
    let scaled = Scenario::load("nbdl-15g-frontal-1637@6g").unwrap();
    assert_eq!(scaled.name, "nbdl-15g-frontal-1637@6g");
    assert!(scaled.description.contains("6 g"), "{}", scaled.description);
    let factor = 6.0 / 15.0;
    for axis in 0..3 {
        for (a, b) in base.samples.translation_m[axis]
            .iter()
            .zip(&scaled.samples.translation_m[axis])
        {
            assert!((a * factor - b).abs() < 1e-12);
        }
    }
    let (r0, r1) = (base.reference.unwrap(), scaled.reference.unwrap());
    for ((n0, v0), (n1, v1)) in r0.channels.iter().zip(&r1.channels) {
        assert_eq!(n0, n1);
        assert!(
            v0.iter()
                .zip(v1)
                .all(|(a, b)| (a * factor - b).abs() < 1e-12),
            "{n0}"
        );
    }
    let (sd0, sd1) = (
        r0.sd("head_x_accel_g").unwrap(),
        r1.sd("head_x_accel_g").unwrap(),
    );
    assert!(sd0
        .iter()
        .zip(sd1)
        .all(|(a, b)| (a * factor - b).abs() < 1e-12));
    for bad in [
        "rear-4.5g@3g",
        "nbdl-15g-frontal@0g",
        "nbdl-15g-frontal@40g",
        "nbdl-15g-frontal@3",
        "nbdl-15g-frontal-9999@3g",
    ] {
        let e = Scenario::load(bad)
            .err()
            .unwrap_or_else(|| panic!("{bad} loaded"));
        assert!(e.to_string().contains("unknown scenario"), "{bad}: {e}");
    }
}

/// `<scenario>@<k>x` scales T1's whole prescribed motion by k (a severity outside the training
/// range), drops the reference (none was measured there), and composes with a turn.
#[test]
fn any_scenario_scales_in_amplitude_without_its_reference() {
    let base = Scenario::load("kang-side").unwrap();
    let louder = Scenario::load("kang-side@1.3x").unwrap();
    assert!(louder.reference.is_none() && base.reference.is_some());
    assert_eq!(louder.pdof_deg, base.pdof_deg);
    for axis in 0..3 {
        for (a, b) in base.samples.translation_m[axis]
            .iter()
            .zip(&louder.samples.translation_m[axis])
        {
            assert!((1.3 * a - b).abs() < 1e-12);
        }
    }
    let turned = Scenario::load("kang-side@0.7x@30deg").unwrap();
    assert_eq!(turned.pdof_deg, 30.0);
    for bad in [
        "kang-side@0x",
        "kang-side@3.5x",
        "kang-side@-1x",
        "kang-side@nanx",
        "kang-side@x",
    ] {
        let e = Scenario::load(bad)
            .err()
            .unwrap_or_else(|| panic!("{bad} loaded"));
        assert!(e.to_string().contains("(0, 3]"), "{bad}: {e}");
    }
}

/// `rows` with column `col` of every data row replaced by `cell`.
fn with_column(rows: &[String], col: usize, cell: impl Fn(usize) -> String) -> Vec<String> {
    rows.iter()
        .enumerate()
        .map(|(i, r)| {
            let mut cells: Vec<String> = r.split(',').map(String::from).collect();
            cells[col] = cell(i);
            cells.join(",")
        })
        .collect()
}

fn column(name: &str) -> usize {
    COLUMNS.iter().position(|c| *c == name).unwrap()
}

/// The missing-channel rule: a head column empty in every row is a channel the record lacks
/// (left out of the reference); an empty cell anywhere else is refused with its place.
#[test]
fn a_head_column_left_empty_is_a_channel_the_record_lacks() {
    let base = rows(&[0.0, 1.0, 2.0, 3.0]);
    let z = column("head_z_disp_mm");
    let test = sled_csv::parse(&csv(&with_column(&base, z, |_| String::new())), "t.csv").unwrap();
    let names: Vec<&str> = test
        .reference
        .channels
        .iter()
        .map(|(c, _)| c.as_str())
        .collect();
    assert_eq!(names.len(), 5);
    assert!(!names.contains(&"head_z_disp_mm"), "{names:?}");
    assert_eq!(test.reference.lacking(), ["head_z_disp_mm"]);
    // whitespace-only cells are empty too, and a user file loads the same way
    let spaced = csv(&with_column(&base, z, |_| " ".into()));
    let s = Scenario::from_csv_text(&spaced, "user.csv").unwrap();
    assert_eq!(s.reference.unwrap().lacking(), ["head_z_disp_mm"]);

    // a column with numbers and an empty cell: refused at the first cell that differs
    let partly = with_column(
        &base,
        z,
        |i| if i == 2 { String::new() } else { "0".into() },
    );
    assert_contains(
        &parse_error(&csv(&partly)),
        &[
            "line 4",
            "data row 3",
            "`head_z_disp_mm`",
            "empty",
            "every cell",
        ],
    );
    let late = with_column(
        &base,
        z,
        |i| if i == 0 { String::new() } else { "0".into() },
    );
    assert_contains(
        &parse_error(&csv(&late)),
        &["line 3", "data row 2", "filled"],
    );
    // T1 and time columns drive the model: never empty
    for name in ["time_ms", "t1_z_accel_g", "t1_y_rot_deg"] {
        let empty = with_column(&base, column(name), |_| String::new());
        assert_contains(
            &parse_error(&csv(&empty)),
            &[
                "line 2",
                &format!("`{name}`"),
                "only a head column may be left out",
            ],
        );
    }
    // NaN is not a way to leave a channel out
    let nan = with_column(&base, z, |_| "NaN".into());
    assert_contains(
        &parse_error(&csv(&nan)),
        &["`head_z_disp_mm`", "not finite"],
    );

    // every head column empty: a motion without a reference response
    let mut bare = base.clone();
    for c in HEAD_CHANNELS {
        bare = with_column(&bare, c, |_| String::new());
    }
    let s = Scenario::from_csv_text(&csv(&bare), "bare.csv").unwrap();
    assert!(s.reference.is_none());
}
