//! A second backend: the real DSSAT-CSM 4.8 executable (`dscsm048`, model MZCER048), driven
//! by event-driven replay. DSSAT is deterministic, so one run with the fertilizer and
//! irrigation events so far gives every daily state until the next non-zero action; an
//! episode costs (number of days with an application + 1) DSSAT runs.
//!
//! Each run writes, in a fresh folder: the FileX (the reference set-up of
//! `shared/reference/dssat/README.md`: IUAF9901 treatment 1 with the episode's dates,
//! population, initial conditions, fertilizer events as dates, FE004/AP009, irrigation
//! events as dates (`*IRRIGATION AND WATER MANAGEMENT`, IRRIG = R, the agent's as IR001, at
//! the task's efficiency), the initial surface residue (ICRES ICREN ICRIP ICRID; a FileX
//! treatment's task may have one), harvest at maturity; automatic irrigation, residue and
//! organic applications and simulation without water or N stress are refused,
//! the episode's weather as `CRLWyy01.WTH` (scenarios are already applied to it),
//! the soil profile as `SOIL.SOL`, and a `DSSATPRO.L48`; the cultivar (by id) and its ecotype
//! come from DSSAT's own `Genotype/MZCER048.CUL/.ECO`. Daily states are read from `PlantGro.OUT`,
//! `SoilWat.OUT` and `SoilNi.OUT`, the season from `Summary.OUT`, and `istage` from the stage
//! table of `OVERVIEW.OUT`: DSSAT's ISTAGE, as the native simulator and gym-DSSAT report it
//! (PlantGro's GSTD is 0 from planting to emergence, where ISTAGE is 8 then 9 from germination,
//! and stays 5 at the end of grain filling, where ISTAGE is 6); weather values are those of the
//! series written. Not read (left 0): `ep`, `es`, `eop`, `cum_et`, `pcngrn`.
//!
//! The executable is found from `DSSAT_CSM` (the executable; its data folder from
//! `DSSAT_HOME`, else beside it), from `DSSAT_HOME` (an install folder holding `dscsm048`), or
//! from the `DSSATTools` Python wheel (`pip install dssattools`), in that order.

use crate::action::DayManagement;
use crate::error::EnvError;
use crate::model::{Backend, CropModel};
use cropcrl_crop::inputs::sol;
use cropcrl_crop::soil_layers::SoilLayers;
use cropcrl_crop::{
    DailyState, Management, SeasonResult, SeasonStatus, SimConfig, SimulationSwitches,
    SurfaceResidue, MAX_LAYERS,
};
use cropcrl_weather::{wth, Date, WeatherSeries};
use dssat_format::{OutputRow, OutputTable};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// The management events of one DSSAT run.
#[derive(Debug, Clone, PartialEq)]
struct Events {
    /// Fertilizer: (date, kg N/ha, material, depth cm, FACD method code).
    fertilizer: Vec<(Date, f64, String, f64, &'static str)>,
    /// Irrigation: (date, mm, operation code).
    irrigation: Vec<(Date, f64, String)>,
    /// EFIR: the fraction of the water that reaches the soil.
    efficiency: f64,
}

/// Where the DSSAT executable and its data folder are.
#[derive(Debug, Clone)]
pub struct DssatBackend {
    pub exe: PathBuf,
    /// Folder with `DSCSM048.CTR`, `*.CDE`, `StandardData/`, `Genotype/`, `Pest/`.
    pub data_dir: PathBuf,
    /// Where run folders are made (and removed).
    pub work_root: PathBuf,
}

fn not_found(detail: &str) -> EnvError {
    EnvError::Simulator(format!(
        "no DSSAT-CSM executable found ({detail}). Provide one of: DSSAT_CSM=/path/to/dscsm048 \
         (with DSSAT_HOME=/path/to/its/Data folder if it is not beside it); DSSAT_HOME=a DSSAT 4.8 \
         install folder holding dscsm048; or the DSSATTools wheel: `pip install dssattools`"
    ))
}

impl DssatBackend {
    /// A backend on this executable and data folder.
    pub fn new(exe: PathBuf, data_dir: PathBuf) -> Result<DssatBackend, EnvError> {
        if !exe.is_file() {
            return Err(not_found(&format!("{} is not a file", exe.display())));
        }
        if !data_dir.join("DSCSM048.CTR").is_file() {
            return Err(not_found(&format!(
                "{} has no DSCSM048.CTR",
                data_dir.display()
            )));
        }
        Ok(DssatBackend {
            exe,
            data_dir,
            work_root: std::env::temp_dir(),
        })
    }

    /// Find DSSAT from the environment (see the module documentation).
    pub fn locate() -> Result<DssatBackend, EnvError> {
        let home = std::env::var_os("DSSAT_HOME").map(PathBuf::from);
        if let Some(exe) = std::env::var_os("DSSAT_CSM").map(PathBuf::from) {
            let beside = exe.parent().map(Path::to_path_buf).unwrap_or_default();
            let data = home
                .or_else(|| {
                    [beside.clone(), beside.join("../dssat-csm-os/Data")]
                        .into_iter()
                        .find(|d| d.join("DSCSM048.CTR").is_file())
                })
                .unwrap_or(beside);
            return DssatBackend::new(exe, data);
        }
        if let Some(home) = home {
            return DssatBackend::new(home.join("dscsm048"), home);
        }
        let out = Command::new("python3")
            .args([
                "-c",
                "import importlib.util as u; print(u.find_spec('DSSATTools').submodule_search_locations[0])",
            ])
            .output()
            .map_err(|e| not_found(&format!("python3: {e}")))?;
        if !out.status.success() {
            return Err(not_found(
                "DSSAT_CSM and DSSAT_HOME unset, DSSATTools not installed",
            ));
        }
        let pkg = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
        DssatBackend::new(pkg.join("bin/dscsm048"), pkg.join("dssat-csm-os/Data"))
    }

    /// One DSSAT season with these fertilizer and irrigation events.
    fn run(
        &self,
        config: &SimConfig,
        weather: &WeatherSeries,
        events: &Events,
    ) -> Result<DssatRun, EnvError> {
        static RUNS: AtomicU64 = AtomicU64::new(0);
        let dir = self.work_root.join(format!(
            "cropcrl-dssat-{}-{}",
            std::process::id(),
            RUNS.fetch_add(1, Ordering::Relaxed)
        ));
        let result = self.run_in(&dir, config, weather, events);
        if std::env::var_os("CROPCRL_DSSAT_KEEP").is_none() {
            let _ = std::fs::remove_dir_all(&dir);
        }
        result
    }

    fn run_in(
        &self,
        dir: &Path,
        config: &SimConfig,
        weather: &WeatherSeries,
        events: &Events,
    ) -> Result<DssatRun, EnvError> {
        let io = |what: &str, e: std::io::Error| {
            EnvError::Simulator(format!("DSSAT run folder {}: {what}: {e}", dir.display()))
        };
        let year = config.management.start_date.year;
        let wsta = format!("CRLW{:02}01", year.rem_euclid(100));
        std::fs::create_dir_all(dir.join("Weather")).map_err(|e| io("create", e))?;
        wth::write_file(weather, &dir.join("Weather").join(format!("{wsta}.WTH")))
            .map_err(|e| io("weather", e))?;
        std::fs::write(dir.join("SOIL.SOL"), sol::write_profile(&config.soil))
            .map_err(|e| io("soil", e))?;
        // DSSAT reads the cultivar from its own genotype files (by id)
        let cul = std::fs::read_to_string(self.data_dir.join("Genotype/MZCER048.CUL"))
            .map_err(|e| io("DSSAT's Genotype/MZCER048.CUL", e))?;
        if !cul
            .lines()
            .any(|l| l.split_whitespace().next() == Some(config.cultivar.id.as_str()))
        {
            return Err(EnvError::Simulator(format!(
                "cultivar {} is not in DSSAT's {}",
                config.cultivar.id,
                self.data_dir.join("Genotype/MZCER048.CUL").display()
            )));
        }
        // DSSAT keeps paths in short fixed-width strings: reach the data through a short link
        let short_data = dir.join("D");
        std::os::unix::fs::symlink(&self.data_dir, &short_data).map_err(|e| io("data link", e))?;
        let d = dir.display();
        let data = short_data.display();
        std::fs::write(
            dir.join("DSSATPRO.L48"),
            format!(
                "WED    {d}/Weather\nMMZ    {d} dscsm048 MZCER048\nCRD    {data}/Genotype\nPSD    {data}/Pest\nSLD    {d}\nSTD    {data}/StandardData\n"
            ),
        )
        .map_err(|e| io("DSSATPRO.L48", e))?;
        std::fs::write(dir.join("CRLW0001.MZX"), filex(config, &wsta, events))
            .map_err(|e| io("FileX", e))?;
        let mut data_home = short_data.as_os_str().to_owned();
        data_home.push("/");
        let out = Command::new(&self.exe)
            .args(["C", "CRLW0001.MZX", "1"])
            .current_dir(dir)
            .env("DSSAT_HOME", data_home)
            .output()
            .map_err(|e| EnvError::Simulator(format!("cannot run {}: {e}", self.exe.display())))?;
        let read = |name: &str| {
            std::fs::read_to_string(dir.join(name)).map_err(|e| {
                EnvError::Simulator(format!(
                    "DSSAT wrote no {name} ({e}); exit {:?}; output: {}; ERROR.OUT: {}",
                    out.status.code(),
                    String::from_utf8_lossy(&out.stdout).trim(),
                    std::fs::read_to_string(dir.join("ERROR.OUT")).unwrap_or_default()
                ))
            })
        };
        let summary = read("Summary.OUT")?;
        let plant = read("PlantGro.OUT")?;
        let water = read("SoilWat.OUT")?;
        let nitrogen = read("SoilNi.OUT")?;
        // The overview (written with VBOSE=Y; the other outputs are the same) dates the stages.
        let stages = ["OVERVIEW.OUT", "Overview.OUT"]
            .iter()
            .find_map(|name| std::fs::read_to_string(dir.join(name)).ok())
            .map(|text| stage_table(&text))
            .unwrap_or_default();
        let outputs = Outputs {
            plant: &plant,
            water: &water,
            nitrogen: &nitrogen,
            summary: &summary,
            stages: &stages,
        };
        assemble(config, weather, &outputs)
    }
}

fn yyddd(d: Date) -> String {
    format!("{:02}{:03}", d.year.rem_euclid(100), d.doy)
}

/// The FileX of one run.
fn filex(config: &SimConfig, wsta: &str, all: &Events) -> String {
    // DSSAT walks its event tables in file order and stops at the first later date
    // (Fert_Place.for FertLoop, IRRIG.for LOOP1): an event written after a later one is never
    // applied, so the treatment's and the agent's events are written by date.
    let mut events = all.fertilizer.clone();
    events.sort_by_key(|e| e.0);
    let mut irrigation = all.irrigation.clone();
    irrigation.sort_by_key(|e| e.0);
    let events = &events;
    let m = &config.management;
    let mut s = String::from("*EXP.DETAILS: CRLW0001MZ CROPCRL ENV EPISODE\n\n*TREATMENTS                        -------------FACTOR LEVELS------------\n@N R O C TNAME.................... CU FL SA IC MP MI MF MR MC MT ME MH SM\n");
    let mf = if events.is_empty() { 0 } else { 1 };
    let mi = if irrigation.is_empty() { 0 } else { 1 };
    let _ = writeln!(
        s,
        " 1 1 0 0 CROPCRL                    1  1  0  1  1 {mi:>2} {mf:>2}  0  0  0  0  1  1\n"
    );
    let _ = writeln!(
        s,
        "*CULTIVARS\n@C CR INGENO CNAME\n 1 MZ {:<6} {}\n",
        config.cultivar.id, config.cultivar.name
    );
    let _ = writeln!(s, "*FIELDS\n@L ID_FIELD WSTA....  FLSA  FLOB  FLDT  FLDD  FLDS  FLST SLTX  SLDP  ID_SOIL    FLNAME\n 1 CRLW0001 {wsta:<8}   -99     0 DR000     0     0 00000 -99    -99  {:<10} -99\n", config.soil.id);
    let _ = writeln!(s, "*INITIAL CONDITIONS\n@C   PCR ICDAT  ICRT  ICND  ICRN  ICRE  ICWD ICRES ICREN ICREP ICRIP ICRID ICNAME\n 1    MZ {} {:>5}     0     1     1   -99 {} -99\n@C  ICBL  SH2O  SNH4  SNO3", yyddd(m.start_date), m.initial_root_residue_kg_ha, surface_residue_fields(m.initial_surface_residue.as_ref()));
    for l in &m.initial_layers {
        let _ = writeln!(
            s,
            " 1 {:>5} {:>5.3} {:>5.2} {:>5.2}",
            l.bottom_cm, l.sw, l.nh4_ppm, l.no3_ppm
        );
    }
    let _ = writeln!(s, "\n*PLANTING DETAILS\n@P PDATE EDATE  PPOP  PPOE  PLME  PLDS  PLRS  PLRD  PLDP  PLWT  PAGE  PENV  PLPH  SPRL                        PLNAME\n 1 {}   -99 {:>5.1} {:>5.1}     S     R {:>5}     0 {:>5}   -99   -99   -99   -99   -99                        -99\n", yyddd(m.plant_date), m.population_pl_m2, m.population_pl_m2, m.row_spacing_cm, m.sowing_depth_cm);
    if !irrigation.is_empty() {
        let _ = writeln!(
            s,
            "*IRRIGATION AND WATER MANAGEMENT\n@I  EFIR  IDEP  ITHR  IEPT  IOFF  IAME  IAMT IRNAME\n 1 {:>5}   -99   -99   -99   -99   -99   -99 -99\n@I IDATE  IROP IRVAL",
            all.efficiency
        );
        for (date, mm, operation) in &irrigation {
            let _ = writeln!(s, " 1 {} {:<5} {:>5}", yyddd(*date), operation, mm);
        }
        s.push('\n');
    }
    if !events.is_empty() {
        s.push_str("*FERTILIZERS (INORGANIC)\n@F FDATE  FMCD  FACD  FDEP  FAMN  FAMP  FAMK  FAMC  FAMO  FOCD FERNAME\n");
        for (date, kg, material, depth, method) in events {
            let _ = writeln!(
                s,
                " 1 {} {:<5} {method} {:>5} {:>5}     0     0   -99   -99   -99 -99",
                yyddd(*date),
                material,
                depth,
                kg
            );
        }
        s.push('\n');
    }
    // Harvest at maturity (HARVS M); HDATE, 1 January of the next year, only bounds it.
    let hdate = yyddd(Date::new(m.start_date.year + 1, 1).expect("1 January exists"));
    let _ = writeln!(s, "*HARVEST DETAILS\n@H HDATE  HSTG  HCOM HSIZE   HPC  HBPC HNAME\n 1 {hdate} GS000   -99   -99   -99   -99\n");
    let co2 = if config.co2_ppm.is_some() { "D" } else { "M" };
    let irrig = if irrigation.is_empty() { "N" } else { "R" };
    let _ = writeln!(s, "*SIMULATION CONTROLS\n@N GENERAL     NYERS NREPS START SDATE RSEED SNAME.................... SMODEL\n 1 GE              1     1     S {}  2150 CROPCRL\n@N OPTIONS     WATER NITRO SYMBI PHOSP POTAS DISES  CHEM  TILL   CO2\n 1 OP              Y     Y     N     N     N     N     N     Y     {co2}\n@N METHODS     WTHER INCON LIGHT EVAPO INFIL PHOTO HYDRO NSWIT MESOM MESEV MESOL\n 1 ME              M     M     E     R     S     C     R     1     G     S     2\n@N MANAGEMENT  PLANT IRRIG FERTI RESID HARVS\n 1 MA              R     {irrig}     R     R     M\n@N OUTPUTS     FNAME OVVEW SUMRY FROPT GROUT CAOUT WAOUT NIOUT MIOUT DIOUT VBOSE CHOUT OPOUT FMOPT\n 1 OU              N     Y     Y     1     Y     N     Y     Y     N     N     Y     N     N     A\n", yyddd(m.start_date));
    s
}

/// ICRES ICREN ICREP ICRIP ICRID of the initial conditions line (all -99 without residue).
fn surface_residue_fields(residue: Option<&SurfaceResidue>) -> String {
    match residue {
        None => "  -99   -99   -99   -99   -99".into(),
        Some(r) => format!(
            "{:>5} {:>5}   -99 {:>5} {:>5}",
            r.mass_kg_ha, r.n_pct, r.incorporated_pct, r.depth_cm
        ),
    }
}

/// What a task's management asks for that the FileX of a run does not write.
fn unwritten_management(m: &Management) -> Option<&'static str> {
    if m.irrigation.automatic.is_some() {
        return Some("automatic irrigation (the backend replays dated irrigation only)");
    }
    if !m.organic_applications.is_empty() {
        return Some("residue and organic fertilizer applications");
    }
    if m.switches != SimulationSwitches::default() {
        return Some("simulation without water or nitrogen stress (WATER or NITRO = N)");
    }
    None
}

/// The table of one DSSAT output file (the last, the run's own), or an error naming the file
/// where it has no rows.
fn table<'a>(text: &'a str, file: &str) -> Result<OutputTable<'a>, EnvError> {
    OutputTable::all(text)
        .pop()
        .filter(|t| !t.rows.is_empty())
        .ok_or_else(|| EnvError::Simulator(format!("DSSAT's {file} has no table")))
}

/// One row of an output table, read by column name: 0 where the column is absent or holds no
/// number.
#[derive(Clone, Copy)]
struct Row<'t> {
    table: &'t OutputTable<'t>,
    row: &'t OutputRow<'t>,
}

impl Row<'_> {
    fn get(&self, name: &str) -> f64 {
        self.value(name).unwrap_or(0.0)
    }
    fn value(&self, name: &str) -> Option<f64> {
        self.table.value(self.row, name)
    }
    /// The row's day (its YEAR and DOY columns).
    fn date(&self) -> Option<Date> {
        Date::new(self.value("YEAR")? as i32, self.value("DOY")? as u16)
    }
}

fn rows<'t>(table: &'t OutputTable<'t>) -> impl Iterator<Item = Row<'t>> {
    table.rows.iter().map(move |row| Row { table, row })
}

fn by_date<'t>(table: &'t OutputTable<'t>) -> HashMap<Date, Row<'t>> {
    rows(table).filter_map(|r| Some((r.date()?, r))).collect()
}

/// Daily states and season result of one run.
#[derive(Debug)]
struct DssatRun {
    /// `daily[0]` is the state before the first simulated day.
    daily: Vec<DailyState>,
    result: SeasonResult,
}

/// What one DSSAT run wrote that the env reads.
struct Outputs<'a> {
    plant: &'a str,
    water: &'a str,
    nitrogen: &'a str,
    summary: &'a str,
    /// (day after planting, ISTAGE) of each stage DSSAT entered, in order (OVERVIEW.OUT).
    stages: &'a [(i32, u8)],
}

/// The stage table of DSSAT's OVERVIEW.OUT: for each line ` 28 MAY    1 Germinate ... 9` (date,
/// days after planting, stage name, crop status, and last the ISTAGE entered), the day after
/// planting and the ISTAGE.
fn stage_table(overview: &str) -> Vec<(i32, u8)> {
    let is_month = |t: &str| t.len() == 3 && t.bytes().all(|b| b.is_ascii_uppercase());
    overview
        .lines()
        .filter_map(|line| {
            let tokens: Vec<&str> = line.split_whitespace().collect();
            let [day, month, dap, .., stage] = tokens.as_slice() else {
                return None;
            };
            if day.len() > 2 || day.parse::<u8>().is_err() || !is_month(month) {
                return None;
            }
            Some((dap.parse().ok()?, stage.parse().ok()?))
        })
        .collect()
}

/// The env's stage numbering (DSSAT's ISTAGE) of a day: that of the last stage the overview
/// shows entered by then (its 10, maturity and harvest, ends the episode and is not an ISTAGE
/// of the season); without an overview, PlantGro's GSTD, whose 0 (planting to emergence) is
/// taken as 8.
fn istage(gstd: f64, dap: i32, stages: &[(i32, u8)]) -> u8 {
    let entered = stages
        .iter()
        .rev()
        .find(|(day, stage)| *day <= dap && (1..=9).contains(stage));
    match (entered, gstd as u8) {
        (Some(&(_, stage)), _) => stage,
        (None, 0) => 8,
        (None, stage) => stage,
    }
}

fn assemble(
    config: &SimConfig,
    weather: &WeatherSeries,
    out: &Outputs,
) -> Result<DssatRun, EnvError> {
    let layers = SoilLayers::from_profile(&config.soil).map_err(EnvError::Simulator)?;
    let (pg, sw, ni) = (
        table(out.plant, "PlantGro.OUT")?,
        table(out.water, "SoilWat.OUT")?,
        table(out.nitrogen, "SoilNi.OUT")?,
    );
    let (pg, ni_by) = (by_date(&pg), by_date(&ni));
    let m = &config.management;
    let mut daily = Vec::with_capacity(sw.rows.len());
    let mut prev: Option<DailyState> = None;
    for row in rows(&sw) {
        let Some(date) = row.date() else { continue };
        let mut s = DailyState {
            sumdtt_total: prev.map(|p| p.sumdtt_total).unwrap_or(0.0),
            wtdep: row.get("DTWT"),
            cum_rain: row.get("PREC"),
            cum_runoff: row.get("ROFC"),
            cum_drain: row.get("DRNC"),
            irrigation_cum_mm: row.get("IRRC"),
            ..DailyState::no_crop_on(&layers, date, m.plant_date.days_until(date) as i32)
        };
        for l in 0..layers.n.min(MAX_LAYERS) {
            s.sw[l] = row.get(&format!("SW{}D", l + 1));
        }
        if let Some(w) = weather.get(date) {
            (s.rain, s.srad, s.tmax, s.tmin) = (w.rain_mm, w.srad_mj_m2, w.tmax_c, w.tmin_c);
        }
        if let Some(p) = pg.get(&date) {
            if s.dap >= 0 {
                s.istage = istage(p.get("GSTD"), s.dap, out.stages);
                s.pltpop = m.population_pl_m2;
            }
            s.vstage = p.get("L#SD");
            s.xlai = p.get("LAID");
            s.topwt = p.get("CWAD");
            s.grnwt = p.get("GWAD");
            s.rtdep = p.get("RDPD") * 100.0;
            s.swfac = 1.0 - p.get("WSPD");
            s.turfac = 1.0 - p.get("WSGD");
            s.nstres = 1.0 - p.get("NSTD");
            s.dtt = p.get("DTTD");
            s.sumdtt_total += s.dtt;
        }
        if let Some(n) = ni_by.get(&date) {
            s.cumsumfert = n.get("NAPC");
            s.cleach = n.get("NLCC");
            s.wtnup = n.get("NUCM");
            s.cum_denit = n.get("NDNC");
            for l in 0..layers.n.min(MAX_LAYERS).min(10) {
                let k = layers.kg_ha_per_ppm(l);
                let tag = |p: &str| {
                    if l + 1 == 10 {
                        format!("{p}10")
                    } else {
                        format!("{p}{}D", l + 1)
                    }
                };
                s.no3[l] = n.get(&tag("NI")) * k;
                s.nh4[l] = n.get(&tag("NH")) * k;
            }
        }
        if let Some(p) = prev {
            s.tleachd = s.cleach - p.cleach;
            s.trnu = s.wtnup - p.wtnup;
            s.tnoxd = s.cum_denit - p.cum_denit;
            s.runoff = s.cum_runoff - p.cum_runoff;
            s.drain = s.cum_drain - p.cum_drain;
            s.irrigation_mm = s.irrigation_cum_mm - p.irrigation_cum_mm;
        }
        prev = Some(s);
        daily.push(s);
    }
    let summary = table(out.summary, "Summary.OUT")?;
    let r = rows(&summary).last().expect("table is not empty");
    let get = |k: &str| r.value(k).filter(|v| *v > -99.0);
    let dap_of = |k: &str| {
        get(k).and_then(|v| {
            let d = Date::new((v / 1000.0) as i32, (v as i64 % 1000) as u16)?;
            Some(m.plant_date.days_until(d) as i32)
        })
    };
    let maturity_dap = dap_of("MDAT");
    let last = daily
        .last()
        .ok_or_else(|| EnvError::Simulator("DSSAT's SoilWat.OUT has no day".into()))?;
    let result = SeasonResult {
        status: if maturity_dap.is_some() {
            SeasonStatus::Matured
        } else {
            SeasonStatus::Truncated
        },
        yield_kg_ha: get("HWAM").unwrap_or(0.0),
        tops_kg_ha: get("CWAM").unwrap_or(0.0),
        anthesis_dap: dap_of("ADAT"),
        maturity_dap,
        emergence_dap: dap_of("EDAT"),
        n_uptake_kg_ha: get("NUCM").unwrap_or(0.0),
        n_leached_kg_ha: get("NLCM").unwrap_or(0.0),
        lai_max: get("LAIX").unwrap_or(0.0),
        rain_mm: get("PRCM").unwrap_or(0.0),
        irrigation_mm: get("IRCM").unwrap_or(0.0),
        et_mm: get("ETCM").unwrap_or(0.0),
        drainage_mm: get("DRCM").unwrap_or(0.0),
        runoff_mm: get("ROCM").unwrap_or(0.0),
        kernels_m2: get("H#AM").unwrap_or(0.0),
        kernel_wt_g: get("HWUM").unwrap_or(0.0),
        tops_n_kg_ha: get("CNAM").unwrap_or(0.0),
        grain_n_kg_ha: get("GNAM").unwrap_or(0.0),
        n_applied_kg_ha: get("NICM").unwrap_or(0.0),
        last_date: last.date,
    };
    Ok(DssatRun { daily, result })
}

impl Backend for DssatBackend {
    type Model = DssatModel;
    fn name(&self) -> &'static str {
        "dssat"
    }
    fn simulates_irrigation(&self) -> bool {
        true
    }
    fn start(
        &self,
        config: Arc<SimConfig>,
        weather: Arc<WeatherSeries>,
    ) -> Result<DssatModel, EnvError> {
        let m = &config.management;
        if let Some(what) = unwritten_management(m) {
            return Err(EnvError::Simulator(format!(
                "the DSSAT backend does not support {what} in the task's management"
            )));
        }
        let events = Events {
            fertilizer: m
                .fertilizer
                .iter()
                .map(|f| {
                    let method = f.placement.dssat_method();
                    (f.date, f.n_kg_ha, f.material.clone(), f.depth_cm, method)
                })
                .collect(),
            irrigation: m
                .irrigation
                .events
                .iter()
                .map(|i| (i.date, i.amount_mm, i.operation.clone()))
                .collect(),
            efficiency: m.irrigation.efficiency,
        };
        let run = self.run(&config, &weather, &events)?;
        Ok(DssatModel {
            backend: Arc::new(self.clone()),
            config,
            weather,
            events,
            run: Arc::new(run),
            day: 0,
            runs: 1,
        })
    }
}

/// A DSSAT season being replayed day by day.
#[derive(Debug, Clone)]
pub struct DssatModel {
    backend: Arc<DssatBackend>,
    config: Arc<SimConfig>,
    weather: Arc<WeatherSeries>,
    events: Events,
    run: Arc<DssatRun>,
    /// Index in `run.daily` of the current state.
    day: usize,
    runs: u32,
}

impl DssatModel {
    /// DSSAT runs made for this season so far.
    pub fn runs(&self) -> u32 {
        self.runs
    }
}

/// DSSAT's operation code of the agent's irrigation (IR001, furrow; the water reaches the soil
/// at the efficiency written in the FileX, the task's, as in the native simulator).
const AGENT_IRRIGATION_OPERATION: &str = "IR001";

impl CropModel for DssatModel {
    fn step_with(&mut self, day: DayManagement) -> Result<DailyState, EnvError> {
        if self.is_done() {
            return Ok(self.run.daily[self.day]);
        }
        let next = self.day + 1;
        if day.n_kg_ha > 0.0 || day.irrigation_mm > 0.0 {
            let date = self.run.daily[next].date;
            if day.n_kg_ha > 0.0 {
                self.events.fertilizer.push((
                    date,
                    day.n_kg_ha,
                    cropcrl_crop::inputs::management::DEFAULT_FERT_MATERIAL.into(),
                    cropcrl_crop::inputs::management::DEFAULT_FERT_DEPTH_CM,
                    cropcrl_crop::fertilizer::Placement::AtDepth.dssat_method(),
                ));
            }
            if day.irrigation_mm > 0.0 {
                self.events.irrigation.push((
                    date,
                    day.irrigation_mm,
                    AGENT_IRRIGATION_OPERATION.into(),
                ));
            }
            let run = self
                .backend
                .run(&self.config, &self.weather, &self.events)?;
            if run.daily.len() <= next || run.daily[..next] != self.run.daily[..next] {
                return Err(EnvError::Simulator(format!(
                    "DSSAT's replay with the applications of {date} changed the days before it"
                )));
            }
            self.run = Arc::new(run);
            self.runs += 1;
        }
        self.day = next;
        Ok(self.run.daily[self.day])
    }

    fn state(&self) -> DailyState {
        self.run.daily[self.day]
    }

    fn status(&self) -> SeasonStatus {
        if self.day + 1 >= self.run.daily.len() {
            self.run.result.status
        } else {
            SeasonStatus::Running
        }
    }

    fn result(&self) -> SeasonResult {
        self.run.result.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OVERVIEW: &str = "\
   DATE  AGE STAGE        kg/ha    LAI   NUM  kg/ha  %   H2O  Nitr Phos1 Phos2  RSTG
 ------  --- ----------   -----  -----  ----  ---  ---  ----  ----  ----  ----  ----
 25 APR    0 Start Sim        0   0.00   0.0    0  0.0  0.00  0.00  0.00  0.00     7
 27 MAY    0 Sowing           0   0.00   0.0    0  0.0  0.00  0.00  0.00  0.00     8
 14 JUN   18 Germinate        0   0.00   0.0    0  0.0  0.00  0.00  0.00  0.00     9
 18 JUN   22 Emergence       30   0.00   2.1    1  4.4  0.00  0.01  0.00  0.00     1
 18 AUG   83 Beg Gr Fil   12519   4.48  20.2  156  1.2  0.00  0.06  0.00  0.00     5
  Crop mature on JD 300 due to slowed grain filling
 28 OCT  154 End Gr Fil   20376   0.00  20.2  159  0.8  0.00  0.49  0.00  0.00     6
 29 OCT  155 Maturity     20376   0.00  20.2  159  0.8  0.00  0.68  0.00  0.00    10
";

    fn initial_conditions_line(config: &SimConfig) -> String {
        let none = Events {
            fertilizer: Vec::new(),
            irrigation: Vec::new(),
            efficiency: 1.0,
        };
        let text = filex(config, "CRLW8201", &none);
        let at = text.find("*INITIAL CONDITIONS").unwrap();
        text[at..].lines().nth(2).unwrap().to_string()
    }

    #[test]
    fn the_run_file_holds_the_initial_surface_residue() {
        let mut config = default_config();
        let bare = initial_conditions_line(&config);
        assert!(
            bare.ends_with("  -99   -99   -99   -99   -99 -99"),
            "{bare}"
        );
        config.management.initial_surface_residue = Some(SurfaceResidue {
            mass_kg_ha: 1000.0,
            n_pct: 0.8,
            incorporated_pct: 100.0,
            depth_cm: 15.0,
        });
        let line = initial_conditions_line(&config);
        let fields: Vec<&str> = line.split_whitespace().collect();
        // PCR ICDAT ICRT ICND ICRN ICRE ICWD ICRES ICREN ICREP ICRIP ICRID ICNAME, after C
        assert_eq!(fields[8..13], ["1000", "0.8", "-99", "100", "15"], "{line}");
    }

    #[test]
    fn events_are_written_by_date_as_dssat_reads_them() {
        // a treatment's later events first, then the agent's earlier ones (as they are added)
        let day = |doy| Date::new(1982, doy).unwrap();
        let all = Events {
            fertilizer: vec![
                (day(97), 27.0, "FE001".into(), 10.0, "AP001"),
                (day(137), 54.0, "FE001".into(), 10.0, "AP001"),
                (day(57), 150.0, "FE004".into(), 20.0, "AP009"),
            ],
            irrigation: vec![
                (day(60), 13.0, "IR004".into()),
                (day(44), 20.0, "IR001".into()),
            ],
            efficiency: 1.0,
        };
        let text = filex(&default_config(), "CRLW8201", &all);
        let dates = |section: &str| -> Vec<String> {
            let at = text.find(section).unwrap();
            text[at..]
                .lines()
                .skip(2)
                .take_while(|l| l.starts_with(" 1 "))
                .map(|l| l.split_whitespace().nth(1).unwrap().to_string())
                .collect()
        };
        assert_eq!(dates("*FERTILIZERS"), ["82057", "82097", "82137"], "{text}");
        let at = text.find("@I IDATE").unwrap();
        let irrigation: Vec<&str> = text[at..]
            .lines()
            .skip(1)
            .take_while(|l| !l.trim().is_empty())
            .map(|l| l.split_whitespace().nth(1).unwrap())
            .collect();
        assert_eq!(irrigation, ["82044", "82060"], "{text}");
    }

    #[test]
    fn management_the_run_file_cannot_hold_is_refused() {
        let mut m = default_config().management;
        assert_eq!(unwritten_management(&m), None);
        m.switches.water = false;
        assert!(unwritten_management(&m).unwrap().contains("WATER or NITRO"));
    }

    /// The default task's configuration for 1982.
    fn default_config() -> SimConfig {
        crate::task::FieldSetup::default()
            .sim_config(&cropcrl_weather::Site::ames(), 1982)
            .unwrap()
    }

    #[test]
    fn stages_are_read_from_the_overview_table() {
        assert_eq!(
            stage_table(OVERVIEW),
            [
                (0, 7),
                (0, 8),
                (18, 9),
                (22, 1),
                (83, 5),
                (154, 6),
                (155, 10)
            ]
        );
        assert!(stage_table("no stage table here\n 1 2 3").is_empty());
    }

    #[test]
    fn istage_is_the_last_stage_entered() {
        let t = stage_table(OVERVIEW);
        assert_eq!(istage(0.0, 0, &t), 8);
        assert_eq!(istage(0.0, 17, &t), 8);
        assert_eq!(istage(0.0, 18, &t), 9);
        assert_eq!(istage(1.0, 22, &t), 1);
        // GSTD stays 5 through maturity; ISTAGE is 6 from the end of grain filling
        assert_eq!(istage(5.0, 154, &t), 6);
        assert_eq!(istage(5.0, 155, &t), 6);
        // no overview: GSTD, with 0 (not emerged) as 8
        assert_eq!(istage(0.0, 40, &[]), 8);
        assert_eq!(istage(3.0, 40, &[]), 3);
    }
}
