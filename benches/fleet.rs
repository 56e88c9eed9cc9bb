//! Criterion: one RK4 step of a dispersed cruise fleet, ECS engine against the plain loop,
//! for 1k, 10k, 100k and 1M aircraft on 1 and 2 threads. `cargo bench --bench fleet`.
//! (`SKYFLEET_BENCH_SIZES=1000,10000` limits the sizes.)

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use skyfleet::integrator::Integrator;
use skyfleet::model::airspeed::SpeedSpec;
use skyfleet::model::{AircraftDefinition, FlightModel};
use skyfleet::plain_loop::{PlainFleet, dispersed_cruise};
use skyfleet::systems::{Fleet, FleetConfig};
use skyfleet::trim::closed_form_level_trim;

fn sizes() -> Vec<usize> {
    std::env::var("SKYFLEET_BENCH_SIZES")
        .ok()
        .map(|text| text.split(',').filter_map(|n| n.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![1_000, 10_000, 100_000, 1_000_000])
}

fn fleet_step(c: &mut Criterion) {
    let definition = AircraftDefinition::from_file(std::path::Path::new("scenes/aircraft/transport.toml")).unwrap();
    let model = FlightModel::new(&definition).unwrap();
    let trim = closed_form_level_trim(&model, 5000.0, SpeedSpec::Mach(0.6)).unwrap();
    let mut group = c.benchmark_group("rk4_step");
    group.sample_size(10);
    for size in sizes() {
        let aircraft = dispersed_cruise(&trim.state, &trim.controls, size);
        group.throughput(Throughput::Elements(size as u64));
        for threads in [1, 2] {
            let config = FleetConfig { threads, ..FleetConfig::default() };
            let mut ecs = Fleet::new(config).unwrap();
            let model_ref = ecs.add_model(model);
            ecs.spawn(aircraft.iter().map(|(s, u)| (model_ref, *s, *u)));
            group.bench_with_input(BenchmarkId::new(format!("ecs_{threads}t"), size), &size, |b, _| b.iter(|| ecs.step()));
            let mut plain = PlainFleet::new(model, 0.01, Integrator::Rk4, threads, config.chunk_size);
            for (state, controls) in &aircraft {
                plain.push(*state, *controls);
            }
            group.bench_with_input(BenchmarkId::new(format!("plain_{threads}t"), size), &size, |b, _| b.iter(|| plain.step()));
        }
    }
    group.finish();
}

criterion_group!(benches, fleet_step);
criterion_main!(benches);
