//! `cropcrl season --filex FILE.MZX`: run the treatments of a DSSAT experiment file and put
//! our yields beside the observed ones of its FileA (.MZA), when there is one.

use super::season::{simulate, SeasonArgs, RESULT_COLUMNS};
use crate::setup::{self, SeasonSpec, WeatherSource};
use anyhow::{bail, Context, Result};
use cropcrl_crop::inputs::filea::read_filea;
use cropcrl_crop::inputs::filex::read_filex;
use cropcrl_crop::{Cultivar, Ecotype, SoilProfile};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub fn run(
    args: &SeasonArgs,
    filex: &Path,
    soil: &SoilProfile,
    cultivar: &(Cultivar, Ecotype),
) -> Result<()> {
    let treatments = read_filex(filex)?;
    let observed = read_filea(&filex.with_extension("MZA")).ok();
    let mut out = format!(
        "trno,name,{},obs_yield_kg_ha,yield_error_pct\n",
        RESULT_COLUMNS.join(",")
    );
    let mut ran = 0;
    for t in &treatments {
        if args.treatment.is_some_and(|n| n != t.number) {
            continue;
        }
        if t.soil_id != soil.id {
            bail!(
                "{}: treatment {} uses soil {}, but the soil in use is {}; pass --soil FILE.SOL --profile {}",
                filex.display(),
                t.number,
                t.soil_id,
                soil.id,
                t.soil_id
            );
        }
        if t.cultivar_id != cultivar.0.id {
            bail!(
                "{}: treatment {} uses cultivar {}, but the cultivar in use is {}; pass --genotype-dir",
                filex.display(),
                t.number,
                t.cultivar_id,
                cultivar.0.id
            );
        }
        let weather = match &args.weather {
            Some(w) => w.clone(),
            None => weather_beside(filex, &t.weather_station)?,
        };
        let spec = SeasonSpec {
            weather: WeatherSource::File(weather),
            scenario: setup::parse_scenario(&args.scenario)?,
            management: Some(t.management.clone()),
            ..SeasonSpec::default()
        };
        let (r, _) = simulate(&spec, soil, cultivar, args.fill_missing, false)
            .with_context(|| format!("treatment {}", t.number))?;
        let obs = observed
            .as_ref()
            .and_then(|o| o.iter().find(|x| x.trno == t.number))
            .and_then(|x| x.values.get("HWAM").copied());
        let values = super::season::result_values(&r).join(",");
        let (o, e) = match obs {
            Some(o) => (
                format!("{o:.0}"),
                format!("{:+.1}", 100.0 * (r.yield_kg_ha / o - 1.0)),
            ),
            None => (String::new(), String::new()),
        };
        let _ = writeln!(
            out,
            "{},{},{values},{o},{e}",
            t.number,
            t.name.replace(',', ";")
        );
        ran += 1;
    }
    if ran == 0 {
        bail!(
            "{}: no treatment {}",
            filex.display(),
            args.treatment.map(|n| n.to_string()).unwrap_or_default()
        );
    }
    print!("{out}");
    Ok(())
}

/// `<filex dir>/../Weather/<WSTA>.WTH`, the layout of a DSSAT data folder.
fn weather_beside(filex: &Path, station: &str) -> Result<PathBuf> {
    let dir = filex.parent().unwrap_or(Path::new("."));
    for candidate in [
        dir.join("../Weather").join(format!("{station}.WTH")),
        dir.join(format!("{station}.WTH")),
    ] {
        if candidate.exists() {
            return Ok(candidate);
        }
    }
    bail!(
        "weather file {station}.WTH not found next to {} or in ../Weather; pass --weather",
        filex.display()
    )
}
