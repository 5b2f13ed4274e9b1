//! `cropcrl demo`'s command line: its options, help and defaults, as a [`DemoRequest`].

use crate::commands::demo::DemoRequest;
use clap::Args;
use std::path::PathBuf;

/// Run the demo: fixed vs continually learned nitrogen policy on generated Ames seasons.
///
/// A generated Ames season under today's climate ("normal") and the same season under
/// +3 °C and -50 % rain ("hot-dry"). A GRU-DQN policy learns the normal season (the fixed
/// policy), then keeps learning on the hot-dry one with EWC (CRL-EQ), with distillation of the
/// normal season's policy (CRL-DQ, beyond the paper) and, for contrast, with neither
/// (fine-tuning); once per training seed (0, 1, 2). Every policy and the baselines (no N,
/// farmer 150 kg at planting, the oracle schedule) are scored on both seasons; the means over
/// the seeds, the claims and a headline of what holds are printed, and the report (report.md,
/// CSV, SVG) is written into --out/report/. About 10 minutes on 2 cores (--training-seeds 0:
/// a third of that; --profile smoke: seconds).
///
///   cropcrl demo                                  # results in cropcrl-demo/
///
///   cropcrl demo --out demo2 --force
///
///   cropcrl demo --training-seeds 0,1,2 --out demo3     # means over three trainings
///
///   cropcrl demo --n-response --seasons 100 --scenario t+3,p-50 --out demo-n
#[derive(Args, Debug, Clone, PartialEq)]
#[command(verbatim_doc_comment)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value_os_t = DemoRequest::default().out)]
    pub out: PathBuf,
    /// Replace the results in --out.
    #[arg(long)]
    pub force: bool,
    /// Budget: demo (the default, minutes), smoke (seconds), quick, paper.
    #[arg(long, default_value_t = DemoRequest::default().profile)]
    pub profile: String,
    /// Units run at the same time (default: the profile's).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Training seeds, comma-separated (default: the profile's, 0). Every learned policy is
    /// trained once per seed and the shares are means over the seeds (one seed is a sample).
    #[arg(long, value_delimiter = ',')]
    pub training_seeds: Option<Vec<u64>>,
    /// The N-response demo instead: yield and profit vs N at planting under two climates.
    #[arg(long)]
    pub n_response: bool,
    /// --n-response: generated seasons per climate (the same seeds in both).
    #[arg(long, default_value_t = DemoRequest::default().seasons, value_parser = clap::value_parser!(u32).range(1..=2000))]
    pub seasons: u32,
    /// --n-response: the changed climate, applied to the generator's monthly statistics.
    #[arg(long, default_value_t = DemoRequest::default().scenario)]
    pub scenario: String,
    /// --n-response: first seed; season k uses seed + k.
    #[arg(long, default_value_t = DemoRequest::default().seed)]
    pub seed: u64,
}

impl From<DemoArgs> for DemoRequest {
    fn from(a: DemoArgs) -> Self {
        DemoRequest {
            out: a.out,
            force: a.force,
            profile: a.profile,
            jobs: a.jobs,
            training_seeds: a.training_seeds,
            n_response: a.n_response,
            seasons: a.seasons,
            scenario: a.scenario,
            seed: a.seed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: DemoArgs = parse(&[]).unwrap();
        assert_eq!(DemoRequest::from(parsed), DemoRequest::default());
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--out",
            "d",
            "--force",
            "--profile",
            "smoke",
            "--jobs",
            "2",
            "--training-seeds",
            "0,1,2",
            "--n-response",
            "--seasons",
            "5",
            "--scenario",
            "t+3,p-50",
            "--seed",
            "9",
        ];
        let parsed: DemoArgs = parse(&argv).unwrap();
        let expected = DemoRequest {
            out: "d".into(),
            force: true,
            profile: "smoke".into(),
            jobs: Some(2),
            training_seeds: Some(vec![0, 1, 2]),
            n_response: true,
            seasons: 5,
            scenario: "t+3,p-50".into(),
            seed: 9,
        };
        assert_eq!(DemoRequest::from(parsed), expected);
        assert!(parse::<DemoArgs>(&["--seasons", "2001"]).is_err());
    }
}
