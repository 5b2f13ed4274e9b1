//! Continual reinforcement learning on the cropcrl agents (paper Sect. 2.3-2.4, Table 2):
//! strategies that plug into the agents' updates ([`strategy`]: EWC in [`ewc`], rehearsal
//! in [`rehearsal`], policy distillation in [`distillation`]), the paper's methods by name ([`method`]), a task-sequence runner
//! generic over the tasks' environments ([`sequence`]), forgetting and transfer metrics of
//! the accuracy matrix ([`metrics`]). Knows nothing of maize (its heat map is drawn by the
//! application, `cropcrl::figures::heatmap`).

pub mod distillation;
pub mod error;
pub mod ewc;
pub mod learner;
pub mod method;
pub mod metrics;
mod pool_store;
pub mod rehearsal;
pub mod selection;
pub mod sequence;
mod store;
pub mod strategy;

pub use distillation::{Distillation, DistillationConfig};
pub use error::{ContinualError, Result};
pub use ewc::{DqnFisherObjective, Ewc, EwcConfig};
pub use learner::{Learner, TaskLearner};
pub use method::{Method, StrategySettings};
pub use metrics::{metrics, Metrics};
pub use rehearsal::{Rehearsal, RehearsalConfig};
pub use selection::SelectionConfig;
pub use sequence::{
    adopt_first_task, run_sequence, Observer, SequenceResult, SequenceRun, SequenceSpec, Silent,
    TaskEnvs,
};
pub use strategy::{AgentMut, Plugins, Strategy};
