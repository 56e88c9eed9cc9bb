//! The recording of a scene (`skyfleet run`, `skyfleet.Fleet.from_scene(record=…)`): its
//! `[output]` rates, watch list and origin, the run's metadata, the scene file attached; and
//! the scene's fleet observing as often as that recording needs.

use std::path::PathBuf;

use super::{Attachment, RecordingConfig, default_watch_list};
use crate::scene::{GroupSetup, Scene};
use crate::systems::{Fleet, spawn};

/// The recording of `scene` into `path` (its folder is created); errors are one line.
pub fn scene_recording(scene: &Scene, path: PathBuf) -> Result<RecordingConfig, String> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
    }
    let output = &scene.file.output;
    let mut config = RecordingConfig::new(path);
    config.start_epoch_ns = scene.start_epoch_ns;
    config.fleet_rate_hz = output.fleet_rate_hz;
    config.watch_rate_hz = output.watch_rate_hz;
    config.pose_rate_hz = output.pose_rate_hz;
    config.watch_list = output.watch.clone().unwrap_or_else(|| default_watch_list(scene.aircraft_count()));
    config.origin_latitude_deg = output.origin_latitude_deg;
    config.origin_longitude_deg = output.origin_longitude_deg;
    let simulation = &scene.file.simulation;
    config.metadata.insert("scene".into(), scene.path.display().to_string());
    config.metadata.insert("seed".into(), simulation.seed.to_string());
    config.metadata.insert("threads".into(), simulation.threads.to_string());
    config.metadata.insert("dt_s".into(), simulation.dt_s.to_string());
    config.metadata.insert("integrator".into(), format!("{:?}", simulation.integrator).to_lowercase());
    let name = scene.path.file_name().map_or("scene.toml".into(), |n| n.to_string_lossy().into_owned());
    config.attachments.push(Attachment { name, media_type: "application/toml".into(), data: scene.text.clone().into_bytes() });
    Ok(config)
}

/// The fleet of the scene (`systems::spawn::scene_fleet`), observing as often as the
/// recording needs and only what it reads (not at all without one); errors are one line.
pub fn scene_fleet(scene: &Scene, groups: &[GroupSetup], recording: Option<&RecordingConfig>) -> Result<Fleet, String> {
    let simulation = &scene.file.simulation;
    let config = match recording {
        Some(config) => config.plan(simulation.dt_s).map_err(|e| format!("[output]: {e}"))?.observing(spawn::fleet_config(scene)),
        None => spawn::fleet_config(scene),
    };
    spawn::scene_fleet(config, groups).map_err(|e| e.to_string())
}
