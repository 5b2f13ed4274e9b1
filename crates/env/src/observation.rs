//! Observations: which simulator variables the agent sees, in which order, with units.
//!
//! The default is the paper's Table 1 (Wang et al., after gym-DSSAT): `cumsumfert`, `dap`,
//! `istage`, `pltpop`, `rain`, `sw` (one value per computational soil layer), `tmax`, `tmin`,
//! `vstage`, `xlai`, as a flat `f32` vector in that order. Any subset of the simulator's
//! [`DailyState`] can be chosen by name (`sw` = all layers, `sw3` = layer 3 only), or `all`.
//!
//! The observation of a decision day is the state at the end of the previous day (the agent
//! decides in the morning, before that day's weather).
//!
//! Fixed scales (for the [`Normalize`](crate::wrappers::Normalize) wrapper, which divides each
//! value by its scale, so that typical values fall in 0..1):
//!
//! | field | unit | scale |
//! |---|---|---|
//! | cumsumfert | kg N/ha | 400 |
//! | dap | days | 200 |
//! | istage | stage code | 9 |
//! | pltpop | plants/m2 | 10 |
//! | rain | mm/day | 50 |
//! | sw1.. | cm3/cm3 | 0.5 |
//! | tmax, tmin | °C | 40 |
//! | vstage | leaves | 20 |
//! | xlai | m2/m2 | 6 |
//! | dtt | °C·d | 30 |
//! | sumdtt | °C·d | 3000 |
//! | topwt, grnwt | kg/ha | 20000 |
//! | rtdep, wtdep | cm | 200 |
//! | pcngrn | % | 3 |
//! | swfac, turfac, nstres | 0..1 | 1 |
//! | srad | MJ/m2/day | 30 |
//! | ep, es, eop | mm/day | 10 |
//! | runoff, drain | mm/day | 50 |
//! | no3_1.., nh4_1.. | kg N/ha | 100 |
//! | tleachd, tnoxd, trnu | kg N/ha/day | 10 |
//! | cleach, wtnup, cum_denit | kg N/ha | 300 |
//! | cum_rain, cum_et, cum_runoff, cum_drain | mm | 1000 |
//! | irrigation | mm/day | 50 |
//! | irrigation_cum | mm | 1000 |

use crate::error::EnvError;
use cropcrl_crop::{DailyState, MAX_LAYERS};
use serde::{Deserialize, Serialize};

/// One observable variable of the simulator (layer variables carry a 0-based layer index).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObsField {
    Cumsumfert,
    Dap,
    Istage,
    Pltpop,
    Rain,
    Sw(usize),
    Tmax,
    Tmin,
    Vstage,
    Xlai,
    Dtt,
    Sumdtt,
    Topwt,
    Grnwt,
    Rtdep,
    Pcngrn,
    Swfac,
    Turfac,
    Nstres,
    Srad,
    Ep,
    Es,
    Eop,
    Runoff,
    Drain,
    No3(usize),
    Nh4(usize),
    Wtdep,
    Tleachd,
    Cleach,
    Tnoxd,
    Trnu,
    Wtnup,
    CumRain,
    CumEt,
    CumRunoff,
    CumDrain,
    CumDenit,
    Irrigation,
    IrrigationCum,
}

/// Scalar (non-layer) fields: name, unit, fixed scale.
const SCALARS: [(ObsField, &str, &str, f32); 37] = [
    (ObsField::Cumsumfert, "cumsumfert", "kg N/ha", 400.0),
    (ObsField::Dap, "dap", "days", 200.0),
    (ObsField::Istage, "istage", "stage", 9.0),
    (ObsField::Pltpop, "pltpop", "plants/m2", 10.0),
    (ObsField::Rain, "rain", "mm/day", 50.0),
    (ObsField::Tmax, "tmax", "°C", 40.0),
    (ObsField::Tmin, "tmin", "°C", 40.0),
    (ObsField::Vstage, "vstage", "leaves", 20.0),
    (ObsField::Xlai, "xlai", "m2/m2", 6.0),
    (ObsField::Dtt, "dtt", "°C·d/day", 30.0),
    (ObsField::Sumdtt, "sumdtt", "°C·d", 3000.0),
    (ObsField::Topwt, "topwt", "kg/ha", 20000.0),
    (ObsField::Grnwt, "grnwt", "kg/ha", 20000.0),
    (ObsField::Rtdep, "rtdep", "cm", 200.0),
    (ObsField::Pcngrn, "pcngrn", "%", 3.0),
    (ObsField::Swfac, "swfac", "0-1", 1.0),
    (ObsField::Turfac, "turfac", "0-1", 1.0),
    (ObsField::Nstres, "nstres", "0-1", 1.0),
    (ObsField::Srad, "srad", "MJ/m2/day", 30.0),
    (ObsField::Ep, "ep", "mm/day", 10.0),
    (ObsField::Es, "es", "mm/day", 10.0),
    (ObsField::Eop, "eop", "mm/day", 10.0),
    (ObsField::Runoff, "runoff", "mm/day", 50.0),
    (ObsField::Drain, "drain", "mm/day", 50.0),
    (ObsField::Wtdep, "wtdep", "cm", 200.0),
    (ObsField::Tleachd, "tleachd", "kg N/ha/day", 10.0),
    (ObsField::Cleach, "cleach", "kg N/ha", 300.0),
    (ObsField::Tnoxd, "tnoxd", "kg N/ha/day", 10.0),
    (ObsField::Trnu, "trnu", "kg N/ha/day", 10.0),
    (ObsField::Wtnup, "wtnup", "kg N/ha", 300.0),
    (ObsField::CumRain, "cum_rain", "mm", 1000.0),
    (ObsField::CumEt, "cum_et", "mm", 1000.0),
    (ObsField::CumRunoff, "cum_runoff", "mm", 1000.0),
    (ObsField::CumDrain, "cum_drain", "mm", 1000.0),
    (ObsField::CumDenit, "cum_denit", "kg N/ha", 300.0),
    (ObsField::Irrigation, "irrigation", "mm/day", 50.0),
    (ObsField::IrrigationCum, "irrigation_cum", "mm", 1000.0),
];

/// Layer fields: name prefix (layer `l` is `<prefix><l+1>`), unit, scale, constructor.
type LayerCtor = fn(usize) -> ObsField;
const LAYERED: [(&str, &str, f32, LayerCtor); 3] = [
    ("sw", "cm3/cm3", 0.5, ObsField::Sw),
    ("no3_", "kg N/ha", 100.0, ObsField::No3),
    ("nh4_", "kg N/ha", 100.0, ObsField::Nh4),
];

/// The paper's Table 1, in order.
pub const TABLE1: [&str; 10] = [
    "cumsumfert",
    "dap",
    "istage",
    "pltpop",
    "rain",
    "sw",
    "tmax",
    "tmin",
    "vstage",
    "xlai",
];

impl ObsField {
    /// Value of the field in a daily state.
    #[inline]
    pub fn value(self, s: &DailyState) -> f64 {
        match self {
            ObsField::Cumsumfert => s.cumsumfert,
            ObsField::Dap => s.dap as f64,
            ObsField::Istage => s.istage as f64,
            ObsField::Pltpop => s.pltpop,
            ObsField::Rain => s.rain,
            ObsField::Sw(l) => s.sw[l],
            ObsField::Tmax => s.tmax,
            ObsField::Tmin => s.tmin,
            ObsField::Vstage => s.vstage,
            ObsField::Xlai => s.xlai,
            ObsField::Dtt => s.dtt,
            ObsField::Sumdtt => s.sumdtt_total,
            ObsField::Topwt => s.topwt,
            ObsField::Grnwt => s.grnwt,
            ObsField::Rtdep => s.rtdep,
            ObsField::Pcngrn => s.pcngrn,
            ObsField::Swfac => s.swfac,
            ObsField::Turfac => s.turfac,
            ObsField::Nstres => s.nstres,
            ObsField::Srad => s.srad,
            ObsField::Ep => s.ep,
            ObsField::Es => s.es,
            ObsField::Eop => s.eop,
            ObsField::Runoff => s.runoff,
            ObsField::Drain => s.drain,
            ObsField::No3(l) => s.no3[l],
            ObsField::Nh4(l) => s.nh4[l],
            ObsField::Wtdep => s.wtdep,
            ObsField::Tleachd => s.tleachd,
            ObsField::Cleach => s.cleach,
            ObsField::Tnoxd => s.tnoxd,
            ObsField::Trnu => s.trnu,
            ObsField::Wtnup => s.wtnup,
            ObsField::CumRain => s.cum_rain,
            ObsField::CumEt => s.cum_et,
            ObsField::CumRunoff => s.cum_runoff,
            ObsField::CumDrain => s.cum_drain,
            ObsField::CumDenit => s.cum_denit,
            ObsField::Irrigation => s.irrigation_mm,
            ObsField::IrrigationCum => s.irrigation_cum_mm,
        }
    }

    /// Name, unit and fixed scale of the field.
    pub fn describe(self) -> (String, &'static str, f32) {
        let layer = |prefix: &str, l: usize| format!("{prefix}{}", l + 1);
        match self {
            ObsField::Sw(l) => (layer("sw", l), LAYERED[0].1, LAYERED[0].2),
            ObsField::No3(l) => (layer("no3_", l), LAYERED[1].1, LAYERED[1].2),
            ObsField::Nh4(l) => (layer("nh4_", l), LAYERED[2].1, LAYERED[2].2),
            f => {
                let (_, name, unit, scale) = SCALARS
                    .iter()
                    .find(|(g, ..)| *g == f)
                    .expect("every scalar field is in SCALARS");
                (name.to_string(), unit, *scale)
            }
        }
    }

    /// Fields named `name` for a profile of `nlayr` layers: a scalar, one layer (`sw3`),
    /// every layer (`sw`, `no3`, `nh4`), `table1`, or `all`.
    pub fn parse(name: &str, nlayr: usize) -> Result<Vec<ObsField>, EnvError> {
        let n = name.trim().to_ascii_lowercase();
        if n == "all" {
            return Ok(all_fields(nlayr));
        }
        if n == "table1" {
            return table1_fields(nlayr);
        }
        if let Some((f, ..)) = SCALARS.iter().find(|(_, s, ..)| *s == n) {
            return Ok(vec![*f]);
        }
        for (prefix, _, _, ctor) in LAYERED {
            let bare = prefix.trim_end_matches('_');
            if n == bare {
                return Ok((0..nlayr).map(ctor).collect());
            }
            let rest = n
                .strip_prefix(prefix)
                .or_else(|| n.strip_prefix(bare))
                .filter(|r| !r.is_empty() && r.bytes().all(|b| b.is_ascii_digit()));
            if let Some(rest) = rest {
                let layer: usize = rest.parse().unwrap_or(0);
                if layer == 0 || layer > nlayr {
                    return Err(EnvError::NoSuchLayer {
                        name: name.into(),
                        layer,
                        nlayr,
                    });
                }
                return Ok(vec![ctor(layer - 1)]);
            }
        }
        Err(EnvError::UnknownField {
            name: name.into(),
            known: known_names(),
        })
    }
}

fn known_names() -> String {
    let mut names: Vec<String> = SCALARS.iter().map(|(_, n, ..)| n.to_string()).collect();
    names.extend(["sw, sw1..", "no3, no3_1..", "nh4, nh4_1..", "table1", "all"].map(String::from));
    names.join(", ")
}

/// Table 1's fields for a profile of `nlayr` layers.
pub fn table1_fields(nlayr: usize) -> Result<Vec<ObsField>, EnvError> {
    let mut out = Vec::new();
    for name in TABLE1 {
        out.extend(ObsField::parse(name, nlayr)?);
    }
    Ok(out)
}

/// Every field of the daily state (fully observed).
pub fn all_fields(nlayr: usize) -> Vec<ObsField> {
    let nlayr = nlayr.min(MAX_LAYERS);
    let mut out: Vec<ObsField> = SCALARS.iter().map(|(f, ..)| *f).collect();
    for (.., ctor) in LAYERED {
        out.extend((0..nlayr).map(ctor));
    }
    out
}

/// One named component of the observation vector.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldSpec {
    pub name: String,
    pub unit: &'static str,
    /// Bounds of the value as observed (after any normalisation).
    pub low: f32,
    pub high: f32,
    /// Observed value * `scale` = value in `unit` (1 unless normalised).
    pub scale: f32,
    /// Fixed scale used by normalisation.
    pub norm_scale: f32,
}

/// The declared observation space: a flat `f32` vector of named fields (a Gymnasium `Box`).
#[derive(Debug, Clone, PartialEq)]
pub struct ObservationSpace {
    pub fields: Vec<FieldSpec>,
}

impl ObservationSpace {
    /// The space of `fields`, unnormalised.
    pub fn of(fields: &[ObsField]) -> ObservationSpace {
        ObservationSpace {
            fields: fields
                .iter()
                .map(|f| {
                    let (name, unit, norm_scale) = f.describe();
                    let low = if matches!(f, ObsField::Tmax | ObsField::Tmin | ObsField::Dap) {
                        f32::NEG_INFINITY
                    } else {
                        0.0
                    };
                    FieldSpec {
                        name,
                        unit,
                        low,
                        high: f32::INFINITY,
                        scale: 1.0,
                        norm_scale,
                    }
                })
                .collect(),
        }
    }

    /// Length of the observation vector.
    pub fn dim(&self) -> usize {
        self.fields.len()
    }

    /// Index of the field called `name` (the current frame when history is stacked).
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.fields.iter().rposition(|f| f.name == name)
    }

    /// Value of field `index` of `obs` in its unit (undoing normalisation).
    pub fn value_in_unit(&self, obs: &[f32], index: usize) -> f64 {
        obs[index] as f64 * self.fields[index].scale as f64
    }

    /// The field names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.fields.iter().map(|f| f.name.as_str()).collect()
    }
}

/// How exactly the observation reports the simulator's state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObservationPrecision {
    /// The state as simulated.
    #[default]
    Exact,
    /// Each field rounded to the decimals DSSAT prints it with in the output files its
    /// backend reads (PlantGro, SoilWat, SoilNi.OUT): what a policy sees when it acts in
    /// DSSAT, so that one trained on the native model meets the same inputs there.
    Dssat,
}

impl std::str::FromStr for ObservationPrecision {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "exact" => Ok(ObservationPrecision::Exact),
            "dssat" => Ok(ObservationPrecision::Dssat),
            other => Err(format!(
                "unknown observation precision {other:?} (exact or dssat)"
            )),
        }
    }
}

impl ObsField {
    /// Decimals of this field in DSSAT's daily output files (DSSAT-CSM 4.8 OPGROW, OPWBAL,
    /// OPSOILNI formats), where the DSSAT backend reads it there; `None` where it comes from
    /// the weather file or the set-up (as exact as the native model's), is not read, or is
    /// converted from another unit (the layers' NO3 and NH4, printed in ppm).
    pub fn dssat_decimals(self) -> Option<i32> {
        use ObsField::*;
        match self {
            Cumsumfert | CumRain | CumRunoff | CumDrain | IrrigationCum | Runoff | Drain
            | Irrigation | Topwt | Grnwt | Rtdep | Wtdep => Some(0),
            Vstage => Some(1),
            Xlai | Dtt | Sumdtt | Cleach | Tleachd | Wtnup | Trnu | CumDenit | Tnoxd => Some(2),
            Sw(_) | Swfac | Turfac | Nstres => Some(3),
            Dap | Istage | Pltpop | Rain | Tmax | Tmin | Srad | Pcngrn | Ep | Es | Eop | CumEt
            | No3(_) | Nh4(_) => None,
        }
    }
}

/// `x` rounded to `decimals` (half away from zero, as Fortran's F edit descriptor).
fn rounded(x: f64, decimals: i32) -> f64 {
    let p = 10f64.powi(decimals);
    (x * p).round() / p
}

/// Write the observation of `state` into `out` (same length as `fields`).
#[inline]
pub fn observe(
    fields: &[ObsField],
    precision: ObservationPrecision,
    state: &DailyState,
    out: &mut [f32],
) {
    match precision {
        ObservationPrecision::Exact => {
            for (o, f) in out.iter_mut().zip(fields) {
                *o = f.value(state) as f32;
            }
        }
        ObservationPrecision::Dssat => {
            for (o, f) in out.iter_mut().zip(fields) {
                let x = f.value(state);
                *o = f.dssat_decimals().map_or(x, |d| rounded(x, d)) as f32;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_has_ten_variables_with_sw_per_layer() {
        let f = table1_fields(11).unwrap();
        assert_eq!(f.len(), 9 + 11);
        let space = ObservationSpace::of(&f);
        let names = space.names();
        assert_eq!(
            &names[..5],
            &["cumsumfert", "dap", "istage", "pltpop", "rain"]
        );
        assert_eq!(names[5], "sw1");
        assert_eq!(names[15], "sw11");
        assert_eq!(&names[16..], &["tmax", "tmin", "vstage", "xlai"]);
        assert_eq!(space.fields[5].unit, "cm3/cm3");
        assert_eq!(space.fields[0].unit, "kg N/ha");
    }

    #[test]
    fn dssat_precision_rounds_fields_as_dssat_prints_them() {
        let fields = ObsField::parse("sw1", 3)
            .unwrap()
            .into_iter()
            .chain(
                ["xlai", "vstage", "cumsumfert", "rain"].map(|n| ObsField::parse(n, 3).unwrap()[0]),
            )
            .collect::<Vec<_>>();
        let mut state = DailyState::no_crop(cropcrl_weather::Date::new(1999, 150).unwrap(), 3);
        state.sw[0] = 0.086_46;
        (state.xlai, state.vstage, state.cumsumfert, state.rain) = (2.456_4, 7.46, 59.6, 12.34);
        let mut out = vec![0f32; fields.len()];
        observe(&fields, ObservationPrecision::Exact, &state, &mut out);
        assert_eq!(out, [0.086_46, 2.456_4, 7.46, 59.6, 12.34]);
        observe(&fields, ObservationPrecision::Dssat, &state, &mut out);
        // SW F8.3, LAID F6.2, L#SD F6.1, NAPC I; rain comes from the weather file as it is
        assert_eq!(out, [0.086, 2.46, 7.5, 60.0, 12.34]);
        assert_eq!("dssat".parse(), Ok(ObservationPrecision::Dssat));
        assert!("rounded"
            .parse::<ObservationPrecision>()
            .unwrap_err()
            .contains("exact or dssat"));
    }

    #[test]
    fn names_parse_and_errors_are_clear() {
        assert_eq!(ObsField::parse("SW3", 11).unwrap(), vec![ObsField::Sw(2)]);
        assert_eq!(
            ObsField::parse("no3_11", 11).unwrap(),
            vec![ObsField::No3(10)]
        );
        assert_eq!(ObsField::parse("nh4", 4).unwrap().len(), 4);
        let e = ObsField::parse("sw12", 11).unwrap_err().to_string();
        assert!(e.contains("layer 12") && e.contains("11 layers"), "{e}");
        let e = ObsField::parse("yield", 11).unwrap_err().to_string();
        assert!(e.contains("\"yield\"") && e.contains("vstage"), "{e}");
        // `all` names every field once
        let all = all_fields(11);
        let space = ObservationSpace::of(&all);
        let mut names = space.names();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), all.len());
        assert_eq!(all.len(), 37 + 3 * 11);
    }
}
