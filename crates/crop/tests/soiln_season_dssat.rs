//! A whole season of soil N against DSSAT 4.8 daily output, with DSSAT's own drivers: its daily
//! soil water (sw1..sw11, drainage), a DSSAT SOILT soil temperature, and its daily plant N
//! uptake given as the demand (roots spread down to DSSAT's rooting depth). What is tested is
//! the soil side: mineralization, nitrification, transport and the uptake limits over the season.

mod soiln_common;

use cropcrl_crop::soil_nitrogen::SoilNitrogen;
use cropcrl_crop::MAX_LAYERS;
use soiln_common::*;

struct Season {
    no3: Vec<(f64, f64)>,
    /// Mineral N less the uptake our roots could not take (what DSSAT's plant took beyond it).
    mineral_corrected: Vec<(f64, f64)>,
    nh4: Vec<(f64, f64)>,
    uptake_shortfall_kg_ha: f64,
    leached: (f64, f64),
    days: usize,
}

fn run(file: &str) -> Season {
    let layers = reference_layers();
    let rows = read_reference(file);
    let mut soil_n = SoilNitrogen::new(&layers, &initial_layers(), 200.0);
    let mut temp = SimpleSoilTemperature::new(9.1, 15.5);
    let mut s = Season {
        no3: Vec::new(),
        mineral_corrected: Vec::new(),
        nh4: Vec::new(),
        uptake_shortfall_kg_ha: 0.0,
        leached: (0.0, 0.0),
        days: 0,
    };
    for i in 1..rows.len() {
        let (before, day) = (&rows[i - 1], &rows[i]);
        let fert = day.n_applied_cum_kg_ha - before.n_applied_cum_kg_ha;
        if fert > 0.0 {
            soil_n.apply_fertilizer(&layers, fert, "FE004", 20.0);
        }
        let (fluxes, up) = fluxes_from_reference(&layers, before, day);
        let nday = soil_n.daily(&layers, &before.sw, &temp.st_c, &fluxes, &up);
        temp.update(&layers, day, &day.sw, 0.09);
        // DSSAT removes a day's plant uptake from the soil at the start of the next day, so its
        // soil N of a day is the state before that day's uptake.
        s.no3.push((soil_n.no3_total_kg_ha(), day.no3_kg_ha));
        s.nh4.push((soil_n.nh4_total_kg_ha(), day.nh4_kg_ha));
        s.mineral_corrected.push((
            soil_n.no3_total_kg_ha() + soil_n.nh4_total_kg_ha() - s.uptake_shortfall_kg_ha,
            day.no3_kg_ha + day.nh4_kg_ha,
        ));
        // Roots down to DSSAT's rooting depth, denser near the surface.
        let root_depth_cm = day.root_depth_m * 100.0;
        let mut rlv = [0.0; MAX_LAYERS];
        for (l, r) in rlv.iter_mut().enumerate().take(layers.n) {
            if layers.top_cm[l] < root_depth_cm {
                *r = 2.0 * (-layers.top_cm[l] / 60.0).exp();
            }
        }
        let demand = (day.uptake_cum_kg_ha - before.uptake_cum_kg_ha).max(0.0);
        let taken = soil_n.uptake(&layers, &day.sw, &rlv, demand);
        s.uptake_shortfall_kg_ha += demand - taken.total_kg_ha;
        s.leached.0 += nday.leached_kg_ha;
        s.days += 1;
    }
    s.leached.1 = rows.last().map(|r| r.leached_cum_kg_ha).unwrap_or(0.0);
    let (last_no3, last_nh4) = (s.no3.last().unwrap(), s.nh4.last().unwrap());
    println!(
        "{file}: {} days: RMSE NO3 {:.2}, NH4 {:.2} kg/ha; end NO3 {:.1} (DSSAT {:.1}), NH4 {:.1} (DSSAT {:.1}); \
         leached {:.2} (DSSAT {:.2}); uptake shortfall {:.2} kg/ha; RMSE mineral N less shortfall {:.2}",
        s.days, rmse(&s.no3), rmse(&s.nh4), last_no3.0, last_no3.1, last_nh4.0, last_nh4.1,
        s.leached.0, s.leached.1, s.uptake_shortfall_kg_ha, rmse(&s.mineral_corrected)
    );
    s
}

/// The NO3 excess at the end (3-4 kg/ha) is the uptake our synthetic roots could not take
/// (measured figures in the report printed by each run).
fn check(s: &Season, file: &str) {
    let (r3, r4, rc) = (rmse(&s.no3), rmse(&s.nh4), rmse(&s.mineral_corrected));
    assert!(s.days > 150, "{file}");
    assert!(r3 < 4.0 && r4 < 0.2, "{file}: RMSE NO3 {r3}, NH4 {r4}");
    assert!(
        rc < 1.0,
        "{file}: RMSE of mineral N less uptake shortfall {rc}"
    );
    assert!(
        s.uptake_shortfall_kg_ha < 6.0,
        "{file}: shortfall {}",
        s.uptake_shortfall_kg_ha
    );
    assert!(
        (s.leached.0 - s.leached.1).abs() < 0.3,
        "{file}: leached {:?}",
        s.leached
    );
}

#[test]
fn season_soil_n_1999_tracks_dssat() {
    for file in [
        "daily_1999_pop7.5_N150_at_plant.csv",
        "daily_1999_pop7.5_N000_at_plant.csv",
    ] {
        check(&run(file), file);
    }
}

#[test]
fn season_soil_n_1983_tracks_dssat() {
    for file in [
        "daily_1983_pop7.5_N150_at_plant.csv",
        "daily_1983_pop7.5_N000_at_plant.csv",
    ] {
        check(&run(file), file);
    }
}
