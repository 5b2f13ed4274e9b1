//! Physical bounds of CERES-Maize cultivar (`.CUL`) and ecotype (`.ECO`) parameters, checked
//! where a genotype file is read, so that a value no maize can have (P5 -80, G2 9e99) is an
//! error naming the file, line and field instead of a season.
//!
//! DSSAT's `MZCER048.CUL` gives calibration ranges in its `999991 MINIMA` / `999992 MAXIMA`
//! lines (P1 5-450, P2 0-2, P5 580-999, G2 248-990, G3 5-16.5, PHINT 38-75); real cultivars of
//! that same file pass them (P5 390-1034, G2 up to 1170), so the bounds here are about twice
//! those maxima: they refuse the impossible, not the unusual. Ecotype bounds hold every
//! ecotype of `MZCER048.ECO` with a wide margin; TOPT and ROPT above TBASE is what the thermal
//! time of CERES-Maize (MZ_PHENOL) needs to be positive.

use crate::inputs::cultivar::{Cultivar, Ecotype};
use cropcrl_weather::plausibility::short_number;

/// A range of a parameter; `low_open` excludes the lower bound (a rate or a duration that
/// must be positive).
#[derive(Debug, Clone, Copy)]
struct Bound {
    field: &'static str,
    low: f64,
    low_open: bool,
    high: f64,
    unit: &'static str,
}

const fn positive(field: &'static str, high: f64, unit: &'static str) -> Bound {
    Bound {
        field,
        low: 0.0,
        low_open: true,
        high,
        unit,
    }
}

const fn closed(field: &'static str, low: f64, high: f64, unit: &'static str) -> Bound {
    Bound {
        field,
        low,
        low_open: false,
        high,
        unit,
    }
}

/// The cultivar bounds, in the order of [`cultivar_values`].
const CULTIVAR_BOUNDS: [Bound; 6] = [
    positive("P1", 1000.0, "°C·d"),
    closed("P2", 0.0, 10.0, "days/h"),
    positive("P5", 2000.0, "°C·d"),
    positive("G2", 2000.0, "kernels/plant"),
    positive("G3", 30.0, "mg/day"),
    positive("PHINT", 200.0, "°C·d"),
];

/// The ecotype bounds, in the order of [`ecotype_values`].
const ECOTYPE_BOUNDS: [Bound; 11] = [
    closed("TBASE", -10.0, 20.0, "°C"),
    closed("TOPT", -10.0, 50.0, "°C"),
    closed("ROPT", -10.0, 50.0, "°C"),
    closed("P20", 0.0, 24.0, "h"),
    positive("DJTI", 30.0, "days"),
    positive("GDDE", 100.0, "°C·d/cm"),
    positive("DSGFT", 1000.0, "°C·d"),
    positive("RUE", 10.0, "g/MJ"),
    positive("KCAN", 1.5, ""),
    closed("TSEN", -20.0, 20.0, "°C"),
    closed("CDAY", 0.0, 100.0, "days"),
];

fn cultivar_values(c: &Cultivar) -> [f64; 6] {
    [c.p1, c.p2, c.p5, c.g2, c.g3, c.phint]
}

fn ecotype_values(e: &Ecotype) -> [f64; 11] {
    [
        e.tbase_c, e.topt_c, e.ropt_c, e.p20_h, e.djti_d, e.gdde, e.dsgft, e.rue_g_mj, e.kcan,
        e.tsen_c, e.cday,
    ]
}

/// What is wrong with `value` against `b`, if anything.
fn violation(b: &Bound, value: f64) -> Option<String> {
    let above_low = if b.low_open {
        value > b.low
    } else {
        value >= b.low
    };
    if above_low && value <= b.high {
        return None;
    }
    let open = if b.low_open { "(" } else { "[" };
    Some(format!(
        "{} {} is outside {open}{}, {}] {}",
        b.field,
        short_number(value),
        b.low,
        b.high,
        b.unit
    ))
}

/// The first parameter of `c` outside its bound: (field, message).
pub fn cultivar_violation(c: &Cultivar) -> Option<(&'static str, String)> {
    CULTIVAR_BOUNDS
        .iter()
        .zip(cultivar_values(c))
        .find_map(|(b, v)| violation(b, v).map(|m| (b.field, m)))
}

/// The first parameter of `e` outside its bound, or TOPT / ROPT not above TBASE.
pub fn ecotype_violation(e: &Ecotype) -> Option<(&'static str, String)> {
    if let Some(found) = ECOTYPE_BOUNDS
        .iter()
        .zip(ecotype_values(e))
        .find_map(|(b, v)| violation(b, v).map(|m| (b.field, m)))
    {
        return Some(found);
    }
    for (field, v) in [("TOPT", e.topt_c), ("ROPT", e.ropt_c)] {
        if v <= e.tbase_c {
            return Some((
                field,
                format!(
                    "{field} {v} °C must be above TBASE {} °C (development needs a positive \
                     thermal time)",
                    e.tbase_c
                ),
            ));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_genotypes_are_within_the_bounds() {
        assert_eq!(cultivar_violation(&Cultivar::ib1052()), None);
        assert_eq!(ecotype_violation(&Ecotype::ib0001()), None);
    }

    #[test]
    fn each_bound_refuses_what_lies_past_it() {
        let mut c = Cultivar::ib1052();
        c.p2 = 0.0;
        assert_eq!(
            cultivar_violation(&c),
            None,
            "P2 0 is a day-neutral cultivar"
        );
        c.p5 = 0.0;
        assert_eq!(
            cultivar_violation(&c).unwrap(),
            ("P5", "P5 0 is outside (0, 2000] °C·d".to_string())
        );
        let mut c = Cultivar::ib1052();
        c.g2 = 9e99;
        assert_eq!(
            cultivar_violation(&c).unwrap().1,
            "G2 9e99 is outside (0, 2000] kernels/plant"
        );
        let mut e = Ecotype::ib0001();
        e.tbase_c = 12.0;
        e.topt_c = 11.0;
        assert_eq!(ecotype_violation(&e).unwrap().0, "TOPT");
        let mut e = Ecotype::ib0001();
        e.kcan = 2.0;
        assert_eq!(ecotype_violation(&e).unwrap().0, "KCAN");
    }
}
