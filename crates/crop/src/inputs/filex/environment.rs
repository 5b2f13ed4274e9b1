//! `*ENVIRONMENT MODIFICATIONS` (DSSAT-CSM IPENV.for, WTHMOD.for): from each ODATE on, the
//! latest modification in effect changes the day's weather. Each of EDAY ERAD EMAX EMIN ERAIN
//! ECO2 EDEW EWIND is a code and an amount: A adds it, S subtracts it, M multiplies by it,
//! R replaces the value by it (WTHSET); an amount of -99 or below is 0. Solar radiation stays
//! at least 0.05 MJ/m2 (PAR scaled with it), rain at least 0. Day length (EDAY) is not
//! simulated; CO2 is one value per season here, so a CO2 change within the season is not
//! either.

use super::table::Row;
use super::unsupported::Unsupported;
use cropcrl_weather::{DailyWeather, Date, WeatherSeries};
use dssat_format::FormatError;

/// How one weather variable is changed (WTHSET).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Adjustment {
    Add(f64),
    Subtract(f64),
    Multiply(f64),
    Replace(f64),
}

impl Adjustment {
    /// The adjusted value; an add or subtract of 0 and a multiply by 1 leave it as it is.
    pub fn apply(self, value: f64) -> f64 {
        match self {
            Adjustment::Add(a) if a.abs() > 1e-5 => value + a,
            Adjustment::Subtract(a) if a.abs() > 1e-5 => value - a,
            Adjustment::Multiply(m) if (m - 1.0).abs() > 1e-5 => value * m,
            Adjustment::Replace(r) => r,
            _ => value,
        }
    }

    /// True when [`Adjustment::apply`] changes nothing.
    pub fn is_identity(self) -> bool {
        !matches!(self, Adjustment::Replace(_)) && self.apply(1.0) == 1.0 && self.apply(0.0) == 0.0
    }
}

/// One dated modification: every variable's adjustment from `date` on.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvironmentModification {
    /// ODATE: first day it applies.
    pub date: Date,
    pub day_length: Adjustment,
    pub srad: Adjustment,
    pub tmax: Adjustment,
    pub tmin: Adjustment,
    pub rain: Adjustment,
    pub co2: Adjustment,
    pub dewpoint: Adjustment,
    pub wind: Adjustment,
}

/// The FileX columns of the eight variables, in file order.
const VARIABLES: [&str; 8] = [
    "EDAY", "ERAD", "EMAX", "EMIN", "ERAIN", "ECO2", "EDEW", "EWIND",
];

/// Parse one `@E ODATE EDAY ERAD ...` row. Codes and amounts are read in pairs; a code may be
/// written against its amount (`A-1.5`), as DSSAT's fixed format allows.
pub(super) fn parse_modification(r: &Row<'_>) -> Result<EnvironmentModification, FormatError> {
    let date = r.required_date("ODATE")?;
    let start = r.header.require(r.file, "ODATE")? + 1;
    let mut rest = r.tokens.iter().skip(start).copied();
    let mut adj = Vec::with_capacity(VARIABLES.len());
    for name in VARIABLES {
        let token = rest.next().ok_or_else(|| FormatError::Truncated {
            at: r.at(),
            field: name.into(),
            found: r.tokens.len(),
            expected: start + 2 * VARIABLES.len(),
        })?;
        let (code, joined) = token.split_at(token.chars().next().map_or(0, char::len_utf8));
        let amount_raw = if joined.is_empty() {
            rest.next().unwrap_or("")
        } else {
            joined
        };
        let amount: f64 = amount_raw
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| FormatError::NotANumber {
                at: r.at(),
                field: name.into(),
                value: amount_raw.into(),
            })?;
        let amount = if amount <= -90.0 { 0.0 } else { amount };
        adj.push(match code.to_ascii_uppercase().as_str() {
            "A" => Adjustment::Add(amount),
            "S" => Adjustment::Subtract(amount),
            "M" => Adjustment::Multiply(amount),
            "R" => Adjustment::Replace(amount),
            other => {
                return Err(r.invalid(
                    name,
                    format!("modification code {other:?} is not A, S, M or R"),
                ))
            }
        });
    }
    Ok(EnvironmentModification {
        date,
        day_length: adj[0],
        srad: adj[1],
        tmax: adj[2],
        tmin: adj[3],
        rain: adj[4],
        co2: adj[5],
        dewpoint: adj[6],
        wind: adj[7],
    })
}

/// What the simulator cannot follow: a day-length change, or CO2 changed after the start
/// (a later modification whose CO2 adjustment differs from the one in effect at the start).
pub(super) fn unsupported_modifications(
    rows: &[(&Row<'_>, EnvironmentModification)],
    start: Date,
) -> Vec<Unsupported> {
    let mods: Vec<EnvironmentModification> = rows.iter().map(|(_, m)| m.clone()).collect();
    let mut sorted = mods.clone();
    sorted.sort_by_key(|m| m.date);
    let co2_at_start = in_effect(&sorted, start).map_or(Adjustment::Add(0.0), |m| m.co2);
    let same = |a: Adjustment, b: Adjustment| a == b || (a.is_identity() && b.is_identity());
    let mut out = Vec::new();
    for (r, m) in rows {
        if !m.day_length.is_identity() {
            out.push(Unsupported::new(
                r.at(),
                "EDAY",
                "a day-length modification".into(),
            ));
        }
        if m.date > start && !same(m.co2, co2_at_start) {
            out.push(Unsupported::new(
                r.at(),
                "ECO2",
                format!(
                    "a CO2 change on {} after the simulation start {start}",
                    m.date
                ),
            ));
        }
    }
    out
}

/// The modification in effect on `date`: the last one whose ODATE is not after it.
pub fn in_effect(mods: &[EnvironmentModification], date: Date) -> Option<&EnvironmentModification> {
    mods.iter().rev().find(|m| m.date <= date)
}

/// Apply the modifications to every day of `weather` (WTHMOD.for, rate step).
pub fn apply_to_weather(mods: &[EnvironmentModification], weather: &mut WeatherSeries) {
    if mods.is_empty() {
        return;
    }
    let mut sorted = mods.to_vec();
    sorted.sort_by_key(|m| m.date);
    for day in weather.values_mut() {
        if let Some(m) = in_effect(&sorted, day.date) {
            apply_to_day(m, day);
        }
    }
}

fn apply_to_day(m: &EnvironmentModification, day: &mut DailyWeather) {
    if !m.srad.is_identity() {
        let srad = m.srad.apply(day.srad_mj_m2).max(0.05);
        if day.srad_mj_m2 > 0.0 {
            day.par_mol_m2 = day.par_mol_m2.map(|p| p * srad / day.srad_mj_m2);
        }
        day.srad_mj_m2 = srad;
    }
    day.tmax_c = m.tmax.apply(day.tmax_c);
    day.tmin_c = m.tmin.apply(day.tmin_c);
    if !m.rain.is_identity() {
        day.rain_mm = m.rain.apply(day.rain_mm).max(0.0);
    }
    day.dewp_c = day.dewp_c.map(|t| m.dewpoint.apply(t));
    day.wind_km_d = day.wind_km_d.map(|w| m.wind.apply(w));
}

/// The season's CO2, ppm: `base_ppm` changed by the modification in effect at `start`, or
/// `None` when none changes it.
pub fn season_co2_ppm(mods: &[EnvironmentModification], start: Date, base_ppm: f64) -> Option<f64> {
    let mut sorted = mods.to_vec();
    sorted.sort_by_key(|m| m.date);
    in_effect(&sorted, start)
        .filter(|m| !m.co2.is_identity())
        .map(|m| m.co2.apply(base_ppm))
}
