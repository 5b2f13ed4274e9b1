//! `cropcrl weather ...`: one file per subcommand, each a plain request and its `run`.

pub mod fit;
pub mod generate;
pub mod perturb;
pub mod summary;

use anyhow::Result;
use serde::{Deserialize, Serialize};

pub use fit::FitRequest;
pub use generate::GenerateRequest;
pub use perturb::PerturbRequest;
pub use summary::{SummaryFormat, SummaryRequest};

/// One of the weather commands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WeatherRequest {
    Summary(SummaryRequest),
    Fit(FitRequest),
    Generate(GenerateRequest),
    Perturb(PerturbRequest),
}

pub fn run(request: WeatherRequest) -> Result<()> {
    match request {
        WeatherRequest::Summary(r) => summary::run(r),
        WeatherRequest::Fit(r) => fit::run(r),
        WeatherRequest::Generate(r) => generate::run(r),
        WeatherRequest::Perturb(r) => perturb::run(r),
    }
}
