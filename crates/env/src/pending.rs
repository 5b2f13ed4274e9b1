//! TEMPORARY stand-ins for contract items other helpers are still writing
//! (`Scenario`, `SoilProfile::isuv950008`, `WgenParams::ames`). Removed once they land.

use cropcrl_weather::wgen::WgenParams;
use cropcrl_weather::WeatherSeries;
use std::sync::OnceLock;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/dssat");

pub fn ames_params() -> WgenParams {
    static P: OnceLock<WgenParams> = OnceLock::new();
    P.get_or_init(|| {
        let years: Vec<WeatherSeries> = (80..100)
            .filter_map(|y| {
                cropcrl_weather::wth::read_file(
                    std::path::Path::new(&format!("{SHARED}/Weather/IUAF{y}01.WTH")),
                    &cropcrl_weather::wth::ReadOptions::fill(),
                )
                .ok()
            })
            .filter(|s| s.days().len() >= 365 && s.site.code == "IUAF")
            .collect();
        cropcrl_weather::wgen::fit(&years).expect("fit")
    })
    .clone()
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scenario {
    pub dtemp_c: f64,
    pub rain_change_pct: f64,
}

impl std::str::FromStr for Scenario {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let mut out = Scenario {
            dtemp_c: 0.0,
            rain_change_pct: 0.0,
        };
        for part in s.split(',') {
            let p = part.trim();
            if let Some(v) = p.strip_prefix('t') {
                out.dtemp_c = v.parse().map_err(|_| format!("bad {p}"))?;
            } else if let Some(v) = p.strip_prefix('p') {
                out.rain_change_pct = v.parse().map_err(|_| format!("bad {p}"))?;
            } else {
                return Err(format!("bad {p}"));
            }
        }
        Ok(out)
    }
}

impl Scenario {
    pub fn apply_to_series(&self, series: &mut WeatherSeries) {
        for d in series.values_mut() {
            d.tmax_c += self.dtemp_c;
            d.tmin_c += self.dtemp_c;
            d.rain_mm *= 1.0 + self.rain_change_pct / 100.0;
        }
    }
}
