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
        "step" => "step number, from 1",
        "momentum.pseudo_iterations" => "nonlinear iterations of the momentum solve (Newton or App. B's pseudo-time)",
        "momentum.converged" => "whether the scaled residual ended below solver.pseudo_tolerance",
        "momentum.stop" => "why the nonlinear loop stopped: converged, iteration_limit, stalled or non_finite",
        "momentum.residual" => "final scaled nonlinear residual (m/s)",
        "momentum.residual_node" => "flat index of the velocity node where the final residual is largest",
        "momentum.residual_history" => "scaled nonlinear residual before the first and after every iteration (m/s)",
        "momentum.linear_solves" => "linear solves of the step",
        "momentum.max_sweeps" => "largest SOR sweep count of one linear solve (0 for the direct solver)",
        "momentum.total_sweeps" => "SOR sweeps of the step in all (0 for the direct solver)",
        "momentum.linear_unconverged" => "linear solves that hit solver.max_sor_sweeps",
        "momentum.line_search_failures" => "Newton line searches that found no decrease of the potential",
        "momentum.line_search_halvings" => "halvings of the Newton step made by the accepted line searches",
        "momentum.max_linear_residual" => "largest scaled residual a linear solve ended with (m/s)",
        "particle_volume" => "ice volume on the particles (m^3)",
        "grid_volume" => "ice volume on the grid, the sum of h A dx dy (m^3)",
        "outflow_volume" => "ice volume that has left through the open edges so far (m^3)",
        "particle_area" => "total particle area (m^2)",
        "max_concentration" => "largest cell concentration after ridging (-)",
        "ridged_cells" => "cells whose concentration the ridging correction capped at 1",
        "ridged_area" => "ice area the ridging correction removed (m^2)",
        "ridging_volume_change" => "particle volume after the ridging correction less before it (m^3)",
        "particles" => "number of particles",
        "pressure_change" => {
            "the step's splitting-error estimate, the relative change of the pressure over the step (-; 0 at the first step)"
        }
        "times" => "wall-clock seconds per stage of the step (advect, particles_to_grid, ridging, pressure, momentum, force)",
        _ => return None,
    })
}

/// The dotted keys of a message, objects descended into unless the object itself is described
/// (`times`, `rejected`), each with its JSON type.
fn keys_of(
    v: &Value,
    path: &str,
    describe: &dyn Fn(&str) -> Option<&'static str>,
    out: &mut Vec<(String, &'static str)>,
) {
    match v {
        Value::Object(o) if path.is_empty() || describe(path).is_none() => {
            for (k, x) in o {
                let key = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                keys_of(x, &key, describe, out);
            }
        }
        Value::Object(_) => out.push((path.to_string(), "object")),
        Value::Array(_) => out.push((path.to_string(), "array")),
        Value::Bool(_) => out.push((path.to_string(), "boolean")),
        Value::Number(n) if n.is_u64() || n.is_i64() => out.push((path.to_string(), "integer")),
        Value::Number(_) => out.push((path.to_string(), "number")),
        Value::String(_) => out.push((path.to_string(), "string")),
        Value::Null => out.push((path.to_string(), "null")),
    }
}

/// A message key that [`channel_rows`] found without a description.
#[derive(Debug, thiserror::Error)]
#[error("the message key {0} has no description in record/schema.rs")]
pub struct UndescribedKey(pub String);

/// Every key of the `/force` and `/diagnostics` messages with its type and description, as
/// markdown rows `| key | type | description |`; a key without a description is an error
/// (the book's run-file reference is generated from these).
pub fn channel_rows() -> Result<(String, String), UndescribedKey> {
    use icepic_solver::step_control::{RejectReason, RejectedAttempt};
    use icepic_solver::{ForceSample, StepDiagnostics};
    let force = serde_json::to_value(ForceSample::default()).expect("json");
    let mut diagnostics = StepDiagnostics::default();
    diagnostics.rejected.push(RejectedAttempt {
        dt: 1.0,
        reason: RejectReason::Diverged,
        residual: 0.0,
        pressure_change: 0.0,
    });
    let diagnostics = serde_json::to_value(diagnostics).expect("json");
    let table = |v: &Value, describe: &dyn Fn(&str) -> Option<&'static str>| -> Result<String, UndescribedKey> {
        let mut keys = Vec::new();
        keys_of(v, "", describe, &mut keys);
        let mut rows = String::from("| key | type | meaning (unit) |\n| --- | --- | --- |\n");
        for (k, ty) in keys {
            let d = describe(&k).ok_or_else(|| UndescribedKey(k.clone()))?;
            rows.push_str(&format!("| `{k}` | {ty} | {d} |\n"));
        }
        Ok(rows)
    };
    Ok((table(&force, &describe_force)?, table(&diagnostics, &describe_diagnostics)?))
}
