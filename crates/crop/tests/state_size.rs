//! The per-step state stays small, so cloning a simulation to branch a rollout is cheap:
//! everything static lives in the shared, `Arc`'d set-up, the `DailyState` is built on demand
//! from the components (only the last day's weather and flows are kept), and fertilizer waiting
//! for the day's soil N step is kept per fertilized layer. The budget is <= 4 KiB; this pins
//! what is reached (3848 bytes: fixed `MAX_LAYERS` = 20 arrays of which ISUV950008 uses 11,
//! yesterday's upward flow for soil N, the soil N and organic pools, and the plant take most;
//! the irrigation totals add 24 bytes, the surface film of soil N 112: yesterday's soil
//! evaporation and albedo it reads come from the last day's flows and the start-of-day water).

use cropcrl_crop::nitrification::RainPulse;
use cropcrl_crop::organic_matter::OrganicMatter;
use cropcrl_crop::plant::Plant;
use cropcrl_crop::soil_nitrogen::SoilNitrogen;
use cropcrl_crop::soil_temperature::SoilTemperature;
use cropcrl_crop::soil_water::SoilWater;
use cropcrl_crop::{DailyState, Simulation};
use std::mem::size_of;

#[test]
fn simulation_state_stays_within_4_kib() {
    let sizes = [
        ("Simulation", size_of::<Simulation>()),
        ("DailyState", size_of::<DailyState>()),
        ("SoilWater", size_of::<SoilWater>()),
        ("SoilTemperature", size_of::<SoilTemperature>()),
        ("SoilNitrogen", size_of::<SoilNitrogen>()),
        ("OrganicMatter", size_of::<OrganicMatter>()),
        ("RainPulse", size_of::<RainPulse>()),
        ("Plant", size_of::<Plant>()),
    ];
    for (name, bytes) in sizes {
        println!("{name}: {bytes} bytes");
    }
    assert!(
        size_of::<Simulation>() <= 3848,
        "Simulation is {} bytes",
        size_of::<Simulation>()
    );
}
