//! The NBDL record conventions the model's responses rely on, verified by integration on every
//! run of every severity (8, 12 and 15 g): accelerations are absolute; the head displacement
//! channels are the head's displacement relative to T1's translation (∬ head − ∬ T1
//! acceleration, lab axes), not relative to the sled; ∬ t1_z_accel is t1_z_disp; the head
//! rotation is the double integral of its angular acceleration (one non-rotating frame,
//! flexion positive). A channel left out of a record (an empty column: 12 g run 1613's head z
//! displacement, wrong in the source) is checked to be absent instead.

use neckgym::scenario::NBDL_SEVERITIES;

const G: f64 = 9.80665;

/// Every shipped record as (name, text), e.g. ("12g-1613", ...).
fn records() -> Vec<(String, &'static str)> {
    NBDL_SEVERITIES
        .iter()
        .flat_map(|s| {
            s.runs
                .iter()
                .map(move |(id, text)| (format!("{}g-{id}", s.nominal_g), *text))
        })
        .collect()
}

/// RewardColumns of a record by name; `None` for a column left empty (a channel the record lacks).
fn columns(text: &str) -> impl Fn(&str) -> Option<Vec<f64>> + '_ {
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<Option<f64>>> = lines
        .map(|l| l.split(',').map(|v| v.parse().ok()).collect())
        .collect();
    move |name| {
        let i = header.iter().position(|h| *h == name).unwrap();
        rows.iter().map(|r| r[i]).collect()
    }
}

/// Trapezoidal double integral from rest, 1 ms samples.
fn double_integral(a: &[f64]) -> Vec<f64> {
    let (mut v, mut x, mut out) = (0.0, 0.0, vec![0.0]);
    for w in a.windows(2) {
        let v1 = v + 0.5e-3 * (w[0] + w[1]);
        x += 0.5e-3 * (v + v1);
        v = v1;
        out.push(x);
    }
    out
}

fn max_error(a: &[f64], b: &[f64], until_ms: usize) -> f64 {
    a.iter()
        .zip(b)
        .take(until_ms)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn every_severity_ships_its_runs_on_the_0_to_299_ms_grid() {
    let counts: Vec<(u32, usize)> = NBDL_SEVERITIES
        .iter()
        .map(|s| (s.nominal_g, s.runs.len()))
        .collect();
    assert_eq!(counts, [(15, 5), (8, 8), (12, 8)]);
    for (run, text) in records() {
        let time = columns(text)("time_ms").unwrap();
        let expected: Vec<f64> = (0..300).map(f64::from).collect();
        assert_eq!(time, expected, "{run}: 1 ms samples from 0 to 299 ms");
    }
}

#[test]
fn head_displacements_are_relative_to_the_translation_of_t1() {
    let mut left_out = Vec::new();
    for (run, text) in records() {
        let c = columns(text);
        let in_mm = |name: &str| {
            let a: Vec<f64> = c(name).unwrap().iter().map(|a| a * G * 1e3).collect();
            double_integral(&a)
        };
        for axis in ["x", "z"] {
            let relative: Vec<f64> = in_mm(&format!("head_{axis}_accel_g"))
                .iter()
                .zip(in_mm(&format!("t1_{axis}_accel_g")))
                .map(|(h, t)| h - t)
                .collect();
            let Some(recorded) = c(&format!("head_{axis}_disp_mm")) else {
                // the response the record lacks is real: the head moves far relative to T1
                let peak = relative[..200].iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(
                    peak > 100.0,
                    "{run} {axis}: ∬ (head − T1) peaks at {peak:.0} mm"
                );
                left_out.push(format!("{run} {axis}"));
                continue;
            };
            // the shared README states 2 mm for the 8/12 g conversion; all measure < 1 mm
            let error = max_error(&relative, &recorded, 200);
            assert!(
                error < 1.5,
                "{run} {axis}: head − T1 differs from head_{axis}_disp_mm by {error:.2} mm"
            );
            // the sled-frame reading (head minus the sled's ∬ t1 accel − t1 disp) is far off
            let peak = recorded.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(peak > 50.0, "{run} {axis}: the head moves tens of mm");
        }
        // within the rounding of the 6-digit tables, integrated over 300 ms
        let error = max_error(&in_mm("t1_z_accel_g"), &c("t1_z_disp_mm").unwrap(), 300);
        assert!(
            error < 1.0,
            "{run}: ∬ t1_z_accel differs from t1_z_disp_mm by {error:.2} mm"
        );
    }
    assert_eq!(
        left_out,
        ["12g-1613 z"],
        "only the known defect is left out"
    );
}

#[test]
fn head_rotation_is_the_integral_of_its_angular_acceleration() {
    for (run, text) in records() {
        let c = columns(text);
        let angle = double_integral(&c("head_y_rot_accel_rad_s2").unwrap());
        let recorded: Vec<f64> = c("head_y_rot_deg")
            .unwrap()
            .iter()
            .map(|d| d.to_radians())
            .collect();
        // within about 1 deg over 0-150 ms (shared data README)
        let error = max_error(&angle, &recorded, 150).to_degrees();
        assert!(error < 2.0, "{run}: rotation differs by {error:.2} deg");
    }
}
