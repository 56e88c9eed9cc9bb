//! A Rerun blueprint (`NAME.rbl`) beside a recording `NAME.mcap`, so that the Rerun Viewer (0.41)
//! opens the run laid out instead of with its single default map view.
//!
//! Layout (left three fifths | right two fifths):
//!
//! ```text
//! ┌──────────────┬──────────────┬──────────────────────┐
//! │ map          │ fleet (enu)  │ altitude h (m)       │
//! │ GeoPoints of │ /fleet/poses │ airspeed V (m/s)     │  one line per watched aircraft,
//! │ /aircraft/*/ │ as boxes,    │ angle of attack α    │  from skyfleet.AircraftState:message
//! │ fix          │ watch-list   │ thrust T (N)         │  (`.altitude_m`, … — a parameter),
//! ├──────────────┼──────────────┤                      │  coloured like the map's fixes
//! │ log (/log)   │ events       │                      │
//! └──────────────┴──────────────┴──────────────────────┘
//! ```
//! with the time panel on `message_log_time` (the one timeline every topic has) and the side
//! panels collapsed.
//!
//! The file is a Rerun RRD stream (see [`rrd`]) holding one blueprint store: one Arrow chunk per
//! blueprint entity (view, its contents and properties, visualizer instructions, containers,
//! viewport, panels), a `BlueprintActivationCommand`, and the RRD footer with its manifest. It
//! is encoded here (hand-written Arrow IPC in [`arrow`], LZ4, protobuf framing with prost), so the
//! build pulls in neither the `rerun` nor the `arrow` crates. The chunk schemas follow what the
//! Rerun 0.41 Python SDK writes; `tests/viewers/rerun/reference_blueprint.py` makes the same
//! layout with the SDK, and `tests/viewers/rerun/check.py` checks a file with the real viewer.
//!
//! The viewer applies a blueprint whose application id is the recording's: for a file opened as
//! `rerun NAME.mcap` that is derived from the file name ([`application_id_for`]).

mod arrow;
pub mod rrd;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{RecordError, topics};
use arrow::{Array, DataType, Field};
use rrd::Tuid;

/// The reflected protobuf message of `/aircraft/NNNN/state`, as Rerun names its component.
pub const STATE_COMPONENT: &str = "skyfleet.AircraftState:message";
/// The timeline the time panel shows: the one every MCAP message gets (custom protobuf topics
/// get only `message_log_time` and `message_publish_time`; Foxglove ones also `timestamp`).
pub const DEFAULT_TIMELINE: &str = "message_log_time";
/// The sorbet (chunk schema) version of Rerun 0.41.
const SORBET_VERSION: &str = "0.1.4";
/// Ids are `Tuid`s, nanoseconds since 1970 and a counter. The blueprint's rows must be older
/// than any edit made in the viewer (those win by row id), so use a fixed past instant:
/// 2025-01-01T00:00:00Z.
const ID_TIME_NS: u64 = 1_735_689_600_000_000_000;

/// One time series view: the `skyfleet.AircraftState` field plotted and the view's title.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotField {
    /// Field of `skyfleet.AircraftState`, e.g. `altitude_m` (the selector is `.altitude_m`).
    pub field: String,
    pub title: String,
}

impl PlotField {
    pub fn new(field: impl Into<String>, title: impl Into<String>) -> Self {
        PlotField { field: field.into(), title: title.into() }
    }
}

/// What the blueprint shows besides the watch list.
#[derive(Clone, Debug, PartialEq)]
pub struct BlueprintOptions {
    /// The time series views, top to bottom.
    pub plots: Vec<PlotField>,
    /// Timeline selected in the time panel.
    pub timeline: String,
    /// Zoom level of the map (OpenStreetMap levels: 13 shows about 5 km across a 600 px view).
    /// The map view centres on the data but does not zoom to it by itself.
    pub map_zoom: f64,
    /// At most this many watched aircraft (the first of the watch list) get plot lines and body
    /// axes in the 3D view: every one costs a few chunks per view.
    pub max_aircraft: usize,
    /// Collapse the blueprint and selection panels (the views get the whole window).
    pub collapse_side_panels: bool,
}

impl Default for BlueprintOptions {
    /// Altitude, airspeed, angle of attack (degrees) and thrust; `message_log_time`; zoom 13;
    /// 16 aircraft.
    fn default() -> Self {
        BlueprintOptions {
            plots: vec![
                PlotField::new("altitude_m", "altitude h (m)"),
                PlotField::new("airspeed_mps", "airspeed V (m/s)"),
                PlotField::new("alpha_deg", "angle of attack α (deg)"),
                PlotField::new("thrust_n", "thrust T (N)"),
            ],
            timeline: DEFAULT_TIMELINE.to_string(),
            map_zoom: 13.0,
            max_aircraft: super::DEFAULT_WATCH_COUNT as usize,
            collapse_side_panels: true,
        }
    }
}

/// `NAME.mcap` → `NAME.rbl`.
pub fn blueprint_path_for(mcap_path: &Path) -> PathBuf {
    mcap_path.with_extension("rbl")
}

/// The application id Rerun 0.41 gives a recording opened as a file (`rerun NAME.mcap`, drag and
/// drop, *Open…*): the file stem with `.` replaced by `_`, then normalised like Rerun's
/// `ApplicationId::try_new` — characters other than ASCII letters, digits and `_- []:` become
/// `-`, at most 180 bytes, and a normalised id ends in 4 hex digits of the XXH64 of the
/// unnormalised one. `quickstart.mcap` → `quickstart`.
///
/// (`rerun mcap convert F.mcap` names the application differently: after its input path as typed,
/// e.g. `quickstart-mcap16e7`; see [`normalize_application_id`].)
pub fn application_id_for(mcap_path: &Path) -> String {
    let stem = mcap_path.file_stem().map(|s| s.to_string_lossy().replace('.', "_")).unwrap_or_default();
    normalize_application_id(&stem)
}

/// Rerun's `ApplicationId::try_new` normalisation (empty: `unknown_app_id`).
pub fn normalize_application_id(id: &str) -> String {
    const MAX_BYTES: usize = 180;
    const HASH_DIGITS: usize = 4;
    let valid = |c: char| c.is_ascii_alphanumeric() || "_- []:".contains(c);
    if id.is_empty() {
        return "unknown_app_id".to_string();
    }
    if id.len() <= MAX_BYTES && id.chars().all(valid) {
        return id.to_string();
    }
    let hash = rrd::xxh64(id.as_bytes(), 0) as u16;
    let prefix: String = id.chars().take(MAX_BYTES - HASH_DIGITS).map(|c| if valid(c) { c } else { '-' }).collect();
    format!("{prefix}{hash:04x}")
}

/// Writes the blueprint for a recording with this watch list (default options).
pub fn write_blueprint(path: &Path, application_id: &str, watch_ids: &[u32]) -> Result<(), RecordError> {
    write_blueprint_with(path, application_id, watch_ids, &BlueprintOptions::default())
}

/// Writes the blueprint with the given options.
pub fn write_blueprint_with(
    path: &Path,
    application_id: &str,
    watch_ids: &[u32],
    options: &BlueprintOptions,
) -> Result<(), RecordError> {
    super::write_whole(path, &encode_blueprint(application_id, watch_ids, options))
}

/// The `.rbl` file's bytes. Deterministic: the same arguments give the same bytes.
pub fn encode_blueprint(application_id: &str, watch_ids: &[u32], options: &BlueprintOptions) -> Vec<u8> {
    let seed = rrd::xxh64(format!("skyfleet blueprint {application_id} {watch_ids:?} {options:?}").as_bytes(), 0);
    let chunks = layout(seed, watch_ids, options);
    let store_id = rrd::StoreId {
        kind: rrd::STORE_KIND_BLUEPRINT,
        recording_id: format!("skyfleet_blueprint_{seed:016x}"),
        application_id: Some(rrd::ApplicationId { id: application_id.to_string() }),
    };
    let mut ids = (0u64..).map(|n| Tuid::new(ID_TIME_NS, (seed & !0xFFFF_FFFF) | n));
    let mut out = rrd::StreamWriter::new();
    let store_info = rrd::SetStoreInfo {
        row_id: ids.next(),
        info: Some(rrd::StoreInfo {
            store_id: Some(store_id.clone()),
            store_source: Some(rrd::StoreSource {
                kind: rrd::STORE_SOURCE_OTHER,
                extra: Some(rrd::StoreSourceExtra { payload: format!("skyfleet {}", env!("CARGO_PKG_VERSION")).into_bytes() }),
            }),
            store_version: Some(rrd::StoreVersion { crate_version_bits: i32::from_le_bytes(rrd::VERSION) }),
        }),
    };
    out.message(rrd::KIND_SET_STORE_INFO, &store_info);
    let chunk_ids: Vec<(Tuid, Tuid)> = chunks.iter().map(|_| (ids.next().expect("endless"), ids.next().expect("endless"))).collect();
    let (payloads, sorbet) = encode_in_two(&chunks, &chunk_ids);
    let mut manifest = Manifest::default();
    for ((chunk, &(chunk_id, _)), payload) in chunks.iter().zip(&chunk_ids).zip(payloads) {
        let message = rrd::ArrowMsg {
            store_id: Some(store_id.clone()),
            chunk_id: Some(chunk_id),
            compression: rrd::COMPRESSION_LZ4,
            uncompressed_size: payload.uncompressed_size,
            encoding: rrd::ENCODING_ARROW_IPC,
            payload: payload.lz4,
            is_static: Some(false),
        };
        let span = out.message(rrd::KIND_ARROW_MSG, &message);
        manifest.add(chunk, chunk_id, span, message.uncompressed_size);
    }
    let activate = rrd::BlueprintActivationCommand { blueprint_id: Some(store_id.clone()), make_active: true, make_default: true };
    out.message(rrd::KIND_BLUEPRINT_ACTIVATION, &activate);
    out.finish(&rrd::RrdFooter { manifests: vec![manifest.build(store_id, sorbet)] })
}

/// One chunk's Arrow IPC stream as an LZ4 block.
struct ChunkPayload {
    uncompressed_size: u64,
    lz4: Vec<u8>,
}

fn encode_chunks(chunks: &[Chunk], ids: &[(Tuid, Tuid)]) -> Vec<ChunkPayload> {
    let encode = |(chunk, &(chunk_id, row_id)): (&Chunk, &(Tuid, Tuid))| {
        let payload = chunk.encode(chunk_id, row_id);
        ChunkPayload { uncompressed_size: payload.len() as u64, lz4: rrd::lz4_compress(&payload) }
    };
    chunks.iter().zip(ids).map(encode).collect()
}

/// The chunks' payloads, in order, and the store's sorbet schema: the schema on a helper
/// thread, since it is half of the blueprint's encode and the recording's `finish` waits
/// for it (`record-demo --aircraft 16 --seconds 0.1`, the whole command, four interleaved
/// rounds of 40: 17.5-23.0 ms with all of it on one thread, 15.4-17.8 ms with the schema
/// beside; giving the helper a share of the chunks too was slower). The bytes do not depend
/// on where they are made; without a helper thread, all of it runs here.
fn encode_in_two(chunks: &[Chunk], ids: &[(Tuid, Tuid)]) -> (Vec<ChunkPayload>, SorbetSchema) {
    std::thread::scope(|scope| {
        let helper = std::thread::Builder::new().name("blueprint".into()).spawn_scoped(scope, || SorbetSchema::of(chunks));
        let payloads = encode_chunks(chunks, ids);
        // No thread to be had (or it panicked, which its inputs do not allow): do it here.
        let sorbet = helper.ok().and_then(|helper| helper.join().ok()).unwrap_or_else(|| SorbetSchema::of(chunks));
        (payloads, sorbet)
    })
}

// --- blueprint entities -------------------------------------------------------------------------

const VIEW_BLUEPRINT: &str = "rerun.blueprint.archetypes.ViewBlueprint";
const VIEW_CONTENTS: &str = "rerun.blueprint.archetypes.ViewContents";
const CONTAINER_BLUEPRINT: &str = "rerun.blueprint.archetypes.ContainerBlueprint";
const VIEWPORT_BLUEPRINT: &str = "rerun.blueprint.archetypes.ViewportBlueprint";
const PANEL_BLUEPRINT: &str = "rerun.blueprint.archetypes.PanelBlueprint";
const TIME_PANEL_BLUEPRINT: &str = "rerun.blueprint.archetypes.TimePanelBlueprint";
const VISUALIZER_INSTRUCTION: &str = "rerun.blueprint.archetypes.VisualizerInstruction";
const ACTIVE_VISUALIZERS: &str = "rerun.blueprint.archetypes.ActiveVisualizers";
const MAP_ZOOM: &str = "rerun.blueprint.archetypes.MapZoom";
const PLOT_LEGEND: &str = "rerun.blueprint.archetypes.PlotLegend";
const SERIES_LINES: &str = "rerun.archetypes.SeriesLines";
const BOXES_3D: &str = "rerun.archetypes.Boxes3D";
const TRANSFORM_AXES_3D: &str = "rerun.archetypes.TransformAxes3D";

const HORIZONTAL: u8 = 2;
const VERTICAL: u8 = 3;
const PANEL_COLLAPSED: u8 = 2;
/// `ComponentSourceKind::SourceComponent`: map a visualizer slot to another component.
const SOURCE_COMPONENT: u8 = 1;

/// The watch-list colours of the map's fixes (`writer::palette_color`, Okabe–Ito), as RGBA.
const PALETTE: [u32; 8] =
    [0xE69F00FF, 0x56B4E9FF, 0x009E73FF, 0xF0E442FF, 0x0072B2FF, 0xD55E00FF, 0xCC79A7FF, 0x999999FF];

/// One component column of a one-row chunk: `List<item>` with its Rerun descriptor.
#[derive(Clone, Debug)]
struct Column {
    archetype: &'static str,
    component: String,
    component_type: &'static str,
    item: DataType,
    values: Array,
}

impl Column {
    fn new(archetype: &'static str, field: &str, component_type: &'static str, item: DataType, values: Array) -> Self {
        let short = archetype.rsplit('.').next().unwrap_or(archetype);
        Column { archetype, component: format!("{short}:{field}"), component_type, item, values }
    }

    fn strings(archetype: &'static str, field: &str, component_type: &'static str, values: &[&str]) -> Self {
        Column::new(archetype, field, component_type, DataType::Utf8, Array::utf8(values))
    }

    fn uuids(archetype: &'static str, field: &str, component_type: &'static str, values: &[[u8; 16]]) -> Self {
        let item = DataType::FixedSizeList(Box::new(Field::new("item", DataType::UInt8, false)), 16);
        Column::new(archetype, field, component_type, item, Array::fixed_size_list(Array::u8s(&values.concat()), 16))
    }

    fn arrow_field(&self, entity_path: Option<&str>) -> Field {
        let list = DataType::List(Box::new(Field::new("item", self.item.clone(), true)));
        let name = match entity_path {
            Some(path) => format!("{path}:{}", self.component),
            None => self.component.clone(),
        };
        let mut metadata = vec![
            ("rerun:archetype", self.archetype),
            ("rerun:component", self.component.as_str()),
            ("rerun:component_type", self.component_type),
            ("rerun:kind", "data"),
        ];
        if let Some(path) = entity_path {
            metadata.push(("rerun:entity_path", path));
        }
        Field::new(name, list, true).with_metadata(&metadata)
    }

    fn descriptor(&self) -> (&'static str, String, &'static str) {
        (self.archetype, self.component.clone(), self.component_type)
    }
}

/// A blueprint entity with its components (one row at `blueprint` = 0).
#[derive(Clone, Debug)]
struct Chunk {
    entity_path: String,
    columns: Vec<Column>,
}

fn row_id_field(sorted: bool) -> Field {
    let mut metadata = vec![
        ("ARROW:extension:metadata", r#"{"namespace":"row"}"#),
        ("ARROW:extension:name", "rerun.datatypes.TUID"),
        ("rerun:kind", "control"),
    ];
    if sorted {
        metadata.push(("rerun:is_sorted", "true"));
    }
    Field::new("rerun.controls.RowId", DataType::FixedSizeBinary(16), false).with_metadata(&metadata)
}

fn blueprint_index_field(sorted: bool) -> Field {
    let mut metadata = vec![("rerun:index_name", "blueprint"), ("rerun:kind", "index")];
    if sorted {
        metadata.push(("rerun:is_sorted", "true"));
    }
    Field::new("blueprint", DataType::Int64, true).with_metadata(&metadata)
}

impl Chunk {
    fn new(entity_path: impl Into<String>, mut columns: Vec<Column>) -> Self {
        columns.sort_by(|a, b| a.component.cmp(&b.component));
        Chunk { entity_path: entity_path.into(), columns }
    }

    /// The chunk as an Arrow IPC stream (Rerun's `ChunkBatch`): row id, the `blueprint`
    /// sequence index, the components.
    fn encode(&self, chunk_id: Tuid, row_id: Tuid) -> Vec<u8> {
        let mut fields = vec![row_id_field(true), blueprint_index_field(true)];
        let mut arrays = vec![Array::fixed_binary(&[row_id.bytes()]), Array::i64s(&[0])];
        for column in &self.columns {
            fields.push(column.arrow_field(None));
            arrays.push(Array::one_row_list(column.values.clone()));
        }
        let metadata = [
            ("rerun:entity_path".to_string(), self.entity_path.clone()),
            ("rerun:id".to_string(), chunk_id.chunk_name()),
            ("sorbet:version".to_string(), SORBET_VERSION.to_string()),
        ];
        arrow::batch_stream(&fields, &metadata, 1, &arrays)
    }
}

/// Deterministic UUIDs (v4 layout) for views, containers and visualizer instructions.
struct Uuids(u64);

impl Uuids {
    fn get(&self, name: &str) -> [u8; 16] {
        let mut bytes = [0u8; 16];
        bytes[..8].copy_from_slice(&rrd::xxh64(name.as_bytes(), self.0).to_be_bytes());
        bytes[8..].copy_from_slice(&rrd::xxh64(name.as_bytes(), !self.0).to_be_bytes());
        bytes[6] = (bytes[6] & 0x0F) | 0x40;
        bytes[8] = (bytes[8] & 0x3F) | 0x80;
        bytes
    }
}

fn uuid_string(id: &[u8; 16]) -> String {
    let hex: String = id.iter().map(|b| format!("{b:02x}")).collect();
    format!("{}-{}-{}-{}-{}", &hex[..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..])
}

/// A visualizer for an entity in a view, with component overrides and mappings
/// (`target` slot ← `source component` + `selector`).
struct Visualizer {
    key: String,
    kind: &'static str,
    mappings: Vec<(&'static str, String, String)>,
    overrides: Vec<Column>,
}

struct Layout {
    uuids: Uuids,
    chunks: Vec<Chunk>,
}

impl Layout {
    /// A view and its contents; returns its id (`view/UUID`, as containers list it).
    fn view(&mut self, class: &str, name: &str, origin: &str, contents: &[&str]) -> (String, [u8; 16]) {
        let id = self.uuids.get(&format!("view {name}"));
        let path = format!("/view/{}", uuid_string(&id));
        self.chunks.push(Chunk::new(
            &path,
            vec![
                Column::strings(VIEW_BLUEPRINT, "class_identifier", "rerun.blueprint.components.ViewClass", &[class]),
                Column::strings(VIEW_BLUEPRINT, "display_name", "rerun.components.Name", &[name]),
                Column::strings(VIEW_BLUEPRINT, "space_origin", "rerun.blueprint.components.ViewOrigin", &[origin]),
            ],
        ));
        self.chunks.push(Chunk::new(
            format!("{path}/ViewContents"),
            vec![Column::strings(VIEW_CONTENTS, "query", "rerun.blueprint.components.QueryExpression", contents)],
        ));
        (format!("view/{}", uuid_string(&id)), id)
    }

    fn property(&mut self, view: &[u8; 16], property: &str, columns: Vec<Column>) {
        self.chunks.push(Chunk::new(format!("/view/{}/{property}", uuid_string(view)), columns));
    }

    /// The visualizers of `entity` in a view (these replace the ones Rerun would pick).
    fn visualizers(&mut self, view: &[u8; 16], entity: &str, visualizers: Vec<Visualizer>) {
        let base = format!("/view/{}/ViewContents/overrides/{}/visualizers", uuid_string(view), entity.trim_start_matches('/'));
        let mut ids = Vec::new();
        for visualizer in visualizers {
            let id = self.uuids.get(&visualizer.key);
            let mut columns = visualizer.overrides;
            columns.push(Column::strings(
                VISUALIZER_INSTRUCTION,
                "visualizer_type",
                "rerun.blueprint.components.VisualizerType",
                &[visualizer.kind],
            ));
            if !visualizer.mappings.is_empty() {
                columns.push(component_mappings(&visualizer.mappings));
            }
            self.chunks.push(Chunk::new(format!("{base}/{}", uuid_string(&id)), columns));
            ids.push(id);
        }
        self.chunks.push(Chunk::new(
            base,
            vec![Column::uuids(ACTIVE_VISUALIZERS, "instruction_ids", "rerun.blueprint.components.VisualizerInstructionId", &ids)],
        ));
    }

    /// A container; returns its id (`container/UUID`).
    fn container(&mut self, name: &str, kind: u8, contents: &[String], col_shares: &[f32], row_shares: &[f32]) -> String {
        let id = self.uuids.get(&format!("container {name}"));
        let contents: Vec<&str> = contents.iter().map(String::as_str).collect();
        let mut columns = vec![
            Column::new(CONTAINER_BLUEPRINT, "container_kind", "rerun.blueprint.components.ContainerKind", DataType::UInt8, Array::u8s(&[kind])),
            Column::strings(CONTAINER_BLUEPRINT, "contents", "rerun.blueprint.components.IncludedContent", &contents),
        ];
        if !col_shares.is_empty() {
            columns.push(Column::new(CONTAINER_BLUEPRINT, "col_shares", "rerun.blueprint.components.ColumnShare", DataType::Float32, Array::f32s(col_shares)));
        }
        if !row_shares.is_empty() {
            columns.push(Column::new(CONTAINER_BLUEPRINT, "row_shares", "rerun.blueprint.components.RowShare", DataType::Float32, Array::f32s(row_shares)));
        }
        self.chunks.push(Chunk::new(format!("/container/{}", uuid_string(&id)), columns));
        format!("container/{}", uuid_string(&id))
    }
}

/// `VisualizerInstruction:component_map`: struct { target, source_kind, source_component?, selector? }.
fn component_mappings(mappings: &[(&'static str, String, String)]) -> Column {
    let item = DataType::Struct(vec![
        Field::new("target", DataType::Utf8, false),
        Field::new("source_kind", DataType::UInt8, false),
        Field::new("source_component", DataType::Utf8, true),
        Field::new("selector", DataType::Utf8, true),
    ]);
    let targets: Vec<&str> = mappings.iter().map(|m| m.0).collect();
    let sources: Vec<&str> = mappings.iter().map(|m| m.1.as_str()).collect();
    let selectors: Vec<&str> = mappings.iter().map(|m| m.2.as_str()).collect();
    let values = Array::structure(
        mappings.len(),
        vec![
            Array::utf8(&targets),
            Array::u8s(&vec![SOURCE_COMPONENT; mappings.len()]),
            Array::utf8(&sources),
            Array::utf8(&selectors),
        ],
    );
    Column::new(VISUALIZER_INSTRUCTION, "component_map", "rerun.blueprint.components.VisualizerComponentMapping", item, values)
}

/// Every blueprint chunk of the layout described in the module documentation.
fn layout(seed: u64, watch_ids: &[u32], options: &BlueprintOptions) -> Vec<Chunk> {
    let mut layout = Layout { uuids: Uuids(seed), chunks: Vec::new() };
    let shown: Vec<(usize, u32)> = watch_ids.iter().copied().enumerate().take(options.max_aircraft).collect();

    let (map, map_id) = layout.view("Map", "map", "/", &["$origin/**"]);
    layout.property(&map_id, "MapZoom", vec![Column::new(MAP_ZOOM, "zoom", "rerun.blueprint.components.ZoomLevel", DataType::Float64, Array::f64s(&[options.map_zoom]))]);

    let (fleet, fleet_id) = layout.view("3D", "fleet (enu)", "/", &["$origin/**"]);
    // The fleet's poses (`InstancePoses3D`) place one box per aircraft, x forward (exaggerated
    // size, so that it shows at fleet scale); the watch list's body frames show as axes.
    let boxes = Visualizer {
        key: "fleet boxes".into(),
        kind: "Boxes3D",
        mappings: Vec::new(),
        overrides: vec![
            Column::new(
                BOXES_3D,
                "half_sizes",
                "rerun.components.HalfSize3D",
                DataType::FixedSizeList(Box::new(Field::new("item", DataType::Float32, false)), 3),
                Array::fixed_size_list(Array::f32s(&[60.0, 40.0, 8.0]), 3),
            ),
            Column::new(BOXES_3D, "colors", "rerun.components.Color", DataType::UInt32, Array::u32s(&[0xC8C8C8FF])),
        ],
    };
    layout.visualizers(&fleet_id, topics::FLEET_POSES, vec![boxes]);
    for &(_, id) in &shown {
        let axes = Visualizer {
            key: format!("axes {id}"),
            kind: "TransformAxes3D",
            mappings: Vec::new(),
            overrides: vec![Column::new(TRANSFORM_AXES_3D, "axis_length", "rerun.components.AxisLength", DataType::Float32, Array::f32s(&[100.0]))],
        };
        layout.visualizers(&fleet_id, &topics::watch(id, topics::TRANSFORM), vec![axes]);
    }

    let (log, _) = layout.view("TextLog", "log", topics::LOG, &["$origin/**"]);
    let (events, _) = layout.view("Dataframe", "events", topics::EVENTS, &["$origin/**"]);

    let states: Vec<String> = shown.iter().map(|&(_, id)| topics::watch(id, topics::STATE)).collect();
    let state_refs: Vec<&str> = states.iter().map(String::as_str).collect();
    let mut plots = Vec::new();
    for plot in &options.plots {
        let (view, view_id) = layout.view("TimeSeries", &plot.title, "/aircraft", &state_refs);
        layout.property(&view_id, "PlotLegend", vec![Column::new(PLOT_LEGEND, "visible", "rerun.components.Visible", DataType::Bool, Array::bools(&[false]))]);
        for (&(slot, id), state) in shown.iter().zip(&states) {
            let line = Visualizer {
                key: format!("plot {} {id}", plot.field),
                kind: "SeriesLines",
                mappings: vec![("Scalars:scalars", STATE_COMPONENT.to_string(), format!(".{}", plot.field))],
                overrides: vec![
                    Column::strings(SERIES_LINES, "names", "rerun.components.Name", &[&format!("{id:04}")]),
                    Column::new(SERIES_LINES, "colors", "rerun.components.Color", DataType::UInt32, Array::u32s(&[PALETTE[slot % PALETTE.len()]])),
                ],
            };
            layout.visualizers(&view_id, state, vec![line]);
        }
        plots.push(view);
    }

    let top = layout.container("map and 3D", HORIZONTAL, &[map, fleet], &[], &[]);
    let bottom = layout.container("log and events", HORIZONTAL, &[log, events], &[], &[]);
    let left = layout.container("left", VERTICAL, &[top, bottom], &[], &[3.0, 1.0]);
    let right = layout.container("plots", VERTICAL, &plots, &[], &[]);
    let root = layout.container("root", HORIZONTAL, &[left, right], &[3.0, 2.0], &[]);
    let root_id = layout.uuids.get("container root");
    layout.chunks.push(Chunk::new(
        "/viewport",
        vec![Column::uuids(VIEWPORT_BLUEPRINT, "root_container", "rerun.blueprint.components.RootContainer", &[root_id])],
    ));
    debug_assert_eq!(root, format!("container/{}", uuid_string(&root_id)));
    if options.collapse_side_panels {
        for panel in ["/blueprint_panel", "/selection_panel"] {
            let state = Column::new(PANEL_BLUEPRINT, "state", "rerun.blueprint.components.PanelState", DataType::UInt8, Array::u8s(&[PANEL_COLLAPSED]));
            layout.chunks.push(Chunk::new(panel, vec![state]));
        }
    }
    layout.chunks.push(Chunk::new(
        "/time_panel",
        vec![Column::strings(TIME_PANEL_BLUEPRINT, "timeline", "rerun.blueprint.components.TimelineName", &[&options.timeline])],
    ));
    layout.chunks
}

// --- RRD manifest ---------------------------------------------------------------------------

/// The RRD footer's index of the store's chunks (Rerun's `RrdManifestBuilder`): one row per chunk
/// (id, entity, byte span) and, per component, whether and where on the `blueprint` timeline each
/// chunk has it.
#[derive(Default)]
struct Manifest {
    entity_paths: Vec<String>,
    chunk_ids: Vec<[u8; 16]>,
    offsets: Vec<u64>,
    sizes: Vec<u64>,
    sizes_uncompressed: Vec<u64>,
    /// Per component descriptor: which chunks hold it.
    components: BTreeMap<(&'static str, String, &'static str), Vec<bool>>,
}

/// The store's sorbet schema (one column per entity and component, after the row id and the
/// `blueprint` index) as the manifest carries it: its IPC stream, and the SHA-256 of the IPC
/// encoding of its fields sorted by name.
struct SorbetSchema {
    stream: Vec<u8>,
    sha256: [u8; 32],
}

impl SorbetSchema {
    fn of(chunks: &[Chunk]) -> Self {
        let mut by_name = BTreeMap::new();
        for chunk in chunks {
            for column in &chunk.columns {
                let field = column.arrow_field(Some(&chunk.entity_path));
                by_name.insert(field.name.clone(), field);
            }
        }
        let mut sorbet: Vec<Field> = vec![row_id_field(false), blueprint_index_field(false)];
        sorbet.extend(by_name.into_values());
        let mut sorted = sorbet.clone();
        sorted.sort_by(|a, b| a.name.cmp(&b.name));
        SorbetSchema { stream: arrow::schema_stream(&sorbet, &[]), sha256: rrd::sha256(&arrow::schema_stream(&sorted, &[])) }
    }
}

impl Manifest {
    fn add(&mut self, chunk: &Chunk, chunk_id: Tuid, (offset, size): (u64, u64), size_uncompressed: u64) {
        let row = self.chunk_ids.len();
        self.entity_paths.push(chunk.entity_path.clone());
        self.chunk_ids.push(chunk_id.bytes());
        self.offsets.push(offset);
        self.sizes.push(size);
        self.sizes_uncompressed.push(size_uncompressed);
        for present in self.components.values_mut() {
            present.push(false);
        }
        for column in &chunk.columns {
            let present = self.components.entry(column.descriptor()).or_insert_with(|| vec![false; row + 1]);
            present[row] = true;
        }
    }

    fn build(self, store_id: rrd::StoreId, sorbet: SorbetSchema) -> rrd::RrdManifest {
        let rows = self.chunk_ids.len();
        let u64s = |name: &str, values: &[u64]| (Field::new(name, DataType::UInt64, false), Array::u64s(values));
        let mut columns = vec![
            (Field::new("chunk_entity_path", DataType::Utf8, false), Array::utf8(&self.entity_paths)),
            (Field::new("chunk_id", DataType::FixedSizeBinary(16), false), Array::fixed_binary(&self.chunk_ids)),
            (Field::new("chunk_is_static", DataType::Bool, false), Array::bools(&vec![false; rows])),
            u64s("chunk_num_rows", &vec![1; rows]),
            u64s("chunk_byte_offset", &self.offsets),
            u64s("chunk_byte_size", &self.sizes),
            u64s("chunk_byte_size_uncompressed", &self.sizes_uncompressed),
        ];
        let descriptor_metadata = |(archetype, component, component_type): &(&'static str, String, &'static str), index: &str| {
            Vec::from([("rerun:archetype", *archetype), ("rerun:component", component.as_str()), ("rerun:component_type", *component_type)])
                .into_iter()
                .chain([("rerun:index", index)])
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect::<Vec<_>>()
        };
        for descriptor in self.components.keys() {
            let mut field = Field::new(format!("{}:has_static_data", descriptor.1), DataType::Bool, false);
            field.metadata = descriptor_metadata(descriptor, "rerun:static");
            columns.push((field, Array::bools(&vec![false; rows])));
        }
        for bound in ["start", "end"] {
            let field = Field::new(format!("blueprint:{bound}"), DataType::Int64, true).with_metadata(&[("rerun:index", "blueprint")]);
            columns.push((field, Array::i64s_nullable(&vec![Some(0); rows])));
        }
        for (descriptor, present) in &self.components {
            let times: Vec<Option<i64>> = present.iter().map(|&p| p.then_some(0)).collect();
            for bound in ["start", "end"] {
                let mut field = Field::new(format!("blueprint:{}:{bound}", descriptor.1), DataType::Int64, true);
                field.metadata = descriptor_metadata(descriptor, "blueprint");
                columns.push((field, Array::i64s_nullable(&times)));
            }
            let mut field = Field::new(format!("blueprint:{}:num_rows", descriptor.1), DataType::UInt64, true);
            field.metadata = descriptor_metadata(descriptor, "blueprint");
            let counts: Vec<u64> = present.iter().map(|&p| p as u64).collect();
            columns.push((field, Array::u64s(&counts)));
        }
        let (fields, arrays): (Vec<Field>, Vec<Array>) = columns.into_iter().unzip();
        let data = arrow::batch_stream(&fields, &[], rows, &arrays);
        rrd::RrdManifest {
            store_id: Some(store_id),
            sorbet_schema: Some(rrd::Schema { arrow_schema: Some(sorbet.stream) }),
            sorbet_schema_sha256: Some(sorbet.sha256.to_vec()),
            data: Some(rrd::DataframePart {
                encoder_version: rrd::ENCODER_VERSION_V0,
                uncompressed_size: data.len() as u64,
                payload: Some(rrd::lz4_compress(&data)),
                compression: rrd::COMPRESSION_LZ4,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn application_ids_follow_rerun() {
        assert_eq!(application_id_for(Path::new("out/quickstart.mcap")), "quickstart");
        assert_eq!(application_id_for(Path::new("/tmp/a b/run.v2.mcap")), "run_v2");
        assert_eq!(application_id_for(Path::new("my run [3]:x.mcap")), "my run [3]:x");
        // What `rerun mcap convert quickstart.mcap` printed (it names the app after the path).
        assert_eq!(normalize_application_id("quickstart.mcap"), "quickstart-mcap16e7");
        let long = "a".repeat(200);
        let id = normalize_application_id(&long);
        assert_eq!(id.len(), 180);
        assert!(id.starts_with(&"a".repeat(176)));
        assert_eq!(normalize_application_id(""), "unknown_app_id");
        assert_eq!(blueprint_path_for(Path::new("out/quickstart.mcap")), Path::new("out/quickstart.rbl"));
    }

    #[test]
    fn uuids_are_deterministic_v4_strings() {
        let uuids = Uuids(7);
        let id = uuids.get("view map");
        assert_eq!(id, Uuids(7).get("view map"));
        assert_ne!(id, uuids.get("view fleet"));
        let text = uuid_string(&id);
        assert_eq!(text.len(), 36);
        assert_eq!(&text[14..15], "4");
    }

    #[test]
    fn encoding_is_deterministic() {
        let options = BlueprintOptions::default();
        let a = encode_blueprint("quickstart", &[0, 1, 2], &options);
        assert_eq!(a, encode_blueprint("quickstart", &[0, 1, 2], &options));
        assert_ne!(a, encode_blueprint("quickstart", &[0, 1, 3], &options));
    }
}
