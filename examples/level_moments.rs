//! Moment budget of one intervertebral level over a run: the flexion moment (about lab y, at
//! the level's bushing centre) that each element crossing the level exerts on the chain above
//! it (disc bushing, each ligament, facets, muscles by group), with the level's rotation.
//! `level_moments [LEVEL] [CONTROLLER] [SCENARIO] [MODEL_JSON]`, e.g. `level_moments C7_T1 reflex-step`;
//! prints a table every 10 ms. Positive moment = extension-resisting (pulls into flexion) is
//! reported with the sign of the rotation: + flexion.
use nalgebra::{Point3, Vector3};
use neckgym::controller::{self, ControlInput};
use neckgym::data::Data;
use neckgym::model::{Model, ModelFile};
use neckgym::scenario::Scenario;
use neckgym::step;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let level = args.get(1).map(String::as_str).unwrap_or("C7_T1");
    let spec = args.get(2).map(String::as_str).unwrap_or("reflex-step");
    let scen = args
        .get(3)
        .map(String::as_str)
        .unwrap_or("nbdl-15g-frontal");
    let text = match args.get(4) {
        Some(p) => std::fs::read_to_string(p).unwrap(),
        None => neckgym::model::DEFAULT_MODEL_JSON.to_string(),
    };
    let file: ModelFile = serde_json::from_str(&text).unwrap();
    let model = Model::compile(&file).unwrap();
    let scenario = Scenario::by_name(scen).unwrap();
    let mut c = controller::parse(spec).unwrap();
    let b = model
        .bushings
        .iter()
        .position(|b| b.name == level)
        .expect("a level name");
    let (lo, up) = (model.bushings[b].lower, model.bushings[b].upper);
    let mut data = Data::new(&model);
    let mut exc = vec![0.0; model.muscles.len()];
    let per_ms = (1e-3 / model.timestep_s).round() as u64;
    let mut kinds: Vec<String> = model
        .ligaments
        .iter()
        .filter(|l| (l.body_a == up && l.body_b == lo) || (l.body_a == lo && l.body_b == up))
        .map(|l| l.kind.clone())
        .collect();
    kinds.dedup();
    println!(
        "t_ms rot_deg bushing_k bushing_c {} facets flexor_m extensor_m total",
        kinds.join(" ")
    );
    let mut peak_rot: f64 = 0.0;
    let steps = (scenario.duration_s() / model.timestep_s) as u64;
    for n in 0..steps {
        let t1 = step::start_and_evaluate(&model, &scenario.motion, &mut data);
        if n % per_ms == 0 {
            let input = ControlInput {
                time_s: data.time_s,
                t1: &t1,
                pdof_deg: scenario.pdof_deg,
                muscles: &model.muscles,
            };
            c.excitations(&input, &mut exc);
            data.set_excitations(&exc);
        }
        let st = data.bushings[b];
        peak_rot = peak_rot.max(st.rotation_rad.y.to_degrees());
        if n % (10 * per_ms) == 0 {
            let kin = &data.kin;
            let centre: Point3<f64> = kin.point(up, &model.bushings[b].local_upper_m);
            let my = |x: &Point3<f64>, f: &Vector3<f64>| (x - centre).cross(f).y;
            let r_lo = kin.rotation(lo);
            // bushing: elastic and viscous parts of the moment on the upper body (force at the centre)
            let bb = &model.bushings[b];
            let k = (r_lo
                * (-bb
                    .rotational_stiffness_nm_per_rad
                    .component_mul(&st.rotation_rad)))
            .y;
            let total_b = (r_lo * st.moment_nm).y;
            let mut row = vec![k, total_b - k];
            for kind in &kinds {
                let mut m = 0.0;
                for (l, s) in model.ligaments.iter().zip(&data.ligaments) {
                    if &l.kind != kind
                        || !((l.body_a == up && l.body_b == lo)
                            || (l.body_a == lo && l.body_b == up))
                    {
                        continue;
                    }
                    let pa = kin.point(l.body_a, &l.local_a_m);
                    let pb = kin.point(l.body_b, &l.local_b_m);
                    let dir = (pb - pa).normalize();
                    if l.body_a == up {
                        m += my(&pa, &(dir * s.force_n));
                    } else {
                        m += my(&pb, &(-dir * s.force_n));
                    }
                }
                row.push(m);
            }
            let mut mf = 0.0;
            for (f, s) in model.facets.iter().zip(&data.facets) {
                if f.upper == up && f.lower == lo && s.force_n > 0.0 {
                    let normal = kin.rotation(lo) * f.local_normal;
                    let contact = kin.point(up, &f.local_contact_m);
                    mf += my(&contact, &(normal * s.force_n));
                }
            }
            row.push(mf);
            let (mut flex, mut ext) = (0.0, 0.0);
            for (mu, s) in model.muscles.iter().zip(&data.muscles) {
                let mut m = 0.0;
                for i in mu.points.start..mu.points.end - 1 {
                    let (a, bb) = (model.muscle_points[i].body, model.muscle_points[i + 1].body);
                    let points = &data.muscle_paths.points_m;
                    let f = (points[i + 1] - points[i]).normalize() * s.force_n;
                    if a >= up && bb <= lo {
                        m += my(&points[i], &f);
                    } else if bb >= up && a <= lo {
                        m += my(&points[i + 1], &(-f));
                    }
                }
                if std::env::var("PER_MUSCLE").is_ok()
                    && m.abs() > 0.5
                    && mu.side == neckgym::model::Side::Right
                {
                    eprintln!(
                        "  {:4.0} ms {:24} {:8.2} N·m  force {:7.1} N  act {:.2}",
                        data.time_s * 1e3,
                        mu.name,
                        2.0 * m,
                        s.force_n,
                        s.activation
                    );
                }
                if mu.is_flexor() {
                    flex += m;
                } else {
                    ext += m;
                }
            }
            row.push(flex);
            row.push(ext);
            let total: f64 = row.iter().sum();
            row.push(total);
            print!(
                "{:5.0} {:7.2} dx{:6.1} dz{:6.1}",
                data.time_s * 1e3,
                st.rotation_rad.y.to_degrees(),
                st.translation_m.x * 1e3,
                st.translation_m.z * 1e3
            );
            for v in row {
                print!(" {v:8.2}");
            }
            println!();
        }
        step::advance(&model, &scenario.motion, &mut data).unwrap();
    }
    println!("peak rotation {peak_rot:.1} deg");
}
