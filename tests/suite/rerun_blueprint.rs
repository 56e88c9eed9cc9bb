//! The Rerun blueprint (`NAME.rbl`) skyfleet writes beside a recording, checked without Rerun:
//! the RRD framing decoded back with the same protobuf messages, the store and its application
//! id, the chunks (Arrow IPC streams) and what they name, and the footer's manifest.
//! `tests/viewers/rerun/check.sh` checks the same files with the real viewer.

use std::path::Path;

use skyfleet::record::blueprint::rrd::{self, RawMessage};
use skyfleet::record::blueprint::{self, BlueprintOptions, PlotField};

fn messages(bytes: &[u8]) -> Vec<RawMessage> {
    rrd::read_stream(bytes).expect("a well-framed RRD stream")
}

fn contains(haystack: &[u8], needle: &str) -> bool {
    haystack.windows(needle.len()).any(|w| w == needle.as_bytes())
}

/// The chunks, their payloads decompressed.
fn arrow_messages(messages: &[RawMessage]) -> Vec<rrd::ArrowMsg> {
    let decode = |m: &RawMessage| {
        let mut arrow: rrd::ArrowMsg = rrd::decode(&m.body).expect("ArrowMsg");
        assert_eq!(arrow.compression, rrd::COMPRESSION_LZ4);
        arrow.payload = rrd::lz4_decompress(&arrow.payload, arrow.uncompressed_size as usize).expect("an LZ4 block");
        arrow
    };
    messages.iter().filter(|m| m.kind == rrd::KIND_ARROW_MSG).map(decode).collect()
}

#[test]
fn the_stream_is_one_blueprint_store_of_the_recordings_application() {
    let app = "zz-run_42";
    let bytes = blueprint::encode_blueprint(app, &[0, 1, 2, 5], &BlueprintOptions::default());
    assert_eq!(&bytes[..4], b"RRF2");
    assert_eq!(bytes[4..8], [0, 41, 0, 0], "claims Rerun 0.41");
    let messages = messages(&bytes);
    let kinds: Vec<u64> = messages.iter().map(|m| m.kind).collect();
    assert_eq!(kinds[0], rrd::KIND_SET_STORE_INFO);
    assert_eq!(kinds[kinds.len() - 2..], [rrd::KIND_BLUEPRINT_ACTIVATION, rrd::KIND_END]);
    assert!(kinds[1..kinds.len() - 2].iter().all(|&k| k == rrd::KIND_ARROW_MSG));

    let info: rrd::SetStoreInfo = rrd::decode(&messages[0].body).unwrap();
    let store = info.info.unwrap().store_id.unwrap();
    assert_eq!(store.kind, rrd::STORE_KIND_BLUEPRINT);
    assert_eq!(store.application_id.as_ref().unwrap().id, app);
    let activation: rrd::BlueprintActivationCommand = rrd::decode(&messages[messages.len() - 2].body).unwrap();
    assert_eq!(activation.blueprint_id.as_ref(), Some(&store));
    assert!(activation.make_active && activation.make_default);

    for arrow in arrow_messages(&messages) {
        assert_eq!(arrow.store_id.as_ref(), Some(&store), "every chunk is in the blueprint store");
        assert_eq!(arrow.encoding, rrd::ENCODING_ARROW_IPC);
        assert_eq!(arrow.uncompressed_size, arrow.payload.len() as u64);
        let payload = &arrow.payload;
        assert_eq!(payload[..4], [0xFF; 4], "an Arrow IPC stream (continuation marker)");
        assert_eq!(payload[payload.len() - 8..], [0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0], "ends with end-of-stream");
        assert_eq!(payload.len() % 8, 0);
        let chunk_name = arrow.chunk_id.unwrap().chunk_name();
        assert!(contains(payload, &chunk_name), "the schema metadata names the chunk {chunk_name}");
        assert!(contains(payload, "rerun:entity_path") && contains(payload, "sorbet:version"));
        // The application id lives only in the protobuf framing: retargeting a blueprint means
        // rewriting the StoreIds, never the Arrow payloads.
        assert!(!contains(payload, app), "no application id inside the Arrow payloads");
    }
}

#[test]
fn the_chunks_name_the_views_and_the_watch_list() {
    let watch = [3, 7, 11];
    let bytes = blueprint::encode_blueprint("quickstart", &watch, &BlueprintOptions::default());
    let arrows = arrow_messages(&messages(&bytes));
    let any = |needle: &str| arrows.iter().any(|a| contains(&a.payload, needle));
    let count = |needle: &str| arrows.iter().filter(|a| contains(&a.payload, needle)).count();
    for class in ["Map", "3D", "TextLog", "Dataframe", "TimeSeries"] {
        assert!(any(class), "a {class} view");
    }
    for needle in ["/viewport", "/time_panel", "message_log_time", "/blueprint_panel", "/selection_panel", "MapZoom:zoom"] {
        assert!(any(needle), "{needle}");
    }
    // One line per watched aircraft in each of the four plots, mapped from the reflected field.
    assert_eq!(count("skyfleet.AircraftState:message"), 4 * watch.len());
    for selector in [".altitude_m", ".airspeed_mps", ".alpha_deg", ".thrust_n"] {
        assert_eq!(count(selector), watch.len(), "{selector}");
    }
    for id in watch {
        assert!(any(&format!("/overrides/aircraft/{id:04}/state/visualizers")));
        assert!(any(&format!("/overrides/aircraft/{id:04}/transform/visualizers")));
        assert!(any(&format!("/aircraft/{id:04}/state")), "the time series views' contents");
    }
    assert!(!any("/aircraft/0000/"), "only the watch list");
    assert!(any("overrides/fleet/poses/visualizers") && any("Boxes3D:half_sizes"));
}

#[test]
fn plot_fields_timeline_and_limits_are_parameters() {
    let options = BlueprintOptions {
        plots: vec![PlotField::new("alpha_deg", "α (°)"), PlotField::new("mach", "Mach")],
        timeline: "timestamp".into(),
        max_aircraft: 2,
        collapse_side_panels: false,
        ..BlueprintOptions::default()
    };
    let bytes = blueprint::encode_blueprint("app", &[0, 1, 2, 3], &options);
    let arrows = arrow_messages(&messages(&bytes));
    let count = |needle: &str| arrows.iter().filter(|a| contains(&a.payload, needle)).count();
    assert_eq!(count(".alpha_deg"), 2);
    assert_eq!(count(".mach"), 2);
    assert_eq!(count(".altitude_m"), 0);
    assert_eq!(count("overrides/aircraft/0002/"), 0, "only the first max_aircraft");
    assert_eq!(count("/blueprint_panel"), 0);
    assert!(count("timestamp") > 0);
}

#[test]
fn the_footer_indexes_every_chunk() {
    let bytes = blueprint::encode_blueprint("quickstart", &[0, 1], &BlueprintOptions::default());
    let messages = messages(&bytes);
    let footer: rrd::RrdFooter = rrd::decode(&messages.last().unwrap().body).unwrap();
    assert_eq!(footer.manifests.len(), 1);
    let manifest = &footer.manifests[0];
    let info: rrd::SetStoreInfo = rrd::decode(&messages[0].body).unwrap();
    assert_eq!(manifest.store_id, info.info.unwrap().store_id);
    let schema = manifest.sorbet_schema.as_ref().and_then(|s| s.arrow_schema.as_ref()).expect("the store's schema");
    assert!(contains(schema, "rerun.controls.RowId") && contains(schema, "/viewport:ViewportBlueprint:root_container"));
    assert_eq!(manifest.sorbet_schema_sha256.as_ref().map(Vec::len), Some(32));
    let data = manifest.data.as_ref().unwrap();
    assert_eq!(data.compression, rrd::COMPRESSION_LZ4);
    let payload = &rrd::lz4_decompress(data.payload.as_ref().unwrap(), data.uncompressed_size as usize).unwrap();
    for column in ["chunk_entity_path", "chunk_id", "chunk_byte_offset", "chunk_byte_size", "blueprint:start", "ViewBlueprint:class_identifier:has_static_data"] {
        assert!(contains(payload, column), "manifest column {column}");
    }
    // Every ArrowMsg's byte span (offset, length) and chunk id is in the manifest's columns.
    for message in messages.iter().filter(|m| m.kind == rrd::KIND_ARROW_MSG) {
        let arrow: rrd::ArrowMsg = rrd::decode(&message.body).unwrap();
        assert!(payload.windows(8).any(|w| w == message.offset.to_le_bytes()), "offset {}", message.offset);
        assert!(payload.windows(8).any(|w| w == (message.body.len() as u64).to_le_bytes()));
        assert!(payload.windows(8).any(|w| w == arrow.uncompressed_size.to_le_bytes()));
        assert!(payload.windows(16).any(|w| w == arrow.chunk_id.unwrap().bytes()));
    }
}

#[test]
fn write_blueprint_writes_the_encoded_bytes_deterministically() {
    let dir = crate::common::test_temp("rbl");
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("quick.start.mcap");
    let rbl = blueprint::blueprint_path_for(&mcap);
    assert_eq!(rbl, dir.join("quick.start.rbl"));
    let app = blueprint::application_id_for(&mcap);
    assert_eq!(app, "quick_start");
    blueprint::write_blueprint(&rbl, &app, &[0, 1, 2]).unwrap();
    let written = std::fs::read(&rbl).unwrap();
    assert_eq!(written, blueprint::encode_blueprint(&app, &[0, 1, 2], &BlueprintOptions::default()));
    messages(&written);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn application_ids_are_the_viewers() {
    assert_eq!(blueprint::application_id_for(Path::new("out/quickstart.mcap")), "quickstart");
    assert_eq!(blueprint::application_id_for(Path::new("runs/2026-06-01 run.mcap")), "2026-06-01 run");
    // Rerun replaces other characters and appends 4 hex digits of the XXH64 of the original:
    // `rerun mcap convert quickstart.mcap` (which names the app after its argument) printed this.
    assert_eq!(blueprint::normalize_application_id("quickstart.mcap"), "quickstart-mcap16e7");
    let odd = blueprint::application_id_for(Path::new("vol+flight.mcap"));
    assert!(odd.starts_with("vol-flight") && odd.len() == "vol-flight".len() + 4, "{odd}");
}
