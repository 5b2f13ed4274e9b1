//! FileX reading: IUAF9901.MZX (2 populations x 2 N rates) and located errors.

use cropcrl_crop::inputs::filex::{parse_filex, read_filex};
use cropcrl_crop::inputs::management::iuaf9901_initial_layers;
use cropcrl_crop::Management;
use cropcrl_weather::Date;
use std::path::{Path, PathBuf};

fn mzx() -> Option<PathBuf> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat/Maize/IUAF9901.MZX"
    ));
    p.is_file().then_some(p).or_else(|| {
        eprintln!("IUAF9901.MZX not found: skipped");
        None
    })
}

fn doy(d: u16) -> Date {
    Date::new(1999, d).unwrap()
}

#[test]
fn iuaf9901_treatments() {
    let Some(f) = mzx() else { return };
    let t = read_filex(&f).unwrap();
    assert_eq!(t.len(), 4);
    assert_eq!(
        t.iter().map(|t| t.name.as_str()).collect::<Vec<_>>(),
        [
            "N=56 KG/HA POP=4.7 PL/M2",
            "N=224 KG/HA POP=4.7 PL/M2",
            "N=56 KG/HA POP=7.5 PL/M2",
            "N=224 KG/HA POP=7.5 PL/M2"
        ]
    );
    for x in &t {
        assert_eq!(x.cultivar_id, "IB1052");
        assert_eq!(x.soil_id, "ISUV950008");
        assert_eq!(x.weather_station, "IUAF9901");
        assert_eq!(x.harvest_date, Some(doy(304)));
        let m = &x.management;
        assert_eq!((m.start_date, m.plant_date), (doy(115), doy(147)));
        assert_eq!((m.row_spacing_cm, m.sowing_depth_cm), (76.0, 4.0));
        assert_eq!(m.initial_layers, iuaf9901_initial_layers());
        assert_eq!(m.initial_root_residue_kg_ha, 200.0);
        assert_eq!(m.fertilizer.len(), 1);
        assert_eq!(m.fertilizer[0].date, doy(130));
        assert_eq!(m.fertilizer[0].material, "FE004");
        assert_eq!(m.fertilizer[0].depth_cm, 20.0);
    }
    // PPOE (plants at emergence) is the population: 4.7, 4.8, 7.6, 7.4.
    let pops: Vec<f64> = t.iter().map(|x| x.management.population_pl_m2).collect();
    assert_eq!(pops, [4.7, 4.8, 7.6, 7.4]);
    let n: Vec<f64> = t
        .iter()
        .map(|x| x.management.fertilizer[0].n_kg_ha)
        .collect();
    assert_eq!(n, [56.0, 224.0, 56.0, 224.0]);
    // Treatment 1 is the reference set-up plus its fertilizer on DOY 130.
    let mut reference = Management::ames_reference(1999, 4.7);
    reference.fertilizer = t[0].management.fertilizer.clone();
    assert_eq!(t[0].management, reference);
}

const MINI: &str = "*TREATMENTS
@N R O C TNAME.................... CU FL SA IC MP MI MF MR MC MT ME MH SM
 1 1 0 0 A TEST                     1  1  0  0  1  0  0  0  0  0  0  0  0
*CULTIVARS
@C CR INGENO CNAME
 1 MZ IB1052 DK 611
*FIELDS
@L ID_FIELD WSTA....  FLSA  FLOB  FLDT  FLDD  FLDS  FLST SLTX  SLDP  ID_SOIL    FLNAME
 1 IUAF0001 IUAF8301   -99     0 DR000     0     0 00000 -99    110  ISUV950008 -99
*PLANTING DETAILS
@P PDATE EDATE  PPOP  PPOE  PLME  PLDS  PLRS  PLRD  PLDP
 1 83147   -99     5   -99     S     R    76     0     4
";

#[test]
fn minimal_filex_uses_ppop_and_icdat_fallbacks() {
    // No IC, no SM: no start date -> error at the treatment line.
    let e = parse_filex(MINI, Path::new("M.MZX")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "M.MZX:3: field SM: treatment 1 has no simulation start: neither SDATE nor ICDAT is given"
    );
    let text = MINI.replace("  0  0  0  0  0  0  0  0\n", "  0  0  0  0  0  0  0  1\n")
        + "*SIMULATION CONTROLS\n@N GENERAL     NYERS NREPS START SDATE RSEED SNAME\n 1 GE              1     1     S 83100  2150 X\n";
    let t = parse_filex(&text, Path::new("M.MZX")).unwrap();
    let m = &t[0].management;
    assert_eq!(m.start_date, Date::new(1983, 100).unwrap());
    assert_eq!(m.population_pl_m2, 5.0); // PPOE -99 -> PPOP
    assert!(m.fertilizer.is_empty() && m.initial_layers.is_empty());
    assert_eq!(t[0].name, "A TEST");
    assert_eq!(t[0].weather_station, "IUAF8301");
}

/// MINI with simulation controls (start on DOY 100).
fn with_sm(text: &str) -> String {
    text.replace("  0  0  0  0  0  0  0  0\n", "  0  0  0  0  0  0  0  1\n")
        + "*SIMULATION CONTROLS\n@N GENERAL     NYERS NREPS START SDATE\n 1 GE 1 1 S 83100\n"
}

#[test]
fn errors_are_located() {
    assert!(parse_filex(&with_sm(MINI), Path::new("M.MZX")).is_ok());
    let text = with_sm(&MINI.replace(" 1  1  0  0  1", " 1  2  0  0  1"));
    let e = parse_filex(&text, Path::new("M.MZX")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "M.MZX:3: field FL: treatment 1 uses level 2, which is not in *FIELDS"
    );
    let text = with_sm(&MINI.replace(" 1 83147   -99", " 1 83400   -99"));
    let e = parse_filex(&text, Path::new("M.MZX")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("M.MZX:12: field PDATE: \"83400\": day of year 400"),
        "{e}"
    );
    let text = with_sm(&MINI.replace("    76     0     4", "   abc     0     4"));
    let e = parse_filex(&text, Path::new("M.MZX")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "M.MZX:12: field PLRS: cannot read \"abc\" as a number"
    );
    let text = with_sm(&MINI.replace("    76     0     4", "    76     0"));
    let e = parse_filex(&text, Path::new("M.MZX")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "M.MZX:12: field PLDP is missing (line too short: 9 of 10 fields)"
    );
    let e = parse_filex("*CULTIVARS\n", Path::new("M.MZX")).unwrap_err();
    assert_eq!(e.to_string(), "M.MZX: no *TREATMENTS section");
}

#[test]
fn fertilizer_days_after_planting_and_harvest_at_maturity() {
    let text = |plant: &str| {
        MINI.replace("  0  0  0  0  0  0  0  0\n", "  0  1  0  0  0  0  0  1\n")
            + "*FERTILIZERS (INORGANIC)\n@F FDATE  FMCD  FACD  FDEP  FAMN\n 1    35 FE005 AP001    10    60\n"
            + "*SIMULATION CONTROLS\n@N GENERAL     NYERS NREPS START SDATE\n 1 GE 1 1 S 83100\n"
            + &format!("@N MANAGEMENT  PLANT IRRIG FERTI RESID HARVS\n 1 MA              {plant}     N     D     N     M\n")
    };
    let t = parse_filex(&text("R"), Path::new("M.MZX")).unwrap();
    let f = &t[0].management.fertilizer;
    assert_eq!(f.len(), 1);
    // FERTI = D: FDATE 35 is 35 days after planting on DOY 147.
    assert_eq!(f[0].date, Date::new(1983, 147 + 35).unwrap());
    assert_eq!(
        (f[0].n_kg_ha, f[0].depth_cm, f[0].material.as_str()),
        (60.0, 10.0, "FE005")
    );
    // HARVS = M: at maturity, no harvest date.
    assert_eq!(t[0].harvest_date, None);
    let e = parse_filex(&text("A"), Path::new("M.MZX")).unwrap_err();
    assert!(
        e.to_string()
            == "M.MZX:20: field PLANT: automatic planting (PLANT = A), which cropcrl does not simulate",
        "{e}"
    );
}
