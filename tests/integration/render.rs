//! The rendered camera follows T1 closely enough that every named scenario's head-neck stays
//! in its view, passive or braced: every muscle point, vertebra and the whole head circle
//! project inside the view's area at every frame; the caption's head angle is the one the
//! responses record.

use neckgym::env::config::{ActionScale, EnvConfig, Task};
use neckgym::env::{Env, EnvSetup, ResetOptions};
use neckgym::model::Model;
use neckgym::render::{caption_lines, head_rel_t1_rot_deg, render_rgb, scene, Caption, View};
use neckgym::scenario::catalogue;
use std::sync::Arc;

/// Frames every 10 ms: coarse enough to keep the 30 episodes quick, fine enough to catch
/// the peak excursions (they last tens of ms).
const FRAME_INTERVAL_MS: f64 = 10.0;
const SIZES: [(usize, usize); 2] = [(640, 360), (320, 320)];

/// Largest excursion from T1 in the view (m): (left, right, below, above), head circle included.
fn excursion_m(view: &View) -> [f64; 4] {
    let mut e = [f64::NEG_INFINITY; 4];
    let mut add = |p: (f64, f64), r: f64| {
        let (dx, dy) = (
            (p.0 - view.t1.0) / view.px_per_m,
            (view.t1.1 - p.1) / view.px_per_m,
        );
        let r = r / view.px_per_m;
        for (slot, v) in e.iter_mut().zip([-dx + r, dx + r, -dy + r, dy + r]) {
            *slot = slot.max(v);
        }
    };
    view.muscles
        .iter()
        .flat_map(|(p, _)| p)
        .for_each(|&p| add(p, 0.0));
    view.vertebrae
        .iter()
        .for_each(|&p| add(p, view.vertebra_radius_px));
    add(view.head, view.head_radius_px);
    add(view.nose, 0.0);
    e
}

fn check_in_view(view: &View, what: &str) {
    let a = &view.area;
    for (i, (points, _)) in view.muscles.iter().enumerate() {
        for p in points {
            assert!(
                a.holds_disc(*p, 0.0),
                "{what}: muscle {i} point {p:?} outside {a:?}"
            );
        }
    }
    for (i, &c) in view.vertebrae.iter().enumerate() {
        assert!(
            a.holds_disc(c, view.vertebra_radius_px),
            "{what}: vertebra {i} at {c:?} outside {a:?}"
        );
    }
    assert!(
        a.holds_disc(view.head, view.head_radius_px),
        "{what}: head circle at {:?} r {:.1} px leaves {a:?}",
        view.head,
        view.head_radius_px
    );
    assert!(
        a.holds_disc(view.nose, 0.0),
        "{what}: face marker outside {a:?}"
    );
}

#[test]
fn every_scenario_keeps_the_whole_head_neck_in_both_views() {
    let names: Vec<String> = catalogue().into_iter().map(|(n, _)| n).collect();
    assert!(names.len() >= 15, "the catalogue lists {names:?}");
    let mut widest = [[0.0f64; 4]; 2];
    let mut peak_flexion_deg = 0.0f64;
    for recipe in ["passive", "reflex-step"] {
        // the recipe sets the excitations every 1 ms; the zero residual action keeps it exact
        let config = EnvConfig {
            scenarios: names.clone(),
            task: Task::Protect,
            control_interval_ms: FRAME_INTERVAL_MS,
            baseline_recipe: Some(recipe.into()),
            action_scale: ActionScale::Symmetric,
            ..EnvConfig::default()
        };
        let setup = Arc::new(EnvSetup::new(Arc::new(Model::default_model()), config).unwrap());
        let mut env = Env::new(Arc::clone(&setup));
        let mut obs = vec![0.0; setup.observation_len()];
        let action = vec![0.0; setup.actions.len()];
        for name in &names {
            let options = ResetOptions {
                scenario: Some(name.clone()),
                nominal: true,
                ..ResetOptions::default()
            };
            env.reset(Some(0), &options, &mut obs).unwrap();
            let flexion_column = env
                .responses()
                .column_index("head_rel_t1_y_rot_deg")
                .unwrap();
            loop {
                let model = &setup.model;
                let t_ms = env.time_s() * 1e3;
                for (w, h) in SIZES {
                    for (v, view) in scene(model, env.data(), w, h).iter().enumerate() {
                        check_in_view(
                            view,
                            &format!("{name} {recipe} {w}×{h} {} at {t_ms:.0} ms", view.name),
                        );
                        for (m, e) in widest[v].iter_mut().zip(excursion_m(view)) {
                            *m = m.max(e);
                        }
                    }
                }
                // the caption reads the recorded (continuous) angle; the pose's own agrees modulo 360°
                let flexion = Caption::of_env(&env).head_rel_t1_rot_deg.y;
                let recorded = env.responses().last_row().unwrap()[flexion_column];
                assert_eq!(flexion, recorded, "{name}");
                let wrapped = head_rel_t1_rot_deg(model, env.data()).y - recorded;
                assert!(
                    ((wrapped + 180.0).rem_euclid(360.0) - 180.0).abs() < 1e-6,
                    "{name}: {wrapped}°"
                );
                peak_flexion_deg = peak_flexion_deg.max(flexion);
                if env.is_done() {
                    break;
                }
                let out = env.step(&action, &mut obs).unwrap();
                assert!(out.failure.is_none(), "{name} {recipe}: {:?}", out.failure);
            }
        }
    }
    // the passive 15 g neck flexes far: the window was sized for it, not for the braced neck
    assert!(peak_flexion_deg > 100.0, "peak flexion {peak_flexion_deg}°");
    // the window has room to spare but not much: ~8 % beyond the largest excursion
    let spare = [0.32, 0.32, 0.27, 0.31];
    for (view, e) in ["sagittal", "coronal"].iter().zip(widest) {
        for (side, (e, w)) in ["left", "right", "below", "above"]
            .iter()
            .zip(e.iter().zip(spare))
        {
            assert!(*e < w, "{view} {side}: {e} m outside the {w} m window");
        }
    }
    println!(
        "largest excursions from T1 (m, left/right/below/above): sagittal {:.3?}, coronal {:.3?}",
        widest[0], widest[1]
    );
}

#[test]
fn a_frame_shows_the_scenario_it_was_given() {
    let model = Model::default_model();
    let setup = Arc::new(EnvSetup::new(Arc::new(model), EnvConfig::default()).unwrap());
    let mut env = Env::new(Arc::clone(&setup));
    let mut obs = vec![0.0; setup.observation_len()];
    let options = ResetOptions {
        scenario: Some("nbdl-15g-frontal@8g".into()),
        nominal: true,
        ..ResetOptions::default()
    };
    env.reset(Some(0), &options, &mut obs).unwrap();
    let caption = Caption::of_env(&env);
    assert_eq!(
        caption_lines(env.data(), &caption)[0],
        "t   0.0 ms   nbdl-15g-frontal@8g"
    );
    // different names draw different captions
    let named = |scenario| {
        let c = Caption {
            scenario,
            ..caption.clone()
        };
        render_rgb(&setup.model, env.data(), &c, 320, 180)
    };
    let (a, b) = (named("rear-4.5g"), named("rear-8.5g"));
    assert_ne!(a, b);
}
