//! DSSAT 4.8's maize cultivar and ecotype files (`MZCER048.CUL`, `MZCER048.ECO`), vendored
//! from the public DSSAT-CSM source (github.com/DSSAT/dssat-csm-os, `Data/Genotype/`; BSD
//! 3-clause licence in `data/genotype/DSSAT-LICENSE.txt`) and embedded, so a FileX's INGENO
//! resolves to its cultivar and ecotype without any file at run time.

use crate::inputs::cul_eco::{parse_cultivars, parse_ecotypes};
use crate::inputs::cultivar::{Cultivar, Ecotype};
use dssat_format::{FormatError, Location};
use std::path::Path;

/// The text of DSSAT 4.8's `MZCER048.CUL`.
pub const MZCER048_CUL: &str = include_str!("../../data/genotype/MZCER048.CUL");
/// The text of DSSAT 4.8's `MZCER048.ECO`.
pub const MZCER048_ECO: &str = include_str!("../../data/genotype/MZCER048.ECO");

const CUL_NAME: &str = "<embedded MZCER048.CUL>";
const ECO_NAME: &str = "<embedded MZCER048.ECO>";

/// Every cultivar of the embedded `MZCER048.CUL`.
pub fn embedded_cultivars() -> Result<Vec<Cultivar>, FormatError> {
    parse_cultivars(MZCER048_CUL, Path::new(CUL_NAME))
}

/// Every ecotype of the embedded `MZCER048.ECO`.
pub fn embedded_ecotypes() -> Result<Vec<Ecotype>, FormatError> {
    parse_ecotypes(MZCER048_ECO, Path::new(ECO_NAME))
}

/// Cultivar `id` (INGENO, e.g. `IB0035`) and its ecotype, from the embedded DSSAT files;
/// the first line of an id, as DSSAT reads it.
pub fn embedded_cultivar(id: &str) -> Result<(Cultivar, Ecotype), FormatError> {
    let cultivar = embedded_cultivars()?
        .into_iter()
        .find(|c| c.id.eq_ignore_ascii_case(id))
        .ok_or_else(|| FormatError::Structure {
            at: Location::new(CUL_NAME, 0),
            message: format!("no cultivar {id:?} in DSSAT 4.8's maize cultivars"),
        })?;
    let ecotype = embedded_ecotypes()?
        .into_iter()
        .find(|e| e.id.eq_ignore_ascii_case(&cultivar.ecotype_id))
        .ok_or_else(|| FormatError::Structure {
            at: Location::new(ECO_NAME, 0),
            message: format!(
                "cultivar {id} names ecotype {:?}, which is not in MZCER048.ECO",
                cultivar.ecotype_id
            ),
        })?;
    Ok((cultivar, ecotype))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_embedded_cultivar_has_its_ecotype() {
        let cultivars = embedded_cultivars().unwrap();
        assert!(cultivars.len() > 50, "{} cultivars", cultivars.len());
        for c in &cultivars {
            // DSSAT takes the first line of an id written twice (IB0067 is).
            let first = cultivars.iter().find(|x| x.id == c.id).unwrap();
            let (found, eco) = embedded_cultivar(&c.id).unwrap();
            assert_eq!(&found, first);
            assert!(eco.id.eq_ignore_ascii_case(&c.ecotype_id));
        }
    }

    #[test]
    fn the_dssat_sites_cultivars_resolve() {
        for id in ["IB0035", "ZA0002", "IB0012", "IB0063", "IB0060", "IB1052"] {
            let (c, _) = embedded_cultivar(id).unwrap();
            assert_eq!(c.id, id);
        }
        // IB1052 (DK 611) is the cultivar the simulator embeds by hand.
        assert_eq!(embedded_cultivar("IB1052").unwrap().0, Cultivar::ib1052());
        assert_eq!(embedded_cultivar("IB1052").unwrap().1, Ecotype::ib0001());
        let e = embedded_cultivar("XX9999").unwrap_err();
        assert_eq!(
            e.to_string(),
            "<embedded MZCER048.CUL>: no cultivar \"XX9999\" in DSSAT 4.8's maize cultivars"
        );
    }
}
