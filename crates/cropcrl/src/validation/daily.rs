//! Daily trajectories against DSSAT's (`shared/reference/dssat/daily/daily_<year>_pop<p>_N<kg>_at_plant.csv`).

use super::metrics::rmse;
use crate::setup::{SeasonSpec, WeatherSource};
use anyhow::{bail, Context, Result};
use cropcrl_crop::{Cultivar, DailyState, Ecotype, SoilProfile};
use cropcrl_weather::Date;
use serde::Serialize;
use std::collections::HashMap;
use std::path::Path;

/// Columns compared: (DSSAT column, our value, label).
type Getter = fn(&DailyState) -> f64;
const COMPARED: [(&str, Getter); 14] = [
    ("lai", |d| d.xlai),
    ("vstage_leaf_no", |d| d.vstage),
    ("sw1", |d| d.sw[0]),
    ("sw2", |d| d.sw[1]),
    ("sw3", |d| d.sw[2]),
    ("sw5", |d| d.sw[4]),
    ("sw8", |d| d.sw[7]),
    ("tops_wt_kg_ha", |d| d.topwt),
    ("grain_wt_kg_ha", |d| d.grnwt),
    ("root_depth_m", |d| d.rtdep / 100.0),
    ("plant_n_uptake_cum_kg_ha", |d| d.wtnup),
    ("soil_no3_kg_ha", |d| d.no3.iter().sum()),
    ("soil_nh4_kg_ha", |d| d.nh4.iter().sum()),
    ("drainage_cum_mm", |d| d.cum_drain),
];

/// RMSE of each compared column for one daily file.
#[derive(Debug, Clone, Serialize)]
pub struct DailyComparison {
    pub file: String,
    pub days_compared: usize,
    pub rmse: Vec<(String, f64)>,
}

/// Parse `daily_1999_pop7.5_N150_at_plant.csv` into (year, population, N at planting).
fn parse_name(name: &str) -> Option<(i32, f64, f64)> {
    let rest = name.strip_prefix("daily_")?.strip_suffix("_at_plant.csv")?;
    let mut it = rest.split('_');
    let year = it.next()?.parse().ok()?;
    let pop = it.next()?.strip_prefix("pop")?.parse().ok()?;
    let n = it.next()?.strip_prefix('N')?.parse().ok()?;
    Some((year, pop, n))
}

/// Compare our daily states with one DSSAT daily file.
pub fn compare_file(
    path: &Path,
    weather_dir: &Path,
    soil: &SoilProfile,
    cultivar: &(Cultivar, Ecotype),
) -> Result<DailyComparison> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let Some((year, pop, n)) = parse_name(name) else {
        bail!(
            "{}: name must look like daily_<year>_pop<p>_N<kg>_at_plant.csv",
            path.display()
        );
    };
    let spec = SeasonSpec {
        weather: WeatherSource::File(weather_dir.join(format!("IUAF{:02}01.WTH", year % 100))),
        start_date: Date::new(year, 115),
        plant_date: Date::new(year, 147),
        population_pl_m2: pop,
        fert: if n > 0.0 {
            format!("0:{n}")
        } else {
            "none".into()
        },
        ..SeasonSpec::default()
    };
    let (_, days) = crate::commands::season::simulate(&spec, soil, cultivar, true, true)?;
    let ours: HashMap<u16, &DailyState> = days.iter().map(|d| (d.date.doy, d)).collect();
    let mut reader =
        csv::Reader::from_path(path).with_context(|| format!("cannot read {}", path.display()))?;
    let headers = reader.headers()?.clone();
    let col = |c: &str| {
        headers
            .iter()
            .position(|h| h == c)
            .with_context(|| format!("{}:1: column {c} is missing", path.display()))
    };
    let doy_col = col("doy")?;
    let cols: Vec<usize> = COMPARED
        .iter()
        .map(|(c, _)| col(c))
        .collect::<Result<_>>()?;
    let mut pairs: Vec<Vec<(f64, f64)>> = vec![Vec::new(); COMPARED.len()];
    let mut days_compared = 0;
    for (i, rec) in reader.records().enumerate() {
        let rec = rec.with_context(|| format!("{}:{}: malformed row", path.display(), i + 2))?;
        let doy: u16 = rec[doy_col]
            .parse()
            .with_context(|| format!("{}:{}: field doy", path.display(), i + 2))?;
        let Some(d) = ours.get(&doy) else { continue };
        days_compared += 1;
        for (k, (_, get)) in COMPARED.iter().enumerate() {
            if let Ok(v) = rec[cols[k]].parse::<f64>() {
                pairs[k].push((v, get(d)));
            }
        }
    }
    Ok(DailyComparison {
        file: name.to_string(),
        days_compared,
        rmse: COMPARED
            .iter()
            .zip(&pairs)
            .map(|((c, _), p)| (c.to_string(), rmse(p)))
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn daily_names_parse() {
        assert_eq!(
            super::parse_name("daily_1999_pop7.5_N150_at_plant.csv"),
            Some((1999, 7.5, 150.0))
        );
        assert_eq!(super::parse_name("daily_1999.csv"), None);
    }
}
