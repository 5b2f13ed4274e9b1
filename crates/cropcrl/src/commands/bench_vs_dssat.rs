//! `cropcrl bench season --vs-dssat --filex X.MZX`: the native simulator and the real DSSAT-CSM
//! on the same treatments in the same sitting, so the speed figure is a ratio that does not
//! depend on how busy the machine is.

use crate::filex::locate::DataOverrides;
use crate::filex::run::run_treatment;
use anyhow::{bail, Context, Result};
use cropcrl_crop::inputs::filex::{read_filex_with, UnsupportedPolicy};
use cropcrl_env::dssat::DssatBackend;
use cropcrl_env::dssat_filex::{summary_treatments, FilexData};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `bench season --vs-dssat` times.
#[derive(Debug, Clone)]
pub struct VsDssat {
    pub filex: PathBuf,
    pub data_dir: Option<PathBuf>,
    /// A soil file (DSSAT gets it as its SOIL.SOL; ours reads the FileX's ID_SOIL from it).
    pub soil: Option<PathBuf>,
    /// Weather repairs on our side (DSSAT reads the file its own way).
    pub fill_missing: bool,
    pub repeats: u32,
}

/// Time `repeats` passes of every treatment of `filex` through DSSAT (one `dscsm048 A` process
/// per pass, as a DSSAT user runs an experiment) and through the native FileX path (one
/// thread), alternating, and print the medians and their ratio.
pub fn run(args: &VsDssat) -> Result<()> {
    let (filex, data_dir) = (args.filex.as_path(), args.data_dir.as_deref());
    let dssat = DssatBackend::locate()?;
    let treatments = read_filex_with(filex, UnsupportedPolicy::Refuse)?;
    let data_root = match data_dir {
        Some(d) => d.to_path_buf(),
        None => filex
            .parent()
            .map(|p| p.join(".."))
            .unwrap_or_else(|| PathBuf::from("..")),
    };
    let data = FilexData {
        filex: filex.to_path_buf(),
        weather_dir: data_root.join("Weather"),
        soil_dir: data_root.join("Soil"),
        soil_file: args.soil.clone(),
    };
    let overrides = DataOverrides {
        data_dir: data_dir.map(Path::to_path_buf),
        soil: args.soil.clone(),
        ..DataOverrides::default()
    };
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    for _ in 0..args.repeats.max(1) {
        let start = Instant::now();
        let summary = dssat.run_filex(&data)?;
        theirs.push(start.elapsed().as_secs_f64());
        let ran = summary_treatments(&summary);
        if ran.len() != treatments.len() {
            bail!(
                "DSSAT ran {} of the {} treatments of {} (treatments {ran:?})",
                ran.len(),
                treatments.len(),
                filex.display()
            );
        }
        let start = Instant::now();
        for t in &treatments {
            let r = run_treatment(filex, t, &overrides, args.fill_missing)
                .with_context(|| format!("{}: treatment {}", filex.display(), t.number))?;
            std::hint::black_box(r);
        }
        ours.push(start.elapsed().as_secs_f64());
    }
    let n = treatments.len() as f64;
    let (ours, theirs) = (median(&mut ours), median(&mut theirs));
    println!("treatments {} -", treatments.len());
    println!("dssat_s_per_treatment {:.6} s", theirs / n);
    println!("cropcrl_s_per_treatment {:.6} s", ours / n);
    println!("speedup_vs_dssat {:.1} x", theirs / ours);
    Ok(())
}

fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}
