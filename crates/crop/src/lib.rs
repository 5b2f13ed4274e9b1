//! cropcrl's maize/soil simulator, after DSSAT CERES-Maize.
//!
//! It knows nothing of reinforcement learning: build a [`Simulation`] from a [`SimConfig`]
//! (site, soil, cultivar, management) and a weather series, then [`Simulation::step`] one day
//! at a time, or run a whole season with [`run_season`].
//!
//! Layout (one process per file, driven by `simulation.rs` like a PCSE engine):
//! - `inputs/`: soil profiles (`.SOL`), cultivars (`.CUL`/`.ECO`), management, FileX.
//! - plant: `phenology`, `leaf_area`, `growth`, `grain`, `plant_nitrogen`, `roots`.
//! - soil: `soil_layers`, `soil_water`, `evapotranspiration`, `soil_temperature`, `soil_nitrogen`.
//!
//! Speed: the per-layer processes with long arithmetic chains (the NO:N2O ratio of
//! nitrification, soil temperature, organic matter decomposition, root growth) have AVX2
//! kernels in a `avx2.rs` beside their scalar code, used on x86-64 CPUs that have AVX2 (runtime
//! detection; `CROPCRL_SIMD=off` or [`fast_math::set_simd_enabled`] turn them off). They
//! perform the scalar code's IEEE operations lane by lane, so both paths give the same bits;
//! tests compare each kernel and whole seasons.

pub mod co2;
pub mod daylight;
pub mod denitrification;
pub mod evapotranspiration;
pub mod fast_math;
pub mod fertilizer;
pub mod grain;
pub mod growth;
pub mod inputs;
pub mod irrigation;
pub mod leaf_area;
pub mod n_uptake;
pub mod nitrate_transport;
pub mod nitrification;
pub mod organic_matter;
pub mod oxidation_layer;
pub mod phenology;
pub mod plant;
pub mod plant_nitrogen;
pub mod residue;
pub mod rlv_grid;
pub mod root_water_uptake;
pub mod roots;
pub mod simulation;
pub mod soil_constants;
pub mod soil_layers;
pub mod soil_nitrogen;
pub mod soil_temperature;
pub mod soil_water;

pub use inputs::cultivar::{Cultivar, Ecotype};
pub use inputs::management::{
    AutoIrrigation, AutoIrrigationAmount, FertilizerEvent, InitialLayer, Irrigation,
    IrrigationEvent, Management, OrganicApplication, SimulationSwitches, SurfaceResidue,
};
pub use inputs::soil_profile::{SoilLayerInput, SoilProfile};
pub use simulation::{
    run_season, Balances, DailyState, DayManagement, SeasonResult, SeasonStatus, SimConfig,
    SimError, Simulation, MAX_LAYERS,
};
