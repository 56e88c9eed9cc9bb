//! The Foxglove layout written beside each recording (`NAME.foxglove-layout.json`), built from
//! what that recording holds: a map of the watch list, a 3D panel of the fleet and the watched
//! body frames, plots of altitude, airspeed, α (degrees) and thrust of the watched aircraft, the
//! altitude of aircraft spread across the fleet from `/fleet/state`, the event log, and the `/events` table
//! when the run had events. No panel points at a topic the file lacks.
//!
//! The JSON is Foxglove's layout file (Layout → Import from file): `configById` holds each
//! panel's settings by panel id (`Type!name`), `layout` the mosaic tree of panel ids.

use serde_json::{Value, json};

use super::topics;

/// Most watched aircraft drawn in one plot (a legend of more is unreadable); the map and the
/// 3D panel show the whole watch list.
pub const MAX_PLOTTED: usize = 8;

/// What a recording holds, as far as its layout is concerned.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedTopics {
    /// Aircraft with `/aircraft/NNNN/{fix,transform,state}` messages, in watch-list order.
    pub watched: Vec<u32>,
    /// Whether `/fleet/state` and `/fleet/poses` carry messages.
    pub fleet: bool,
    /// Aircraft in each `/fleet/state` snapshot.
    pub fleet_size: usize,
    /// Whether `/events` carries messages (`/log` always does: the recording's first line).
    pub events: bool,
}

/// One plotted quantity: its title, the `AircraftState` field and the `FleetState` field that
/// stands in for it when nothing is watched.
struct Quantity {
    id: &'static str,
    title: &'static str,
    watch_field: &'static str,
    fleet_field: &'static str,
    fleet_title: &'static str,
}

const QUANTITIES: [Quantity; 4] = [
    Quantity { id: "altitude", title: "Altitude h (m)", watch_field: "altitude_m", fleet_field: "altitude_m", fleet_title: "Altitude h (m)" },
    Quantity {
        id: "airspeed",
        title: "True airspeed V (m/s)",
        watch_field: "airspeed_mps",
        fleet_field: "airspeed_mps",
        fleet_title: "True airspeed V (m/s)",
    },
    Quantity { id: "alpha", title: "Angle of attack α (deg)", watch_field: "alpha_deg", fleet_field: "alpha_rad", fleet_title: "Angle of attack α (rad)" },
    Quantity { id: "thrust", title: "Thrust T (N)", watch_field: "thrust_n", fleet_field: "thrust_n", fleet_title: "Thrust T (N)" },
];

/// The layout of a recording holding `recorded`.
pub fn foxglove_layout(recorded: &RecordedTopics) -> Value {
    let mut panels = serde_json::Map::new();
    let mut left = Vec::new();
    if let Some(&first) = recorded.watched.first() {
        panels.insert("map!watch".into(), map_panel(first));
        left.push("map!watch".to_string());
    }
    if recorded.fleet || !recorded.watched.is_empty() {
        panels.insert("3D!fleet".into(), scene_panel(recorded));
        left.push("3D!fleet".to_string());
    }
    let mut plots = Vec::new();
    if !recorded.watched.is_empty() || recorded.fleet {
        for quantity in &QUANTITIES {
            let id = format!("Plot!{}", quantity.id);
            panels.insert(id.clone(), time_plot(quantity, recorded));
            plots.push(id);
        }
    }
    let mut bottom = Vec::new();
    if recorded.fleet && recorded.fleet_size > 0 {
        panels.insert("Plot!fleet_altitude".into(), fleet_plot(recorded.fleet_size));
        bottom.push("Plot!fleet_altitude".to_string());
    }
    panels.insert("RosOut!log".into(), json!({ "foxglovePanelTitle": "Log (/log)", "topicToRender": topics::LOG, "searchTerms": [], "minLogLevel": 1 }));
    bottom.push("RosOut!log".to_string());
    if recorded.events {
        panels.insert("RawMessages!events".into(), json!({ "topicPath": topics::EVENTS, "diffEnabled": false, "diffMethod": "custom", "diffTopicPath": "", "showFullMessageForDiff": false, "foxglovePanelTitle": "Last event (/events)" }));
        bottom.push("RawMessages!events".to_string());
    }
    let right: Vec<Value> = plots.chunks(2).map(|pair| row(pair)).chain([row(&bottom)]).collect();
    let right = split("column", &right);
    let tree = if left.is_empty() { right } else { split("row", &[split("column", &strings(&left)), right]) };
    json!({
        "configById": panels,
        "globalVariables": {},
        "userNodes": {},
        "linkedGlobalVariables": [],
        "playbackConfig": { "speed": 1, "messageOrder": "receiveTime" },
        "layout": tree,
    })
}

fn map_panel(follow: u32) -> Value {
    json!({
        "foxglovePanelTitle": "Watch list (map)",
        "layer": "map",
        "customTileUrl": "",
        "disabledTopics": [],
        "followTopic": topics::watch(follow, topics::FIX),
        "topicColors": {},
        "zoomLevel": 11,
    })
}

fn scene_panel(recorded: &RecordedTopics) -> Value {
    let mut shown = serde_json::Map::new();
    if recorded.fleet {
        shown.insert(topics::FLEET_POSES.into(), json!({ "visible": true, "type": "arrow", "arrowScale": [300, 40, 40] }));
    }
    for &id in &recorded.watched {
        shown.insert(topics::watch(id, topics::TRANSFORM), json!({ "visible": true }));
    }
    json!({
        "foxglovePanelTitle": "Fleet (3D, frame enu, m)",
        "cameraState": { "distance": 20000, "perspective": true, "phi": 55, "targetOffset": [0, 0, 0], "thetaOffset": 45, "fovy": 45, "near": 1, "far": 500000 },
        "followMode": "follow-none",
        "followTf": topics::LOCAL_FRAME,
        "scene": { "transforms": { "showLabel": false, "axisScale": 200 } },
        "layers": { "grid": { "visible": true, "layerId": "foxglove.Grid", "frameId": topics::LOCAL_FRAME, "size": 50000, "divisions": 50, "lineWidth": 1, "color": "#248eff", "position": [0, 0, 0], "rotation": [0, 0, 0], "order": 1 } },
        "transforms": {},
        "topics": shown,
    })
}

/// A quantity against time: the first [`MAX_PLOTTED`] watched aircraft, or, with no watch
/// list, the first aircraft of the fleet snapshot.
fn time_plot(quantity: &Quantity, recorded: &RecordedTopics) -> Value {
    let (title, paths): (&str, Vec<Value>) = if recorded.watched.is_empty() {
        let path = format!("{}.{}[0]", topics::FLEET_STATE, quantity.fleet_field);
        (quantity.fleet_title, vec![plot_path(&path, "aircraft 0 (fleet snapshot)")])
    } else {
        let paths = recorded.watched.iter().take(MAX_PLOTTED).map(|&id| {
            let path = format!("{}.{}", topics::watch(id, topics::STATE), quantity.watch_field);
            plot_path(&path, &format!("aircraft {id}"))
        });
        (quantity.title, paths.collect())
    };
    plot_panel(title, paths)
}

/// A plot against time, its legend showing each series' current value.
fn plot_panel(title: &str, paths: Vec<Value>) -> Value {
    json!({
        "foxglovePanelTitle": title,
        "title": title,
        "paths": paths,
        "xAxisVal": "timestamp",
        "showXAxisLabels": true,
        "showYAxisLabels": true,
        "showLegend": true,
        "legendDisplay": "floating",
        "showPlotValuesInLegend": true,
        "isSynced": true,
        "sidebarDimension": 240,
    })
}

/// Most fleet members in the fleet plot.
const FLEET_PLOTTED: usize = 5;

/// The altitude of up to [`FLEET_PLOTTED`] aircraft spread evenly over the fleet (first to
/// last), from the fleet-wide snapshots.
fn fleet_plot(fleet_size: usize) -> Value {
    let count = fleet_size.min(FLEET_PLOTTED);
    let mut indexes: Vec<usize> = (0..count).map(|k| if count == 1 { 0 } else { k * (fleet_size - 1) / (count - 1) }).collect();
    indexes.dedup();
    let paths: Vec<Value> = indexes
        .iter()
        .map(|&i| plot_path(&format!("{}.altitude_m[{i}]", topics::FLEET_STATE), &format!("fleet[{i}]")))
        .collect();
    plot_panel("Altitude h (m) across the fleet (/fleet/state)", paths)
}

fn plot_path(value: &str, label: &str) -> Value {
    json!({ "value": value, "enabled": true, "timestampMethod": "receiveTime", "label": label })
}

fn strings(ids: &[String]) -> Vec<Value> {
    ids.iter().map(|id| Value::String(id.clone())).collect()
}

fn row(ids: &[String]) -> Value {
    split("row", &strings(ids))
}

/// A mosaic node splitting `children` evenly in `direction` (a single child is itself).
fn split(direction: &str, children: &[Value]) -> Value {
    match children {
        [] => Value::Null,
        [only] => only.clone(),
        [first, rest @ ..] => {
            let percentage = 100.0 / children.len() as f64;
            json!({ "direction": direction, "first": first, "second": split(direction, rest), "splitPercentage": percentage })
        }
    }
}

/// Every topic a layout's panels read (message paths cut at their first `.`).
pub fn topics_read(layout: &Value) -> Vec<String> {
    let mut found = Vec::new();
    let Some(panels) = layout.get("configById").and_then(Value::as_object) else { return found };
    for config in panels.values() {
        collect_topics(config, &mut found);
    }
    found.sort();
    found.dedup();
    found
}

fn collect_topics(value: &Value, found: &mut Vec<String>) {
    match value {
        Value::String(text) if text.starts_with('/') => {
            let topic = text.split(['.', '[']).next().unwrap_or(text);
            found.push(topic.to_string());
        }
        Value::Array(items) => items.iter().for_each(|item| collect_topics(item, found)),
        Value::Object(map) => {
            for (key, item) in map {
                if key.starts_with('/') {
                    found.push(key.clone());
                }
                collect_topics(item, found);
            }
        }
        _ => {}
    }
}
