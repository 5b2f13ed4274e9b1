//! A two-task toy sequence built so that fine-tuning forgets: a contextual bandit whose
//! observation is a one-hot state plus a task flag; task 0 pays for naming the state,
//! task 1 for naming the mirrored state (n - 1 - s). One network can serve both (it sees
//! the flag), but trained on task 1 alone it overwrites the answers of task 0.

#![allow(dead_code)]

use cropcrl_agents::network::NetConfig;
use cropcrl_agents::toy::{ToyEnv, VecOf};
use cropcrl_agents::{AdamConfig, DqnConfig, PpoConfig, VecEnvLike};
use cropcrl_continual::{Result, TaskEnvs};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

pub const STATES: usize = 4;
pub const LENGTH: usize = 8;
/// The task cue: small, so that ignoring it is the easy way to fit task 1 alone.
pub const FLAG: f32 = 0.25;

#[derive(Clone, Debug)]
pub struct FlagBandit {
    pub task: usize,
    state: usize,
    t: usize,
}

impl FlagBandit {
    pub fn new(task: usize) -> Self {
        FlagBandit {
            task,
            state: 0,
            t: 0,
        }
    }
    fn obs(&self) -> Vec<f32> {
        let mut o = vec![0.0; STATES + 1];
        o[self.state] = 1.0;
        o[STATES] = FLAG * self.task as f32;
        o
    }
    fn answer(&self) -> usize {
        if self.task == 0 {
            self.state
        } else {
            STATES - 1 - self.state
        }
    }
}

impl ToyEnv for FlagBandit {
    fn obs_dim(&self) -> usize {
        STATES + 1
    }
    fn num_actions(&self) -> usize {
        STATES
    }
    fn reset(&mut self, rng: &mut ChaCha8Rng) -> Vec<f32> {
        self.state = rng.random_range(0..STATES);
        self.t = 0;
        self.obs()
    }
    fn step(&mut self, action: usize, rng: &mut ChaCha8Rng) -> (Vec<f32>, f32, bool, bool) {
        let reward = if action == self.answer() { 1.0 } else { 0.0 };
        self.state = rng.random_range(0..STATES);
        self.t += 1;
        (self.obs(), reward, false, self.t >= LENGTH)
    }
}

pub struct FlagTasks;

impl TaskEnvs for FlagTasks {
    fn len(&self) -> usize {
        2
    }
    fn name(&self, task: usize) -> String {
        format!("flag{task}")
    }
    fn train_env(&self, task: usize) -> Result<Box<dyn VecEnvLike>> {
        Ok(Box::new(VecOf::new(FlagBandit::new(task), 1, 1)))
    }
    fn eval_env(&self, task: usize) -> Result<Box<dyn VecEnvLike>> {
        Ok(Box::new(VecOf::new(FlagBandit::new(task), 1, 1)))
    }
}

pub fn net(outputs: usize) -> NetConfig {
    NetConfig {
        obs_dim: STATES + 1,
        window_len: 1,
        gru_hidden: 16,
        mlp_hidden: vec![32],
        outputs,
        dueling: false,
        branches: Vec::new(),
    }
}

/// `value` with the agents' optional remedies (reward scaling, exploration prior, n-step
/// returns) switched off where the agent has them: the toy needs plain DQN and PPO.
fn plain<T: serde::Serialize + serde::de::DeserializeOwned>(value: T) -> T {
    let mut v = serde_json::to_value(value).unwrap();
    for (key, plain) in [
        ("reward_scale", serde_json::json!(1.0)),
        ("explore_default_prob", serde_json::json!(0.0)),
        ("n_step", serde_json::json!(1)),
    ] {
        if let Some(slot) = v.get_mut(key) {
            *slot = plain;
        }
    }
    serde_json::from_value(v).unwrap()
}

pub fn dqn_config(seed: u64) -> DqnConfig {
    let mut c = plain(DqnConfig::paper(STATES + 1, STATES));
    c.net = net(STATES);
    c.gamma = 0.0;
    c.adam = AdamConfig::with_lr(3e-3);
    c.batch_size = 32;
    c.buffer_size = 200;
    c.learning_starts = 100;
    c.train_freq = 2;
    c.target_update_interval = 100;
    c.eps_decay_steps = 800;
    c.eps_end = 0.1;
    c.seed = seed;
    c.threads = 1;
    c
}

pub fn ppo_config(seed: u64) -> PpoConfig {
    let mut c = plain(PpoConfig::paper(STATES + 1, STATES));
    c.actor = net(STATES);
    c.critic = net(1);
    c.gamma = 0.0;
    c.n_steps = 128;
    c.batch_size = 32;
    c.n_epochs = 4;
    c.adam = AdamConfig::with_lr(3e-3);
    c.seed = seed;
    c.threads = 1;
    c
}
