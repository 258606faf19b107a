//! Static equilibrium: with no input the neutral posture is force-free and stays at rest;
//! under gravity the neck settles where the tissue forces carry the weight of the head, and,
//! like the ligamentous spine in vitro, it cannot hold the head upright without muscles;
//! passive muscles resist the forward pitch with an extension moment.

use crate::common;
use nalgebra::Vector3;
use neckgym::data::Data;
use neckgym::elements::total_wrench;
use neckgym::model::{Model, T1};
use neckgym::step;

#[test]
fn neutral_posture_without_input_is_force_free_and_stays_at_rest() {
    let model = Model::default_model();
    let motion = common::still_t1(0.2);
    let mut data = Data::new(&model);
    let start = data.kin.com_m.clone();
    for _ in 0..(0.2 / model.timestep_s) as usize {
        step::step(&model, &motion, &mut data).unwrap();
    }
    for (i, neutral) in start.iter().enumerate().skip(1) {
        let w = total_wrench(data.forces.all(), i);
        assert!(
            w.force_n.norm() < 1e-9 && w.torque_nm.norm() < 1e-9,
            "body {i} loaded at neutral: {w:?}"
        );
        assert!(
            (data.kin.com_m[i] - neutral).norm() < 1e-12,
            "body {i} moved"
        );
    }
}

#[test]
fn under_gravity_the_tissues_carry_the_weight_of_the_head_and_neck() {
    let model = common::ligamentous_model().with_gravity(true);
    let data = common::equilibrium_under_head_moment(&model, Vector3::zeros());
    let g = model.gravity_m_per_s2;
    let head = model.landmarks.head;
    // on the head: tissue force balances its weight within 1 %
    let on_head = total_wrench(data.forces.tissue(), head).force_n;
    let weight_head = g * model.bodies[head].mass_kg;
    assert!(
        (on_head + weight_head).norm() < 0.01 * weight_head.norm(),
        "head: tissue {on_head:?} vs weight {weight_head:?}"
    );
    // on T1: the reaction equals the weight of all free bodies (they are at rest)
    let total_mass: f64 = model.bodies.iter().skip(1).map(|b| b.mass_kg).sum();
    let on_t1 = total_wrench(data.forces.tissue(), T1).force_n;
    assert!(
        (on_t1 - g * total_mass).norm() < 0.01 * g.norm() * total_mass,
        "T1 reaction {on_t1:?}"
    );
    assert!(
        data.kin.velocity_m_per_s.iter().all(|v| v.norm() < 1e-4),
        "not at rest"
    );
    // the ligamentous cervical spine buckles at about 10 N (Panjabi et al. 1998, Clin Biomech
    // 13:11), a quarter of the head's weight: without muscles the head sinks far from neutral
    let drop = model.bodies[head].neutral_com_m.z - data.kin.com_m[head].z;
    assert!(drop > 0.01 && drop < 0.15, "head drop {drop} m");
}

#[test]
fn passive_muscles_resist_the_forward_pitch_of_the_head() {
    let settle = |m: &Model| common::equilibrium_under_head_moment(m, Vector3::zeros());
    let (ligamentous, full) = (
        common::ligamentous_model().with_gravity(true),
        Model::default_model().with_gravity(true),
    );
    let head = full.landmarks.head;
    let pitch = |d: &Data| d.kin.orientation(head).scaled_axis().y.to_degrees();
    let (without, with) = (settle(&ligamentous), settle(&full));
    assert!(
        pitch(&without) > 10.0,
        "the head pitches forward under its weight: {:.1} deg",
        pitch(&without)
    );
    assert!(
        pitch(&with) < pitch(&without),
        "muscles should limit the pitch: {:.1} vs {:.1} deg",
        pitch(&with),
        pitch(&without)
    );
    // tension-only muscles pull the head down towards their origins: they hold it by an
    // extension moment about the occipital condyles, not by lift
    let w = with.forces.muscle.wrenches[head];
    let oc = with.kin.point(head, &full.landmarks.oc_local_m);
    let moment_oc = w.torque_nm + (with.kin.com_m[head] - oc).cross(&w.force_n);
    assert!(
        moment_oc.y < 0.0 && w.force_n.z < 0.0,
        "muscle moment {moment_oc:?}, force {:?}",
        w.force_n
    );
    let on_head = total_wrench(with.forces.tissue(), head).force_n;
    let weight = full.gravity_m_per_s2 * full.bodies[head].mass_kg;
    assert!(
        (on_head + weight).norm() < 0.01 * weight.norm(),
        "the tissues, muscles included, carry the head"
    );
}
