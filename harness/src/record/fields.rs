//! Field snapshots: the grid fields of one step, captured from a running simulation, and their
//! form in an MCAP file as `foxglove.Grid` messages (JSON encoding), so that Foxglove shows them
//! as maps over time.
//!
//! Two topics, because the B-grid has two lattices (section 2.3):
//! - [`CELLS_TOPIC`] (`/fields/cells`): one grid cell per model cell, origin (0, 0), fields
//!   `concentration` (-), `thickness` (floe thickness, m), `pressure` (p of Eq. 2.5, N/m) and
//!   `sigma_xx` (N/m, **compressive positive**: -sigma_xx of Eq. 2.4, as the paper's Fig. 4);
//! - [`NODES_TOPIC`] (`/fields/nodes`): one grid cell per velocity node, centred on the node
//!   (origin (-dx/2, -dx/2)), fields `u` and `v` (m/s).
//!
//! Values are FLOAT32, little-endian, rows along y (row j holds the cells or nodes with index j
//! across the channel), columns along x: byte offset = j row_stride + i cell_stride + field
//! offset. The frame is `channel` (x along the channel, y across, metres); the timestamp is the
//! simulation time.

use super::format::{log_time, DecodeError};
use super::read::read_channel;
use super::write::ExtraChannel;
use base64::Engine as _;
use icepic_solver::strain::Gradients;
use icepic_solver::{Simulation, State};
use serde_json::{json, Value};

pub const CELLS_TOPIC: &str = "/fields/cells";
pub const NODES_TOPIC: &str = "/fields/nodes";
pub const GRID_SCHEMA: &str = "foxglove.Grid";
pub const FRAME: &str = "channel";
/// foxglove.NumericType FLOAT32.
const FLOAT32: u64 = 7;

pub const CELL_FIELDS: [&str; 4] = ["concentration", "thickness", "pressure", "sigma_xx"];
pub const NODE_FIELDS: [&str; 2] = ["u", "v"];

/// The grid fields at the end of one step.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSnapshot {
    /// Simulation time (s).
    pub t: f64,
    pub nx: usize,
    pub ny: usize,
    /// Cell size (m).
    pub dx: f64,
    /// Per cell (index i ny + j).
    pub concentration: Vec<f64>,
    pub thickness: Vec<f64>,
    pub pressure: Vec<f64>,
    /// -sigma_xx (N/m), compressive positive.
    pub sigma_xx: Vec<f64>,
    /// Per node (index i (ny + 1) + j), m/s.
    pub u: Vec<f64>,
    pub v: Vec<f64>,
}

impl FieldSnapshot {
    /// The fields after `sim.step(state)`: the stress is that of the step's final velocities and
    /// viscosities, evaluated as the solver's face-line force does (`MohrCoulomb::stress` with
    /// the tension cut-off, plus the shock viscosity's stress).
    pub fn capture(sim: &Simulation, state: &State) -> FieldSnapshot {
        let g = *sim.grid();
        let mut sigma_xx = vec![0.0; g.cells()];
        for i in 0..g.nx {
            for j in 0..g.ny {
                let c = g.cell(i, j);
                if state.pressure[c] > 0.0 {
                    let grads = Gradients::of_cell(&g, i, j, &state.u, &state.v);
                    sigma_xx[c] = -sim.rheology().stress(state.pressure[c], sim.eta()[c], &grads).xx
                        + icepic_solver::shock_viscosity::stress(sim.shock_viscosity()[c], &grads);
                }
            }
        }
        FieldSnapshot {
            t: state.time,
            nx: g.nx,
            ny: g.ny,
            dx: g.dx,
            concentration: sim.ice().concentration.clone(),
            thickness: sim.ice().thickness.clone(),
            pressure: state.pressure.clone(),
            sigma_xx,
            u: state.u.clone(),
            v: state.v.clone(),
        }
    }

    pub fn cell_field(&self, name: &str) -> Option<&[f64]> {
        Some(match name {
            "concentration" => &self.concentration,
            "thickness" => &self.thickness,
            "pressure" => &self.pressure,
            "sigma_xx" => &self.sigma_xx,
            _ => return None,
        })
    }

    /// The two `foxglove.Grid` messages (cells, nodes) of this snapshot.
    pub fn to_grid_messages(&self) -> (Value, Value) {
        let cells: Vec<&[f64]> = CELL_FIELDS.iter().map(|f| self.cell_field(f).expect("known field")).collect();
        let cell_msg = grid_message(self.t, [0.0, 0.0], self.dx, self.nx, self.ny, &CELL_FIELDS, &cells);
        let h = -0.5 * self.dx;
        let node_msg =
            grid_message(self.t, [h, h], self.dx, self.nx + 1, self.ny + 1, &NODE_FIELDS, &[&self.u, &self.v]);
        (cell_msg, node_msg)
    }

    /// A snapshot from its two grid messages (values come back as f32).
    pub fn from_grid_messages(cells: &Value, nodes: &Value) -> Result<FieldSnapshot, GridError> {
        let c = parse_grid(cells)?;
        let n = parse_grid(nodes)?;
        if n.columns != c.columns + 1 || n.rows != c.rows + 1 {
            return Err(GridError::Mismatch { nodes: (n.columns, n.rows), cells: (c.columns, c.rows) });
        }
        let get = |g: &ParsedGrid, name: &str| {
            g.fields
                .iter()
                .find(|(f, _)| f == name)
                .map(|(_, v)| v.clone())
                .ok_or_else(|| GridError::NoField(name.into()))
        };
        Ok(FieldSnapshot {
            t: c.t,
            nx: c.columns,
            ny: c.rows,
            dx: c.cell_size,
            concentration: get(&c, "concentration")?,
            thickness: get(&c, "thickness")?,
            pressure: get(&c, "pressure")?,
            sigma_xx: get(&c, "sigma_xx")?,
            u: get(&n, "u")?,
            v: get(&n, "v")?,
        })
    }
}

/// Both channels for a list of snapshots, ready for [`super::encode_with_channels`].
pub fn channels(snapshots: &[FieldSnapshot]) -> Vec<ExtraChannel> {
    let mut cells = Vec::with_capacity(snapshots.len());
    let mut nodes = Vec::with_capacity(snapshots.len());
    for s in snapshots {
        let (c, n) = s.to_grid_messages();
        let t = log_time(s.t);
        cells.push((t, c));
        nodes.push((t, n));
    }
    vec![
        ExtraChannel {
            topic: CELLS_TOPIC.into(),
            schema_name: GRID_SCHEMA.into(),
            schema: grid_schema(),
            messages: cells,
        },
        ExtraChannel {
            topic: NODES_TOPIC.into(),
            schema_name: GRID_SCHEMA.into(),
            schema: grid_schema(),
            messages: nodes,
        },
    ]
}

/// Every snapshot stored in MCAP bytes (empty when the run recorded none).
pub fn read_snapshots(buf: &[u8]) -> Result<Vec<FieldSnapshot>, GridError> {
    let cells = read_channel(buf, CELLS_TOPIC)?;
    let nodes = read_channel(buf, NODES_TOPIC)?;
    if cells.len() != nodes.len() {
        return Err(GridError::Counts { cells: cells.len(), nodes: nodes.len() });
    }
    cells.iter().zip(&nodes).map(|((_, c), (_, n))| FieldSnapshot::from_grid_messages(c, n)).collect()
}

/// The layout of `foxglove.Grid` as a JSON schema (field names and types as Foxglove defines
/// them; descriptions ours).
pub fn grid_schema() -> Value {
    let number = json!({"type": "number"});
    let uint = json!({"type": "integer", "minimum": 0});
    let numeric_type: Vec<Value> =
        ["UNKNOWN", "UINT8", "INT8", "UINT16", "INT16", "UINT32", "INT32", "FLOAT32", "FLOAT64"]
            .iter()
            .enumerate()
            .map(|(k, t)| json!({"title": t, "const": k}))
            .collect();
    json!({
        "title": GRID_SCHEMA,
        "description": "A 2-D grid of packed numeric fields",
        "type": "object",
        "properties": {
            "timestamp": {"type": "object", "title": "time", "description": "simulation time",
                "properties": {"sec": uint, "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}}},
            "frame_id": {"type": "string", "description": "frame of reference"},
            "pose": {"title": "foxglove.Pose", "type": "object",
                "description": "the grid's corner in the frame; the grid lies in the x-y plane",
                "properties": {
                    "position": {"title": "foxglove.Vector3", "type": "object",
                        "properties": {"x": number, "y": number, "z": number}},
                    "orientation": {"title": "foxglove.Quaternion", "type": "object",
                        "properties": {"x": number, "y": number, "z": number, "w": number}}}},
            "column_count": {"type": "integer", "minimum": 0, "description": "columns (along x)"},
            "cell_size": {"title": "foxglove.Vector2", "type": "object", "description": "cell size along x and y (m)",
                "properties": {"x": number, "y": number}},
            "row_stride": {"type": "integer", "minimum": 0, "description": "bytes between rows"},
            "cell_stride": {"type": "integer", "minimum": 0, "description": "bytes between cells of a row"},
            "fields": {"type": "array", "description": "the fields packed in each cell",
                "items": {"title": "foxglove.PackedElementField", "type": "object",
                    "properties": {"name": {"type": "string"}, "offset": uint,
                        "type": {"title": "foxglove.NumericType", "oneOf": numeric_type}}}},
            "data": {"type": "string", "contentEncoding": "base64",
                "description": "cell data, rows along y (row-major, y-major)"}
        }
    })
}

fn grid_message(
    t: f64,
    origin: [f64; 2],
    dx: f64,
    columns: usize,
    rows: usize,
    names: &[&str],
    values: &[&[f64]],
) -> Value {
    let cell_stride = 4 * names.len();
    let row_stride = cell_stride * columns;
    let mut data = Vec::with_capacity(row_stride * rows);
    for j in 0..rows {
        for i in 0..columns {
            for v in values {
                data.extend_from_slice(&(v[i * rows + j] as f32).to_le_bytes());
            }
        }
    }
    let ns = log_time(t);
    let fields: Vec<Value> =
        names.iter().enumerate().map(|(k, n)| json!({"name": n, "offset": 4 * k, "type": FLOAT32})).collect();
    json!({
        "timestamp": {"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000},
        "frame_id": FRAME,
        "pose": {"position": {"x": origin[0], "y": origin[1], "z": 0.0},
                 "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
        "column_count": columns,
        "cell_size": {"x": dx, "y": dx},
        "row_stride": row_stride,
        "cell_stride": cell_stride,
        "fields": fields,
        "data": base64::engine::general_purpose::STANDARD.encode(&data),
    })
}

/// Why the field snapshots of a run file cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum GridError {
    #[error(transparent)]
    Decode(#[from] DecodeError),
    #[error("{cells} {CELLS_TOPIC} messages but {nodes} {NODES_TOPIC}")]
    Counts { cells: usize, nodes: usize },
    #[error("node grid {}x{} does not match cell grid {}x{}", .nodes.0, .nodes.1, .cells.0, .cells.1)]
    Mismatch { nodes: (usize, usize), cells: (usize, usize) },
    #[error("no field {0}")]
    NoField(String),
    #[error("grid message lacks {0}")]
    Lacks(&'static str),
    #[error("field without {0}")]
    FieldLacks(&'static str),
    #[error("grid data: {0}")]
    Base64(#[source] base64::DecodeError),
    #[error("grid data of {bytes} bytes does not fit row_stride {row_stride}")]
    Stride { bytes: usize, row_stride: usize },
    #[error("field {0}: only FLOAT32 within the cell is read")]
    NotFloat32(String),
}

struct ParsedGrid {
    t: f64,
    columns: usize,
    rows: usize,
    cell_size: f64,
    /// Values in model order (index i rows + j).
    fields: Vec<(String, Vec<f64>)>,
}

fn parse_grid(m: &Value) -> Result<ParsedGrid, GridError> {
    let uint = |p: &'static str| m.pointer(p).and_then(Value::as_u64).ok_or(GridError::Lacks(p));
    let columns = uint("/column_count")? as usize;
    let row_stride = uint("/row_stride")? as usize;
    let cell_stride = uint("/cell_stride")? as usize;
    let t = uint("/timestamp/sec")? as f64 + uint("/timestamp/nsec")? as f64 * 1e-9;
    let cell_size = m.pointer("/cell_size/x").and_then(Value::as_f64).ok_or(GridError::Lacks("cell_size"))?;
    let data = m.get("data").and_then(Value::as_str).ok_or(GridError::Lacks("data"))?;
    let data = base64::engine::general_purpose::STANDARD.decode(data).map_err(GridError::Base64)?;
    if row_stride == 0 || data.len() % row_stride != 0 || row_stride < columns * cell_stride {
        return Err(GridError::Stride { bytes: data.len(), row_stride });
    }
    let rows = data.len() / row_stride;
    let mut fields = Vec::new();
    for f in m.get("fields").and_then(Value::as_array).ok_or(GridError::Lacks("fields"))? {
        let name = f.get("name").and_then(Value::as_str).ok_or(GridError::FieldLacks("name"))?.to_string();
        let offset = f.get("offset").and_then(Value::as_u64).ok_or(GridError::FieldLacks("offset"))? as usize;
        if f.get("type").and_then(Value::as_u64) != Some(FLOAT32) || offset + 4 > cell_stride {
            return Err(GridError::NotFloat32(name));
        }
        let mut v = vec![0.0; columns * rows];
        for j in 0..rows {
            for i in 0..columns {
                let b = j * row_stride + i * cell_stride + offset;
                v[i * rows + j] = f32::from_le_bytes(data[b..b + 4].try_into().expect("4 bytes")) as f64;
            }
        }
        fields.push((name, v));
    }
    Ok(ParsedGrid { t, columns, rows, cell_size, fields })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> FieldSnapshot {
        let (nx, ny) = (3, 2);
        let cells = |k: f64| (0..nx * ny).map(|c| k + c as f64).collect::<Vec<_>>();
        let nodes = |k: f64| (0..(nx + 1) * (ny + 1)).map(|c| k - c as f64 * 0.25).collect::<Vec<_>>();
        FieldSnapshot {
            t: 12.5,
            nx,
            ny,
            dx: 10.0,
            concentration: cells(0.0),
            thickness: cells(10.0),
            pressure: cells(100.0),
            sigma_xx: cells(1000.0),
            u: nodes(0.5),
            v: nodes(-0.5),
        }
    }

    #[test]
    fn grid_messages_round_trip_with_rows_along_y() {
        let s = sample();
        let (c, n) = s.to_grid_messages();
        assert_eq!(c["column_count"], 3, "columns run along x");
        assert_eq!(c["row_stride"], 3 * 16);
        assert_eq!(n["pose"]["position"]["x"], -5.0, "node cells are centred on the nodes");
        assert_eq!(c["timestamp"], json!({"sec": 12, "nsec": 500_000_000}));
        let back = FieldSnapshot::from_grid_messages(&c, &n).unwrap();
        assert_eq!(back, s, "values exactly representable in f32 come back unchanged");
        // Cell (i = 1, j = 0) is the second value of the first row (y-major order).
        let data = base64::engine::general_purpose::STANDARD.decode(c["data"].as_str().unwrap()).unwrap();
        let second = f32::from_le_bytes(data[16..20].try_into().unwrap()) as f64;
        assert_eq!(second, s.concentration[2]);
    }

    #[test]
    fn schema_names_the_foxglove_grid_fields() {
        let s = grid_schema();
        for key in [
            "timestamp",
            "frame_id",
            "pose",
            "column_count",
            "cell_size",
            "row_stride",
            "cell_stride",
            "fields",
            "data",
        ] {
            assert!(s["properties"].get(key).is_some(), "{key}");
        }
        assert_eq!(s["properties"]["fields"]["items"]["properties"]["type"]["oneOf"][7]["title"], "FLOAT32");
    }
}
