//! Applications dated after the day a season ended (maturity, or a cold kill, came first) are
//! not applied, as in DSSAT, whose run ends with the crop. Each one is reported on stderr, so
//! a result is never read as that of the management asked for.

use cropcrl_crop::inputs::management::Management;
use cropcrl_crop::SeasonResult;

/// One note per fertilizer or irrigation event of `m` after the last simulated day of `r`;
/// `whose` prefixes each (e.g. `treatment 2: `).
pub fn unapplied_events(whose: &str, m: &Management, r: &SeasonResult) -> Vec<String> {
    let ended = format!(
        "the season ended on {} ({})",
        r.last_date,
        r.status.as_str()
    );
    let fertilizer = m
        .fertilizer
        .iter()
        .filter(|f| f.date > r.last_date)
        .map(|f| (f.date, format!("fertilizer of {} kg N/ha", f.n_kg_ha)));
    let irrigation = m
        .irrigation
        .events
        .iter()
        .filter(|e| e.date > r.last_date)
        .map(|e| (e.date, format!("irrigation of {} mm", e.amount_mm)));
    fertilizer
        .chain(irrigation)
        .map(|(date, what)| format!("{whose}note: {what} on {date} was not applied: {ended}"))
        .collect()
}

/// Print [`unapplied_events`] to stderr.
pub fn report_unapplied(whose: &str, m: &Management, r: &SeasonResult) {
    for line in unapplied_events(whose, m, r) {
        eprintln!("{line}");
    }
}
