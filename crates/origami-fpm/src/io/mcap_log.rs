//! MCAP logs that open in Foxglove with no plugin (`[output] mcap = "run.mcap"`): protobuf
//! messages with the published Foxglove schemas, written by the official SDK through the mcap
//! crate in zstd-compressed chunks, so a killed run leaves every complete chunk readable.
//!
//! Channels (log time = simulated time):
//! * `/sheet` — `foxglove.SceneUpdate`: one entity `sheet` in frame `world`, a triangle list
//!   coloured by panel kind (two lists over all particles, in model order, with the index
//!   triples of the tuck panels and of the others) or by tuck (three points per panel, a
//!   colour per point).
//! * `/energy` — the energy terms (J) for Foxglove's plot panel (JSON with a JSON schema).
//! * `/dihedrals` — every crease's dihedral, the paper's convention in degrees (JSON).
//!
//! A metadata record `model` holds the sizes, the panels and the crease table as JSON.

use crate::analysis::crease_angles_at;
use crate::analysis::energy::EnergySample;
use crate::error::Error;
use crate::model::Model;
use crate::run::{Flow, FrameClock, Observer};
use crate::state::State;
use foxglove::schemas::{Color, Point3, SceneEntity, SceneUpdate, Timestamp, TriangleListPrimitive};
use foxglove::{
    Channel, Context, McapCompression, McapWriteOptions, McapWriter, McapWriterHandle, PartialMetadata, RawChannel,
    Schema,
};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, SyncSender};
use std::sync::Arc;
use std::thread::JoinHandle;

/// JSON schema of the `/energy` messages (J).
const ENERGY_SCHEMA: &str = r#"{"title": "origami_fpm.Energy", "type": "object", "properties": {
"stored": {"type": "number"}, "released": {"type": "number"}, "remaining": {"type": "number"},
"strain": {"type": "number"}, "kinetic": {"type": "number"}, "damping": {"type": "number"},
"contact": {"type": "number"}, "actuation": {"type": "number"}, "numerical": {"type": "number"}}}"#;

/// JSON schema of the `/dihedrals` messages (degrees, one per crease).
const DIHEDRAL_SCHEMA: &str = r#"{"title": "origami_fpm.Dihedrals", "type": "object", "properties": {"deg": {"type": "array", "items": {"type": "number"}}}}"#;

/// Tuck panels' colour (amber) and the others' (blue).
const TUCK: Color = Color {
    r: 0.95,
    g: 0.76,
    b: 0.31,
    a: 1.0,
};
const OTHER: Color = Color {
    r: 0.29,
    g: 0.56,
    b: 0.85,
    a: 1.0,
};

/// One frame on its way to the writer thread.
struct Frame {
    /// Log time, ns of simulated time.
    t: u64,
    /// (particles) positions, m.
    x: Vec<nalgebra::Vector3<f64>>,
    /// (creases) tracked angles, rad.
    theta: Vec<f64>,
    sample: EnergySample,
}

/// Frames handed to the writer thread at once: one wake-up per batch instead of per frame
/// (at 60 frames/s a batch is about a quarter of a simulated second; a killed run loses it
/// along with the chunk being filled, Ctrl-C and the end of a run flush it).
const BATCH: usize = 16;

/// What the writer thread owns: the SDK context, channels and writer, and the model's topology.
struct Writer {
    _ctx: Arc<Context>,
    writer: McapWriterHandle<BufWriter<File>>,
    sheet: Channel<SceneUpdate>,
    energy: Arc<RawChannel>,
    dihedrals: Arc<RawChannel>,
    /// Colour per panel (`color_by = "tuck"`), or `None`: two lists, tuck panels and others.
    colors: Option<Vec<Color>>,
    /// (panels) whether each panel is a tuck panel.
    in_tuck: Vec<u8>,
    panels: Vec<[u32; 3]>,
    crease_nodes: Vec<[u32; 4]>,
    /// Reused buffer for the JSON messages, bytes.
    json: Vec<u8>,
    /// (creases) reused buffer for the dihedrals, degrees.
    deg: Vec<f64>,
}

/// The `/energy` message (J).
#[derive(serde::Serialize)]
struct EnergyMsg {
    stored: f64,
    released: f64,
    remaining: f64,
    strain: f64,
    kinetic: f64,
    damping: f64,
    contact: f64,
    actuation: f64,
    numerical: f64,
}

/// The `/dihedrals` message (degrees).
#[derive(serde::Serialize)]
struct DihedralMsg<'a> {
    deg: &'a [f64],
}

/// An observer that logs frames every `every` simulated seconds. Frames are encoded,
/// compressed and written by a thread of their own, so the run only pays for copying the
/// positions (the writer thread uses the core a serial run leaves free).
pub struct McapLog {
    path: PathBuf,
    send: Option<SyncSender<Vec<Frame>>>,
    /// Frames not yet handed to the writer (fewer than `BATCH`).
    pending: Vec<Frame>,
    thread: Option<JoinHandle<std::result::Result<(), String>>>,
    clock: FrameClock,
    /// Frames logged so far.
    pub frames: u64,
    /// Simulated time of the last frame, s.
    last: f64,
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    }
}

impl McapLog {
    /// Creates `path` (replacing it), writes the model's metadata and starts the writer.
    pub fn create(model: &Model, path: &Path, every: f64, by_tuck: bool) -> crate::error::Result<McapLog> {
        let ctx = Context::new();
        let options = McapWriteOptions::new()
            .compression(Some(McapCompression::Zstd))
            // Level 1 ("fast") costs half of the default level 3 and these frames compress
            // about as well; no zstd worker threads: the writer thread is the one spare core.
            .compression_level(1)
            .compression_threads(0)
            .chunk_size(Some(256 * 1024));
        let file = File::create(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let writer = McapWriter::with_options(options)
            .context(&ctx)
            .create(BufWriter::new(file))
            .map_err(|e| io_err(path, e))?;
        let panels = serde_json::to_string(&model.panel_nodes).unwrap_or_default();
        let creases: Vec<serde_json::Value> = (0..model.creases())
            .map(|c| {
                serde_json::json!({
                    "id": c,
                    "kind": model.crease_kind[c].name(),
                    "tuck": model.crease_tuck[c],
                    "nodes": model.crease_nodes[c],
                })
            })
            .collect();
        let mut meta = BTreeMap::new();
        meta.insert("particles".into(), model.particles().to_string());
        meta.insert("panels".into(), panels);
        meta.insert("creases".into(), serde_json::to_string(&creases).unwrap_or_default());
        meta.insert("frame_interval_s".into(), every.to_string());
        writer.write_metadata("model", meta).map_err(|e| io_err(path, e))?;
        let panel_tuck = crate::io::mesh::panel_tucks(model);
        let in_tuck: Vec<u8> = panel_tuck.iter().map(|t| t.is_some() as u8).collect();
        let palette = |k: u32| {
            let h = (k as f64 * 0.618_034) % 1.0;
            Color {
                r: 0.35 + 0.6 * h,
                g: 0.45 + 0.5 * (1.0 - h),
                b: 0.9 - 0.6 * h,
                a: 1.0,
            }
        };
        let colors = by_tuck.then(|| {
            (0..model.panels())
                .map(|f| match panel_tuck[f] {
                    Some(t) => palette(t),
                    None => Color {
                        r: 0.8,
                        g: 0.8,
                        b: 0.8,
                        a: 1.0,
                    },
                })
                .collect()
        });
        let json_channel = |topic: &str, name: &str, schema: &str| {
            ctx.channel_builder(topic)
                .message_encoding("json")
                .schema(Schema::new(name, "jsonschema", schema.as_bytes().to_vec()))
                .build_raw()
                .map_err(|e| io_err(path, e))
        };
        let energy = json_channel("/energy", "origami_fpm.Energy", ENERGY_SCHEMA)?;
        let dihedrals = json_channel("/dihedrals", "origami_fpm.Dihedrals", DIHEDRAL_SCHEMA)?;
        let mut w = Writer {
            sheet: ctx.channel_builder("/sheet").build(),
            _ctx: ctx,
            writer,
            energy,
            dihedrals,
            colors,
            in_tuck,
            panels: model.panel_nodes.clone(),
            crease_nodes: model.crease_nodes.clone(),
            json: Vec::new(),
            deg: Vec::new(),
        };
        let (send, receive) = sync_channel::<Vec<Frame>>(4);
        let thread = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || {
                for batch in receive {
                    for frame in &batch {
                        w.write(frame);
                    }
                }
                w.writer.close().map(|_| ()).map_err(|e| e.to_string())
            })
            .map_err(|e| io_err(path, e))?;
        Ok(McapLog {
            path: path.to_path_buf(),
            send: Some(send),
            pending: Vec::with_capacity(BATCH),
            thread: Some(thread),
            clock: FrameClock::new(every, 0.0),
            frames: 0,
            last: f64::NAN,
        })
    }

    /// Logs the state as one frame at simulated time `state.time` (once per time).
    pub fn log(&mut self, _model: &Model, state: &State, sample: &EnergySample) {
        if state.time == self.last {
            return;
        }
        self.last = state.time;
        let frame = Frame {
            t: (state.time * 1e9).round() as u64,
            x: state.position.clone(),
            theta: state.crease_theta.clone(),
            sample: *sample,
        };
        self.pending.push(frame);
        if self.pending.len() >= BATCH {
            self.flush();
        }
        self.frames += 1;
    }

    /// Hands the pending frames to the writer thread.
    fn flush(&mut self) {
        let batch = std::mem::replace(&mut self.pending, Vec::with_capacity(BATCH));
        if let (Some(send), false) = (&self.send, batch.is_empty()) {
            // A writer that died (disk full, say) reports at finish.
            let _ = send.send(batch);
        }
    }

    /// Waits for the writer, which writes the summary and footer: the file is complete.
    pub fn finish(mut self) -> crate::error::Result<u64> {
        self.flush();
        drop(self.send.take());
        if let Some(t) = self.thread.take() {
            t.join()
                .map_err(|_| io_err(&self.path, "the MCAP writer thread panicked"))?
                .map_err(|e| io_err(&self.path, e))?;
        }
        Ok(self.frames)
    }
}

impl Writer {
    fn write(&mut self, f: &Frame) {
        let stamp = Timestamp::new((f.t / 1_000_000_000) as u32, (f.t % 1_000_000_000) as u32);
        let point = |p: u32| {
            let x = f.x[p as usize];
            Point3 { x: x.x, y: x.y, z: x.z }
        };
        let triangles = match &self.colors {
            // One colour per panel: three points per panel, a colour per point.
            Some(colors) => {
                let mut points = Vec::with_capacity(3 * self.panels.len());
                let mut per_point = Vec::with_capacity(3 * self.panels.len());
                for (k, tri) in self.panels.iter().enumerate() {
                    for &p in tri {
                        points.push(point(p));
                        per_point.push(colors[k]);
                    }
                }
                vec![TriangleListPrimitive {
                    points,
                    colors: per_point,
                    ..Default::default()
                }]
            }
            // By kind: every particle once, and two index lists (tuck panels, the others).
            None => {
                let points: Vec<Point3> = (0..f.x.len() as u32).map(point).collect();
                [(1u8, TUCK), (0u8, OTHER)]
                    .into_iter()
                    .map(|(kind, color)| TriangleListPrimitive {
                        points: points.clone(),
                        color: Some(color),
                        indices: self
                            .panels
                            .iter()
                            .zip(&self.in_tuck)
                            .filter(|(_, &k)| k == kind)
                            .flat_map(|(t, _)| t.iter().copied())
                            .collect(),
                        ..Default::default()
                    })
                    .collect()
            }
        };
        let update = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![SceneEntity {
                timestamp: Some(stamp),
                frame_id: "world".into(),
                id: "sheet".into(),
                frame_locked: true,
                triangles,
                ..Default::default()
            }],
        };
        self.sheet.log_with_time(&update, f.t);
        let meta = PartialMetadata { log_time: Some(f.t) };
        let s = &f.sample;
        let e = EnergyMsg {
            stored: s.stored,
            released: s.released,
            remaining: s.remaining,
            strain: s.strain,
            kinetic: s.kinetic,
            damping: s.damping,
            contact: s.contact,
            actuation: s.actuation,
            numerical: s.numerical,
        };
        self.json.clear();
        if serde_json::to_writer(&mut self.json, &e).is_ok() {
            self.energy.log_with_meta(&self.json, meta);
        }
        self.deg.clear();
        let angles = crease_angles_at(&self.crease_nodes, &f.x, &f.theta);
        self.deg.extend(angles.iter().map(|a| a.to_degrees()));
        self.json.clear();
        if serde_json::to_writer(&mut self.json, &DihedralMsg { deg: &self.deg }).is_ok() {
            self.dihedrals.log_with_meta(&self.json, meta);
        }
    }
}

impl McapLog {
    /// Logs the start state (t = 0) as the first frame.
    pub fn start(&mut self, model: &Model, state: &State) {
        let stored = model.stored_energy();
        let sample = EnergySample {
            stored,
            remaining: stored,
            strain: model.initial_strain_energy(),
            ..EnergySample::default()
        };
        self.log(model, state, &sample);
        self.clock.next = self.clock.every;
    }

    /// The log a scene asks for (`[output] mcap`), if any.
    pub fn from_scene(model: &Model, scene: &crate::Scene) -> crate::error::Result<Option<McapLog>> {
        match &scene.output.mcap {
            None => Ok(None),
            Some(path) => McapLog::create(
                model,
                Path::new(path),
                scene.output.frame_interval,
                scene.output.color_by == "tuck",
            )
            .map(Some),
        }
    }
}

impl Observer for McapLog {
    fn observe(&mut self, model: &Model, state: &State, sample: &EnergySample) -> Flow {
        if self.clock.due(state.time, model.opt.dt) {
            self.log(model, state, sample);
        }
        Flow::Continue
    }
}
