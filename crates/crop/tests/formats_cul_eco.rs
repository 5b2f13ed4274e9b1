//! `.CUL` / `.ECO` reading and writing: the shared MZCER048 files, embedded defaults, errors.

use cropcrl_crop::inputs::cul_eco::{
    parse_cultivars, parse_ecotypes, read_cultivar, read_ecotype, write_cultivars, write_ecotypes,
};
use cropcrl_crop::{Cultivar, Ecotype};
use std::path::{Path, PathBuf};

fn genotype(ext: &str) -> Option<PathBuf> {
    let p = PathBuf::from(format!(
        "{}/../../../shared/data/dssat/Genotype/MZCER048.{ext}",
        env!("CARGO_MANIFEST_DIR")
    ));
    p.is_file().then_some(p).or_else(|| {
        eprintln!("shared genotype files not found: skipped");
        None
    })
}

#[test]
fn shared_ib1052_and_ib0001_equal_the_embedded_defaults() {
    let (Some(cul), Some(eco)) = (genotype("CUL"), genotype("ECO")) else {
        return;
    };
    assert_eq!(read_cultivar(&cul, "IB1052").unwrap(), Cultivar::ib1052());
    assert_eq!(read_ecotype(&eco, "IB0001").unwrap(), Ecotype::ib0001());
}

#[test]
fn whole_shared_files_parse_and_round_trip() {
    let (Some(cul), Some(eco)) = (genotype("CUL"), genotype("ECO")) else {
        return;
    };
    let cultivars = parse_cultivars(&std::fs::read_to_string(&cul).unwrap(), &cul).unwrap();
    // 155+ active lines (commented ones skipped), names with spaces kept.
    assert!(cultivars.len() > 150, "{}", cultivars.len());
    let gl = cultivars.iter().find(|c| c.id == "IB0093").unwrap();
    assert_eq!(gl.name, "GL 582 MOD KBS");
    assert_eq!(gl.g3, 8.6);
    let exc = cultivars.iter().find(|c| c.id == "IB0174").unwrap();
    assert_eq!(exc.g2, 1170.0); // written "1170."
                                // A name longer than its 16-character column runs on.
    let gf = cultivars.iter().find(|c| c.id == "GF0001").unwrap();
    assert_eq!(
        (gf.name.as_str(), gf.ecotype_id.as_str(), gf.p1),
        ("Base Garst808-wh403", "IB0001", 250.0)
    );
    let back = parse_cultivars(&write_cultivars(&cultivars), Path::new("W.CUL")).unwrap();
    assert_eq!(back, cultivars);

    let ecotypes = parse_ecotypes(&std::fs::read_to_string(&eco).unwrap(), &eco).unwrap();
    assert_eq!(
        ecotypes.iter().map(|e| e.id.as_str()).collect::<Vec<_>>(),
        ["IB0001", "IB0002", "IB0003", "IB0004", "DFAULT"]
    );
    assert_eq!(ecotypes[3].name, "+5% RUE MIDWEST1");
    assert_eq!(ecotypes[1].rue_g_mj, 4.5);
    let back = parse_ecotypes(&write_ecotypes(&ecotypes), Path::new("W.ECO")).unwrap();
    assert_eq!(back, ecotypes);
}

#[test]
fn writer_reproduces_the_dssat_cultivar_line() {
    let text = write_cultivars(&[Cultivar::ib1052()]);
    assert!(
        text.contains(
            "@VAR#  VRNAME.......... EXPNO   ECO#    P1    P2    P5    G2    G3 PHINT\n\
         IB1052 DK 611               . IB0001 260.0 0.100 800.0 980.0  5.70 48.00\n"
        ),
        "{text}"
    );
}

#[test]
fn long_names_and_extra_decimals_round_trip() {
    let mut c = Cultivar::ib1052();
    c.name = "A VERY LONG CULTIVAR NAME".into();
    c.p2 = 0.12345;
    let back = parse_cultivars(&write_cultivars(&[c.clone()]), Path::new("W.CUL")).unwrap();
    assert_eq!(back, vec![c]);
    let mut e = Ecotype::ib0001();
    e.name = "X".into();
    e.kcan = 0.855;
    let back = parse_ecotypes(&write_ecotypes(&[e.clone()]), Path::new("W.ECO")).unwrap();
    assert_eq!(back, vec![e]);
}

const CUL: &str = "*MAIZE CULTIVAR COEFFICIENTS\n@VAR#  VRNAME.......... EXPNO   ECO#    P1    P2    P5    G2    G3 PHINT\n";

#[test]
fn errors_are_located() {
    let t = format!("{CUL}IB1052 DK 611               . IB0001 260.0 0.100 800.0 980.0  5.70\n");
    let e = parse_cultivars(&t, Path::new("T.CUL")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "T.CUL:3: field PHINT is missing (line too short: 9 of 10 fields)"
    );
    let t =
        format!("{CUL}IB1052 DK 611               . IB0001 260.0 0.100 800.0 abc    5.70 48.00\n");
    let e = parse_cultivars(&t, Path::new("T.CUL")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "T.CUL:3: field G2: cannot read \"abc\" as a number"
    );
    let t =
        format!("{CUL}IB1052 DK 611               . IB0001 260.0 0.100   -99 980.0  5.70 48.00\n");
    let e = parse_cultivars(&t, Path::new("T.CUL")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "T.CUL:3: field P5: value -99 is missing (-99)"
    );
    let t = CUL.replace(" PHINT", "");
    let e = parse_cultivars(&t, Path::new("T.CUL")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "T.CUL:2: required column PHINT is not in the header"
    );
    let dir = std::env::temp_dir().join(format!("formats_cul_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("T.CUL");
    std::fs::write(&f, write_cultivars(&[Cultivar::ib1052()])).unwrap();
    let e = read_cultivar(&f, "XX9999").unwrap_err();
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        e.to_string()
            .ends_with("T.CUL: no cultivar \"XX9999\" (the file has 1 of them)"),
        "{e}"
    );
}

#[test]
fn ecotype_without_tsen_cday_gets_dssat_defaults() {
    let t = "@ECO#  ECONAME.........  TBASE  TOPT ROPT   P2O  DJTI  GDDE  DSGFT  RUE   KCAN\nIB0001 GENERIC MIDWEST1    8.0 34.0  34.0  12.5   4.0   6.0   170.  4.2   0.85\n";
    let e = &parse_ecotypes(t, Path::new("O.ECO")).unwrap()[0];
    assert_eq!(e, &Ecotype::ib0001());
}

/// The vendored DSSAT 4.8 genotype files are the shared ones, byte for byte.
#[test]
fn vendored_genotype_files_equal_the_shared_ones() {
    use cropcrl_crop::inputs::embedded_genotypes::{MZCER048_CUL, MZCER048_ECO};
    let dir = std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat/Genotype"
    ));
    if !dir.is_dir() {
        eprintln!("{} not found: skipped", dir.display());
        return;
    }
    let cul = std::fs::read_to_string(dir.join("MZCER048.CUL")).unwrap();
    let eco = std::fs::read_to_string(dir.join("MZCER048.ECO")).unwrap();
    assert!(
        cul == MZCER048_CUL,
        "MZCER048.CUL differs from the shared one"
    );
    assert!(
        eco == MZCER048_ECO,
        "MZCER048.ECO differs from the shared one"
    );
}

/// Header columns count bytes: a multi-byte character where the name column starts (found by
/// tests/fuzz_parsers.rs) is read as part of the name instead of panicking.
#[test]
fn a_multibyte_character_in_the_name_column_is_read_not_a_panic() {
    let text = "@VAR#  VRNAME.......... EXPNO   ECO#    P1    P2    P5    G2    G3 PHINT\n\
                IB0027\u{81aa3}Garst 8750           . IB0001 190.0 0.200 930.0 891.0  6.30 38.90\n\
                IB0028 Caf\u{e9} au lait         . IB0001 190.0 0.200 930.0 891.0  6.30 38.90\n";
    let cultivars = parse_cultivars(text, Path::new("NAMES.CUL")).unwrap();
    assert_eq!(cultivars.len(), 2);
    assert!(
        cultivars[0].name.contains("Garst 8750"),
        "{:?}",
        cultivars[0].name
    );
    assert_eq!(cultivars[1].name, "Caf\u{e9} au lait");
    assert_eq!(cultivars[1].p1, 190.0);
}

#[test]
fn parameters_no_maize_can_have_are_refused_naming_file_line_and_field() {
    let line = |p5: &str, g2: &str, phint: &str| {
        format!("{CUL}IB1052 DK 611               . IB0001 260.0 0.100 {p5:>5} {g2:>5}  5.70 {phint:>5}\n")
    };
    for (text, expected) in [
        (
            line("-80.0", "980.0", "48.00"),
            "T.CUL:3: field P5: P5 -80 is outside (0, 2000] °C·d",
        ),
        (
            line("800.0", "980.0", "0.00"),
            "T.CUL:3: field PHINT: PHINT 0 is outside (0, 200] °C·d",
        ),
        (
            line("800.0", "9e99", "48.00"),
            "T.CUL:3: field G2: G2 9e99 is outside (0, 2000] kernels/plant",
        ),
    ] {
        let e = parse_cultivars(&text, Path::new("T.CUL")).unwrap_err();
        assert_eq!(e.to_string(), expected);
    }
    // DSSAT's calibration maxima (P5 999, G2 990) are passed by real cultivars: accepted
    assert!(parse_cultivars(&line("1034.", "1170.", "48.00"), Path::new("T.CUL")).is_ok());

    let eco = "@ECO#  ECONAME.........  TBASE  TOPT ROPT   P20  DJTI  GDDE  DSGFT  RUE   KCAN\n";
    let e = parse_ecotypes(
        &format!(
            "{eco}IB0001 GENERIC MIDWEST1   12.0 10.0  34.0  12.5   4.0   6.0   170.  4.2   0.85\n"
        ),
        Path::new("T.ECO"),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "T.ECO:2: field TOPT: TOPT 10 °C must be above TBASE 12 °C (development needs a \
         positive thermal time)"
    );
    let e = parse_ecotypes(
        &format!(
            "{eco}IB0001 GENERIC MIDWEST1    8.0 34.0  34.0  12.5   4.0   6.0   170.   -1   0.85\n"
        ),
        Path::new("T.ECO"),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "T.ECO:2: field RUE: RUE -1 is outside (0, 10] g/MJ"
    );
}

#[test]
fn an_id_written_twice_with_other_values_is_refused_when_it_is_read() {
    let dir = std::env::temp_dir().join(format!("formats_cul_twice_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("T.CUL");
    let ib1052 = "IB1052 DK 611               . IB0001 260.0 0.100 800.0 980.0  5.70 48.00\n";
    let other = "IB1052 DK 611 TEST          . IB0001 130.0 0.500 720.0 380.0  7.50 75.00\n";
    // the same line twice is harmless
    std::fs::write(&f, format!("{CUL}{ib1052}{ib1052}")).unwrap();
    assert_eq!(read_cultivar(&f, "IB1052").unwrap(), Cultivar::ib1052());
    std::fs::write(&f, format!("{CUL}{ib1052}{other}")).unwrap();
    let e = read_cultivar(&f, "IB1052").unwrap_err().to_string();
    assert!(
        e.ends_with(
            "T.CUL:4: field VAR#: cultivar IB1052 is also on line 3 with other values: one id, \
             one line (rename or remove one of them)"
        ),
        "{e}"
    );
    // the other ids of such a file are read
    let two = format!("{CUL}{ib1052}{other}{}", ib1052.replace("IB1052", "IB9999"));
    std::fs::write(&f, two).unwrap();
    let p5 = read_cultivar(&f, "IB9999").unwrap().p5;
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(p5, 800.0);
}
