//! Turning command-line choices into simulator inputs: weather, soil, cultivar, management.
//! Everything has an embedded default, so no file is ever required.

use anyhow::{bail, Context, Result};
use cropcrl_crop::fertilizer::Placement;
use cropcrl_crop::inputs::cul_eco;
use cropcrl_crop::inputs::management::{DEFAULT_FERT_DEPTH_CM, DEFAULT_FERT_MATERIAL};
use cropcrl_crop::inputs::sol;
use cropcrl_crop::{Cultivar, Ecotype, FertilizerEvent, Management, SimConfig, SoilProfile};
use cropcrl_weather::scenario::Scenario;
use cropcrl_weather::wth::{self, MissingPolicy, ReadOptions};
use cropcrl_weather::{wgen, Date, Site, WeatherSeries};
use std::path::{Path, PathBuf};

/// Day of year on which simulations start by default (the reference set-up).
pub const DEFAULT_START_DOY: u16 = 115;
/// Day of year of planting by default (the reference set-up).
pub const DEFAULT_PLANT_DOY: u16 = 147;
/// Plants per m2 by default.
pub const DEFAULT_POPULATION: f64 = 7.5;
/// First year of seasons generated with `--wgen-seed`.
pub const WGEN_YEAR: i32 = 2001;

/// Where the weather of a season comes from.
#[derive(Debug, Clone)]
pub enum WeatherSource {
    File(std::path::PathBuf),
    /// One year from the embedded Ames WGEN parameters.
    Wgen(u64),
}

/// Read or generate the weather, then apply the scenario.
pub fn load_weather(
    source: &WeatherSource,
    scenario: Option<&Scenario>,
    fill_missing: bool,
) -> Result<WeatherSeries> {
    let mut series = match source {
        WeatherSource::File(path) => {
            let opts = ReadOptions {
                missing: if fill_missing {
                    MissingPolicy::Fill
                } else {
                    MissingPolicy::Error
                },
            };
            wth::read_file(path, &opts).map_err(|e| {
                let hint = !fill_missing && !matches!(e, dssat_format::FormatError::Io { .. });
                anyhow::anyhow!(
                    "{e}{}",
                    if hint {
                        "\n(pass --fill-missing to repair missing or duplicated records explicitly)"
                    } else {
                        ""
                    }
                )
            })?
        }
        WeatherSource::Wgen(seed) => wgen::generate(
            &wgen::WgenParams::ames(),
            &Site::ames(),
            WGEN_YEAR,
            1,
            *seed,
        ),
    };
    if let Some(s) = scenario {
        s.apply_to_series(&mut series).map_err(|e| match source {
            WeatherSource::File(path) => anyhow::anyhow!("{}: {e}", path.display()),
            WeatherSource::Wgen(seed) => anyhow::anyhow!("WGEN weather of seed {seed}: {e}"),
        })?;
    }
    Ok(series)
}

/// Parse a scenario option (`none` or empty means no change).
pub fn parse_scenario(text: &str) -> Result<Option<Scenario>> {
    let t = text.trim();
    if t.is_empty() || t.eq_ignore_ascii_case("none") {
        return Ok(None);
    }
    let s: Scenario = t
        .parse()
        .map_err(|e| anyhow::anyhow!("scenario {t:?}: {e}"))?;
    Ok(Some(s))
}

/// The soil and cultivar of every command that simulates seasons (`season`, `validate`,
/// `simulate`, `train`, `evaluate`, `crl`); stored flat in a run's `run.json`. Unset: the
/// embedded Clarion loam ISUV950008 and cultivar IB1052 "DK 611" (their command line:
/// [`crate::cli::FieldArgs`]).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FieldOptions {
    /// Soil profile file (.SOL).
    pub soil: Option<PathBuf>,
    /// Profile id inside `soil`.
    pub profile: Option<String>,
    /// Cultivar id (with `genotype_dir`).
    pub cultivar: Option<String>,
    /// Folder holding MZCER048.CUL and MZCER048.ECO.
    pub genotype_dir: Option<PathBuf>,
}

impl FieldOptions {
    /// The soil profile these options name ([`load_soil`]).
    pub fn load_soil(&self) -> Result<SoilProfile> {
        load_soil(self.soil.as_deref(), self.profile.as_deref())
    }

    /// The cultivar and ecotype these options name ([`load_cultivar`]).
    pub fn load_cultivar(&self) -> Result<(Cultivar, Ecotype)> {
        load_cultivar(self.cultivar.as_deref(), self.genotype_dir.as_deref())
    }

    /// The same options with their two paths passed through `f` (e.g. made absolute).
    pub fn map_paths(&self, f: impl Fn(&Path) -> PathBuf) -> Self {
        FieldOptions {
            soil: self.soil.as_deref().map(&f),
            genotype_dir: self.genotype_dir.as_deref().map(&f),
            ..self.clone()
        }
    }
}

/// The soil profile: `id` from `file`, or the embedded ISUV950008.
pub fn load_soil(file: Option<&Path>, id: Option<&str>) -> Result<SoilProfile> {
    match file {
        Some(f) => {
            let id = id.unwrap_or("ISUV950008");
            let soil = sol::read_profile(f, id)?;
            for r in &soil.repaired {
                eprintln!("repaired: {r}");
            }
            Ok(soil)
        }
        None => {
            if let Some(id) = id {
                if id != "ISUV950008" {
                    bail!("soil profile {id} is not embedded; give the .SOL file with --soil");
                }
            }
            Ok(SoilProfile::isuv950008())
        }
    }
}

/// Cultivar and its ecotype: from `MZCER048.CUL`/`.ECO` in `genotype_dir`, or embedded IB1052.
pub fn load_cultivar(id: Option<&str>, genotype_dir: Option<&Path>) -> Result<(Cultivar, Ecotype)> {
    match genotype_dir {
        Some(dir) => {
            let id = id.unwrap_or("IB1052");
            let cul = find_genotype_file(dir, "CUL")?;
            let eco = find_genotype_file(dir, "ECO")?;
            let c = cul_eco::read_cultivar(&cul, id)?;
            let e = cul_eco::read_ecotype(&eco, &c.ecotype_id)?;
            Ok((c, e))
        }
        None => {
            if let Some(id) = id {
                if id != "IB1052" {
                    bail!(
                        "cultivar {id} is not embedded; give the folder of MZCER048.CUL/.ECO with --genotype-dir"
                    );
                }
            }
            Ok((Cultivar::ib1052(), Ecotype::ib0001()))
        }
    }
}

fn find_genotype_file(dir: &Path, ext: &str) -> Result<std::path::PathBuf> {
    let p = dir.join(format!("MZCER048.{ext}"));
    if p.exists() {
        return Ok(p);
    }
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))?;
    for e in entries.flatten() {
        let path = e.path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.to_ascii_uppercase().starts_with("MZCER")
            && name.to_ascii_uppercase().ends_with(ext)
        {
            return Ok(path);
        }
    }
    bail!("no MZCER*.{ext} file in {}", dir.display())
}

/// Parse `--fert DAP:KG[,DAP:KG...]` (`none` = no fertilizer).
pub fn parse_fert(
    text: &str,
    plant_date: Date,
    material: &str,
    depth_cm: f64,
) -> Result<Vec<FertilizerEvent>> {
    check_fert_material(material)?;
    let t = text.trim();
    if t.is_empty() || t.eq_ignore_ascii_case("none") {
        return Ok(Vec::new());
    }
    let mut events = Vec::new();
    for item in t.split(',') {
        let (dap, kg) = item
            .split_once(':')
            .with_context(|| format!("fertilizer {item:?}: expected DAP:KG, e.g. 0:150"))?;
        let dap: i64 = dap.trim().parse().with_context(|| {
            format!("fertilizer {item:?}: DAP {dap:?} is not a whole number of days")
        })?;
        let kg: f64 = kg
            .trim()
            .parse()
            .with_context(|| format!("fertilizer {item:?}: amount {kg:?} is not a number"))?;
        if !(0.0..=2000.0).contains(&kg) {
            bail!("fertilizer {item:?}: amount must be 0..2000 kg N/ha");
        }
        if !(-200..=400).contains(&dap) {
            bail!("fertilizer {item:?}: DAP must be within -200..400 days of planting");
        }
        events.push(FertilizerEvent {
            date: plant_date.add_days(dap),
            n_kg_ha: kg,
            material: material.to_string(),
            depth_cm,
            placement: Placement::AtDepth,
        });
    }
    Ok(events)
}

/// A DSSAT fertilizer material with N (`FE004`); the error lists the known codes.
pub fn check_fert_material(material: &str) -> Result<()> {
    if cropcrl_crop::fertilizer::n_forms(material).is_none() || material.trim().is_empty() {
        bail!(
            "unknown fertilizer material {material:?}; the known DSSAT codes with N are: {}",
            cropcrl_crop::fertilizer::material_codes()
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(())
}

/// Every fertilizer date within the days the season can simulate: from `start` to the last
/// day of weather (an application outside them would silently never happen).
fn check_fert_dates(
    events: &[FertilizerEvent],
    plant: Date,
    start: Date,
    weather_end: Date,
) -> Result<()> {
    for e in events {
        let dap = plant.days_until(e.date);
        if e.date < start {
            bail!(
                "fertilizer at DAP {dap} ({}) is before the simulation starts ({start}): it \
                 would never be applied",
                e.date
            );
        }
        if e.date > weather_end {
            bail!(
                "fertilizer at DAP {dap} ({}) is after the weather ends ({weather_end}), so \
                 after the season ends: it would never be applied",
                e.date
            );
        }
    }
    Ok(())
}

/// Options that define one season (shared by `season` and its `--batch` rows).
#[derive(Debug, Clone)]
pub struct SeasonSpec {
    pub weather: WeatherSource,
    pub start_date: Option<Date>,
    pub plant_date: Option<Date>,
    pub population_pl_m2: f64,
    pub fert: String,
    pub fert_material: String,
    pub fert_depth_cm: f64,
    pub scenario: Option<Scenario>,
    /// A complete management (e.g. from a FileX treatment); when set, the date, population
    /// and fertilizer fields above are ignored.
    pub management: Option<Management>,
}

impl Default for SeasonSpec {
    fn default() -> Self {
        SeasonSpec {
            weather: WeatherSource::Wgen(0),
            start_date: None,
            plant_date: None,
            population_pl_m2: DEFAULT_POPULATION,
            fert: "none".into(),
            fert_material: DEFAULT_FERT_MATERIAL.into(),
            fert_depth_cm: DEFAULT_FERT_DEPTH_CM,
            scenario: None,
            management: None,
        }
    }
}

/// Build the management of a season on `weather` (dates default to DOY 115 / 147 of its first year).
pub fn management(spec: &SeasonSpec, weather: &WeatherSeries) -> Result<Management> {
    if let Some(m) = &spec.management {
        return Ok(m.clone());
    }
    let year = weather.first_date().year;
    if spec.start_date.is_none() && weather.last_date().year > year {
        // a file of many years: say which one is simulated
        eprintln!(
            "note: the weather covers {year}-{}; simulating {year} (give --start-date and \
             --plant-date for another year)",
            weather.last_date().year
        );
    }
    // Default start: DOY 115, or the first day with weather when the file starts later.
    let start = spec.start_date.unwrap_or_else(|| {
        Date::new(year, DEFAULT_START_DOY)
            .expect("valid doy")
            .max(weather.first_date())
    });
    let plant = spec
        .plant_date
        .unwrap_or_else(|| Date::new(start.year, DEFAULT_PLANT_DOY).expect("valid doy"));
    if plant < start {
        bail!("planting date {plant} is before the simulation start {start}");
    }
    if !(0.1..=30.0).contains(&spec.population_pl_m2) {
        bail!(
            "population {} pl/m2 is outside 0.1..30",
            spec.population_pl_m2
        );
    }
    if !(0.0..=100.0).contains(&spec.fert_depth_cm) {
        bail!(
            "fertilizer depth {} cm is outside 0..=100 cm (0 is the surface)",
            spec.fert_depth_cm
        );
    }
    let mut m = Management::ames_reference(start.year, spec.population_pl_m2);
    m.start_date = start;
    m.plant_date = plant;
    m.fertilizer = parse_fert(&spec.fert, plant, &spec.fert_material, spec.fert_depth_cm)?;
    check_fert_dates(&m.fertilizer, plant, start, weather.last_date())?;
    Ok(m)
}

/// The full simulator configuration for a season.
pub fn sim_config(
    spec: &SeasonSpec,
    weather: &WeatherSeries,
    soil: &SoilProfile,
    cultivar: &(Cultivar, Ecotype),
) -> Result<SimConfig> {
    Ok(SimConfig {
        site: weather.site.clone(),
        soil: soil.clone(),
        cultivar: cultivar.0.clone(),
        ecotype: cultivar.1.clone(),
        management: management(spec, weather)?,
        co2_ppm: None,
    })
}

/// Refuse a weather file whose defects fall inside the simulated season (from the start date
/// on), the way DSSAT stops on them; defects before the start do not affect the season.
pub fn check_season_weather(spec: &SeasonSpec) -> Result<()> {
    let WeatherSource::File(path) = &spec.weather else {
        return Ok(());
    };
    for d in cropcrl_weather::defects::inspect_file(path)? {
        if !d.kind.blocks_reading() {
            continue;
        }
        let day = defect_date(&d.kind);
        let start = spec
            .start_date
            .or_else(|| day.and_then(|x| Date::new(x.year, DEFAULT_START_DOY)));
        if let (Some(day), Some(start)) = (day, start) {
            if day >= start {
                bail!("weather defect inside the season: {d}");
            }
        }
    }
    Ok(())
}

fn defect_date(kind: &cropcrl_weather::defects::DefectKind) -> Option<Date> {
    use cropcrl_weather::defects::DefectKind as K;
    match kind {
        K::BlankField { date, .. }
        | K::MissingValue { date, .. }
        | K::DuplicateDay { date, .. }
        | K::OutOfOrder { date, .. } => Some(*date),
        K::Gap { first, .. } => Some(*first),
        _ => None,
    }
}
