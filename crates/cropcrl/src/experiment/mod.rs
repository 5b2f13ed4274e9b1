//! Experiments: the paper's Sections 3.1-3.3 as TOML specs (`experiments/`), resolved into
//! independent units (trainings, continual-learning sequences, evaluations) that
//! `cropcrl run` executes resumably and shard by shard, and that `cropcrl report` merges into
//! tables, figures and a comparison with the paper's published numbers, with intervals over
//! training seeds.

pub mod inputs;
pub mod normalise;
pub mod plots;
pub mod provenance;
pub mod queue;
pub mod report;
pub mod runner;
pub mod shard;
pub mod spec;
pub mod stats;
pub mod units;
