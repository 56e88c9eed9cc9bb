//! Development aid: fly the autopilot on the shipped aircraft and print the responses.
use skyfleet::pilot::autopilot::{Autopilot, AutopilotGains, AutopilotMemory, AutopilotTargets, ControlScaling};
use skyfleet::integrator::Integrator;
use skyfleet::model::airspeed::SpeedSpec;
use skyfleet::model::{AircraftDefinition, FlightModel};
use skyfleet::trim::closed_form_level_trim;

fn main() {
    for file in ["scenes/aircraft/transport.toml", "scenes/aircraft/bizjet.toml"] {
        let def = AircraftDefinition::from_file(std::path::Path::new(file)).unwrap();
        let model = FlightModel::new(&def).unwrap();
        let point = closed_form_level_trim(&model, 5000.0, SpeedSpec::Mach(0.6)).unwrap();
        let scaling = ControlScaling::for_model(&model, &point.state, &point.controls);
        let cas = SpeedSpec::Cas(point.calibrated_airspeed_mps);
        let autopilot = Autopilot {
            targets: AutopilotTargets { altitude_m: Some(6000.0), airspeed: Some(cas), heading_rad: Some(1.5707963), ..Default::default() },
            schedule: vec![],
            max_vertical_speed_mps: 12.0,
            bank_limit_rad: 0.4363,
            gains: AutopilotGains::default(),
        };
        let mut memory = AutopilotMemory::default();
        let mut x = point.state;
        let dt = 0.01;
        println!("{file}: scaling {scaling:?}");
        for k in 0..40000 {
            let t = k as f64 * dt;
            let atmosphere = model.environment_block(&x).outputs.atmosphere;
            let u = autopilot.command(t, dt, &x, &atmosphere, &point.controls, &scaling, &mut memory);
            if k % 1000 == 0 {
                println!("t {t:6.1} h {:8.2} V {:7.2} γ2 {:7.4} ψ {:7.2}° φ {:6.2}° α {:6.4} δT {:7.4} f {:.3} δA {:.4}", x.altitude_m, x.airspeed_mps, x.flight_path_rad, x.heading_rad.to_degrees(), x.bank_rad.to_degrees(), x.alpha_rad, u.tail_rad, u.fuel_demand, u.aileron_rad);
            }
            x = Integrator::Rk4.step(&model, &x, &u, dt);
        }
    }
}
