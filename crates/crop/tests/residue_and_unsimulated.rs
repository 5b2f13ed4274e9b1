//! Initial crop residue in the soil organic matter on the embedded Ames field (no ../shared
//! needed): its N is in the soil from the start, N stays conserved, a wide-C:N residue
//! immobilizes mineral N at first; and management the simulator does not model is refused.

use cropcrl_crop::{
    Management, OrganicApplication, SimConfig, SimError, Simulation, SurfaceResidue,
};
use cropcrl_weather::{wgen, Site, WeatherSeries};
use std::sync::Arc;

fn weather() -> Arc<WeatherSeries> {
    Arc::new(wgen::generate(
        &wgen::WgenParams::ames(),
        &Site::ames(),
        2001,
        1,
        7,
    ))
}

fn sim(m: Management) -> Result<Simulation, SimError> {
    Simulation::new(
        Arc::new(SimConfig::ames_reference(Site::ames(), m)),
        weather(),
    )
}

fn residue() -> SurfaceResidue {
    SurfaceResidue {
        mass_kg_ha: 1000.0,
        n_pct: 0.8,
        incorporated_pct: 100.0,
        depth_cm: 15.0,
    }
}

#[test]
fn incorporated_residue_adds_its_n_immobilizes_and_conserves_n() {
    let bare = Management::ames_reference(2001, 7.5);
    let mut with = bare.clone();
    with.initial_surface_residue = Some(residue());
    let (mut a, mut b) = (sim(bare).unwrap(), sim(with).unwrap());
    let (a0, b0) = (a.balances(), b.balances());
    assert!((b0.soil_n_total_kg_ha - a0.soil_n_total_kg_ha - 8.0).abs() < 1e-9);
    assert_eq!(a0.mineral_n_kg_ha, b0.mineral_n_kg_ha);
    for _ in 0..30 {
        a.step(0.0);
        b.step(0.0);
    }
    // C:N 50 residue (40 % C, 0.8 % N) takes mineral N while it decomposes.
    let (a30, b30) = (a.balances(), b.balances());
    assert!(
        b30.mineralized_net_n_kg_ha < a30.mineralized_net_n_kg_ha - 0.5,
        "net mineralization {} with residue vs {} without",
        b30.mineralized_net_n_kg_ha,
        a30.mineralized_net_n_kg_ha
    );
    while !b.is_done() {
        b.step(0.0);
    }
    let end = b.balances();
    let losses = end.uptake_n_kg_ha
        + end.leached_n_kg_ha
        + end.denitrified_n_kg_ha
        + end.volatilized_n_kg_ha
        + end.gaseous_n_kg_ha;
    let residual = end.fertilizer_n_kg_ha + end.residue_n_kg_ha
        - losses
        - (end.soil_n_total_kg_ha - b0.soil_n_total_kg_ha);
    assert!(residual.abs() < 0.1, "N residual {residual} kg/ha");
}

fn refused(m: Management) -> (String, String) {
    match sim(m) {
        Err(SimError::InvalidParameter { name, message }) => (name, message),
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted"),
    }
}

#[test]
fn surface_residue_organic_applications_and_switches_off_are_refused() {
    let base = Management::ames_reference(2001, 7.5);
    let mut m = base.clone();
    m.initial_surface_residue = Some(SurfaceResidue {
        incorporated_pct: 0.0,
        ..residue()
    });
    assert_eq!(refused(m).0, "initial_surface_residue.incorporated_pct");
    let mut m = base.clone();
    m.organic_applications.push(OrganicApplication {
        date: m.plant_date,
        material: "RE003".into(),
        mass_kg_ha: 2000.0,
        n_pct: 1.5,
        incorporated_pct: 100.0,
        depth_cm: 10.0,
    });
    let (name, message) = refused(m);
    assert_eq!(name, "organic_applications");
    assert!(
        message.contains("RE003") && message.contains("not simulated"),
        "{message}"
    );
    let mut m = base.clone();
    m.switches.water = false;
    assert_eq!(refused(m).0, "switches.water");
    let mut m = base;
    m.switches.nitrogen = false;
    assert_eq!(refused(m).0, "switches.nitrogen");
}
