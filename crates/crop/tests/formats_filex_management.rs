//! FileX management beyond planting and fertilizer: irrigation options, environment
//! modifications, switches, what is refused as not simulated, and plausibility checks.

use cropcrl_crop::fertilizer::Placement;
use cropcrl_crop::inputs::filex::{
    environment, parse_filex, parse_filex_with, Adjustment, UnsupportedPolicy,
};
use cropcrl_crop::inputs::management::AutoIrrigationAmount;
use cropcrl_crop::SoilProfile;
use cropcrl_weather::{DailyWeather, Date, Site, WeatherSeries};
use std::path::Path;

/// One treatment; `levels` are its `MI MF MR MC MT ME MH SM` factor levels.
fn filex(levels: &str, extra: &str) -> String {
    format!(
        "*TREATMENTS
@N R O C TNAME.................... CU FL SA IC MP MI MF MR MC MT ME MH SM
 1 1 0 0 A TEST                     1  1  0  1  1 {levels}
*CULTIVARS
@C CR INGENO CNAME
 1 MZ IB1052 DK 611
*FIELDS
@L ID_FIELD WSTA....  FLSA  FLOB  FLDT  FLDD  FLDS  FLST SLTX  SLDP  ID_SOIL    FLNAME
 1 IUAF0001 IUAF8301   -99     0 DR000     0     0 00000 -99    110  ISUV950008 -99
*INITIAL CONDITIONS
@C   PCR ICDAT  ICRT  ICND  ICRN  ICRE  ICWD ICRES ICREN ICREP ICRIP ICRID ICNAME
 1    MZ 83100   200     0     1     1   -99   -99   -99   -99   -99   -99 -99
@C  ICBL  SH2O  SNH4  SNO3
 1    15  .189     0     1
 1    40   .30     0     1
*PLANTING DETAILS
@P PDATE EDATE  PPOP  PPOE  PLME  PLDS  PLRS  PLRD  PLDP
 1 83147   -99     5   4.7     S     R    76     0     4
{extra}"
    )
}

fn controls(options: &str, management: &str) -> String {
    format!(
        "*SIMULATION CONTROLS
@N GENERAL     NYERS NREPS START SDATE RSEED SNAME.................... SMODEL
 1 GE              1     1     S 83100  2150 TEST RUN
@N OPTIONS     WATER NITRO SYMBI PHOSP POTAS DISES  CHEM  TILL   CO2
 1 OP          {options}
@N METHODS     WTHER INCON LIGHT EVAPO INFIL PHOTO HYDRO NSWIT MESOM MESEV MESOL
 1 ME              M     M     E     R     S     R     R     1     G     S     2
@N MANAGEMENT  PLANT IRRIG FERTI RESID HARVS
 1 MA          {management}
@N IRRIGATION  IMDEP ITHRL ITHRU IROFF IMETH IRAMT IREFF
 1 IR             40    60    90 GS000 IR004    12   .9
"
    )
}

const OPTIONS: &str = "    Y     Y     N     N     N     N     N     Y     M";
const IRRIGATION: &str = "*IRRIGATION AND WATER MANAGEMENT
@I  EFIR  IDEP  ITHR  IEPT  IOFF  IAME  IAMT IRNAME
 1   .75   -99   -99   -99   -99   -99   -99 -99
@I IDATE  IROP IRVAL
 1    10 IR001    25
 1    30 IR005    15
";

fn parse(text: &str) -> Result<Vec<cropcrl_crop::inputs::filex::FilexTreatment>, String> {
    parse_filex(text, Path::new("T.MZX")).map_err(|e| e.to_string())
}

#[test]
fn irrigation_options_dated_days_after_planting_and_automatic() {
    let days = filex(
        " 1  0  0  0  0  0  0  1",
        &(IRRIGATION.to_string() + &controls(OPTIONS, "    R     D     R     N     M")),
    );
    let t = parse(&days).unwrap();
    let irr = &t[0].management.irrigation;
    // IRRIG = D: days after planting on DOY 147; EFIR 0.75.
    let dates: Vec<Date> = irr.events.iter().map(|e| e.date).collect();
    assert_eq!(
        dates,
        [Date::new(1983, 157).unwrap(), Date::new(1983, 177).unwrap()]
    );
    assert_eq!(irr.efficiency, 0.75);
    assert!(irr.automatic.is_none());
    // IRRIG = N: none, whatever the level.
    let none = days.replace("    R     D     R", "    R     N     R");
    assert!(parse(&none).unwrap()[0]
        .management
        .irrigation
        .events
        .is_empty());
    // IRRIG = F: automatic with the simulation controls' line, a fixed 12 mm.
    let fixed = days.replace("    R     D     R", "    R     F     R");
    let auto = parse(&fixed).unwrap()[0]
        .management
        .irrigation
        .automatic
        .clone()
        .unwrap();
    assert_eq!(
        (
            auto.management_depth_cm,
            auto.threshold_pct,
            auto.refill_pct,
            auto.efficiency
        ),
        (40.0, 60.0, 90.0, 0.9)
    );
    assert_eq!(auto.amount, AutoIrrigationAmount::FixedMm(12.0));
    assert_eq!(auto.operation, "IR004");
    // IRRIG = R reads IDATE as a date, as DSSAT does: 10 is YYDDD 00010, day 10 of 2000.
    let dated = days.replace("    R     D     R", "    R     R     R");
    let t = parse(&dated).unwrap();
    assert_eq!(
        t[0].management.irrigation.events[0].date,
        Date::new(2000, 10).unwrap()
    );
}

#[test]
fn irrigation_operations_refused_or_unknown() {
    let text = |op: &str| {
        filex(
            " 1  0  0  0  0  0  0  1",
            &(IRRIGATION.replace("IR005", op)
                + &controls(OPTIONS, "    R     D     R     N     M")),
        )
    };
    assert_eq!(
        parse(&text("IR009")).unwrap_err(),
        "T.MZX:24: field IROP: irrigation operation IR009 (rice flood, bund or water table), \
         which cropcrl does not simulate"
    );
    let e = parse(&text("IR077")).unwrap_err();
    assert!(
        e.starts_with("T.MZX:24: field IROP: unknown irrigation operation \"IR077\""),
        "{e}"
    );
    // Ignored on request: the flood event is kept, and reported.
    let t = parse_filex_with(
        &text("IR006"),
        Path::new("T.MZX"),
        UnsupportedPolicy::Ignore,
    )
    .unwrap();
    assert_eq!(t[0].ignored.len(), 1);
    assert_eq!(t[0].ignored[0].field, "IROP");
}

#[test]
fn simulation_options_switches_and_refusals() {
    let mgmt = "    R     N     R     N     M";
    let t = parse(&filex(
        " 0  0  0  0  0  0  0  1",
        &controls(&OPTIONS.replacen('Y', "N", 1), mgmt),
    ))
    .unwrap();
    assert!(!t[0].management.switches.water && t[0].management.switches.nitrogen);
    for (from, to, field) in [
        (
            "N     N     N     N     N     Y",
            "N     Y     N     N     N     Y",
            "PHOSP",
        ),
        (
            "N     N     N     N     N     Y",
            "N     N     Y     N     N     Y",
            "POTAS",
        ),
        (
            "N     N     N     N     N     Y",
            "Y     N     N     N     N     Y",
            "SYMBI",
        ),
        (
            "N     N     N     N     N     Y",
            "N     N     N     Y     N     Y",
            "DISES",
        ),
    ] {
        let text = filex(
            " 0  0  0  0  0  0  0  1",
            &controls(&OPTIONS.replace(from, to), mgmt),
        );
        let e = parse(&text).unwrap_err();
        assert!(e.starts_with(&format!("T.MZX:23: field {field}: ")), "{e}");
        assert!(e.ends_with("which cropcrl does not simulate"), "{e}");
    }
    let text = filex(
        " 0  0  0  0  0  0  0  1",
        &controls(OPTIONS, "    R     N     A     N     M"),
    );
    assert!(parse(&text)
        .unwrap_err()
        .starts_with("T.MZX:27: field FERTI: automatic fertilization"));
    let text = filex(" 0  0  0  0  0  0  0  1", &controls(OPTIONS, mgmt))
        .replace("     G     S     2", "     P     S     2");
    assert!(parse(&text)
        .unwrap_err()
        .starts_with("T.MZX:25: field MESOM: method MESOM = P"));
    // Tillage counts only when the treatment uses a level of it.
    let tillage = "*TILLAGE AND ROTATIONS\n@T TDATE TIMPL  TDEP TNAME\n 1 83120 TI001    15 -99\n";
    let unused = filex(
        " 0  0  0  0  0  0  0  1",
        &(tillage.to_string() + &controls(OPTIONS, mgmt)),
    );
    assert!(parse(&unused).is_ok());
    let used = unused.replacen(" 0  0  0  0  0  0  0  1", " 0  0  0  0  1  0  0  1", 1);
    assert!(parse(&used)
        .unwrap_err()
        .starts_with("T.MZX:26: field TILL: tillage"));
}

#[test]
fn fertilizer_and_planting_plausibility() {
    let fert = |row: &str| {
        filex(
            " 0  1  0  0  0  0  0  1",
            &format!(
                "*FERTILIZERS (INORGANIC)\n@F FDATE  FMCD  FACD  FDEP  FAMN\n{row}\n{}",
                controls(OPTIONS, "    R     N     R     N     M")
            ),
        )
    };
    assert!(parse(&fert(" 1 83150 FE005 AP001    10    60")).is_ok());
    assert_eq!(
        parse(&fert(" 1 83150 FE005 AP001    10   -60")).unwrap_err(),
        "T.MZX:21: field FAMN: -60 must not be negative"
    );
    let e = parse(&fert(" 1 83150 FE999 AP001    10    60")).unwrap_err();
    assert!(
        e.starts_with("T.MZX:21: field FMCD: unknown fertilizer material 'FE999'"),
        "{e}"
    );
    // The application method places the N (DSSAT FertLayers); a missing or unknown one is
    // DSSAT's AP001, reported with its line; one cropcrl does not place is refused.
    let placement = |row: &str| parse(&fert(row)).unwrap()[0].management.fertilizer[0].placement;
    assert_eq!(
        placement(" 1 83150 FE005 AP001    10    60"),
        Placement::Surface
    );
    assert_eq!(
        placement(" 1 83150 FE005 AP004    10    60"),
        Placement::Incorporated
    );
    assert_eq!(
        placement(" 1 83150 FE004 AP009    20    60"),
        Placement::Deep
    );
    for method in ["-99", "AP000", "AP099"] {
        let t = &parse(&fert(&format!(" 1 83150 FE005 {method:>5}    10    60"))).unwrap()[0];
        assert_eq!(t.management.fertilizer[0].placement, Placement::Surface);
        assert_eq!(t.repaired.len(), 1);
        let r = t.repaired[0].to_string();
        assert!(
            r.starts_with(&format!(
                "T.MZX:21: field FACD: application method {method} read as AP001"
            )),
            "{r}"
        );
    }
    assert!(parse(&fert(" 1 83150 FE005 AP001    10    60")).unwrap()[0]
        .repaired
        .is_empty());
    for (method, why) in [("AP006", "adds no fertilizer"), ("AP012", "flooded")] {
        let row = fert(&format!(" 1 83150 FE005 {method}    10    60"));
        let e = parse(&row).unwrap_err();
        assert!(
            e.starts_with(&format!(
                "T.MZX:21: field FACD: fertilizer application method {method}"
            )) && e.contains(why)
                && e.ends_with("which cropcrl does not simulate"),
            "{e}"
        );
        let t = &parse_filex_with(&row, Path::new("T.MZX"), UnsupportedPolicy::Ignore).unwrap()[0];
        assert!(t.management.fertilizer.is_empty() && t.ignored.len() == 1);
    }
    let zero = filex(
        " 0  0  0  0  0  0  0  1",
        &controls(OPTIONS, "    R     N     R     N     M"),
    )
    .replace("     5   4.7", "     5     0");
    assert_eq!(
        parse(&zero).unwrap_err(),
        "T.MZX:18: field PPOE: population 0 plants/m2 must be positive"
    );
}

#[test]
fn a_fertilizer_date_after_the_harvest_date_is_refused() {
    let harvest = "*HARVEST DETAILS\n@H HDATE  HSTG  HCOM HSIZE   HPC  HBPC HNAME\n 1 83280 GS000   -99   -99   -99   -99 -99\n";
    let text = |fdate: &str| {
        filex(
            " 0  1  0  0  0  0  1  1",
            &format!(
                "*FERTILIZERS (INORGANIC)\n@F FDATE  FMCD  FACD  FDEP  FAMN\n 1 {fdate} FE005 AP001    10    60\n{harvest}{}",
                controls(OPTIONS, "    R     N     R     N     R")
            ),
        )
    };
    let end_of_weather = Date::new(1983, 365).unwrap();
    let t = parse(&text("83150")).unwrap().remove(0);
    assert_eq!(t.harvest_date, Some(Date::new(1983, 280).unwrap()));
    assert!(t.check_dates_before(end_of_weather).is_ok());
    let t = parse(&text("83300")).unwrap().remove(0);
    assert_eq!(
        t.check_dates_before(end_of_weather)
            .unwrap_err()
            .to_string(),
        "T.MZX:21: field FDATE: 1983-10-27 is after the harvest on 1983-10-07 (HDATE): it would \
         never be applied"
    );
}

#[test]
fn initial_water_and_event_dates_checked_against_soil_and_weather() {
    let text = filex(
        " 1  0  0  0  0  0  0  1",
        &(IRRIGATION.to_string() + &controls(OPTIONS, "    R     D     R     N     M")),
    );
    let mut t = parse(&text).unwrap().remove(0);
    let soil = SoilProfile::isuv950008();
    assert!(t.check_initial_water(&soil).is_ok());
    t.management.initial_layers[1].sw = 0.6;
    let e = t.check_initial_water(&soil).unwrap_err().to_string();
    assert!(
        e.starts_with("T.MZX:15: field SH2O: 0.6 cm3/cm3 is not within 0..0."),
        "{e}"
    );
    assert!(t.check_dates_before(Date::new(1983, 300).unwrap()).is_ok());
    let e = t
        .check_dates_before(Date::new(1983, 170).unwrap())
        .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("T.MZX:24: field IDATE: 1983-06-26 is after the end"),
        "{e}"
    );
}

fn series(days: u16) -> WeatherSeries {
    let days = (1..=days)
        .map(|d| DailyWeather {
            date: Date::new(1983, d).unwrap(),
            srad_mj_m2: 20.0,
            tmax_c: 30.0,
            tmin_c: 15.0,
            rain_mm: 4.0,
            dewp_c: None,
            wind_km_d: Some(100.0),
            par_mol_m2: Some(40.0),
            rhum_pct: None,
        })
        .collect();
    WeatherSeries::new(Site::ames(), days).unwrap()
}

#[test]
fn environment_modifications_apply_from_their_date() {
    let env = "*ENVIRONMENT MODIFICATIONS
@E ODATE EDAY  ERAD  EMAX  EMIN  ERAIN ECO2  EDEW  EWIND ENVNAME
 1 83100 A   0 M 0.5 A 2.0 S 1.5 M   0 R 550 A   0 A   0 warmer
 1 83120 A   0 A   0 R  25 A   0 A   0 R 550 A   0 M 2.0 later
";
    let text = filex(
        " 0  0  0  0  0  1  0  1",
        &(env.to_string() + &controls(OPTIONS, "    R     N     R     N     M")),
    );
    let t = parse(&text).unwrap();
    let mods = &t[0].environment;
    assert_eq!(mods.len(), 2);
    assert_eq!(mods[0].srad, Adjustment::Multiply(0.5));
    assert_eq!(mods[0].co2, Adjustment::Replace(550.0));
    let mut w = series(130);
    environment::apply_to_weather(mods, &mut w);
    let day = |d: u16| *w.get(Date::new(1983, d).unwrap()).unwrap();
    // Before the first ODATE: unchanged.
    assert_eq!(
        (day(99).tmax_c, day(99).srad_mj_m2, day(99).rain_mm),
        (30.0, 20.0, 4.0)
    );
    // From DOY 100: radiation halved (PAR with it), +2 on Tmax, -1.5 on Tmin, no rain.
    let d = day(110);
    assert_eq!(
        (d.srad_mj_m2, d.par_mol_m2, d.tmax_c, d.tmin_c, d.rain_mm),
        (10.0, Some(20.0), 32.0, 13.5, 0.0)
    );
    // From DOY 120 the second one alone: Tmax replaced by 25, wind doubled, rain as measured.
    let d = day(125);
    assert_eq!(
        (d.srad_mj_m2, d.tmax_c, d.tmin_c, d.rain_mm, d.wind_km_d),
        (20.0, 25.0, 15.0, 4.0, Some(200.0))
    );
    let start = t[0].management.start_date;
    assert_eq!(environment::season_co2_ppm(mods, start, 340.0), Some(550.0));
    // A CO2 change after the start, or a day-length change, is refused.
    let later = text.replace("R 550 A   0 M 2.0", "R 700 A   0 M 2.0");
    assert!(parse(&later)
        .unwrap_err()
        .starts_with("T.MZX:22: field ECO2: a CO2 change on 1983-04-30"));
    let eday = text.replace(" 1 83100 A   0 M", " 1 83100 A 1.0 M");
    assert!(parse(&eday)
        .unwrap_err()
        .starts_with("T.MZX:21: field EDAY: a day-length modification"));
}
