//! The agent options of `cropcrl train` and `crl` (learning rate, batch, exploration, ...),
//! as [`HyperParams`].

use crate::cli::values::PresetArg;
use crate::commands::train::HyperParams;
use clap::Args;

/// Agent settings; unset ones keep the documented defaults (`DqnConfig::paper`, `PpoConfig::paper`).
#[derive(Args, Debug, Clone, PartialEq)]
pub struct HyperArgs {
    /// Starting settings: `default` (the paper's network and batch with reward scaling, and
    /// no discounting (gamma 1), for DQN lr 1e-4, no-op-biased exploration and 5-step returns,
    /// for PPO Monte Carlo advantages (lambda 1) and a decaying lr) or `paper` (exactly the
    /// paper's lr 1e-5 and batch 640, unscaled rewards, uniform exploration, one-step DQN,
    /// gamma 0.99; SB3's PPO).
    #[arg(long, value_enum)]
    pub preset: Option<PresetArg>,
    /// Adam learning rate (DQN 1e-4, paper preset 1e-5; PPO 3e-4).
    #[arg(long)]
    pub lr: Option<f64>,
    /// Discount factor (1: the undiscounted season return; paper preset 0.99).
    #[arg(long)]
    pub gamma: Option<f64>,
    /// Mini-batch size (DQN 640, PPO 64).
    #[arg(long)]
    pub batch_size: Option<usize>,
    /// DQN: transitions before the first update (1000).
    #[arg(long)]
    pub learning_starts: Option<u64>,
    /// DQN: one update every this many transitions (4).
    #[arg(long)]
    pub train_freq: Option<u64>,
    /// DQN: replay capacity in transitions (75000).
    #[arg(long)]
    pub buffer_size: Option<usize>,
    /// DQN: transitions over which epsilon falls from 1 to 0.05 (100000).
    #[arg(long)]
    pub eps_decay_steps: Option<u64>,
    /// DQN: target-network copy every this many transitions (1000).
    #[arg(long)]
    pub target_update_interval: Option<u64>,
    /// DQN: Double DQN targets.
    #[arg(long)]
    pub double_dqn: bool,
    /// DQN: dueling Q-network head, Q = V + A - mean(A) (Wang et al. 2016).
    #[arg(long)]
    pub dueling: bool,
    /// DQN: final exploration rate (0.05).
    #[arg(long)]
    pub eps_end: Option<f64>,
    /// Rewards are multiplied by this in the TD / value targets (0.01; paper preset 1).
    #[arg(long)]
    pub reward_scale: Option<f64>,
    /// PPO: entropy bonus coefficient (0).
    #[arg(long)]
    pub ent_coef: Option<f64>,
    /// DQN: a random (epsilon) action is "apply nothing" with this probability, else uniform
    /// (0.9; paper preset 0).
    #[arg(long)]
    pub explore_noop_prob: Option<f64>,
    /// DQN: steps of the TD return (5; paper preset 1 = one-step targets).
    #[arg(long)]
    pub n_step: Option<usize>,
    /// PPO: steps per environment per rollout (2048).
    #[arg(long)]
    pub n_steps: Option<usize>,
    /// PPO: lambda of the generalized advantage estimate (1 = Monte Carlo returns minus the
    /// critic's value; paper preset 0.95).
    #[arg(long)]
    pub gae_lambda: Option<f64>,
    /// PPO: passes over each rollout (10).
    #[arg(long)]
    pub n_epochs: Option<usize>,
    /// PPO: decay the learning rate linearly to 0 over the run's --episodes (over each
    /// task's episodes in `crl`), as CleanRL's anneal_lr; a resumed run keeps its schedule.
    /// On by default; off with --constant-lr or --preset paper.
    #[arg(long, conflicts_with = "constant_lr")]
    pub anneal_lr: bool,
    /// PPO: keep the learning rate constant (SB3's default; --preset paper does).
    #[arg(long)]
    pub constant_lr: bool,
    /// PPO: stop an update's epochs once a mini-batch's approximate KL divergence from the
    /// rollout policy exceeds 1.5 x this (SB3's target_kl; e.g. 0.02).
    #[arg(long)]
    pub target_kl: Option<f64>,
    /// PPO: the untrained policy applies nothing with this probability on every day (an action
    /// prior; e.g. 0.99 starts near one application a season instead of a random dose daily).
    #[arg(long)]
    pub initial_noop_prob: Option<f64>,
}

impl From<HyperArgs> for HyperParams {
    fn from(a: HyperArgs) -> Self {
        HyperParams {
            preset: a.preset.map(Into::into),
            lr: a.lr,
            gamma: a.gamma,
            batch_size: a.batch_size,
            learning_starts: a.learning_starts,
            train_freq: a.train_freq,
            buffer_size: a.buffer_size,
            eps_decay_steps: a.eps_decay_steps,
            target_update_interval: a.target_update_interval,
            double_dqn: a.double_dqn,
            dueling: a.dueling,
            eps_end: a.eps_end,
            reward_scale: a.reward_scale,
            ent_coef: a.ent_coef,
            explore_noop_prob: a.explore_noop_prob,
            n_step: a.n_step,
            n_steps: a.n_steps,
            gae_lambda: a.gae_lambda,
            n_epochs: a.n_epochs,
            anneal_lr: a.anneal_lr,
            constant_lr: a.constant_lr,
            target_kl: a.target_kl,
            initial_noop_prob: a.initial_noop_prob,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::parse;
    use crate::commands::train::Preset;

    #[test]
    fn the_command_line_defaults_are_the_requests() {
        let parsed: HyperArgs = parse(&[]).unwrap();
        assert_eq!(HyperParams::from(parsed), HyperParams::default());
    }

    #[test]
    fn every_option_reaches_its_field() {
        let argv = [
            "--preset",
            "paper",
            "--lr",
            "0.1",
            "--gamma",
            "0.9",
            "--batch-size",
            "8",
            "--learning-starts",
            "11",
            "--train-freq",
            "2",
            "--buffer-size",
            "99",
            "--eps-decay-steps",
            "12",
            "--target-update-interval",
            "13",
            "--double-dqn",
            "--dueling",
            "--eps-end",
            "0.2",
            "--reward-scale",
            "0.5",
            "--ent-coef",
            "0.3",
            "--explore-noop-prob",
            "0.7",
            "--n-step",
            "3",
            "--n-steps",
            "14",
            "--gae-lambda",
            "0.8",
            "--n-epochs",
            "4",
            "--anneal-lr",
            "--target-kl",
            "0.02",
            "--initial-noop-prob",
            "0.6",
        ];
        let parsed: HyperArgs = parse(&argv).unwrap();
        let expected = HyperParams {
            preset: Some(Preset::Paper),
            lr: Some(0.1),
            gamma: Some(0.9),
            batch_size: Some(8),
            learning_starts: Some(11),
            train_freq: Some(2),
            buffer_size: Some(99),
            eps_decay_steps: Some(12),
            target_update_interval: Some(13),
            double_dqn: true,
            dueling: true,
            eps_end: Some(0.2),
            reward_scale: Some(0.5),
            ent_coef: Some(0.3),
            explore_noop_prob: Some(0.7),
            n_step: Some(3),
            n_steps: Some(14),
            gae_lambda: Some(0.8),
            n_epochs: Some(4),
            anneal_lr: true,
            constant_lr: false,
            target_kl: Some(0.02),
            initial_noop_prob: Some(0.6),
        };
        assert_eq!(HyperParams::from(parsed), expected);
        let constant: HyperArgs = parse(&["--constant-lr"]).unwrap();
        assert!(HyperParams::from(constant).constant_lr);
        assert!(parse::<HyperArgs>(&["--anneal-lr", "--constant-lr"]).is_err());
    }
}
