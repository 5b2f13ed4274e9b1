//! DSSAT's own maize experiments (`../shared/data/dssat-sites/Maize`) read as DSSAT reads them:
//! every level of every section, irrigation, residue, simulation switches, refusals.

use cropcrl_crop::inputs::filex::{read_filex, read_filex_with, FilexTreatment, UnsupportedPolicy};
use cropcrl_crop::inputs::management::{AutoIrrigationAmount, SurfaceResidue};
use cropcrl_weather::Date;
use std::path::PathBuf;

fn site(name: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/")).join(name);
    p.is_file().then_some(p).or_else(|| {
        eprintln!("{name} not found: skipped");
        None
    })
}

fn maize(name: &str) -> Option<Vec<FilexTreatment>> {
    let f = site(&format!("data/dssat-sites/Maize/{name}"))?;
    Some(read_filex(&f).unwrap_or_else(|e| panic!("{e}")))
}

fn d(year: i32, doy: u16) -> Date {
    Date::new(year, doy).unwrap()
}

fn irrigation_mm(t: &FilexTreatment) -> f64 {
    t.management
        .irrigation
        .events
        .iter()
        .map(|e| e.amount_mm)
        .sum()
}

#[test]
fn flsc8101_two_initial_condition_levels() {
    let Some(t) = maize("FLSC8101.MZX") else {
        return;
    };
    assert_eq!(t.len(), 2);
    let sw = |i: usize| -> Vec<f64> {
        t[i].management
            .initial_layers
            .iter()
            .map(|l| l.sw)
            .collect()
    };
    assert_eq!(sw(0), [0.189, 0.189, 0.228, 0.31, 0.32, 0.28, 0.28]);
    assert_eq!(sw(1), [0.075, 0.075, 0.1, 0.21, 0.21, 0.193, 0.213]);
    // Treatment 1 irrigated 13 times (251 mm), treatment 2 (MI = 0) not at all.
    assert_eq!(t[0].management.irrigation.events.len(), 13);
    assert_eq!(irrigation_mm(&t[0]), 251.0);
    assert!(t[1].management.irrigation.events.is_empty());
    assert_eq!(
        t[0].management.initial_surface_residue,
        Some(SurfaceResidue {
            mass_kg_ha: 500.0,
            n_pct: 0.5,
            incorporated_pct: 100.0,
            depth_cm: 10.0
        })
    );
    assert_eq!(t[0].cultivar_id, "IB0012");
    assert_eq!(t[0].soil_id, "IBMZ910023");
}

#[test]
fn ufga8201_irrigation_levels_match_dssat_totals() {
    let Some(t) = maize("UFGA8201.MZX") else {
        return;
    };
    assert_eq!(t.len(), 6);
    // DSSAT's IRCM of the six treatments (summary.csv): 13, 13, 264, 264, 201, 201 mm.
    let totals: Vec<f64> = t.iter().map(irrigation_mm).collect();
    assert_eq!(totals, [13.0, 13.0, 264.0, 264.0, 201.0, 201.0]);
    let first = &t[2].management.irrigation.events[0];
    assert_eq!(
        (first.date, first.operation.as_str()),
        (d(1982, 63), "IR001")
    );
    assert_eq!(t[2].management.irrigation.efficiency, 1.0);
    // MF 2: six splits of ammonium nitrate, 401 kg N/ha (DSSAT NICM 401).
    let n: f64 = t[1].management.fertilizer.iter().map(|f| f.n_kg_ha).sum();
    assert_eq!(n, 401.0);
    assert!(t[1]
        .management
        .fertilizer
        .iter()
        .all(|f| f.material == "FE001"));
    for x in &t {
        assert_eq!(
            (x.cultivar_id.as_str(), x.soil_id.as_str()),
            ("IB0035", "IBMZ910014")
        );
        assert_eq!(x.weather_station, "UFGA");
        assert!(x.management.switches.water && x.management.switches.nitrogen);
        assert_eq!(
            x.management
                .initial_surface_residue
                .as_ref()
                .unwrap()
                .mass_kg_ha,
            1000.0
        );
        assert_eq!(x.management.start_date, d(1982, 56));
        assert_eq!(x.harvest_date, None); // HARVS = M
    }
}

#[test]
fn ibwa8301_and_siaz9601_levels_and_cultivars() {
    let Some(t) = maize("IBWA8301.MZX") else {
        return;
    };
    let cul: Vec<&str> = t.iter().map(|x| x.cultivar_id.as_str()).collect();
    assert_eq!(
        cul,
        ["IB0063", "IB0063", "IB0063", "IB0060", "IB0060", "IB0060"]
    );
    // Six initial-condition levels, each its own table: SNO3 of the top layer differs.
    let no3: Vec<f64> = t
        .iter()
        .map(|x| x.management.initial_layers[0].no3_ppm)
        .collect();
    assert_eq!(no3, [3.6, 5.2, 4.3, 4.3, 5.2, 4.3]);
    // YY 83/84 dates across the new year.
    let ev = &t[0].management.irrigation.events;
    assert_eq!(
        (ev[0].date, ev.last().unwrap().date),
        (d(1983, 337), d(1984, 88))
    );
    // DSSAT's IRCM: 304 mm for every treatment.
    assert!(t.iter().all(|x| irrigation_mm(x) == 304.0));
    let Some(s) = maize("SIAZ9601.MZX") else {
        return;
    };
    assert_eq!(s.len(), 9);
    // DSSAT's IRCM (summary.csv) of the nine regimes.
    let totals: Vec<f64> = s.iter().map(irrigation_mm).collect();
    assert_eq!(
        totals,
        [505.0, 259.0, 150.0, 388.0, 400.0, 372.0, 283.0, 267.0, 255.0]
    );
    assert!(s
        .iter()
        .all(|x| x.cultivar_id == "ZA0002" && x.soil_id == "SIAZ950001"));
    // ICRES 0: no surface residue.
    assert_eq!(s[0].management.initial_surface_residue, None);
}

#[test]
fn iuaf9902_pest_damage_is_refused_or_reported() {
    let Some(f) = site("data/dssat-sites/Maize/IUAF9902.MZX") else {
        return;
    };
    let e = read_filex(&f).unwrap_err().to_string();
    assert!(
        e.ends_with(":68: field DISES: pests and diseases (DISES = Y, damage from the FileT), which cropcrl does not simulate"),
        "{e}"
    );
    let t = read_filex_with(&f, UnsupportedPolicy::Ignore).unwrap();
    assert_eq!(t.len(), 7);
    for x in &t {
        let fields: Vec<&str> = x.ignored.iter().map(|u| u.field.as_str()).collect();
        assert_eq!(fields, ["DISES"]);
    }
}

#[test]
fn ufga_grid_automatic_irrigation_level() {
    let Some(f) = site("reference/dssat-sites/ufga_grid/UFGA7901_grid.MZX") else {
        return;
    };
    let t = read_filex(&f).unwrap();
    assert_eq!(t.len(), 15);
    // 1-5 rainfed, 6-10 14 x 20 mm, 11-15 automatic (simulation controls level 2, IRRIG = A).
    assert!(t[0].management.irrigation.events.is_empty());
    assert!(t[0].management.irrigation.automatic.is_none());
    assert_eq!(irrigation_mm(&t[5]), 280.0);
    let auto = t[10].management.irrigation.automatic.as_ref().unwrap();
    assert_eq!(
        (
            auto.management_depth_cm,
            auto.threshold_pct,
            auto.refill_pct
        ),
        (30.0, 50.0, 100.0)
    );
    assert_eq!(auto.amount, AutoIrrigationAmount::Refill);
    assert_eq!(
        (auto.end_stage.as_str(), auto.operation.as_str()),
        ("GS000", "IR001")
    );
    assert!(t[10].management.irrigation.events.is_empty());
    let n: Vec<f64> = t[..5]
        .iter()
        .map(|x| x.management.fertilizer.iter().map(|f| f.n_kg_ha).sum())
        .collect();
    assert_eq!(n, [0.0, 60.0, 120.0, 180.0, 240.0]);
}
