//! Static intervertebral rotations of the ligamentous spine (muscles removed) under pure head
//! moments, as the in-vitro tests of tests/integration/passive_stiffness.rs load it, for any model
//! file: `passive_rom [MODEL_JSON]` prints JSON {"<moment N·m>": {"<level>": deg}} about y
//! (flexion +), and {"x <moment>": …} (lateral bending) and {"z <moment>": …} (axial rotation)
//! about the other two axes, each rotation about the moment's own axis.
//! studies/calibrate.py uses it to keep candidates inside the Moroney 1988 / Panjabi 2001 ranges.
#[path = "../tests/integration/common.rs"]
mod common;
use nalgebra::Vector3;
use neckgym::model::{Model, ModelFile};

fn main() {
    let text = match std::env::args().nth(1) {
        Some(path) => std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}")),
        None => neckgym::model::DEFAULT_MODEL_JSON.to_string(),
    };
    let mut file: ModelFile = serde_json::from_str(&text).expect("a model file");
    file.muscles.clear();
    let model = Model::compile(&file).expect("a valid model");
    let mut out = serde_json::Map::new();
    let cases = [1.8, -1.8, 1.5, -1.5]
        .map(|m| (1, m, format!("{m}")))
        .into_iter()
        .chain(
            [1.5, -1.5]
                .into_iter()
                .flat_map(|m| [(0, m, format!("x {m}")), (2, m, format!("z {m}"))]),
        );
    for (axis, moment, key) in cases {
        let mut torque = Vector3::zeros();
        torque[axis] = moment;
        let data = common::equilibrium_under_head_moment(&model, torque);
        let levels: serde_json::Map<String, serde_json::Value> =
            common::level_rotations_deg(&model, &data, axis)
                .into_iter()
                .map(|(name, deg)| (name, deg.into()))
                .collect();
        out.insert(key, levels.into());
    }
    println!("{}", serde_json::Value::Object(out));
}
