//! `hexaflex sweep --json`: the model, its axes and every grid point's result (or why it
//! failed), the first axis outer.

use serde_json::{Value, json};

use crate::load::Loaded;
use crate::sweep::{Axis, Point};

/// The `--json` object of a sweep of `loaded` over `axes`.
pub fn report(loaded: &Loaded, axes: &[Axis], points: &[Point]) -> Value {
    json!({
        "model": loaded.model.name,
        "source": loaded.origin(),
        "physics": super::physics_names(&loaded.model),
        "axes": axes.iter().map(|a| json!({
            "key": a.key, "start": a.start, "stop": a.stop, "count": a.count,
        })).collect::<Vec<_>>(),
        "order": "row-major: the first axis outer",
        "points": points.iter().map(|p| json!({
            "values": p.values,
            "status": match &p.result { Ok(_) => "ok".to_string(), Err(e) => e.clone() },
            "result": p.result.as_ref().ok(),
        })).collect::<Vec<_>>(),
    })
}
