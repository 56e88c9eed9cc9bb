//! The fleet-wide messages (`skyfleet.FleetState`, `foxglove.PosesInFrame`) written straight
//! into the protobuf wire format, without per-element dispatch or intermediate messages.
//!
//! They carry one entry per aircraft at the fleet rate, so they are most of a recording's
//! encoding work. The bytes are exactly what prost writes for the same message (proto3:
//! zero scalars and empty arrays omitted, present sub-messages always written): the tests
//! below compare the two. Wire format: <https://protobuf.dev/programming-guides/encoding/>.
//! - Packed `float` arrays are little-endian IEEE-754 already: a copy, no per-element work
//!   beyond the byte order (which is the identity on little-endian machines).
//! - A pose is written directly from the fleet's columns: its quaternion (`attitude_enu`) is
//!   computed into the output bytes, no `Vec<Pose>` in between, and rounded to single
//!   precision like the columns it comes from.

use super::geo::attitude_enu;
use super::schema::FleetState;

/// Protobuf wire types.
const WIRE_VARINT: u32 = 0;
const WIRE_FIXED64: u32 = 1;
const WIRE_LEN: u32 = 2;

/// Appends `value` as a base-128 varint.
fn put_varint(buffer: &mut Vec<u8>, mut value: u64) {
    while value >= 0x80 {
        buffer.push((value as u8) | 0x80);
        value >>= 7;
    }
    buffer.push(value as u8);
}

/// Bytes of `value` as a varint.
fn varint_len(value: u64) -> usize {
    // 1 byte per started 7 bits, at least 1 (prost's formula).
    ((((value | 1).leading_zeros() ^ 63) * 9 + 73) / 64) as usize
}

fn put_key(buffer: &mut Vec<u8>, field: u32, wire_type: u32) {
    put_varint(buffer, u64::from(field << 3 | wire_type));
}

/// A proto3 `double` field (omitted when zero).
fn put_double(buffer: &mut Vec<u8>, field: u32, value: f64) {
    if value != 0.0 {
        put_key(buffer, field, WIRE_FIXED64);
        buffer.extend_from_slice(&value.to_le_bytes());
    }
}

/// A proto3 `uint32`/`uint64` field (omitted when zero).
fn put_uint(buffer: &mut Vec<u8>, field: u32, value: u64) {
    if value != 0 {
        put_key(buffer, field, WIRE_VARINT);
        put_varint(buffer, value);
    }
}

/// A packed repeated `float` field: key, byte length, the values little-endian.
fn put_packed_f32(buffer: &mut Vec<u8>, field: u32, values: &[f32]) {
    if values.is_empty() {
        return;
    }
    put_key(buffer, field, WIRE_LEN);
    put_varint(buffer, 4 * values.len() as u64);
    let start = buffer.len();
    buffer.resize(start + 4 * values.len(), 0);
    // A straight copy on little-endian machines (LLVM turns this loop into a memcpy).
    for (bytes, value) in buffer[start..].chunks_exact_mut(4).zip(values) {
        bytes.copy_from_slice(&value.to_le_bytes());
    }
}

/// A packed repeated `uint32` field (varints).
fn put_packed_u32(buffer: &mut Vec<u8>, field: u32, values: &[u32]) {
    if values.is_empty() {
        return;
    }
    put_key(buffer, field, WIRE_LEN);
    put_varint(buffer, values.iter().map(|&v| varint_len(u64::from(v)) as u64).sum());
    for &value in values {
        put_varint(buffer, u64::from(value));
    }
}

/// Appends the `FleetState` message's bytes (what `prost::Message::encode` writes).
pub fn put_fleet_state(buffer: &mut Vec<u8>, fleet: &FleetState) {
    put_double(buffer, 1, fleet.time_s);
    put_uint(buffer, 2, fleet.step_index);
    put_packed_u32(buffer, 3, &fleet.id);
    let floats: [&[f32]; 15] = [
        &fleet.east_m,
        &fleet.north_m,
        &fleet.altitude_m,
        &fleet.airspeed_mps,
        &fleet.mach,
        &fleet.calibrated_airspeed_mps,
        &fleet.bank_rad,
        &fleet.flight_path_rad,
        &fleet.heading_rad,
        &fleet.alpha_rad,
        &fleet.roll_rate_radps,
        &fleet.pitch_rate_radps,
        &fleet.engine_speed,
        &fleet.thrust_n,
        &fleet.fuel_flow_kgps,
    ];
    for (field, values) in (4..).zip(floats) {
        put_packed_f32(buffer, field, values);
    }
    put_packed_u32(buffer, 19, &fleet.status);
}

/// Appends a message of doubles (`foxglove.Vector3` or `Quaternion`) as field `field` of its
/// parent: key, length, the non-zero components as fields 1, 2, ….
fn put_doubles_message(buffer: &mut Vec<u8>, field: u32, components: &[f64]) {
    let present = components.iter().filter(|&&c| c != 0.0).count();
    put_key(buffer, field, WIRE_LEN);
    buffer.push((9 * present) as u8); // ≤ 36 bytes: a one-byte length
    for (number, &component) in (1..).zip(components) {
        put_double(buffer, number, component);
    }
}

/// Appends one `foxglove.Pose` (field 3 of `PosesInFrame`): position (e, n, h) and the
/// attitude quaternion of [`attitude_enu`].
fn put_pose(buffer: &mut Vec<u8>, position: [f64; 3], orientation: [f64; 4]) {
    let nonzero = |values: &[f64]| values.iter().filter(|&&c| c != 0.0).count();
    let pose_len = 2 + 9 * nonzero(&position) + 2 + 9 * nonzero(&orientation);
    put_key(buffer, 3, WIRE_LEN);
    buffer.push(pose_len as u8); // ≤ 67 bytes: a one-byte length
    put_doubles_message(buffer, 1, &position);
    put_doubles_message(buffer, 2, &orientation);
}

/// Appends the `foxglove.PosesInFrame` of the fleet: timestamp, frame id and one pose per
/// aircraft in the local ENU frame, entry i from entry i of the fleet's columns.
pub fn put_fleet_poses(buffer: &mut Vec<u8>, fleet: &FleetState, (sec, nsec): (u32, u32), frame_id: &str) {
    put_key(buffer, 1, WIRE_LEN);
    put_varint(buffer, (timestamp_field_len(sec) + timestamp_field_len(nsec)) as u64);
    put_uint(buffer, 1, u64::from(sec));
    put_uint(buffer, 2, u64::from(nsec));
    if !frame_id.is_empty() {
        put_key(buffer, 2, WIRE_LEN);
        put_varint(buffer, frame_id.len() as u64);
        buffer.extend_from_slice(frame_id.as_bytes());
    }
    buffer.reserve(69 * fleet.len());
    for i in 0..fleet.len() {
        let at = |column: &[f32]| f64::from(column[i]);
        let position = [at(&fleet.east_m), at(&fleet.north_m), at(&fleet.altitude_m)];
        let orientation = attitude_enu(at(&fleet.heading_rad), at(&fleet.flight_path_rad), at(&fleet.bank_rad), at(&fleet.alpha_rad));
        put_pose(buffer, position, orientation.map(single_precision));
    }
}

/// `value` rounded to the nearest `f32`: the fleet's quaternions carry the single precision
/// of the angles they come from (the viewers draw in `f32`), and their 29 zero low mantissa
/// bits, like the positions', make the chunks compress faster and smaller.
fn single_precision(value: f64) -> f64 {
    f64::from(value as f32)
}

/// Bytes of a proto3 uint32 field of `Timestamp` (0 when omitted).
fn timestamp_field_len(value: u32) -> usize {
    if value == 0 { 0 } else { 1 + varint_len(u64::from(value)) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::messages::{Pose, PosesInFrame, Quaternion, Timestamp, Vector3};
    use prost::Message;

    /// A fleet of `n` with every kind of entry: zeros (omitted fields), negative values,
    /// ids and statuses needing several varint bytes.
    fn fleet(n: usize) -> FleetState {
        let column = |scale: f32, offset: f32| (0..n).map(|i| if i % 7 == 3 { 0.0 } else { scale * i as f32 - offset }).collect::<Vec<f32>>();
        FleetState {
            time_s: 12.34,
            step_index: 1234,
            id: (0..n as u32).map(|i| i * 37).collect(),
            east_m: column(1234.5, 3.0e4),
            north_m: column(-987.25, 1.0),
            altitude_m: column(10.5, -1000.0),
            airspeed_mps: column(0.5, -200.0),
            mach: column(0.001, -0.6),
            calibrated_airspeed_mps: column(0.4, -150.0),
            bank_rad: column(0.013, 0.4),
            flight_path_rad: column(-0.002, 0.05),
            heading_rad: column(0.31, 3.0),
            alpha_rad: column(0.0007, -0.05),
            roll_rate_radps: column(0.01, 0.0),
            pitch_rate_radps: column(-0.01, 0.0),
            engine_speed: column(0.002, -0.7),
            thrust_n: column(100.0, -2.0e4),
            fuel_flow_kgps: column(0.001, -0.3),
            status: (0..n as u32).map(|i| i % 4).collect(),
        }
    }

    #[test]
    fn fleet_state_bytes_are_prosts() {
        for n in [0, 1, 40, 300] {
            let fleet = fleet(n);
            let mut buffer = Vec::new();
            put_fleet_state(&mut buffer, &fleet);
            assert_eq!(buffer, fleet.encode_to_vec(), "{n} aircraft");
            assert_eq!(FleetState::decode(buffer.as_slice()).unwrap(), fleet);
        }
        let mut empty = Vec::new();
        put_fleet_state(&mut empty, &FleetState::default());
        assert!(empty.is_empty());
    }

    /// The poses as the writer built them before: a `PosesInFrame` encoded by prost.
    fn prost_poses(fleet: &FleetState, stamp: Timestamp, frame_id: &str) -> Vec<u8> {
        let at = |column: &[f32], i: usize| f64::from(column[i]);
        let poses = (0..fleet.len())
            .map(|i| {
                let attitude = attitude_enu(at(&fleet.heading_rad, i), at(&fleet.flight_path_rad, i), at(&fleet.bank_rad, i), at(&fleet.alpha_rad, i));
                let [x, y, z, w] = attitude.map(|c| f64::from(c as f32));
                Pose {
                    position: Some(Vector3 { x: at(&fleet.east_m, i), y: at(&fleet.north_m, i), z: at(&fleet.altitude_m, i) }),
                    orientation: Some(Quaternion { x, y, z, w }),
                }
            })
            .collect();
        PosesInFrame { timestamp: Some(stamp), frame_id: frame_id.to_string(), poses }.encode_to_vec()
    }

    #[test]
    fn fleet_poses_bytes_are_prosts() {
        for (n, sec, nsec, frame_id) in [(0, 0, 0, ""), (1, 1_800_000_000, 0, "enu"), (40, 0, 999_999_999, "enu"), (300, 17, 5, "local")] {
            let fleet = fleet(n);
            let mut buffer = Vec::new();
            put_fleet_poses(&mut buffer, &fleet, (sec, nsec), frame_id);
            let stamp = Timestamp::new_checked(sec, nsec).unwrap();
            assert_eq!(buffer, prost_poses(&fleet, stamp, frame_id), "{n} aircraft at {sec}.{nsec}");
            let decoded = PosesInFrame::decode(buffer.as_slice()).unwrap();
            assert_eq!((decoded.poses.len(), decoded.timestamp), (n, Some(stamp)));
        }
    }

    #[test]
    fn varint_lengths() {
        for (value, len) in [(0u64, 1), (127, 1), (128, 2), (16_383, 2), (16_384, 3), (u64::from(u32::MAX), 5), (u64::MAX, 10)] {
            let mut buffer = Vec::new();
            put_varint(&mut buffer, value);
            assert_eq!((buffer.len(), varint_len(value)), (len, len), "{value}");
        }
    }
}
