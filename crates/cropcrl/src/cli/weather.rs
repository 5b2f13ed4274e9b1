//! `cropcrl weather ...`'s command line: the subcommands' options and help, as the plain
//! requests of [`crate::commands::weather`].

use crate::commands::weather::generate::{DEFAULT_FIRST_YEAR, MAX_YEARS};
use crate::commands::weather::{
    FitRequest, GenerateRequest, PerturbRequest, SummaryFormat, SummaryRequest, WeatherRequest,
};
use clap::{Args, Subcommand};
use cropcrl_weather::scenario::Scenario;
use std::path::PathBuf;

#[derive(Subcommand, Debug, Clone, PartialEq)]
pub enum WeatherCommand {
    // each takes its help (short and long) from the doc of its Args struct; a doc comment here
    // would replace the long help with its one line.
    Summary(SummaryArgs),
    Fit(FitArgs),
    Generate(GenerateArgs),
    Perturb(PerturbArgs),
}

impl From<WeatherCommand> for WeatherRequest {
    fn from(c: WeatherCommand) -> Self {
        match c {
            WeatherCommand::Summary(a) => WeatherRequest::Summary(a.into()),
            WeatherCommand::Fit(a) => WeatherRequest::Fit(a.into()),
            WeatherCommand::Generate(a) => WeatherRequest::Generate(a.into()),
            WeatherCommand::Perturb(a) => WeatherRequest::Perturb(a.into()),
        }
    }
}

/// The long help of `cropcrl weather summary` (shown after the options).
const HELP: &str = "\
For each calendar month: mean TMAX, TMIN and SRAD over the days that have them; the mean
monthly rain total and the mean number of wet days (rain >= 0.1 mm), both over the
month-years that are complete; and the count of missing values (-99 or blank).

Defects are listed with their line: blank or -99 values, duplicate days, days out of order,
gaps, commented-out records, notes after the last column, impossible values (outside the
physical bounds: SRAD 0-45 MJ/m2, TMAX/TMIN -90-70 °C, RAIN 0-2000 mm and at most 10000 mm
in 31 days, DEWP as temperatures, WIND 0-4320 km, PAR 0-103.5 mol/m2, RHUM 0-100 %; refused
even with --fill-missing), implausible values (TMIN above TMAX, which a simulation refuses on
the days it uses, more than 35 °C between them, beyond ±50 °C), runs
of identical records (filler), TAV/AMP of -99, and a series that starts after January 1 or
ends before December 31. Lines marked `!` stop reading without --fill-missing; lines marked
`-` are reported only: the values are used as written, as DSSAT uses them.

Without --fill-missing the file is summarised as written (missing values left out of the
means). With --fill-missing it is first repaired, as --fill-missing does everywhere in
cropcrl, and each repair is listed: duplicate day -> the first record is kept
(as DSSAT does); day out of order -> moved to its place; absent day -> inserted; missing
SRAD/TMAX/TMIN -> linear interpolation between the nearest days that have a value (the
nearest value at the ends of the file); missing RAIN -> 0 mm.

Exit status: 0 when the file can be used as it is (it has no defect, or only ones that do
not stop a simulation, such as a short year) or --fill-missing was given; 1 when it has
defects that stop reading it without --fill-missing, or an impossible value (the table and
the defects are still printed first), or when it cannot be read at all.

Examples:
  cropcrl weather summary IUAF9701.WTH
  cropcrl weather summary IUAF9701.WTH --fill-missing --format json";

/// Monthly table of a DSSAT weather file and every defect in it.
#[derive(Args, Debug, Clone, PartialEq)]
#[command(after_help = HELP)]
pub struct SummaryArgs {
    /// The DSSAT weather file (.WTH) to summarise.
    pub file: PathBuf,
    /// Repair the defects that stop reading (see below) and list each repair.
    #[arg(long)]
    pub fill_missing: bool,
    /// Output: an aligned table, CSV of the monthly rows (defects go to stderr), or JSON with
    /// months, defects and repairs.
    #[arg(long, value_enum, default_value_t = SummaryFormatArg::Table)]
    pub format: SummaryFormatArg,
}

/// `--format` of `weather summary`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SummaryFormatArg {
    Table,
    Csv,
    Json,
}

impl From<SummaryFormatArg> for SummaryFormat {
    fn from(a: SummaryFormatArg) -> Self {
        match a {
            SummaryFormatArg::Table => SummaryFormat::Table,
            SummaryFormatArg::Csv => SummaryFormat::Csv,
            SummaryFormatArg::Json => SummaryFormat::Json,
        }
    }
}

impl From<SummaryArgs> for SummaryRequest {
    fn from(a: SummaryArgs) -> Self {
        SummaryRequest {
            file: a.file,
            fill_missing: a.fill_missing,
            format: a.format.into(),
        }
    }
}

/// Fit WGEN stochastic weather generator parameters to daily weather files
///
/// WGEN (Richardson 1981; Richardson & Wright 1984): monthly two-state Markov chain of wet
/// days, monthly gamma distribution of wet-day rain, and Tmax/Tmin/Srad as seasonal Fourier
/// means and standard deviations (different on wet and dry days) with lag-1 correlated
/// residuals (Matalas 1967). The result is a TOML file for `weather generate --params`.
///
/// Every file must hold whole calendar years of one station. A file that cannot be used is
/// SKIPPED with its reason printed (the fit goes on with the others):
///   - it cannot be read (a -99 or blank value, a duplicate or missing day ...) and
///     --fill-missing is not given;
///   - it does not cover 1 January to 31 December, or has implausible values;
///   - it repeats a year of an earlier file (the first file given wins);
///   - its station is more than 0.1 degree from that of the first usable file (unless
///     --any-station).
///
/// The TOML file starts with a comment naming the command, the files used and those skipped.
///
/// Examples:
///   cropcrl weather fit IUAF8*.WTH IUAF9901.WTH --fill-missing --out ames.toml
///   cropcrl weather fit station/*.WTH --out params.toml --force
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct FitArgs {
    /// Daily weather files (.WTH), one or more years each.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Where to write the parameters (TOML).
    #[arg(long)]
    pub out: PathBuf,
    /// Replace --out if it exists.
    #[arg(long)]
    pub force: bool,
    /// Repair defects while reading (duplicate day: first kept; absent day inserted; missing
    /// SRAD/TMAX/TMIN interpolated; missing RAIN = 0) and print each repair.
    #[arg(long)]
    pub fill_missing: bool,
    /// Accept files from stations more than 0.1 degree apart.
    #[arg(long)]
    pub any_station: bool,
}

impl From<FitArgs> for FitRequest {
    fn from(a: FitArgs) -> Self {
        FitRequest {
            files: a.files,
            out: a.out,
            force: a.force,
            fill_missing: a.fill_missing,
            any_station: a.any_station,
        }
    }
}

/// Generate years of daily weather with the WGEN stochastic weather generator
///
/// Without --params the embedded Ames, Iowa parameters are used (fitted by `weather fit` to
/// the whole years of the Ames DSSAT files 1980-1999). The same --seed always gives the same
/// weather, bit for bit.
///
/// --scenario changes the generator, not the days (paper Section 3.3): Tmax and Tmin means
/// move by dT and wet-day rain amounts are scaled, so monthly means and totals follow the
/// scenario while days stay random. The wet days and the random residuals are the same for one
/// seed under every scenario, so policies can be compared on paired seasons.
/// Scenario syntax: t+2 (°C), p-35 (% rain), t+2,p-35, none.
///
/// The output format follows the extension of --out: .WTH (DSSAT, values rounded to 0.1 as
/// DSSAT files are) or .csv (date,year,doy,srad_mj_m2,tmax_c,tmin_c,rain_mm, full precision).
/// The file is written atomically and an existing file is kept unless --force.
///
/// Examples:
///   cropcrl weather generate --years 3 --seed 42 --scenario t+2,p-35 --out ames_t+2_p-35.WTH
///   cropcrl weather generate --params my.toml --years 100 --seed 7 --first-year 2030 --out w.csv
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct GenerateArgs {
    /// WGEN parameters (TOML, as written by `weather fit`); default: embedded Ames.
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Number of whole calendar years to generate (1-2000).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_YEARS as i64))]
    pub years: u32,
    /// Random seed; the same seed gives the same weather.
    #[arg(long)]
    pub seed: u64,
    /// First calendar year of the output.
    #[arg(long, default_value_t = DEFAULT_FIRST_YEAR)]
    pub first_year: i32,
    /// Climate scenario: t+2, p-35, t+2,p-35 or none.
    #[arg(long, default_value = "none")]
    pub scenario: Scenario,
    /// Output file: .WTH or .csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace --out if it exists.
    #[arg(long)]
    pub force: bool,
}

impl From<GenerateArgs> for GenerateRequest {
    fn from(a: GenerateArgs) -> Self {
        GenerateRequest {
            params: a.params,
            years: a.years,
            seed: a.seed,
            first_year: a.first_year,
            scenario: a.scenario,
            out: a.out,
            force: a.force,
        }
    }
}

/// Apply a climate scenario to each day of a DSSAT weather file (paper Section 3.2)
///
/// t+dT adds dT (°C) to every TMAX and TMIN (as DSSAT's EMAX A dT, EMIN A dT); p-35 multiplies
/// every day's RAIN by 0.65 (ERAIN M 0.65). SRAD and the optional columns are unchanged; the
/// header's TAV moves by dT. Scenario syntax: t+2, p-35, t+2,p-35, none.
///
/// The output format follows the extension of --out: .WTH (values rounded to 0.01) or .csv
/// (full precision). The file is written atomically and an existing file is kept unless --force.
///
/// Examples:
///   cropcrl weather perturb IUAF9901.WTH --scenario t+2,p-35 --out IUAF9901_t+2_p-35.WTH
///   cropcrl weather perturb IUAF9701.WTH --fill-missing --scenario p-50 --out dry97.WTH
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct PerturbArgs {
    /// The DSSAT weather file (.WTH) to change.
    pub file: PathBuf,
    /// Climate scenario: t+2, p-35, t+2,p-35 or none.
    #[arg(long)]
    pub scenario: Scenario,
    /// Output file: .WTH or .csv.
    #[arg(long)]
    pub out: PathBuf,
    /// Replace --out if it exists.
    #[arg(long)]
    pub force: bool,
    /// Repair defects while reading (duplicate day: first kept; absent day inserted; missing
    /// SRAD/TMAX/TMIN interpolated; missing RAIN = 0) and print each repair.
    #[arg(long)]
    pub fill_missing: bool,
}

impl From<PerturbArgs> for PerturbRequest {
    fn from(a: PerturbArgs) -> Self {
        PerturbRequest {
            file: a.file,
            scenario: a.scenario,
            out: a.out,
            force: a.force,
            fill_missing: a.fill_missing,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;

    #[test]
    fn summary_options_reach_their_fields() {
        let plain: SummaryArgs = parse(&["w.WTH"]).unwrap();
        assert_eq!(
            SummaryRequest::from(plain),
            SummaryRequest {
                file: "w.WTH".into(),
                fill_missing: false,
                format: SummaryFormat::default(),
            }
        );
        let all: SummaryArgs = parse(&["w.WTH", "--fill-missing", "--format", "json"]).unwrap();
        let r = SummaryRequest::from(all);
        assert!(r.fill_missing);
        assert_eq!(r.format, SummaryFormat::Json);
    }

    #[test]
    fn fit_options_reach_their_fields_and_name_the_command() {
        let a: FitArgs = parse(&[
            "a.WTH",
            "b.WTH",
            "--out",
            "p.toml",
            "--force",
            "--fill-missing",
            "--any-station",
        ])
        .unwrap();
        let r = FitRequest::from(a);
        assert_eq!(
            r,
            FitRequest {
                files: vec!["a.WTH".into(), "b.WTH".into()],
                out: "p.toml".into(),
                force: true,
                fill_missing: true,
                any_station: true,
            }
        );
        assert_eq!(
            r.command_line(),
            "cropcrl weather fit a.WTH b.WTH --out p.toml --force --fill-missing --any-station"
        );
        assert!(
            parse::<FitArgs>(&["--out", "p.toml"]).is_err(),
            "files are required"
        );
    }

    #[test]
    fn generate_defaults_and_options_reach_their_fields() {
        let plain: GenerateArgs =
            parse(&["--years", "3", "--seed", "7", "--out", "w.WTH"]).unwrap();
        assert_eq!(
            GenerateRequest::from(plain),
            GenerateRequest {
                params: None,
                years: 3,
                seed: 7,
                first_year: DEFAULT_FIRST_YEAR,
                scenario: Scenario::NONE,
                out: "w.WTH".into(),
                force: false,
            }
        );
        let all: GenerateArgs = parse(&[
            "--params",
            "p.toml",
            "--years",
            "2",
            "--seed",
            "1",
            "--first-year",
            "2030",
            "--scenario",
            "t+2,p-35",
            "--out",
            "w.csv",
            "--force",
        ])
        .unwrap();
        let r = GenerateRequest::from(all);
        assert_eq!(r.params, Some("p.toml".into()));
        assert_eq!(r.first_year, 2030);
        assert_eq!(r.scenario, "t+2,p-35".parse::<Scenario>().unwrap());
        assert!(r.force);
        let too_many = (MAX_YEARS + 1).to_string();
        assert!(
            parse::<GenerateArgs>(&["--years", &too_many, "--seed", "1", "--out", "w.WTH"])
                .is_err()
        );
    }

    #[test]
    fn perturb_options_reach_their_fields() {
        let a: PerturbArgs = parse(&[
            "w.WTH",
            "--scenario",
            "p-50",
            "--out",
            "d.WTH",
            "--force",
            "--fill-missing",
        ])
        .unwrap();
        assert_eq!(
            PerturbRequest::from(a),
            PerturbRequest {
                file: "w.WTH".into(),
                scenario: "p-50".parse().unwrap(),
                out: "d.WTH".into(),
                force: true,
                fill_missing: true,
            }
        );
    }
}
