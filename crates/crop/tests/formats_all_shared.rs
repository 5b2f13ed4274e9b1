//! Every file under `../shared/data/dssat` that cropcrl reads parses: `.WTH` (with Fill
//! where it is defective), `.SOL`, `.CUL`, `.ECO`, `.MZX`.

use cropcrl_crop::inputs::{cul_eco, filex, sol};
use cropcrl_weather::wth::{self, ReadOptions};
use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

#[test]
fn every_shared_input_file_parses() {
    let root = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/dssat"
    ));
    if !root.is_dir() {
        eprintln!("{} not found: skipped", root.display());
        return;
    }
    let mut all = Vec::new();
    files(&root, &mut all);
    all.sort();
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    for f in &all {
        let ext = f
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_uppercase();
        let text = || std::fs::read_to_string(f).unwrap();
        let ok = match ext.as_str() {
            "WTH" => wth::read_file(f, &ReadOptions::fill()).map(|s| s.days().len()),
            "SOL" => sol::parse_profiles(&text(), f).map(|p| p.len()),
            "CUL" => cul_eco::parse_cultivars(&text(), f).map(|c| c.len()),
            "ECO" => cul_eco::parse_ecotypes(&text(), f).map(|e| e.len()),
            "MZX" => filex::read_filex(f).map(|t| t.len()),
            _ => continue,
        };
        let n = ok.unwrap_or_else(|e| panic!("{e}"));
        assert!(n > 0, "{}: nothing read", f.display());
        *counts.entry(ext).or_default() += 1;
    }
    let counts: Vec<(&str, usize)> = counts.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    assert_eq!(
        counts,
        [("CUL", 1), ("ECO", 1), ("MZX", 1), ("SOL", 1), ("WTH", 20)]
    );
}
