//! Events set: status changes (ground contact, limit exceeded, diverged, out of the model's
//! domain) and first-seen validity warnings become log entries, in aircraft order, without stopping the fleet.

use bevy_ecs::prelude::*;

use crate::components::*;
use skyfleet_model::State;
use skyfleet_model::step::{FlightStatus, warning};

/// What happened to an aircraft.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// h reached 0: the aircraft is frozen at the contact point.
    GroundContact,
    /// Mach ≥ 1, where the model is undefined: frozen.
    LimitExceeded,
    /// The state became non-finite: frozen at the last finite state.
    Diverged,
    /// H above 20 km, where the atmosphere (eq 1.10) is undefined: frozen below it.
    AboveCeiling,
    /// Mach above 0.85 (warning).
    HighMach,
    /// ω below flight idle 0.325 (warning).
    EngineBelowRange,
    /// V ≤ 0, where eqs 1.7 and 1.63 divide by V: frozen at the last V > 0.
    AirspeedNotPositive,
    /// |α| above 0.3 rad, beyond the linear lift's plausible range (warning).
    AlphaBeyondValidity,
}

impl EventKind {
    pub const ALL: [EventKind; 8] = [
        EventKind::GroundContact,
        EventKind::LimitExceeded,
        EventKind::Diverged,
        EventKind::AboveCeiling,
        EventKind::HighMach,
        EventKind::EngineBelowRange,
        EventKind::AirspeedNotPositive,
        EventKind::AlphaBeyondValidity,
    ];

    /// snake_case name, as in logs and summaries.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::GroundContact => "ground_contact",
            EventKind::LimitExceeded => "limit_exceeded",
            EventKind::Diverged => "diverged",
            EventKind::AboveCeiling => "above_ceiling",
            EventKind::HighMach => "high_mach",
            EventKind::EngineBelowRange => "engine_below_range",
            EventKind::AirspeedNotPositive => "airspeed_not_positive",
            EventKind::AlphaBeyondValidity => "alpha_beyond_validity",
        }
    }

    fn of_status(status: FlightStatus) -> Option<EventKind> {
        match status {
            FlightStatus::Flying => None,
            FlightStatus::Landed => Some(EventKind::GroundContact),
            FlightStatus::LimitExceeded => Some(EventKind::LimitExceeded),
            FlightStatus::Diverged => Some(EventKind::Diverged),
            FlightStatus::AboveCeiling => Some(EventKind::AboveCeiling),
            FlightStatus::AirspeedNotPositive => Some(EventKind::AirspeedNotPositive),
        }
    }

    fn of_warning_bit(bit: u8) -> EventKind {
        match bit {
            warning::HIGH_MACH => EventKind::HighMach,
            warning::ALPHA_BEYOND_VALIDITY => EventKind::AlphaBeyondValidity,
            _ => EventKind::EngineBelowRange,
        }
    }

    /// True for the events that freeze the aircraft (every status but flying).
    pub fn stops_aircraft(self) -> bool {
        !matches!(self, EventKind::HighMach | EventKind::EngineBelowRange | EventKind::AlphaBeyondValidity)
    }
}

/// One logged event: which aircraft, what, when, and its state then.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FleetEvent {
    pub aircraft: AircraftId,
    pub kind: EventKind,
    pub time_s: f64,
    pub state: State,
}

/// Every event of the run so far: tick by tick, and within a tick by aircraft then kind.
#[derive(Resource, Default, Debug)]
pub struct EventLog {
    pub events: Vec<FleetEvent>,
    /// Events appended by the latest tick start at this index (for recorders).
    pub new_from: usize,
}

/// Appends the changes of this tick's step to the log, sorted by aircraft for determinism.
pub fn collect_events(
    clock: Res<SimClock>,
    mut pending: ResMut<PendingChanges>,
    mut log: ResMut<EventLog>,
    mut query: Query<(&Aircraft, &mut Status, &FlightState)>,
) {
    log.new_from = log.events.len();
    if pending.0 == 0 {
        return;
    }
    pending.0 = 0;
    let step_end_s = clock.time_s() + clock.dt_s;
    let first_new = log.events.len();
    for (aircraft, mut status, state) in &mut query {
        let id = aircraft.id;
        let health = status.health;
        if health.status != status.reported_status {
            if let Some(kind) = EventKind::of_status(health.status) {
                log.events.push(FleetEvent { aircraft: id, kind, time_s: health.status_time_s, state: state.0 });
            }
        }
        let new_bits = health.warnings & !status.reported_warnings & warning::ALL;
        for bit in warning::EACH {
            if new_bits & bit != 0 {
                let kind = EventKind::of_warning_bit(bit);
                log.events.push(FleetEvent { aircraft: id, kind, time_s: step_end_s, state: state.0 });
            }
        }
        status.reported_status = health.status;
        status.reported_warnings = health.warnings;
    }
    log.events[first_new..].sort_by(|a, b| (a.aircraft, a.kind).cmp(&(b.aircraft, b.kind)));
}

/// How many aircraft had each kind of event, with the first few aircraft ids.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct EventCounts {
    pub counts: Vec<(EventKind, usize, Vec<u32>)>,
}

impl EventCounts {
    /// Counts per kind from a log; keeps up to `first` aircraft ids per kind.
    pub fn from_log(log: &[FleetEvent], first: usize) -> Self {
        let counts = EventKind::ALL
            .iter()
            .map(|&kind| {
                let ids: Vec<u32> = log.iter().filter(|e| e.kind == kind).map(|e| e.aircraft.0).collect();
                let shown = ids.iter().copied().take(first).collect();
                (kind, ids.len(), shown)
            })
            .collect();
        EventCounts { counts }
    }

    /// Count of one kind.
    pub fn count(&self, kind: EventKind) -> usize {
        self.counts.iter().find(|(k, _, _)| *k == kind).map_or(0, |(_, n, _)| *n)
    }
}
