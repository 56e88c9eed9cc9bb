//! From the model's flat-Earth frame (e East, n North, h up, metres about the scene origin)
//! to what viewers draw: latitude/longitude for maps and an attitude quaternion for 3D.
//! The sines and cosines are the maths seam's, so a recording has the same bytes on every
//! machine (glibc's and glam's own `sin_cos` run the platform libm).

use glam::DQuat;

use crate::maths::sin_cos;

/// WGS-84 semi-major axis, m (NIMA TR8350.2, table 3.1).
pub const WGS84_A_M: f64 = 6_378_137.0;
/// WGS-84 first eccentricity squared (NIMA TR8350.2, table 3.3).
pub const WGS84_E2: f64 = 6.694_379_990_14e-3;

/// The scene origin on the WGS-84 ellipsoid and its local radii of curvature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoOrigin {
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    /// Meridian radius of curvature M at the origin, m.
    meridian_radius_m: f64,
    /// Prime-vertical radius N times cos φ0 (radius of the parallel), m.
    parallel_radius_m: f64,
}

impl GeoOrigin {
    /// The origin at (φ0, λ0) in degrees; `None` unless |φ0| < 90° and |λ0| ≤ 180° (finite).
    pub fn new(latitude_deg: f64, longitude_deg: f64) -> Option<Self> {
        let valid = latitude_deg.abs() < 90.0 && longitude_deg.abs() <= 180.0;
        if !valid {
            return None;
        }
        let (sin_lat, cos_lat) = sin_cos(latitude_deg.to_radians());
        let w = (1.0 - WGS84_E2 * sin_lat * sin_lat).sqrt();
        let meridian_radius_m = WGS84_A_M * (1.0 - WGS84_E2) / (w * w * w);
        let normal_radius_m = WGS84_A_M / w;
        let parallel_radius_m = normal_radius_m * cos_lat;
        Some(GeoOrigin { latitude_deg, longitude_deg, meridian_radius_m, parallel_radius_m })
    }

    /// Latitude and longitude, degrees, of a point e m East and n m North of the origin: the
    /// local tangent-plane (small-displacement) mapping φ = φ0 + n/M, λ = λ0 + e/(N cos φ0).
    pub fn latitude_longitude_deg(&self, east_m: f64, north_m: f64) -> (f64, f64) {
        let latitude_deg = self.latitude_deg + (north_m / self.meridian_radius_m).to_degrees();
        let longitude_deg = self.longitude_deg + (east_m / self.parallel_radius_m).to_degrees();
        (latitude_deg, wrap_longitude_deg(longitude_deg))
    }
}

fn wrap_longitude_deg(longitude_deg: f64) -> f64 {
    if longitude_deg.abs() <= 180.0 { longitude_deg } else { (longitude_deg + 180.0).rem_euclid(360.0) - 180.0 }
}

/// Body attitude in the local ENU frame, body axes x forward, y left, z up (FLU, the
/// convention of foxglove and Rerun): yaw to the heading γ3 (from North towards East, so the
/// ENU yaw is π/2 − γ3), pitch up by the flight-path angle γ2, bank right wing down by γ1
/// about the velocity vector, then pitch up by α about the body y axis (eqs 1.1–1.9 frames).
/// Returned as (x, y, z, w).
pub fn attitude_enu(heading_rad: f64, flight_path_rad: f64, bank_rad: f64, alpha_rad: f64) -> [f64; 4] {
    let yaw = std::f64::consts::FRAC_PI_2 - heading_rad;
    let wind = yaw_pitch_roll(yaw, -flight_path_rad, bank_rad);
    let (sin_half_alpha, cos_half_alpha) = sin_cos(-alpha_rad * 0.5);
    let body = wind * DQuat::from_xyzw(0.0, sin_half_alpha, 0.0, cos_half_alpha);
    body.to_array()
}

/// q_z(yaw) q_y(pitch) q_x(roll) in closed form (the half-angle products, as nalgebra's
/// `from_euler_angles` computes them, so the recorded poses keep their bits; glam's
/// `from_euler(EulerRot::ZYX, …)` is the same rotation rounded differently).
fn yaw_pitch_roll(yaw: f64, pitch: f64, roll: f64) -> DQuat {
    let (sr, cr) = sin_cos(roll * 0.5);
    let (sp, cp) = sin_cos(pitch * 0.5);
    let (sy, cy) = sin_cos(yaw * 0.5);
    DQuat::from_xyzw(
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )
}

/// Ground velocity in ENU (no wind: the air-relative velocity), m/s.
pub fn velocity_enu_mps(airspeed_mps: f64, flight_path_rad: f64, heading_rad: f64) -> [f64; 3] {
    let ((sin_path, cos_path), (sin_heading, cos_heading)) = (sin_cos(flight_path_rad), sin_cos(heading_rad));
    let horizontal = airspeed_mps * cos_path;
    [horizontal * sin_heading, horizontal * cos_heading, airspeed_mps * sin_path]
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn one_degree_of_latitude_is_about_111_km() {
        let origin = GeoOrigin::new(45.0, 7.0).unwrap();
        let (lat, lon) = origin.latitude_longitude_deg(0.0, 111_132.0);
        assert!((lat - 46.0).abs() < 1e-3, "{lat}");
        assert_eq!(lon, 7.0);
        assert!(GeoOrigin::new(90.0, 0.0).is_none());
        assert!(GeoOrigin::new(f64::NAN, 0.0).is_none());
    }

    #[test]
    fn heading_east_level_points_body_x_east() {
        let [x, y, z, w] = attitude_enu(std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0);
        let q = DQuat::from_xyzw(x, y, z, w);
        let forward = q * DVec3::X;
        assert!((forward - DVec3::X).length() < 1e-12);
        // Climbing at 0.1 rad heading North: forward has +North and +Up.
        let [x, y, z, w] = attitude_enu(0.0, 0.1, 0.0, 0.0);
        let q = DQuat::from_xyzw(x, y, z, w);
        let forward = q * DVec3::X;
        assert!((forward - DVec3::new(0.0, 0.1f64.cos(), 0.1f64.sin())).length() < 1e-12);
        // Bank right wing down: the body's left (y) axis tilts up.
        let [x, y, z, w] = attitude_enu(0.0, 0.0, 0.3, 0.0);
        let q = DQuat::from_xyzw(x, y, z, w);
        assert!((q * DVec3::Y).z > 0.0);
    }

    #[test]
    fn the_closed_form_is_glams_zyx_rotation() {
        for (yaw, pitch, roll) in [(0.3, -0.2, 1.1), (-2.9, 0.7, -0.4), (1.0, 0.0, 0.0)] {
            let closed = yaw_pitch_roll(yaw, pitch, roll);
            let euler = DQuat::from_euler(glam::EulerRot::ZYX, yaw, pitch, roll);
            assert!(closed.abs_diff_eq(euler, 1e-15), "{closed} vs {euler}");
        }
    }
}
