//! Recordings read back with the mcap crate: every message decoded dynamically with the
//! schema stored in the file, topics and channel counts, metadata, attachments, events,
//! determinism; a run killed mid-flight recovered up to its last flush; a run interrupted
//! with SIGINT finished as a complete, valid file; watch samples of a piloted aircraft hold
//! the controls of their step.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use mcap::read::{MessageStream, Summary};
use prost_reflect::{DescriptorPool, DynamicMessage, MessageDescriptor, ReflectMessage, Value};
use skyfleet::model::airspeed::SpeedSpec;
use skyfleet::record::inspect::inspect_bytes;
use skyfleet::record::recover::recover;
use skyfleet::record::{self, RecordingConfig, RecordingPlan, RecordingSummary, epoch, topics};
use skyfleet::systems::{Fleet, FleetConfig};

use crate::common;
use common::{assert_every_reader_accepts, assert_typescript_reader_accepts, transport};
use skyfleet::trim::closed_form_level_trim;

fn scratch(name: &str) -> PathBuf {
    let dir = common::test_temp("mcap-tests");
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// A trimmed fleet of `count` aircraft 1 km apart, the last `descending` low and diving.
fn fleet(count: usize, descending: usize, plan: &RecordingPlan) -> Fleet {
    let model = transport();
    let trim = closed_form_level_trim(&model, 5000.0, SpeedSpec::Mach(0.6)).expect("§6 trim");
    let config = FleetConfig { observe_every: plan.observe_every(), ..FleetConfig::default() };
    let mut fleet = Fleet::new(config).expect("fleet builds");
    let model_ref = fleet.add_model(model);
    fleet.spawn((0..count).map(|i| {
        let mut state = trim.state;
        state.east_m = 1000.0 * i as f64;
        state.heading_rad = 0.1 * i as f64;
        if i >= count - descending {
            state.altitude_m = 150.0;
            state.flight_path_rad = -0.3;
        }
        (model_ref, state, trim.controls)
    }));
    fleet
}

fn config(path: &Path, watch: u32) -> RecordingConfig {
    let mut config = RecordingConfig::new(path);
    config.start_epoch_ns = epoch::parse_utc_ns("2025-06-01T12:00:00Z").unwrap();
    config.watch_list = (0..watch).collect();
    config.origin_latitude_deg = 46.0;
    config.origin_longitude_deg = 7.0;
    config.metadata.insert("scene".into(), "tests/suite/mcap.rs".into());
    config.metadata.insert("seed".into(), "7".into());
    config.metadata.insert("threads".into(), "1".into());
    config.attachments.push(record::Attachment {
        name: "scene.toml".into(),
        media_type: "application/toml".into(),
        data: b"name = \"test\"\n".to_vec(),
    });
    config
}

/// Records `count` aircraft for `seconds` (10 Hz fleet, 50 Hz watch).
fn record_fleet(path: &Path, count: usize, descending: usize, watch: u32, seconds: f64) -> RecordingSummary {
    let plan = RecordingPlan::new(0.01, 10.0, 50.0, 1.0).unwrap();
    let mut fleet = fleet(count, descending, &plan);
    let handle = record::install(&mut fleet, &config(path, watch)).expect("recorder installs");
    fleet.run((seconds / 0.01).round() as u64);
    handle.finish().expect("recording finishes")
}

/// Decoders built from the schemas stored in the file, by schema name.
#[derive(Default)]
struct Decoders(HashMap<String, MessageDescriptor>);

impl Decoders {
    fn decode(&mut self, message: &mcap::Message<'_>) -> DynamicMessage {
        let schema = message.channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "protobuf");
        assert_eq!(message.channel.message_encoding, "protobuf");
        let descriptor = self.0.entry(schema.name.clone()).or_insert_with(|| {
            let pool = DescriptorPool::decode(schema.data.as_ref()).expect("schema data is a FileDescriptorSet");
            pool.get_message_by_name(&schema.name).expect("schema name is the fully qualified message name")
        });
        let decoded = DynamicMessage::decode(descriptor.clone(), message.data.as_ref()).expect("message decodes with its schema");
        assert_eq!(decoded.unknown_fields().count(), 0, "{}: fields missing from the schema", schema.name);
        decoded
    }
}

fn field(message: &DynamicMessage, name: &str) -> Value {
    message.get_field_by_name(name).unwrap_or_else(|| panic!("{} has no field {name}", message.descriptor().full_name())).into_owned()
}

fn f64_field(message: &DynamicMessage, name: &str) -> f64 {
    field(message, name).as_f64().unwrap_or_else(|| panic!("{name} is not a double"))
}

/// Every message of a file in file order, decoded; the linear reader stops at the first error.
fn decode_all(bytes: &[u8]) -> (Vec<(String, u64, DynamicMessage, Vec<u8>)>, Option<String>) {
    let mut decoders = Decoders::default();
    let mut messages = Vec::new();
    let stream = MessageStream::new_with_options(bytes, mcap::read::Options::IgnoreEndMagic.into()).expect("starts with magic");
    for message in stream {
        match message {
            Ok(message) => {
                let decoded = decoders.decode(&message);
                messages.push((message.channel.topic.clone(), message.log_time, decoded, message.data.to_vec()));
            }
            Err(error) => return (messages, Some(error.to_string())),
        }
    }
    (messages, None)
}


#[test]
fn every_message_decodes_with_its_schema_and_the_file_is_complete() {
    let path = scratch("complete.mcap");
    let summary = record_fleet(&path, 12, 2, 4, 5.0);
    assert!(!record::part_path(&path).exists(), "the .part file is renamed when finished");
    let bytes = std::fs::read(&path).unwrap();
    assert_every_reader_accepts(&bytes);
    assert_typescript_reader_accepts(&[&path]);
    let index = Summary::read(&bytes).expect("summary reads").expect("a finished file has a summary");
    let stats = index.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count, summary.totals.messages);
    assert_eq!(index.channels.len(), 4 + 3 * 4);
    assert!(stats.chunk_count >= 5, "at least one chunk per simulated second, got {}", stats.chunk_count);

    let (messages, error) = decode_all(&bytes);
    assert_eq!(error, None);
    assert_eq!(messages.len() as u64, summary.totals.messages);
    let start_ns = epoch::parse_utc_ns("2025-06-01T12:00:00Z").unwrap();
    assert_eq!(messages.first().map(|m| m.1), Some(start_ns), "log time starts at the scene epoch");
    let count = |topic: &str| messages.iter().filter(|m| m.0 == topic).count();
    assert_eq!(count(topics::FLEET_STATE), 50);
    assert_eq!(count(topics::FLEET_POSES), 10, "the fleet drawn at the default 2 Hz");
    assert_eq!(count("/aircraft/0000/fix"), 250);
    assert_eq!(count("/aircraft/0003/transform"), 250);
    assert_eq!(count("/aircraft/0002/state"), 250);
    assert_eq!(count(topics::EVENTS), 2, "two ground contacts");
    assert_eq!(count(topics::LOG), 3, "the opening line and the two contacts");
    let opening = messages.iter().find(|m| m.0 == topics::LOG).map(|m| field(&m.2, "message").as_str().unwrap_or_default().to_string());
    let opening = opening.expect("an opening line");
    assert!(opening.ends_with("watch list of 4 aircraft at 50 Hz, fleet at 10 Hz (in 3D at 2 Hz)"), "{opening}");

    for (topic, log_time, message, _) in &messages {
        match message.descriptor().full_name() {
            "foxglove.LocationFix" => {
                assert!(message.has_field_by_name("color"), "{topic}: a LocationFix needs a colour for Rerun");
                let latitude = f64_field(message, "latitude");
                assert!((45.9..46.1).contains(&latitude), "{topic}: latitude {latitude}");
            }
            "foxglove.PosesInFrame" => {
                assert_eq!((log_time - start_ns) % 500_000_000, 0, "{topic}: poses at t = 0, 0.5, 1, … s");
                assert_eq!(field(message, "poses").as_list().unwrap().len(), 12);
                let snapshot = messages.iter().any(|m| m.0 == topics::FLEET_STATE && m.1 == *log_time);
                assert!(snapshot, "{topic}: drawn from the fleet snapshot of its tick");
            }
            "skyfleet.FleetState" => {
                let ids = field(message, "id");
                assert_eq!(ids.as_list().unwrap().len(), 12);
                let time_s = f64_field(message, "time_s");
                assert_eq!(*log_time, start_ns + (time_s * 1e9).round() as u64);
            }
            "skyfleet.AircraftState" => {
                assert!(f64_field(message, "thrust_n") > 0.0 && f64_field(message, "lift_n") > 0.0);
                assert!(f64_field(message, "temperature_k") > 200.0);
                for angle in ["bank", "flight_path", "heading", "alpha", "tail", "aileron", "flap"] {
                    let radians = f64_field(message, &format!("{angle}_rad"));
                    assert_eq!(f64_field(message, &format!("{angle}_deg")), radians.to_degrees(), "{angle}");
                }
                for rate in ["roll_rate", "pitch_rate"] {
                    assert_eq!(f64_field(message, &format!("{rate}_degps")), f64_field(message, &format!("{rate}_radps")).to_degrees());
                }
            }
            "skyfleet.Event" => {
                assert_eq!(field(message, "kind").as_str(), Some("ground_contact"));
                assert!(f64_field(message, "time_s") > 0.0);
            }
            "foxglove.FrameTransform" | "foxglove.Log" => {}
            other => panic!("unexpected schema {other} on {topic}"),
        }
    }

    let metadata_index = index.metadata_indexes.first().expect("a metadata record");
    let metadata = mcap::read::metadata(&bytes, metadata_index).unwrap();
    for key in ["skyfleet_version", "scene", "seed", "threads", "start_epoch", "watch_list"] {
        assert!(metadata.metadata.contains_key(key), "metadata lacks {key}");
    }
    let attachment = mcap::read::attachment(&bytes, &index.attachment_indexes[0]).unwrap();
    assert_eq!((attachment.name.as_str(), attachment.data.as_ref()), ("scene.toml", b"name = \"test\"\n".as_slice()));
}

#[test]
fn the_fleet_snapshot_is_the_fleet_in_id_order() {
    let path = scratch("snapshot.mcap");
    record_fleet(&path, 5, 0, 1, 0.5);
    let bytes = std::fs::read(&path).unwrap();
    let (messages, _) = decode_all(&bytes);
    let first = &messages.iter().find(|m| m.0 == topics::FLEET_STATE).unwrap().2;
    let ids: Vec<u32> = field(first, "id").as_list().unwrap().iter().map(|v| v.as_u32().unwrap()).collect();
    assert_eq!(ids, [0, 1, 2, 3, 4]);
    let east: Vec<f32> = field(first, "east_m").as_list().unwrap().iter().map(|v| v.as_f32().unwrap()).collect();
    assert_eq!(east, [0.0, 1000.0, 2000.0, 3000.0, 4000.0]);
    let mach: Vec<f32> = field(first, "mach").as_list().unwrap().iter().map(|v| v.as_f32().unwrap()).collect();
    assert!(mach.iter().all(|m| (m - 0.6).abs() < 1e-4), "observed Mach {mach:?}");
}

#[test]
fn channel_count_does_not_grow_with_the_fleet_and_recordings_are_deterministic() {
    let (small, large, again) = (scratch("n5.mcap"), scratch("n60.mcap"), scratch("n60-again.mcap"));
    record_fleet(&small, 5, 0, 3, 1.0);
    record_fleet(&large, 60, 0, 3, 1.0);
    record_fleet(&again, 60, 0, 3, 1.0);
    let channels = |path: &Path| Summary::read(&std::fs::read(path).unwrap()).unwrap().unwrap().channels.len();
    assert_eq!(channels(&small), channels(&large));
    assert_eq!(std::fs::read(&large).unwrap(), std::fs::read(&again).unwrap(), "same run, same bytes");
}

#[test]
fn bad_rates_watch_lists_and_epochs_are_errors_not_panics() {
    let plan = RecordingPlan::new(0.01, 10.0, 50.0, 1.0).unwrap();
    let path = scratch("bad.mcap");
    let mut bad_rate = config(&path, 2);
    bad_rate.watch_rate_hz = 30.0;
    assert!(matches!(record::install(&mut fleet(4, 0, &plan), &bad_rate), Err(record::RecordError::Rate { .. })));
    let mut bad_watch = config(&path, 2);
    bad_watch.watch_list = vec![1, 9];
    assert!(record::install(&mut fleet(4, 0, &plan), &bad_watch).is_err());
    let mut bad_epoch = config(&path, 2);
    bad_epoch.start_epoch_ns = 0;
    assert!(record::install(&mut fleet(4, 0, &plan), &bad_epoch).is_err());
    let unobserved = RecordingPlan::new(0.01, 0.0, 50.0, 1.0).unwrap();
    assert!(record::install(&mut fleet(4, 0, &unobserved), &config(&path, 2)).is_err(), "fleet topic needs observations");
}

/// The CLI with the hidden `record-demo` command: 20 aircraft (2 watched), paced so signals
/// land mid-flight.
fn spawn_demo(out: &Path, seconds: f64, pace_ms: u64) -> Child {
    Command::new(env!("CARGO_BIN_EXE_skyfleet"))
        .args(["record-demo", "--aircraft", "20", "--watch", "2", "--descending", "1"])
        .args(["--seconds", &seconds.to_string(), "--pace-ms", &pace_ms.to_string()])
        .arg("--out")
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("skyfleet runs")
}

/// Waits until the `.part` file holds at least `seconds` of flushed data.
fn wait_for_flushed(part: &Path, seconds: f64, child: &mut Child) {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it was signalled");
        assert!(Instant::now() < deadline, "no flushed data in {}", part.display());
        if let Ok(bytes) = std::fs::read(part) {
            if inspect_bytes(&bytes).map(|i| i.duration_s() >= seconds).unwrap_or(false) {
                return;
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn wait_with_timeout(child: &mut Child, timeout: Duration) -> std::process::ExitStatus {
    let deadline = Instant::now() + timeout;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        assert!(Instant::now() < deadline, "the run did not stop");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_killed_run_is_recovered_up_to_its_last_flush() {
    let out = scratch("killed.mcap");
    let part = record::part_path(&out);
    let mut child = spawn_demo(&out, 10_000.0, 40);
    wait_for_flushed(&part, 3.0, &mut child);
    child.kill().expect("SIGKILL");
    child.wait().unwrap();
    assert!(!out.exists(), "a killed run never renames its .part file");

    let damaged = std::fs::read(&part).unwrap();
    assert!(Summary::read(&damaged).is_err() || Summary::read(&damaged).unwrap().is_none());
    let (flushed, _) = decode_all(&damaged);
    let recovered_path = scratch("killed-recovered.mcap");
    let report = recover(&part, &recovered_path).expect("recovers");
    assert!(report.stopped_by.is_some());
    assert_eq!(report.messages as usize, flushed.len());
    assert!((report.metadata, report.attachments) == (1, 1));

    let recovered = std::fs::read(&recovered_path).unwrap();
    assert_every_reader_accepts(&recovered);
    assert_typescript_reader_accepts(&[&recovered_path]);
    let index = Summary::read(&recovered).unwrap().expect("the recovered file is complete");
    assert_eq!(index.stats.unwrap().message_count as usize, flushed.len());
    let (messages, error) = decode_all(&recovered);
    assert_eq!(error, None);
    let last_s = (messages.last().unwrap().1 - messages[0].1) as f64 * 1e-9;
    assert!(last_s >= 3.0 - 0.021, "recovered {last_s} s");

    // The run is deterministic: what was recovered is exactly the start of a complete run.
    let reference_path = scratch("killed-reference.mcap");
    let mut reference = spawn_demo(&reference_path, last_s.ceil() + 1.0, 0);
    assert!(wait_with_timeout(&mut reference, Duration::from_secs(120)).success());
    let (reference_messages, _) = decode_all(&std::fs::read(&reference_path).unwrap());
    assert!(reference_messages.len() > messages.len());
    for (got, want) in messages.iter().zip(&reference_messages) {
        assert_eq!((&got.0, got.1), (&want.0, want.1));
        assert!(got.3 == want.3, "{} at {}: payloads differ", got.0, got.1);
    }
}

#[test]
fn sigint_ends_the_run_at_a_step_and_finishes_the_file() {
    let out = scratch("interrupted.mcap");
    let part = record::part_path(&out);
    let mut child = spawn_demo(&out, 10_000.0, 40);
    wait_for_flushed(&part, 1.0, &mut child);
    // SAFETY: kill(2) on our own child's pid.
    let sent = unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    assert_eq!(sent, 0);
    let status = wait_with_timeout(&mut child, Duration::from_secs(60));
    let output = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(status.success(), "exit {status:?}: {}", String::from_utf8_lossy(&output.stderr));
    assert!(stdout.contains("interrupted at t ="), "{stdout}");
    assert!(out.exists() && !part.exists(), "finished and renamed");

    let bytes = std::fs::read(&out).unwrap();
    assert_every_reader_accepts(&bytes);
    assert_typescript_reader_accepts(&[&out]);
    let index = Summary::read(&bytes).unwrap().expect("complete file");
    let (messages, error) = decode_all(&bytes);
    assert_eq!(error, None);
    assert_eq!(index.stats.unwrap().message_count as usize, messages.len());
    let inspection = inspect_bytes(&bytes).unwrap();
    assert!(inspection.complete && inspection.stopped_by.is_none());
    assert!(inspection.duration_s() >= 1.0 && inspection.duration_s() < 10_000.0);
}

#[test]
fn watch_samples_hold_the_controls_of_their_step_when_the_pass_flies_the_pilots() {
    use skyfleet::pilot::{AutopilotMemory, Pilot};
    use skyfleet::step::{self, Health, Lane};
    // The climb scene cut to 0.3 s (its turn at 0.2 s), the fleet snapshot at 2 Hz but the
    // watch list at 100 Hz: most watch ticks are no observation ticks, and on those the
    // Controls set must still set u_k before the watch sample reads it (the Motion pass
    // would set it only later).
    let out = scratch("watch_controls.mcap");
    let text = std::fs::read_to_string("scenes/climb_10km.toml").expect("shipped scene");
    // The scene's [[expect]] entries (at its end) measure the whole 1100 s flight: not this one.
    let text = text.split("[[expect]]").next().expect("the scene before its expectations").to_string();
    let bizjet = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/aircraft/bizjet.toml");
    let text = text
        .replace("duration_s = 1100.0", "duration_s = 0.3")
        .replace("at_s = 800.0", "at_s = 0.2")
        .replace("\"aircraft/bizjet.toml\"", &format!("{bizjet:?}"))
        .replace("\"out/climb_10km.mcap\"", &format!("{:?}", out.display().to_string()))
        .replace("watch_rate_hz = 10.0", "watch_rate_hz = 100.0");
    let scene_path = scratch("watch_controls.toml");
    std::fs::write(&scene_path, &text).unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_skyfleet")).args(["run", scene_path.to_str().unwrap(), "--quiet"]).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    // The reference: the scene's one aircraft flown by its plan, step by step.
    let scene = skyfleet::scene::load(&scene_path).expect("scene loads");
    let group = &scene.groups().expect("scene builds")[0];
    let plan = group.plan_entry().expect("the climb is flown by its autopilot");
    let (mut state, mut controls, mut memory, mut health) = (group.states[0], plan.plan.base, AutopilotMemory::default(), Health::default());
    let mut held = Vec::new();
    for k in 0..30 {
        let pilot = Some(Pilot { plan: &plan, memory: &mut memory });
        let lane = Lane { model: &group.model, state: &mut state, controls: &mut controls, pilot, health: &mut health };
        step::advance_lane(scene.file.simulation.integrator, 0.01, k as f64 * 0.01, lane);
        held.push(controls);
    }
    let (messages, error) = decode_all(&std::fs::read(&out).unwrap());
    assert!(error.is_none(), "{error:?}");
    let samples: Vec<_> = messages.iter().filter(|(topic, ..)| topic == "/aircraft/0000/state").collect();
    assert!(samples.len() >= 30, "{} watch samples", samples.len());
    let first_ns = samples[0].1;
    for (_, log_time, message, _) in samples.iter().filter(|(_, t, ..)| ((t - first_ns) / 10_000_000) < 30) {
        let k = ((log_time - first_ns) / 10_000_000) as usize;
        let recorded = (f64_field(message, "fuel_demand"), f64_field(message, "tail_rad"));
        assert_eq!(recorded, (held[k].fuel_demand, held[k].tail_rad), "watch sample at step {k}");
    }
    assert_ne!(held[29].tail_rad, held[0].tail_rad, "the autopilot moved the tail");
}

/// A recording of the order older builds wrote (channels, then the metadata record, which
/// closed a chunk of channels alone) comes out of `recover` with every chunk holding messages.
#[test]
fn recover_rewrites_a_file_with_an_empty_first_chunk_into_one_every_reader_accepts() {
    let path = scratch("empty-first-chunk.mcap");
    let mut writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .create(std::io::BufWriter::new(std::fs::File::create(&path).unwrap()))
        .unwrap();
    let schema = writer.add_schema("skyfleet.Test", "protobuf", b"").unwrap();
    let channel = writer.add_channel(schema, "/test", "protobuf", &Default::default()).unwrap();
    writer.write_metadata(&mcap::records::Metadata { name: "skyfleet".into(), metadata: Default::default() }).unwrap();
    for i in 1..=5u64 {
        let header = mcap::records::MessageHeader { channel_id: channel, sequence: i as u32, log_time: i * 1000, publish_time: i * 1000 };
        writer.write_to_known_channel(&header, &[i as u8]).unwrap();
    }
    writer.finish().unwrap();
    drop(writer);
    let old = Summary::read(&std::fs::read(&path).unwrap()).unwrap().unwrap();
    assert!(old.chunk_indexes[0].message_index_offsets.is_empty(), "the old order leaves an empty first chunk");
    let (accepted, printed) = common::typescript_reader_accepts(&[&path]);
    assert!(!accepted && printed.contains("no message index"), "@mcap/core must refuse the old order: {printed}");

    let recovered = scratch("empty-first-chunk-recovered.mcap");
    let report = recover(&path, &recovered).expect("recovers");
    assert_eq!((report.messages, report.metadata, report.channels, report.stopped_by), (5, 1, 1, None));
    assert_every_reader_accepts(&std::fs::read(&recovered).unwrap());
    assert_typescript_reader_accepts(&[&recovered]);
}

/// The layout written beside a recording reads only topics the file holds messages on, and
/// shows each kind of topic it holds: with a watch list, the fleet, events; and without.
#[test]
fn the_foxglove_layout_beside_a_recording_reads_only_topics_it_holds() {
    for (name, count, descending, watch) in [("layout-fleet.mcap", 12, 2, 4), ("layout-one.mcap", 1, 0, 1), ("layout-unwatched.mcap", 3, 0, 0)] {
        let path = scratch(name);
        let summary = record_fleet(&path, count, descending, watch, 5.0);
        assert_eq!(summary.layout, record::layout_path(&path));
        let layout: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary.layout).expect("layout written")).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let mut with_messages = std::collections::BTreeSet::new();
        for message in MessageStream::new(&bytes).unwrap() {
            with_messages.insert(message.unwrap().channel.topic.clone());
        }
        let read = record::layout::topics_read(&layout);
        for topic in &read {
            assert!(with_messages.contains(topic), "{name}: the layout reads {topic}, which has no message in the file");
        }
        let panels: Vec<&String> = layout["configById"].as_object().unwrap().keys().collect();
        let has = |kind: &str| panels.iter().any(|id| id.starts_with(kind));
        assert_eq!(has("map!"), watch > 0, "{name}: {panels:?}");
        assert!(has("3D!") && has("RosOut!") && panels.iter().filter(|id| id.starts_with("Plot!")).count() == 5, "{name}: {panels:?}");
        assert_eq!(has("RawMessages!"), descending > 0, "{name}: the events panel only when events came");
        for id in 0..watch {
            assert!(read.contains(&topics::watch(id, topics::STATE)) && read.contains(&topics::watch(id, topics::TRANSFORM)), "{name}: {read:?}");
        }
        assert!(read.contains(&topics::FLEET_STATE.to_string()) && read.contains(&topics::FLEET_POSES.to_string()), "{name}: {read:?}");
        let alpha = layout["configById"]["Plot!alpha"]["paths"][0]["value"].as_str().unwrap();
        assert!(alpha.ends_with(if watch > 0 { ".alpha_deg" } else { ".alpha_rad[0]" }), "{alpha}");
    }
}
