//! `.SOL` reading and writing: the shared ISUV950008 file, the embedded default, errors.

use cropcrl_crop::inputs::sol::{parse_profiles, read_profile, write_profile};
use cropcrl_crop::SoilProfile;
use dssat_format::FormatError;
use std::path::{Path, PathBuf};

fn sol_file() -> Option<PathBuf> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat/Soil/ISUV950008.SOL"
    ));
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("{} not found: skipped", p.display());
        None
    }
}

#[test]
fn shared_profile_equals_the_embedded_default() {
    let Some(f) = sol_file() else { return };
    let p = read_profile(&f, "ISUV950008").unwrap();
    assert_eq!(p, SoilProfile::isuv950008());
    assert_eq!(p.layers.len(), 10);
    assert_eq!(p.layers[9].bottom_cm, 152.0);
    assert_eq!(p.layers[0].silt_pct, None);
    assert_eq!(p.lat_deg, Some(42.0));
}

#[test]
fn write_then_parse_is_exact() {
    let mut p = SoilProfile::isuv950008();
    p.layers[2].ll = 0.1234;
    p.layers[3].ksat_cm_h = None;
    p.lat_deg = None;
    let text = write_profile(&p);
    let back = parse_profiles(&text, Path::new("W.SOL")).unwrap();
    assert_eq!(back, vec![p], "{text}");
    let mut q = SoilProfile::isuv950008();
    q.lat_deg = Some(-41.5875);
    let back = parse_profiles(&write_profile(&q), Path::new("W.SOL")).unwrap();
    assert_eq!(back, vec![q]);
    let text = write_profile(&SoilProfile::isuv950008());
    assert!(text.contains("\n     5   -99 0.110 0.300 0.361 1.000  3.30  1.45  2.03  21.0   -99   -99   -99   6.4   -99   -99\n"), "{text}");
}

fn two_profiles() -> String {
    let a = write_profile(&SoilProfile::isuv950008());
    let mut b = SoilProfile::isuv950008();
    b.id = "TEST000002".into();
    b.layers.truncate(2);
    // A second layer table, as many DSSAT files have, must be skipped.
    let extra = "@  SLB  SLPX  SLPT  SLPO CACO3  SLAL  SLFE  SLMN  SLBS  SLPA  SLPB  SLKE  SLMG  SLNA  SLSU  SLEC  SLCA\n     5   -99   -99   -99   -99   -99   -99   -99   -99   -99   -99   -99   -99   -99   -99   -99   -99\n";
    format!("*SOILS: test file\n\n{a}{extra}\n{}", write_profile(&b))
}

#[test]
fn many_profiles_are_selected_by_id_and_extra_tables_skipped() {
    let dir = std::env::temp_dir().join(format!("formats_sol_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("T.SOL");
    std::fs::write(&f, two_profiles()).unwrap();
    let p = read_profile(&f, "TEST000002").unwrap();
    assert_eq!(p.layers.len(), 2);
    assert_eq!(
        read_profile(&f, "isuv950008").unwrap(),
        SoilProfile::isuv950008()
    );
    let e = read_profile(&f, "XXXX000001").unwrap_err();
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        e.to_string().ends_with(
            "T.SOL: no soil profile \"XXXX000001\" (the file has: ISUV950008, TEST000002)"
        ),
        "{e}"
    );
}

fn with_line(n: usize, f: impl Fn(&str) -> String) -> String {
    let text = write_profile(&SoilProfile::isuv950008());
    text.lines()
        .enumerate()
        .map(|(i, l)| if i + 1 == n { f(l) } else { l.to_string() })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn required_missing_values_are_located() {
    // Line 7 is the first layer; SDUL is the 4th field.
    let text = with_line(7, |l| l.replacen("0.300", "  -99", 1));
    let e = parse_profiles(&text, Path::new("B.SOL")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "B.SOL:7: field SDUL: value -99 is missing (-99)"
    );
    let text = with_line(5, |l| l.replacen("0.09", " -99", 1));
    let e = parse_profiles(&text, Path::new("B.SOL")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "B.SOL:5: field SALB: value -99 is missing (-99)"
    );
    let text = with_line(8, |l| l.replacen("1.45", "x.45", 1));
    let e = parse_profiles(&text, Path::new("B.SOL")).unwrap_err();
    assert!(
        matches!(e, FormatError::NotANumber { ref field, .. } if field == "SBDM"),
        "{e}"
    );
}

#[test]
fn dssat_substitutions_are_made_and_reported() {
    // SBDM -99 and 0 are SOILDYN's 1.2 g/cm3; SLHW 14 is 7.0; each reported with its line.
    let text = with_line(8, |l| l.replacen("1.45", " -99", 1));
    let text = text
        .lines()
        .enumerate()
        .map(|(i, l)| match i + 1 {
            9 => l.replacen("1.45", "0.00", 1),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let p = &parse_profiles(&text, Path::new("B.SOL")).unwrap()[0];
    assert_eq!(p.layers[1].bulk_density_g_cm3, 1.2);
    assert_eq!(
        p.repaired[0],
        "B.SOL:8: field SBDM: bulk density -99 g/cm3 read as 1.2 g/cm3 (as DSSAT-CSM does)"
    );
    assert!(p
        .repaired
        .iter()
        .any(|r| r.starts_with("B.SOL:9: field SBDM: bulk density 0 g/cm3")));
    let text = with_line(8, |l| l.replacen("   6.4", "  14.0", 1));
    let p = &parse_profiles(&text, Path::new("B.SOL")).unwrap()[0];
    assert_eq!(p.layers[1].ph_water, Some(7.0));
    assert_eq!(
        p.repaired,
        ["B.SOL:8: field SLHW: pH 14 read as 7.0 (as DSSAT-CSM does)"]
    );
}

#[test]
fn physical_checks_are_located() {
    let text = with_line(8, |l| l.replacen("0.110", "0.310", 1));
    let e = parse_profiles(&text, Path::new("B.SOL")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "B.SOL:8: field SLLL: lower limit 0.31 must be >= 0 and below SDUL 0.3"
    );
    let text = with_line(9, |l| l.replacen("0.361", "0.299", 1));
    let e = parse_profiles(&text, Path::new("B.SOL")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("B.SOL:9: field SSAT: saturation 0.299"),
        "{e}"
    );
    let text = with_line(9, |l| l.replacen("    31", "    12", 1));
    let e = parse_profiles(&text, Path::new("B.SOL")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "B.SOL:9: field SLB: layer bottom 12 cm is not below the layer above (18 cm): depths must increase"
    );
}

#[test]
fn missing_column_and_structure_errors() {
    let text = with_line(6, |l| l.replace("  SBDM", ""));
    let e = parse_profiles(&text, Path::new("B.SOL")).unwrap_err();
    // One field too many for the header now.
    assert!(e.to_string().starts_with("B.SOL:7:"), "{e}");
    let text = "*X  no tables\n";
    let e = parse_profiles(text, Path::new("B.SOL")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "B.SOL:1: profile X has no surface line (@ SCOM SALB SLU1 ...)"
    );
    let text = "@ SCOM  SALB\n";
    let e = parse_profiles(text, Path::new("B.SOL")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("B.SOL:1: line outside any soil profile"),
        "{e}"
    );
}

#[test]
fn missing_required_column_and_default_factors() {
    let text = "*P1  x\n@ SCOM  SALB  SLU1  SLDR  SLRO\n   -99  0.09   9.8  0.40  84.0\n@  SLB  SLLL  SDUL  SSAT  SRGF  SBDM\n     5 0.110 0.300 0.361 1.000  1.45\n";
    let e = parse_profiles(text, Path::new("C.SOL")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "C.SOL:4: required column SLOC is not in the header"
    );
    let text = text
        .replace("  SBDM\n", "  SBDM  SLOC\n")
        .replace("  1.45\n", "  1.45  2.00\n");
    let p = &parse_profiles(&text, Path::new("C.SOL")).unwrap()[0];
    assert_eq!((p.mineralization_factor, p.fertility_factor), (1.0, 1.0));
    assert_eq!(p.layers[0].ksat_cm_h, None);
    assert_eq!(p.description, "x");
}

/// DSSAT's generic SOIL.SOL holds incomplete profiles: only the one asked for is read.
#[test]
fn soil_sol_reads_only_the_profile_asked_for() {
    let f = std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat-sites/Soil/SOIL.SOL"
    ));
    if !f.is_file() {
        eprintln!("{} not found: skipped", f.display());
        return;
    }
    let p = cropcrl_crop::inputs::sol::read_profile(&f, "IBMZ910014").unwrap();
    assert_eq!(p.id, "IBMZ910014");
    assert_eq!(p.layers.last().unwrap().bottom_cm, 180.0);
    assert!(
        p.description.contains("Millhopper Fine Sand"),
        "{}",
        p.description
    );
    assert!(p.repaired.is_empty(), "{:?}", p.repaired);
    // IBSB910009 (bulk density and organic carbon 0): DSSAT takes the bulk density as 1.2 but
    // estimates the organic carbon from texture, which is not simulated: an error when it is
    // the one asked for.
    let e = cropcrl_crop::inputs::sol::read_profile(&f, "IBSB910009").unwrap_err();
    assert!(
        e.to_string()
            .contains("SOIL.SOL:291: field SLOC: organic carbon 0 % is below 0.001 %"),
        "{e}"
    );
    let e = cropcrl_crop::inputs::sol::read_profile(&f, "XXXX000000").unwrap_err();
    assert!(
        e.to_string()
            .contains("no soil profile \"XXXX000000\" (the file has: "),
        "{e}"
    );
}
