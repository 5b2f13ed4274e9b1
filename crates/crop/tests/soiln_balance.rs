//! N mass balance of the soil over a synthetic season: every day the change of total soil N
//! (mineral + urea + organic, fertilizer not yet integrated included) must equal
//! fertilizer + residue added - uptake - leached - denitrified (- volatilised, 0 here).

mod soiln_common;

use cropcrl_crop::soil_nitrogen::SoilNitrogen;
use cropcrl_crop::soil_water::WaterFluxes;
use cropcrl_crop::MAX_LAYERS;
use soiln_common::*;

/// Synthetic drivers of day `d`: wet spells (above DUL for a week, to start denitrification),
/// drying, a warm season, drainage after rain and upward flow while drying.
fn drivers(
    layers: &cropcrl_crop::soil_layers::SoilLayers,
    d: usize,
) -> (
    [f64; MAX_LAYERS],
    [f64; MAX_LAYERS],
    WaterFluxes,
    [f64; MAX_LAYERS],
) {
    let mut sw = [0.0; MAX_LAYERS];
    let mut st = [0.0; MAX_LAYERS];
    let mut down = [0.0; MAX_LAYERS];
    let mut up = [0.0; MAX_LAYERS];
    let wet_spell = (40..52).contains(&d) || (120..130).contains(&d);
    let rain_day = d.is_multiple_of(9) || wet_spell;
    for l in 0..layers.n {
        let phase = (d as f64 * 0.21 + l as f64 * 0.5).sin();
        sw[l] = if wet_spell {
            layers.dul[l] + 0.8 * (layers.sat[l] - layers.dul[l])
        } else {
            layers.ll[l] + (0.55 + 0.4 * phase) * (layers.dul[l] - layers.ll[l])
        };
        let season = 5.0 + 22.0 * (std::f64::consts::PI * d as f64 / 200.0).sin();
        st[l] = season - 0.03 * layers.top_cm[l] + 3.0 * phase;
        if rain_day {
            down[l] = (if wet_spell { 45.0 } else { 25.0 }) * (-(l as f64) * 0.15).exp();
        } else if l + 1 < layers.n {
            up[l] = 0.6 * phase;
        }
    }
    let fluxes = WaterFluxes {
        runoff_mm: 0.0,
        infiltration_mm: down[0],
        irrigation_mm: 0.0,
        drainage_mm: down[layers.n - 1],
        flux_down_mm: down,
    };
    (sw, st, fluxes, up)
}

#[test]
fn soil_n_mass_balance_holds_daily_and_over_a_season() {
    let layers = reference_layers();
    let mut soil_n = SoilNitrogen::new(&layers, &initial_layers(), 200.0);
    let start_total = soil_n.total_n_kg_ha();
    let mut sw_prev = drivers(&layers, 0).0;
    let mut rlv: [f64; MAX_LAYERS] = [0.0; MAX_LAYERS];
    let (mut fert, mut residue, mut uptake, mut leached, mut denit, mut gas) =
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let mut worst_daily: f64 = 0.0;
    for d in 1..=200 {
        let before = soil_n.total_n_kg_ha();
        let mut fert_today = 0.0;
        let mut residue_today = 0.0;
        match d {
            30 => {
                soil_n.apply_fertilizer(&layers, 150.0, "FE004", 20.0);
                fert_today += 150.0;
            }
            60 => {
                soil_n.apply_fertilizer(&layers, 50.0, "FE005", 0.0);
                fert_today += 50.0;
            }
            90 => {
                soil_n.apply_fertilizer(&layers, 40.0, "FE010", 5.0);
                soil_n.apply_fertilizer(&layers, 20.0, "FE001", 10.0);
                fert_today += 60.0;
            }
            _ => {}
        }
        let (sw, st, fluxes, up) = drivers(&layers, d);
        let day = soil_n.daily(&layers, &sw_prev, &st, &fluxes, &up);
        // Roots grow from day 40, take up to 4 kg N/ha/day and shed residue.
        if d >= 40 {
            for (l, r) in rlv.iter_mut().enumerate().take(layers.n) {
                let depth_reached = (d - 40) as f64 * 2.0;
                if layers.top_cm[l] < depth_reached {
                    *r = (*r + 0.05).min(3.0 * (-(layers.top_cm[l]) / 60.0).exp());
                }
            }
            if d.is_multiple_of(10) {
                soil_n.add_root_residue(2, 30.0, 0.4);
                residue_today += 0.4;
            }
        }
        let taken = soil_n.uptake(&layers, &sw, &rlv, 4.0);
        assert!(taken.total_kg_ha <= 4.0 + 1e-12);
        let after = soil_n.total_n_kg_ha();
        let expected = fert_today + residue_today
            - taken.total_kg_ha
            - day.leached_kg_ha
            - day.denitrified_kg_ha
            - day.gaseous_kg_ha;
        let residual = (after - before) - expected;
        worst_daily = worst_daily.max(residual.abs());
        assert!(
            residual.abs() < 1e-6,
            "day {d}: residual {residual:e} kg/ha"
        );
        for l in 0..layers.n {
            assert!(
                soil_n.no3_kg_ha[l] >= -1e-9
                    && soil_n.nh4_kg_ha[l] >= -1e-9
                    && soil_n.urea_kg_ha[l] >= -1e-9,
                "negative pool in layer {l} on day {d}: no3 {} nh4 {} urea {}",
                soil_n.no3_kg_ha[l],
                soil_n.nh4_kg_ha[l],
                soil_n.urea_kg_ha[l]
            );
        }
        fert += fert_today;
        residue += residue_today;
        uptake += taken.total_kg_ha;
        leached += day.leached_kg_ha;
        denit += day.denitrified_kg_ha;
        gas += day.gaseous_kg_ha;
        sw_prev = sw;
    }
    let season_residual =
        (soil_n.total_n_kg_ha() - start_total) - (fert + residue - uptake - leached - denit - gas);
    println!(
        "season: fert {fert:.1}, residue {residue:.1}, uptake {uptake:.2}, leached {leached:.3}, denitrified {denit:.3}, N2O+NO {gas:.3} kg/ha; \
         worst daily residual {worst_daily:.2e}, season residual {season_residual:.2e} kg/ha"
    );
    assert!(season_residual.abs() < 0.1);
    // The drivers exercise every loss path.
    assert!(uptake > 50.0, "uptake {uptake}");
    assert!(leached > 0.01, "leached {leached}");
    assert!(denit > 0.01, "denitrified {denit}");
    // Cumulative totals kept by the component agree with the sums of the daily values.
    let t = soil_n.totals;
    assert!((t.fertilizer_kg_ha - fert).abs() < 1e-9);
    assert!((t.uptake_kg_ha - uptake).abs() < 1e-9);
    assert!((t.leached_kg_ha - leached).abs() < 1e-9);
    assert!((t.denitrified_kg_ha - denit).abs() < 1e-9);
    assert!((t.residue_added_kg_ha - residue).abs() < 1e-9);
    assert!((t.gaseous_kg_ha - gas).abs() < 1e-9);
    assert!(gas > 0.0 && gas < 0.02 * t.nitrified_kg_ha, "gaseous {gas}");
    assert_eq!(t.volatilized_kg_ha, 0.0);
    // All urea has hydrolysed within 21 days of the last urea application.
    assert!(soil_n.urea_total_kg_ha().abs() < 1e-9);
}
