//! Property-based fuzzing of the DSSAT file parsers (WTH, SOL, CUL/ECO, FileX, FileA): from a
//! valid file (embedded data, or the shared DSSAT files where they are), mutated text (bytes
//! replaced, lines deleted, duplicated or swapped, numbers replaced by extreme values, text cut)
//! never panics a parser, and every refusal names the file. A profile that parses also lays
//! out into computational layers without panicking. proptest shrinks a failure to a small
//! mutation and reports it; the number of cases is fixed (no timed test).

use cropcrl_crop::inputs::cul_eco::{parse_cultivars, parse_ecotypes};
use cropcrl_crop::inputs::embedded_genotypes::{MZCER048_CUL, MZCER048_ECO};
use cropcrl_crop::inputs::filea::parse_filea;
use cropcrl_crop::inputs::filex::parse_filex;
use cropcrl_crop::inputs::soil_profile::SoilProfile;
use cropcrl_crop::inputs::sol::{parse_profiles, write_profile};
use cropcrl_crop::soil_layers::SoilLayers;
use cropcrl_weather::wgen::{generate, WgenParams};
use cropcrl_weather::wth::{self, MissingPolicy, ReadOptions};
use cropcrl_weather::Site;
use proptest::prelude::*;
use std::path::Path;

mod mutation;
use mutation::{edits, mutated};

fn shared(rel: &str) -> Option<String> {
    let p = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/")).join(rel);
    std::fs::read_to_string(p).ok()
}

/// An error of a parser must name the file it read.
fn names_file<T, E: std::fmt::Display>(result: Result<T, E>, file: &str) -> Result<(), String> {
    match result {
        Ok(_) => Ok(()),
        Err(e) if e.to_string().contains(file) => Ok(()),
        Err(e) => Err(format!("error without the file name {file}: {e}")),
    }
}

fn wth_seed() -> String {
    let series = generate(&WgenParams::ames(), &Site::ames(), 1999, 1, 3);
    wth::write_string(&series)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn wth_parser_refuses_or_reads_mutated_weather(edits in edits()) {
        let text = mutated(&wth_seed(), &edits);
        for missing in [MissingPolicy::Error, MissingPolicy::Fill] {
            let opts = ReadOptions { missing };
            let r = wth::parse_str(&text, Path::new("FUZZ.WTH"), &opts);
            prop_assert!(names_file(r, "FUZZ.WTH").is_ok(), "{text}");
        }
    }

    #[test]
    fn sol_parser_refuses_or_reads_mutated_profiles(edits in edits()) {
        let text = mutated(&write_profile(&SoilProfile::isuv950008()), &edits);
        match parse_profiles(&text, Path::new("FUZZ.SOL")) {
            Ok(profiles) => {
                for p in &profiles {
                    let _ = SoilLayers::from_profile(p);
                }
            }
            Err(e) => prop_assert!(e.to_string().contains("FUZZ.SOL"), "{e}"),
        }
    }

    #[test]
    fn cul_and_eco_parsers_refuse_or_read_mutated_genotypes(edits in edits()) {
        let cul = mutated(MZCER048_CUL, &edits);
        prop_assert!(names_file(parse_cultivars(&cul, Path::new("FUZZ.CUL")), "FUZZ.CUL").is_ok());
        let eco = mutated(MZCER048_ECO, &edits);
        prop_assert!(names_file(parse_ecotypes(&eco, Path::new("FUZZ.ECO")), "FUZZ.ECO").is_ok());
    }

    #[test]
    fn filex_and_filea_parsers_refuse_or_read_mutated_experiments(edits in edits()) {
        for name in ["data/dssat-sites/Maize/UFGA8201.MZX", "data/dssat/Maize/IUAF9901.MZX"] {
            let Some(seed) = shared(name) else { continue };
            let text = mutated(&seed, &edits);
            prop_assert!(names_file(parse_filex(&text, Path::new("FUZZ.MZX")), "FUZZ.MZX").is_ok());
        }
        if let Some(seed) = shared("data/dssat-sites/Maize/UFGA8201.MZA") {
            let text = mutated(&seed, &edits);
            prop_assert!(names_file(parse_filea(&text, Path::new("FUZZ.MZA")), "FUZZ.MZA").is_ok());
        }
    }
}
