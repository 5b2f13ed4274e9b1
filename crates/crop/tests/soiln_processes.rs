//! Single soil N processes against their equations and DSSAT's rules: Gilmour nitrification,
//! denitrification lag, urea hydrolysis and its 21-day cut-off, decomposition and its N balance,
//! residue immobilization, the DayCent rain pulse.

mod soiln_common;

use cropcrl_crop::denitrification::{denitrification_kg_ha, DenitLayer};
use cropcrl_crop::nitrification::{
    nitrification_fraction, nitrification_gas_kg_ha, relative_diffusivity, RainPulse,
};
use cropcrl_crop::organic_matter::{decay_temperature_factor, OrganicMatter};
use cropcrl_crop::soil_nitrogen::SoilNitrogen;
use cropcrl_crop::soil_water::WaterFluxes;
use cropcrl_crop::MAX_LAYERS;
use soiln_common::*;

const NO_FLOW: WaterFluxes = WaterFluxes {
    runoff_mm: 0.0,
    infiltration_mm: 0.0,
    irrigation_mm: 0.0,
    drainage_mm: 0.0,
    flux_down_mm: [0.0; MAX_LAYERS],
};

#[test]
fn nitrification_follows_gilmour() {
    // 15 °C, moist (SW/SAT > 0.4, below DUL), pH 6.4: exp(-6572/288 + 21.4) * 0.752.
    let f = nitrification_fraction(15.0, 0.29, 0.30, 0.361, 6.4);
    let expected = (-6572.0_f64 / 288.0 + 21.4).exp() * (0.33 * 6.4 - 1.36);
    assert!(
        (f - expected).abs() < 1e-12 && (0.17..0.19).contains(&f),
        "{f}"
    );
    // Warmer nitrifies faster; dry and waterlogged soil slower; acid soil not at all.
    assert!(nitrification_fraction(25.0, 0.29, 0.30, 0.361, 6.4) > f);
    assert!(nitrification_fraction(15.0, 0.10, 0.30, 0.361, 6.4) < f);
    // At saturation WF2 = 2.55 - 2.5 = 0.05.
    let saturated = nitrification_fraction(15.0, 0.361, 0.30, 0.361, 6.4);
    assert!((saturated - 0.05 * expected).abs() < 1e-12, "{saturated}");
    assert_eq!(nitrification_fraction(15.0, 0.29, 0.30, 0.361, 4.0), 0.0);
    // N2O is 0.1 % of nitrification, NO a multiple that grows with diffusivity.
    let (n2o, no_wet) = nitrification_gas_kg_ha(100.0, relative_diffusivity(0.33, 0.30, 0.45), 1.0);
    let (_, no_dry) = nitrification_gas_kg_ha(100.0, relative_diffusivity(0.15, 0.30, 0.45), 1.0);
    assert!((n2o - 0.1).abs() < 1e-12);
    assert!(
        no_dry > no_wet && no_wet > 0.0 && no_dry < 1.0,
        "{no_wet} {no_dry}"
    );
}

#[test]
fn denitrification_needs_five_wet_days() {
    let layer = DenitLayer {
        no3_kg_ha: 30.0,
        kg_ha_per_ppm: 0.725,
        sw: 0.35,
        dul: 0.30,
        sat: 0.361,
        st_c: 20.0,
        humus_c_kg_ha: 14717.5,
        fom_c_kg_ha: 0.0,
    };
    let mut wet = 0;
    for day in 1..=4 {
        assert_eq!(
            denitrification_kg_ha(&layer, &mut wet),
            Some(0.0),
            "day {day}"
        );
    }
    let rate = denitrification_kg_ha(&layer, &mut wet).unwrap();
    // 6e-4 * CW * NO3ppm * WF * TF / KG2PPM, CW = 24.5 + 0.0031 * C ppm.
    let ppm = 30.0 / 0.725;
    let cw = 24.5 + 0.0031 * 14717.5 / 0.725;
    let wf = 1.0 - (0.361 - 0.35) / (0.361 - 0.30);
    let tf = 0.1 * (0.046_f64 * 20.0).exp();
    assert!(
        (rate - 6e-4 * cw * ppm * wf * tf * 0.725).abs() < 1e-9,
        "{rate}"
    );
    // A drier day resets the lag.
    let dry = DenitLayer { sw: 0.25, ..layer };
    assert_eq!(denitrification_kg_ha(&dry, &mut wet), None);
    assert_eq!(wet, 0);
}

#[test]
fn urea_hydrolyses_and_is_gone_after_21_days() {
    let layers = reference_layers();
    let mut soil_n = SoilNitrogen::new(&layers, &initial_layers(), 0.0);
    soil_n.apply_fertilizer(&layers, 100.0, "FE005", 0.0);
    let mut sw = [0.0; MAX_LAYERS];
    sw[..layers.n].copy_from_slice(&layers.dul[..layers.n]);
    // Cold soil: hydrolysis at the temperature factor 0.2 + ST/40 with ST = 2 °C.
    let st = [2.0; MAX_LAYERS];
    let mut hydrolysed = 0.0;
    for day in 1..=21 {
        let d = soil_n.daily(&layers, &sw, &st, &NO_FLOW, &[0.0; MAX_LAYERS]);
        hydrolysed += d.urea_hydrolyzed_kg_ha;
        if day == 1 {
            assert!(d.urea_hydrolyzed_kg_ha > 5.0 && d.urea_hydrolyzed_kg_ha < 100.0);
        }
    }
    assert!(
        soil_n.urea_total_kg_ha() > 1e-6,
        "some urea left before the cut-off"
    );
    let d = soil_n.daily(&layers, &sw, &st, &NO_FLOW, &[0.0; MAX_LAYERS]);
    hydrolysed += d.urea_hydrolyzed_kg_ha;
    assert_eq!(soil_n.urea_total_kg_ha(), 0.0);
    assert!((hydrolysed - 100.0).abs() < 1e-9);
}

#[test]
fn decomposition_conserves_n_and_follows_temperature() {
    let layers = reference_layers();
    let mineral = [2.0; MAX_LAYERS];
    let mut om = OrganicMatter::new(&layers, 200.0, &mineral);
    // Humus at C:N 10 from SLOC (2.03 % in the top layer, 5 cm, BD 1.45).
    assert!((om.humus_c_kg_ha[0] - 2.03 * 1000.0 * 1.45 * 5.0).abs() < 1e-9);
    assert!((om.humus_n_kg_ha[0] - om.humus_c_kg_ha[0] / 10.0).abs() < 1e-9);
    // 200 kg/ha of root residue with 0.9 % N, shared over the profile.
    let fom: f64 = (0..layers.n).map(|l| om.fom_total_kg_ha(l)).sum();
    let fon: f64 = om.fom_n_kg_ha[..layers.n].iter().sum();
    assert!((fom - 200.0).abs() < 1e-9 && (fon - 1.8).abs() < 1e-9);
    assert!(om.fom_total_kg_ha(0) > om.fom_total_kg_ha(layers.n - 1));

    let mut sw = [0.0; MAX_LAYERS];
    sw[..layers.n].copy_from_slice(&layers.dul[..layers.n]);
    let organic_before = om.total_n_kg_ha(layers.n);
    let mut net = [0.0; MAX_LAYERS];
    om.decompose(&layers, &sw, &[20.0; MAX_LAYERS], &mineral, &mut net);
    let released: f64 = net[..layers.n].iter().sum();
    assert!((organic_before - om.total_n_kg_ha(layers.n) - released).abs() < 1e-12);
    assert!(released > 0.0);
    // Below 5 °C nothing decomposes.
    assert_eq!(decay_temperature_factor(4.9), 0.0);
    let mut cold = om.clone();
    cold.decompose(&layers, &sw, &[3.0; MAX_LAYERS], &mineral, &mut net);
    assert!(net.iter().all(|&x| x == 0.0));
    assert_eq!(cold, om);
}

#[test]
fn n_poor_residue_immobilizes_mineral_n() {
    let layers = reference_layers();
    let mineral = [5.0; MAX_LAYERS];
    let mut om = OrganicMatter::new(&layers, 0.0, &mineral);
    // 5 t/ha of straw-like residue with 0.4 % N in layer 2: it needs 2 % N to decompose.
    om.add_residue(1, 5000.0, 20.0, [0.2, 0.7, 0.1]);
    let mut sw = [0.0; MAX_LAYERS];
    sw[..layers.n].copy_from_slice(&layers.dul[..layers.n]);
    let mut net = [0.0; MAX_LAYERS];
    om.decompose(&layers, &sw, &[25.0; MAX_LAYERS], &mineral, &mut net);
    assert!(net[1] < 0.0, "layer 2 immobilizes: {}", net[1]);
    assert!(-net[1] <= 5.0 + 1e-12, "limited to the mineral N present");
}

#[test]
fn rain_after_a_dry_fortnight_starts_a_no_pulse() {
    let mut pulse = RainPulse::default();
    for _ in 0..14 {
        assert_eq!(pulse.step(0.0), 1.0);
    }
    let first = pulse.step(10.0);
    assert!((first - 4.615 * (-0.208_f64).exp()).abs() < 1e-12);
    let second = pulse.step(0.0);
    assert!(second > 1.0 && second < first);
    // Rain on soil wetted within the last 14 days does not (once the first pulse is over).
    let mut wet = RainPulse::default();
    for _ in 0..20 {
        wet.step(5.0);
    }
    assert_eq!(wet.step(5.0), 1.0);
}
