//! Dated irrigation against DSSAT 4.8.2 on UFGA8201 (Gainesville fine sand: rainfed, irrigated
//! and vegetative-stress irrigated x low and high N). Reads ../shared; skipped when absent.

mod ufga_common;

use cropcrl_crop::{SeasonResult, Simulation};
use std::sync::Arc;
use ufga_common::{daily_out, summary, ufga8201};

fn run(t: &ufga_common::Treatment) -> (Vec<cropcrl_crop::DailyState>, SeasonResult) {
    let mut sim = Simulation::new(Arc::new(t.config.clone()), t.weather.clone()).unwrap();
    let mut days = Vec::new();
    while !sim.is_done() {
        days.push(sim.step(0.0));
    }
    (days, sim.result())
}

#[test]
fn season_irrigation_is_dssat_ircm_and_yields_follow_the_water() {
    let Some(treatments) = ufga8201() else { return };
    let reference = summary("UFGA8201");
    assert_eq!(treatments.len(), 6);
    let mut report = Vec::new();
    let mut yields = Vec::new();
    for (t, r) in treatments.iter().zip(&reference) {
        let (_, result) = run(t);
        let num = |k: &str| r[k].parse::<f64>().unwrap();
        let n = t.number;
        assert_eq!(result.irrigation_mm, num("IRCM"), "treatment {n}");
        // The season's water: ET and drainage within 1 % of DSSAT, runoff within 2 mm.
        for (ours, key) in [(result.et_mm, "ETCM"), (result.drainage_mm, "DRCM")] {
            let rel = ours / num(key) - 1.0;
            assert!(rel.abs() < 0.01, "T{n} {key} {ours:.0} vs {}", num(key));
        }
        assert!((result.runoff_mm - num("ROCM")).abs() < 2.0, "T{n} ROCM");
        yields.push((result.yield_kg_ha, num("HWAM")));
        report.push(format!(
            "T{}: HWAM {:.0} vs DSSAT {:.0}, ETCM {:.0} vs {:.0}, DRCM {:.0} vs {:.0}, ROCM {:.0} vs {:.0}",
            t.number,
            result.yield_kg_ha,
            num("HWAM"),
            result.et_mm,
            num("ETCM"),
            result.drainage_mm,
            num("DRCM"),
            result.runoff_mm,
            num("ROCM")
        ));
    }
    eprintln!("{}", report.join("\n"));
    // Irrigation is what lifts the yield on this sand: 2.1 t/ha rainfed, 8 to 12 t/ha watered.
    assert!(yields[2].0 > 3.0 * yields[0].0 && yields[3].0 > 3.0 * yields[1].0);
    let mean = yields.iter().map(|y| y.1).sum::<f64>() / yields.len() as f64;
    let mse = yields.iter().map(|(a, b)| (a - b).powi(2)).sum::<f64>() / yields.len() as f64;
    let nrmse = mse.sqrt() / mean;
    eprintln!("UFGA8201 yield nRMSE vs DSSAT HWAM: {:.1} %", 100.0 * nrmse);
    // Reached: 0.03 % (every treatment within 1 kg/ha), with the fertilizer on the surface
    // (AP001) and its ammonia losses as DSSAT has them.
    assert!(nrmse < 0.005, "yield nRMSE {nrmse}");
}

#[test]
fn daily_profile_water_follows_dssat_soilwat() {
    let Some(treatments) = ufga8201() else { return };
    let runs = daily_out("UFGA8201", "SoilWat.OUT");
    assert_eq!(runs.len(), 6);
    for (t, dssat) in treatments.iter().zip(&runs) {
        let (days, _) = run(t);
        let mut worst: f64 = 0.0;
        let mut sum2 = 0.0;
        let mut n = 0;
        for s in &days {
            let Some(d) = dssat.iter().find(|d| d.date == s.date) else {
                continue;
            };
            // SWTD: profile water, mm (integer in the file); IRRC: cumulative irrigation, mm.
            assert_eq!(
                s.irrigation_cum_mm.round(),
                d.values["IRRC"],
                "T{} {}",
                t.number,
                s.date
            );
            let swtd: f64 = (0..s.nlayr as usize)
                .map(|l| {
                    let top = if l == 0 { 0.0 } else { s.ds[l - 1] };
                    s.sw[l] * (s.ds[l] - top) * 10.0
                })
                .sum();
            let e = swtd - d.values["SWTD"];
            worst = worst.max(e.abs());
            sum2 += e * e;
            n += 1;
        }
        let rmse = (sum2 / n as f64).sqrt();
        eprintln!(
            "T{}: SWTD RMSE {rmse:.1} mm, worst {worst:.1} mm over {n} days",
            t.number
        );
        assert!(n > 100);
        // SWTD is printed in whole mm; the profile holds 100 to 250 mm here.
        assert!(
            rmse < 1.0 && worst < 2.0,
            "T{}: SWTD RMSE {rmse}, worst {worst}",
            t.number
        );
    }
}
