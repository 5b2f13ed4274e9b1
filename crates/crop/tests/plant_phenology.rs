//! Phenology of the plant alone (no water or N limitation) on the real Ames weather, against
//! DSSAT 4.8's emergence, silking and maturity dates (baseline rows of the odd-year grid).
//! CERES-Maize phenology depends on temperature and photoperiod only, so this isolates it.

mod plant_common;
use plant_common::*;

/// Dates of one DSSAT baseline row, days after planting.
struct RefDates {
    year: i32,
    edat: Option<f64>,
    adat: Option<f64>,
    mdat: Option<f64>,
    status: String,
}

/// The DSSAT baseline rows at 7.5 pl/m2, 150 kg N at planting.
fn reference_dates() -> Vec<RefDates> {
    let csv = Csv::read("reference/dssat/dssat_grid_odd_years.csv");
    csv.rows
        .iter()
        .filter(|r| {
            csv.get(r, "scenario") == "baseline"
                && csv.get(r, "n_schedule") == "N150_at_plant"
                && csv.get(r, "population_pl_m2") == "7.5"
        })
        .map(|r| RefDates {
            year: csv.get(r, "year").parse().unwrap(),
            edat: csv.num(r, "EDAT_dap"),
            adat: csv.num(r, "ADAT_dap"),
            mdat: csv.num(r, "MDAT_dap"),
            status: csv.get(r, "status").to_string(),
        })
        .collect()
}

#[test]
fn silking_and_maturity_dates_match_dssat_for_odd_years() {
    let mut edat_err = Vec::new();
    let mut adat_err = Vec::new();
    let mut mdat_err = Vec::new();
    let mut lines = Vec::new();
    for RefDates {
        year,
        edat,
        adat,
        mdat,
        status,
    } in reference_dates()
    {
        let run = potential_season(&weather(year), year, 7.5);
        if let (Some(e), Some(sim)) = (edat, run.emergence_dap) {
            edat_err.push((sim as f64 - e).abs());
        }
        if let (Some(a), Some(sim)) = (adat, run.silking_dap) {
            adat_err.push((sim as f64 - a).abs());
        }
        if status == "ok" {
            if let (Some(m), Some(sim)) = (mdat, run.maturity_dap) {
                mdat_err.push((sim as f64 - m).abs());
            }
        }
        lines.push(format!(
            "{year} {status}: EDAT {:?}/{:?} ADAT {:?}/{:?} MDAT {:?}/{:?}",
            run.emergence_dap, edat, run.silking_dap, adat, run.maturity_dap, mdat
        ));
    }
    eprintln!("{}", lines.join("\n"));
    let ma = median(adat_err.clone());
    let mm = median(mdat_err.clone());
    eprintln!(
        "median |ADAT err| {ma} d over {}, median |MDAT err| {mm} d over {}",
        adat_err.len(),
        mdat_err.len()
    );
    // Germination also waits for seed-layer water (dry springs, e.g. 1995), which is off here.
    assert!(median(edat_err) <= 1.0, "median emergence error");
    assert!(adat_err.len() >= 9, "silking reached in too few years");
    assert!(ma <= 3.0, "median ADAT error {ma}");
    assert!(mdat_err.len() >= 5 && mm <= 3.0, "median MDAT error {mm}");
}

#[test]
fn cold_autumn_of_1985_kills_the_crop_on_doy_314() {
    let run = potential_season(&weather(1985), 1985, 7.5);
    assert!(run.killed_by_cold, "not killed; last DOY {}", run.last_doy);
    assert!(
        (run.last_doy as i32 - 314).abs() <= 2,
        "killed on {}",
        run.last_doy
    );
}
