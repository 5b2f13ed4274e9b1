//! Shared helpers of the soil-N tests: the reference soil, DSSAT daily reference rows, and
//! simple drivers (soil temperature after DSSAT STEMP, water fluxes from the reference water).
#![allow(dead_code, clippy::needless_range_loop)]

use cropcrl_crop::inputs::management::iuaf9901_initial_layers;
use cropcrl_crop::soil_layers::SoilLayers;
use cropcrl_crop::soil_temperature::hourly_mean_air_temperature_c;
use cropcrl_crop::soil_water::WaterFluxes;
use cropcrl_crop::{SoilLayerInput, SoilProfile, MAX_LAYERS};

pub const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared");

/// ISUV950008 read from the shared `.SOL` file (a minimal reader for tests).
pub fn isuv950008() -> SoilProfile {
    let path = format!("{SHARED}/data/dssat/Soil/ISUV950008.SOL");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let lines: Vec<&str> = text.lines().collect();
    let header = lines
        .iter()
        .position(|l| l.starts_with("@ SCOM"))
        .expect("SCOM header");
    let f: Vec<&str> = lines[header + 1].split_whitespace().collect();
    let num = |s: &str| s.parse::<f64>().expect("number");
    let opt = |s: &str| {
        let v = num(s);
        (v > -98.0).then_some(v)
    };
    let layer_header = lines
        .iter()
        .position(|l| l.starts_with("@  SLB"))
        .expect("layer header");
    let mut layers = Vec::new();
    for line in &lines[layer_header + 1..] {
        let v: Vec<&str> = line.split_whitespace().collect();
        if v.len() < 16 {
            break;
        }
        layers.push(SoilLayerInput {
            bottom_cm: num(v[0]),
            ll: num(v[2]),
            dul: num(v[3]),
            sat: num(v[4]),
            srgf: num(v[5]),
            ksat_cm_h: opt(v[6]),
            bulk_density_g_cm3: num(v[7]),
            org_carbon_pct: num(v[8]),
            clay_pct: opt(v[9]),
            silt_pct: opt(v[10]),
            coarse_pct: opt(v[11]),
            total_n_pct: opt(v[12]),
            ph_water: opt(v[13]),
            ph_buffer: opt(v[14]),
            cec_cmol_kg: opt(v[15]),
        });
    }
    SoilProfile {
        id: "ISUV950008".into(),
        description: "CLARION LOAM".into(),
        albedo: num(f[1]),
        slu1_mm: num(f[2]),
        drainage_rate: num(f[3]),
        runoff_curve: num(f[4]),
        mineralization_factor: num(f[5]),
        fertility_factor: num(f[6]),
        lat_deg: Some(42.0),
        repaired: Vec::new(),
        layers,
    }
}

pub fn reference_layers() -> SoilLayers {
    SoilLayers::from_profile(&isuv950008()).expect("layers")
}

pub fn initial_layers() -> Vec<cropcrl_crop::InitialLayer> {
    iuaf9901_initial_layers()
}

/// One row of a DSSAT daily reference file.
#[derive(Debug, Clone)]
pub struct RefDay {
    pub doy: u16,
    pub sw: [f64; MAX_LAYERS],
    pub tmax_c: f64,
    pub tmin_c: f64,
    pub rain_mm: f64,
    pub srad_mj_m2: f64,
    pub no3_kg_ha: f64,
    pub nh4_kg_ha: f64,
    pub uptake_cum_kg_ha: f64,
    pub leached_cum_kg_ha: f64,
    pub drainage_cum_mm: f64,
    pub runoff_cum_mm: f64,
    pub n_applied_cum_kg_ha: f64,
    pub root_depth_m: f64,
}

pub fn read_reference(name: &str) -> Vec<RefDay> {
    let path = format!("{SHARED}/reference/dssat/daily/{name}");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |n: &str| {
        head.iter()
            .position(|h| *h == n)
            .unwrap_or_else(|| panic!("column {n}"))
    };
    let val = |v: &[&str], n: &str| v[col(n)].trim().parse::<f64>().unwrap_or(0.0);
    lines
        .map(|line| {
            let v: Vec<&str> = line.split(',').collect();
            let mut sw = [0.0; MAX_LAYERS];
            for (l, s) in sw.iter_mut().enumerate().take(11) {
                *s = val(&v, &format!("sw{}", l + 1));
            }
            RefDay {
                doy: val(&v, "doy") as u16,
                sw,
                tmax_c: val(&v, "tmax_c"),
                tmin_c: val(&v, "tmin_c"),
                rain_mm: val(&v, "rain_mm"),
                srad_mj_m2: val(&v, "srad_mj_m2"),
                no3_kg_ha: val(&v, "soil_no3_kg_ha"),
                nh4_kg_ha: val(&v, "soil_nh4_kg_ha"),
                uptake_cum_kg_ha: val(&v, "plant_n_uptake_cum_kg_ha"),
                leached_cum_kg_ha: val(&v, "n_leached_cum_kg_ha"),
                drainage_cum_mm: val(&v, "drainage_cum_mm"),
                runoff_cum_mm: val(&v, "runoff_cum_mm"),
                n_applied_cum_kg_ha: val(&v, "n_applied_cum_kg_ha"),
                root_depth_m: val(&v, "root_depth_m"),
            }
        })
        .collect()
}

/// Soil temperature after DSSAT STEMP/SOILT (EPIC): an annual wave around TAV damped with depth,
/// shifted by the 5-day mean air temperature anomaly. Test driver only.
pub struct SimpleSoilTemperature {
    surface_5d: [f64; 5],
    pub st_c: [f64; MAX_LAYERS],
    tav_c: f64,
    amp_c: f64,
}

impl SimpleSoilTemperature {
    pub fn new(tav_c: f64, amp_c: f64) -> Self {
        SimpleSoilTemperature {
            surface_5d: [tav_c; 5],
            st_c: [tav_c; MAX_LAYERS],
            tav_c,
            amp_c,
        }
    }

    pub fn update(
        &mut self,
        layers: &SoilLayers,
        day: &RefDay,
        sw: &[f64; MAX_LAYERS],
        albedo: f64,
    ) {
        // DSSAT 4.8.2 SOILT as the reference output implies: the 5-day memory holds the day's
        // hourly-mean air temperature TAVG, with no radiation/albedo term.
        let _ = albedo;
        let tavg = hourly_mean_air_temperature_c(day.tmax_c, day.tmin_c, day.doy, 42.02);
        self.surface_5d.rotate_right(1);
        self.surface_5d[0] = tavg;
        let alx = (f64::from(day.doy) - 200.0) * 0.0174;
        let ta = self.tav_c + self.amp_c * alx.cos() / 2.0;
        let dt = self.surface_5d.iter().sum::<f64>() / 5.0 - ta;
        // Damping depth from bulk density and profile water (STEMP DP, WW, FX).
        let n = layers.n;
        let depth_mm = layers.depth_cm() * 10.0;
        let mut bd = 0.0;
        let mut pesw_cm = 0.0;
        for l in 0..n {
            bd += layers.bulk_density[l] * layers.thickness_cm[l];
            pesw_cm += (sw[l] - layers.ll[l]).max(0.0) * layers.thickness_cm[l];
        }
        let abd = bd / layers.depth_cm();
        let dp = 1000.0 + 2500.0 * abd / (abd + 686.0 * (-5.63 * abd).exp());
        let ww = 0.356 - 0.144 * abd;
        let b = (500.0 / dp).ln();
        let wc = (pesw_cm.max(0.01)) / (ww * depth_mm) * 10.0;
        let fx = (b * ((1.0 - wc) / (1.0 + wc)).powi(2)).exp();
        let dd = fx * dp;
        for l in 0..n {
            let z_mm = (layers.top_cm[l] + layers.thickness_cm[l] / 2.0) * 10.0;
            let zd = -z_mm / dd;
            self.st_c[l] = self.tav_c + (self.amp_c / 2.0 * (alx + zd).cos() + dt) * zd.exp();
        }
    }
}

/// Water fluxes reconstructed from two successive reference water profiles: infiltration
/// (rain less runoff) enters the top, each layer passes on what it does not store; the bottom
/// outflow is set to the reference drainage. Test driver only (evaporation and uptake ignored).
pub fn fluxes_from_reference(
    layers: &SoilLayers,
    before: &RefDay,
    after: &RefDay,
) -> (WaterFluxes, [f64; MAX_LAYERS]) {
    let runoff = (after.runoff_cum_mm - before.runoff_cum_mm).max(0.0);
    let drainage = (after.drainage_cum_mm - before.drainage_cum_mm).max(0.0);
    let mut flux_down = [0.0; MAX_LAYERS];
    let mut inflow = (after.rain_mm - runoff).max(0.0);
    for l in 0..layers.n {
        let stored = (after.sw[l] - before.sw[l]) * layers.thickness_cm[l] * 10.0;
        let out = (inflow - stored.max(0.0)).max(0.0);
        flux_down[l] = out;
        inflow = out;
    }
    flux_down[layers.n - 1] = drainage;
    (
        WaterFluxes {
            runoff_mm: runoff,
            infiltration_mm: (after.rain_mm - runoff).max(0.0),
            irrigation_mm: 0.0,
            drainage_mm: drainage,
            flux_down_mm: flux_down,
        },
        [0.0; MAX_LAYERS],
    )
}

pub fn rmse(pairs: &[(f64, f64)]) -> f64 {
    (pairs.iter().map(|(a, b)| (a - b).powi(2)).sum::<f64>() / pairs.len() as f64).sqrt()
}
