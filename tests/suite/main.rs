//! The integration tests, one module per subject, built as one test binary: one link of
//! the engine instead of one per file, which is most of a cold `cargo test --release`.
//! Run one subject with `cargo test --release --locked --test suite <module>::`.

mod common;

mod aircraft_files;
mod architecture;
mod carry;
mod cli_atmosphere;
mod cli_outputs;
mod doc_links;
mod engine;
mod expectations;
mod field_names;
mod input_bounds;
mod invariants;
mod io_faults;
mod linearize;
mod mcap;
mod montecarlo;
mod montecarlo_cli;
mod montecarlo_intervals;
mod mutated_inputs;
mod piloting;
mod platform_maths;
mod python;
mod readme_messages;
mod rerun_blueprint;
mod scene_errors;
mod scenes_e2e;
mod simd_kernel;
mod slurm;
mod spec_tables;
mod study_faults;
mod trim;
mod trim_point;
mod validity;
mod viewers;
