//! The DSSAT reference grid format (`shared/reference/dssat/dssat_grid_odd_years.csv`).

use anyhow::{bail, Context, Result};
use std::collections::HashMap;
use std::path::Path;

/// One DSSAT season of the reference grid: its inputs and DSSAT's outputs.
#[derive(Debug, Clone)]
pub struct ReferenceRow {
    /// 1-based line in the CSV file.
    pub line: usize,
    pub year: i32,
    pub weather_file: String,
    pub sim_start_doy: u16,
    pub plant_doy: u16,
    pub population_pl_m2: f64,
    pub n_schedule: String,
    pub n_at_plant_kg_ha: f64,
    pub n_topdress_kg_ha: f64,
    pub n_topdress_dap: Option<i64>,
    pub n_total_kg_ha: f64,
    pub scenario: String,
    pub scenario_kind: String,
    pub dtemp_c: f64,
    pub rain_mult: f64,
    pub status: String,
    pub hwam: f64,
    pub cwam: f64,
    pub adat_dap: Option<f64>,
    pub mdat_dap: Option<f64>,
    pub nucm: f64,
    pub nlcm: f64,
    pub laix: f64,
    pub prcm: f64,
    pub etcm: f64,
}

impl ReferenceRow {
    /// The FileX-style fertilizer schedule as `DAP:KG` items.
    pub fn fert_spec(&self) -> String {
        let mut items = Vec::new();
        if self.n_at_plant_kg_ha > 0.0 {
            items.push(format!("0:{}", self.n_at_plant_kg_ha));
        }
        if self.n_topdress_kg_ha > 0.0 {
            if let Some(d) = self.n_topdress_dap {
                items.push(format!("{d}:{}", self.n_topdress_kg_ha));
            }
        }
        if items.is_empty() {
            "none".into()
        } else {
            items.join(",")
        }
    }

    /// A single application at planting (the rows of the N-response curves).
    pub fn is_single_at_plant(&self) -> bool {
        self.n_schedule.ends_with("_at_plant")
    }

    pub fn is_ok(&self) -> bool {
        self.status == "ok"
    }
}

/// Read every row of a reference grid, with located errors.
pub fn read_reference(path: &Path) -> Result<Vec<ReferenceRow>> {
    let mut reader = csv::Reader::from_path(path)
        .with_context(|| format!("cannot read reference grid {}", path.display()))?;
    let headers = reader.headers()?.clone();
    let index: HashMap<&str, usize> = headers.iter().enumerate().map(|(i, h)| (h, i)).collect();
    const REQUIRED: [&str; 22] = [
        "year",
        "weather_file",
        "sim_start_doy",
        "plant_doy",
        "population_pl_m2",
        "n_schedule",
        "n_at_plant_kg_ha",
        "n_topdress_kg_ha",
        "n_topdress_dap",
        "n_total_kg_ha",
        "scenario",
        "scenario_kind",
        "dtemp_c",
        "rain_mult",
        "status",
        "HWAM_kg_ha",
        "CWAM_kg_ha",
        "ADAT_dap",
        "MDAT_dap",
        "NUCM_kg_ha",
        "NLCM_kg_ha",
        "LAIX",
    ];
    for c in REQUIRED.iter().chain(&["PRCM_mm", "ETCM_mm"]) {
        if !index.contains_key(c) {
            bail!("{}:1: required column {c} is missing", path.display());
        }
    }
    let mut rows = Vec::new();
    for (i, rec) in reader.records().enumerate() {
        let line = i + 2;
        let rec = rec.with_context(|| format!("{}:{line}: malformed CSV row", path.display()))?;
        let text = |c: &str| rec.get(index[c]).unwrap_or("").trim();
        let num = |c: &str| -> Result<f64> {
            let t = text(c);
            t.parse::<f64>().with_context(|| {
                format!(
                    "{}:{line}: field {c}: {t:?} is not a number",
                    path.display()
                )
            })
        };
        let opt = |c: &str| -> Result<Option<f64>> {
            if text(c).is_empty() {
                Ok(None)
            } else {
                num(c).map(Some)
            }
        };
        rows.push(ReferenceRow {
            line,
            year: num("year")? as i32,
            weather_file: text("weather_file").to_string(),
            sim_start_doy: num("sim_start_doy")? as u16,
            plant_doy: num("plant_doy")? as u16,
            population_pl_m2: num("population_pl_m2")?,
            n_schedule: text("n_schedule").to_string(),
            n_at_plant_kg_ha: num("n_at_plant_kg_ha")?,
            n_topdress_kg_ha: num("n_topdress_kg_ha")?,
            n_topdress_dap: opt("n_topdress_dap")?.map(|v| v as i64),
            n_total_kg_ha: num("n_total_kg_ha")?,
            scenario: text("scenario").to_string(),
            scenario_kind: text("scenario_kind").to_string(),
            dtemp_c: num("dtemp_c")?,
            rain_mult: num("rain_mult")?,
            status: text("status").to_string(),
            hwam: num("HWAM_kg_ha")?,
            cwam: num("CWAM_kg_ha")?,
            adat_dap: opt("ADAT_dap")?,
            mdat_dap: opt("MDAT_dap")?,
            nucm: num("NUCM_kg_ha")?,
            nlcm: num("NLCM_kg_ha")?,
            laix: num("LAIX")?,
            prcm: num("PRCM_mm")?,
            etcm: num("ETCM_mm")?,
        });
    }
    if rows.is_empty() {
        bail!("{}: the reference grid has no rows", path.display());
    }
    Ok(rows)
}
