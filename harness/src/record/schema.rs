//! The JSON schemas of the `/force` and `/diagnostics` channels: the types inferred from a
//! message, with a description of every field a reader of the file needs.

use serde_json::Value;

/// A JSON schema for an example message: types inferred from the values, with descriptions.
pub(super) fn schema_of(title: &str, example: &Value, describe: &dyn Fn(&str) -> Option<&'static str>) -> Value {
    fn infer(v: &Value, path: &str, describe: &dyn Fn(&str) -> Option<&'static str>) -> Value {
        let mut s = match v {
            Value::Bool(_) => serde_json::json!({"type": "boolean"}),
            Value::Number(n) if n.is_u64() || n.is_i64() => serde_json::json!({"type": "integer"}),
            Value::Number(_) => serde_json::json!({"type": "number"}),
            Value::String(_) => serde_json::json!({"type": "string"}),
            Value::Array(_) => serde_json::json!({"type": "array", "items": {"type": "number"}}),
            Value::Object(o) => {
                let props: serde_json::Map<String, Value> =
                    o.iter().map(|(k, x)| (k.clone(), infer(x, &format!("{path}{k}."), describe))).collect();
                serde_json::json!({"type": "object", "properties": props})
            }
            Value::Null => serde_json::json!({}),
        };
        if let Some(d) = describe(path.trim_end_matches('.')) {
            s["description"] = Value::String(d.into());
        }
        s
    }
    let mut s = infer(example, "", describe);
    s["title"] = Value::String(title.into());
    s["$schema"] = Value::String("https://json-schema.org/draft/2020-12/schema".into());
    s
}

pub(super) fn describe_force(key: &str) -> Option<&'static str> {
    Some(match key {
        "t" => "simulation time (s)",
        "dt" => "time step of this step (s)",
        "rejected" => {
            "attempts at this step the adaptive time step rejected (dt, reason, residual), each retried with dt halved"
        }
        "fx" => "force along the drift by the mask reaction, method (a) (N)",
        "fy" => "force across the drift by the mask reaction (N)",
        "fx_line" => "force along the drift by the face line, method (b) (N)",
        "fy_line" => "force across the drift by the face line (N)",
        "max_stress" => "largest compressive -sigma_xx next to the structure (N/m)",
        _ => return None,
    })
}

pub(super) fn describe_diagnostics(key: &str) -> Option<&'static str> {
    Some(match key {
        "t" => "simulation time (s)",
        "dt" => "time step of this step (s)",
        "rejected" => {
            "attempts at this step the adaptive time step rejected (dt, reason, residual), each retried with dt halved"
        }
        "momentum.pseudo_iterations" => "pseudo-time iterations of the momentum solve",
        "momentum.residual" => "final scaled nonlinear residual (m/s)",
        "momentum.max_sweeps" => "largest SOR sweep count of one linear solve (0 for the direct solver)",
        "particle_volume" => "ice volume on the particles (m^3)",
        "grid_volume" => "ice volume on the grid (m^3)",
        "outflow_volume" => "ice volume that has left through the open edges so far (m^3)",
        "particle_area" => "total particle area (m^2)",
        "times" => "wall-clock seconds per stage of the step",
        _ => return None,
    })
}
