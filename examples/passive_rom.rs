//! Static intervertebral rotations of the ligamentous spine (muscles removed) under pure head
//! moments about y, as the in-vitro tests of tests/integration/passive_stiffness.rs load it, for any model
//! file: `passive_rom [MODEL_JSON]` prints JSON {"<moment N·m>": {"<level>": deg}}.
//! python/neckgym/studies/calibrate.py uses it to keep candidates inside the Moroney 1988 / Panjabi 2001 ranges.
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
    for moment in [1.8, -1.8, 1.5, -1.5] {
        let data = common::equilibrium_under_head_moment(&model, Vector3::new(0.0, moment, 0.0));
        let levels: serde_json::Map<String, serde_json::Value> =
            common::level_rotations_deg(&model, &data, 1)
                .into_iter()
                .map(|(name, deg)| (name, deg.into()))
                .collect();
        out.insert(format!("{moment}"), levels.into());
    }
    println!("{}", serde_json::Value::Object(out));
}
