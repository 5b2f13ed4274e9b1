//! A full season (1999, 7.5 pl/m2, 150 kg N at planting) against DSSAT 4.8's daily output.

mod season_common;
use cropcrl_crop::{SeasonStatus, Simulation};
use season_common::*;
use std::collections::HashMap;
use std::sync::Arc;

/// RMSE of (LAI, VSTAGE, tops kg/ha, grain kg/ha) over the season, and the season result.
fn compare_daily(year: i32, n: f64) -> ([f64; 4], cropcrl_crop::SeasonResult) {
    let w = Arc::new(weather(year));
    let mut sim = Simulation::new(reference_config(&w, year, 7.5, n), w).unwrap();
    let mut ours = HashMap::new();
    while !sim.is_done() {
        let s = sim.step(0.0);
        ours.insert(s.date.doy, (s, sim.plant().tops_n_kg_ha()));
    }
    let csv = Csv::read(&format!(
        "reference/dssat/daily/daily_{year}_pop7.5_N{:03}_at_plant.csv",
        n as i32
    ));
    let mut lai = Vec::new();
    let mut vst = Vec::new();
    let mut tops = Vec::new();
    let mut grain = Vec::new();
    let mut nup = Vec::new();
    let mut rdep = Vec::new();
    for r in &csv.rows {
        let doy: u16 = csv.get(r, "doy").parse().unwrap();
        let Some((s, tops_n)) = ours.get(&doy) else {
            continue;
        };
        if s.dap < 0 {
            continue;
        }
        lai.push((s.xlai, csv.num(r, "lai").unwrap()));
        vst.push((s.vstage, csv.num(r, "vstage_leaf_no").unwrap()));
        tops.push((s.topwt, csv.num(r, "tops_wt_kg_ha").unwrap()));
        grain.push((s.grnwt, csv.num(r, "grain_wt_kg_ha").unwrap()));
        nup.push((s.wtnup, csv.num(r, "plant_n_uptake_cum_kg_ha").unwrap()));
        rdep.push((s.rtdep / 100.0, csv.num(r, "root_depth_m").unwrap()));
        if doy.is_multiple_of(10) || (year == 1999 && n > 0.0 && (200..216).contains(&doy)) {
            eprintln!(
                "doy {doy} st {} lai {:.2}/{} v {}/{} tops {:.0}/{} grain {:.0}/{} nup {:.0}/{} rd {:.2}/{} nst {:.2}/{} sw {:.2}/{}",
                s.istage, s.xlai, csv.get(r, "lai"), s.vstage, csv.get(r, "vstage_leaf_no"),
                s.topwt, csv.get(r, "tops_wt_kg_ha"), s.grnwt, csv.get(r, "grain_wt_kg_ha"),
                s.wtnup, csv.get(r, "plant_n_uptake_cum_kg_ha"), s.rtdep / 100.0, csv.get(r, "root_depth_m"),
                1.0 - s.nstres, csv.get(r, "n_stress"), 1.0 - s.swfac, csv.get(r, "water_stress_photo"),
            );
            eprintln!(
                "    no3 {:.1}/{} nh4 {:.1}/{} topsN {:.1}/{} sw {:.0}/{}",
                s.no3.iter().sum::<f64>(),
                csv.get(r, "soil_no3_kg_ha"),
                s.nh4.iter().sum::<f64>(),
                csv.get(r, "soil_nh4_kg_ha"),
                tops_n,
                csv.get(r, "tops_n_kg_ha"),
                s.sw.iter()
                    .zip(s.ds.iter())
                    .enumerate()
                    .map(|(l, (w, d))| w * (d - if l == 0 { 0.0 } else { s.ds[l - 1] }) * 10.0)
                    .sum::<f64>(),
                csv.get(r, "sw_total_mm"),
            );
        }
    }
    let res = sim.result();
    eprintln!("{year} N{n}: result {res:?}");
    let (r_lai, r_v, r_tops, r_grain) = (rmse(&lai), rmse(&vst), rmse(&tops), rmse(&grain));
    eprintln!(
        "{year} N{n}: RMSE LAI {r_lai:.3}, VSTAGE {r_v:.2}, tops {r_tops:.0} kg/ha, grain {r_grain:.0} kg/ha, N uptake {:.1} kg/ha, root depth {:.3} m over {} days",
        rmse(&nup), rmse(&rdep), lai.len()
    );
    ([r_lai, r_v, r_tops, r_grain], res)
}

#[test]
fn season_1999_n150_follows_dssat_daily_trajectory() {
    let ([r_lai, r_v, r_tops, r_grain], res) = compare_daily(1999, 150.0);
    assert_eq!(res.status, SeasonStatus::Matured);
    assert_eq!(res.anthesis_dap, Some(70));
    assert_eq!(res.maturity_dap, Some(155));
    assert!(r_v < 0.25, "VSTAGE RMSE {r_v}");
    assert!(r_lai < 0.2, "LAI RMSE {r_lai}");
    assert!(r_tops < 600.0, "tops RMSE {r_tops}");
    assert!(r_grain < 400.0, "grain RMSE {r_grain}");
}

#[test]
fn unfertilized_and_1983_seasons_follow_dssat_daily_trajectory() {
    for (year, n) in [(1999, 0.0), (1983, 0.0), (1983, 150.0)] {
        let ([r_lai, r_v, r_tops, r_grain], res) = compare_daily(year, n);
        assert_eq!(res.status, SeasonStatus::Matured);
        assert!(r_v < 0.5, "{year} N{n}: VSTAGE RMSE {r_v}");
        assert!(r_lai < 0.4, "{year} N{n}: LAI RMSE {r_lai}");
        assert!(r_tops < 1500.0, "{year} N{n}: tops RMSE {r_tops}");
        assert!(r_grain < 800.0, "{year} N{n}: grain RMSE {r_grain}");
    }
}
