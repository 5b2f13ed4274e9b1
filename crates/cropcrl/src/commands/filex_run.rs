//! `cropcrl season --filex FILE.MZX`: run the treatments of a DSSAT experiment file, each
//! with its inputs found as DSSAT finds them, and print one CSV row per treatment (our yields
//! beside the observed ones of its FileA (.MZA), when there is one).

use super::season::{SeasonRequest, RESULT_COLUMNS};
use crate::filex::locate::DataOverrides;
use crate::filex::run::{run_treatment_with, TreatmentRun};
use crate::output::write_atomic;
use anyhow::{bail, Context, Result};
use cropcrl_crop::inputs::filea::read_filea;
use cropcrl_crop::inputs::filex::{read_filex_with, FilexTreatment, UnsupportedPolicy};
use std::path::Path;

/// The CSV columns, in order (a stable contract): `trno`, `name`, the season columns, the
/// irrigation applied (DSSAT's IRCM), the observed yield and our error against it.
pub fn filex_columns() -> Vec<&'static str> {
    let mut c = vec!["trno", "name"];
    c.extend(RESULT_COLUMNS);
    c.extend(["irrigation_mm", "obs_yield_kg_ha", "yield_error_pct"]);
    c
}

pub fn run(args: &SeasonRequest, filex: &Path) -> Result<()> {
    if args.field.cultivar.is_some() {
        bail!("--cultivar does not apply with --filex: the FileX names each treatment's cultivar (use --genotype-dir for other cultivar files)");
    }
    let treatments = read_filex_with(filex, UnsupportedPolicy::Ignore)?;
    let chosen: Vec<&FilexTreatment> = treatments
        .iter()
        .filter(|t| args.treatment.is_none_or(|n| n == t.number))
        .collect();
    if chosen.is_empty() {
        bail!(
            "{}: no treatment {}",
            filex.display(),
            args.treatment.map(|n| n.to_string()).unwrap_or_default()
        );
    }
    for t in &chosen {
        refuse_or_report(t, args.ignore_unsupported)?;
    }
    if args.format == super::season::Format::Json {
        bail!("--format json does not apply with --filex: it prints one CSV row per treatment");
    }
    if args.daily.is_some() && chosen.len() > 1 {
        bail!(
            "--daily writes one season: {} has {} treatments, choose one with --treatment",
            filex.display(),
            chosen.len()
        );
    }
    let run = TreatmentRun {
        fill_missing: args.fill_missing,
        scenario: crate::setup::parse_scenario(&args.scenario)?,
        keep_daily: args.daily.is_some(),
    };
    let overrides = DataOverrides {
        data_dir: args.data_dir.clone(),
        weather: args.weather.clone(),
        soil: args.field.soil.clone(),
        profile: args.field.profile.clone(),
        genotype_dir: args.field.genotype_dir.clone(),
    };
    let observed = read_filea(&filex.with_extension("MZA")).ok();
    let mut out = csv::Writer::from_writer(std::io::stdout());
    out.write_record(filex_columns())?;
    for t in chosen {
        let (r, daily) = run_treatment_with(filex, t, &overrides, &run)
            .with_context(|| format!("{}: treatment {}", filex.display(), t.number))?;
        let whose = format!("{}: treatment {}: ", filex.display(), t.number);
        crate::unapplied::report_unapplied(&whose, &t.management, &r);
        if let Some(path) = &args.daily {
            write_atomic(
                path,
                super::season::daily_csv(&daily).as_bytes(),
                args.force,
            )?;
        }
        let obs = observed
            .as_ref()
            .and_then(|o| o.iter().find(|x| x.trno == t.number))
            .and_then(|x| x.values.get("HWAM").copied());
        let mut row = vec![t.number.to_string(), t.name.clone()];
        row.extend(super::season::result_values(&r));
        row.push(format!("{:.1}", r.irrigation_mm));
        match obs {
            Some(o) => row.extend([
                format!("{o:.0}"),
                format!("{:+.1}", 100.0 * (r.yield_kg_ha / o - 1.0)),
            ]),
            None => row.extend([String::new(), String::new()]),
        }
        out.write_record(&row)?;
    }
    out.flush()?;
    Ok(())
}

/// Refuse a treatment that asks for what is not simulated, or, with `--ignore-unsupported`,
/// print each ignored item to stderr; print each value filled in as DSSAT fills it.
fn refuse_or_report(t: &FilexTreatment, ignore: bool) -> Result<()> {
    for r in &t.repaired {
        eprintln!("treatment {}: repaired: {r}", t.number);
    }
    if let Some(first) = t.ignored.first() {
        if !ignore {
            bail!(
                "{}\n(treatment {}; pass --ignore-unsupported to run it without it)",
                first.to_error(),
                t.number
            );
        }
        for u in &t.ignored {
            eprintln!("treatment {}: ignored: {u}", t.number);
        }
    }
    Ok(())
}
