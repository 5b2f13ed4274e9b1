use super::*;
use crate::episode::evaluate;
use crate::toy::{Identity, MemoryCue, VecOf};

fn small_cfg(obs_dim: usize, actions: usize, window_len: usize) -> PpoConfig {
    let mut cfg = PpoConfig::paper_exact(obs_dim, actions);
    let net = |outputs| NetConfig {
        obs_dim,
        window_len,
        gru_hidden: 16,
        mlp_hidden: vec![16],
        outputs,
    };
    cfg.actor = net(actions);
    cfg.critic = net(1);
    cfg.n_steps = 64;
    cfg.batch_size = 64;
    cfg.n_epochs = 4;
    cfg.adam = AdamConfig::with_lr(3e-3);
    cfg.threads = 1;
    cfg.seed = 2;
    cfg
}

#[test]
fn gae_matches_hand_computation_and_stops_at_episode_ends() {
    let mut ro = Rollout {
        rewards: vec![1.0, 2.0, 3.0],
        values: vec![0.5, 1.0, 1.5],
        dones: vec![false, true, false],
        ..Default::default()
    };
    let (g, l) = (0.9f32, 0.8f32);
    compute_gae(&mut ro, 1, &[2.0], g as f64, l as f64);
    let d2 = 3.0 + g * 2.0 - 1.5;
    let d1 = 2.0 - 1.0; // episode ended: no bootstrap, no carry-over
    let d0 = 1.0 + g * 1.0 - 0.5;
    let want = [d0 + g * l * d1, d1, d2];
    for (a, w) in ro.advantages.iter().zip(want) {
        assert!((a - w).abs() < 1e-6, "{:?} vs {want:?}", ro.advantages);
    }
    assert!((ro.returns[2] - (d2 + 1.5)).abs() < 1e-6);
}

#[test]
fn gae_handles_interleaved_envs() {
    // two envs, two steps, step-major; env 1 ends at step 0
    let mut ro = Rollout {
        rewards: vec![1.0, 5.0, 1.0, 0.0],
        values: vec![0.0; 4],
        dones: vec![false, true, false, false],
        ..Default::default()
    };
    compute_gae(&mut ro, 2, &[0.0, 10.0], 1.0, 1.0);
    assert_eq!(ro.advantages, vec![2.0, 5.0, 1.0, 10.0]);
}

#[test]
fn learns_identity_bandit() {
    let mut cfg = small_cfg(3, 3, 1);
    cfg.gamma = 0.0;
    let mut agent = PpoAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(Identity::new(3, 8), 2, 1);
    agent.train_episodes(&mut env, 300, |_| {}).unwrap();
    let returns = evaluate(&mut env, 20, 7, |w, n| agent.greedy(w, n)).unwrap();
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    assert!(mean >= 7.5, "greedy return {mean} of 8");
}

#[test]
fn gru_policy_solves_delayed_memory_task() {
    let mut cfg = small_cfg(3, 2, 5);
    cfg.gamma = 0.9;
    cfg.ent_coef = 0.01;
    let mut agent = PpoAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(MemoryCue::new(4), 2, 5);
    agent.train_episodes(&mut env, 2_000, |_| {}).unwrap();
    let returns = evaluate(&mut env, 200, 5, |w, n| agent.greedy(w, n)).unwrap();
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    assert!(mean >= 0.9, "mean return {mean}");
}

fn run(seed: u64, save_between: bool) -> (Vec<f32>, Vec<f64>) {
    let mut cfg = small_cfg(3, 2, 5);
    cfg.seed = seed;
    cfg.threads = 2;
    cfg.clip_range_vf = Some(0.5);
    let mut agent = PpoAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(MemoryCue::new(4), 2, 5);
    let mut curve = Vec::new();
    agent
        .train_episodes(&mut env, 40, |r| curve.push(r.total_reward))
        .unwrap();
    if save_between {
        let dir = tempfile::tempdir().unwrap();
        agent.save(dir.path()).unwrap();
        agent = PpoAgent::load(dir.path(), &Device::Cpu).unwrap();
    }
    agent
        .train_episodes(&mut env, 40, |r| curve.push(r.total_reward))
        .unwrap();
    let mut w = agent.actor().params().flat_values().unwrap();
    w.extend(agent.critic().params().flat_values().unwrap());
    (w, curve)
}

#[test]
fn same_seed_is_reproducible_and_resume_is_exact() {
    let (w1, c1) = run(9, false);
    let (w2, c2) = run(9, false);
    assert_eq!((&w1, &c1), (&w2, &c2));
    let (w3, c3) = run(9, true);
    assert_eq!(c1, c3);
    assert_eq!(w1, w3);
    let (w4, _) = run(10, false);
    assert_ne!(w1, w4);
}

#[test]
fn rejects_critic_with_several_outputs() {
    let mut cfg = small_cfg(3, 2, 5);
    cfg.critic.outputs = 2;
    let err = PpoAgent::new(cfg, &Device::Cpu).err().unwrap().to_string();
    assert!(err.contains("critic.outputs"), "{err}");
}

#[test]
fn reward_scale_scales_the_critic_values() {
    // ConstantReward: reward 1 for 5 steps, then truncated (bootstrapped); with gamma 0.5 the
    // value is 1 / (1 - 0.5) = 2 unscaled, 0.2 with the rewards scaled by 0.1
    let mut cfg = small_cfg(1, 2, 1);
    cfg.gamma = 0.5;
    cfg.reward_scale = 0.1;
    let mut agent = PpoAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(crate::toy::ConstantReward::new(5), 1, 1);
    agent.train_episodes(&mut env, 400, |_| {}).unwrap();
    let v = agent.values(&[1.0], 1).unwrap()[0];
    assert!((v - 0.2).abs() < 0.03, "V = {v}, expected 0.2");
}

#[test]
fn configs_without_reward_scale_still_load_and_bad_scales_are_refused() {
    let cfg = small_cfg(2, 3, 2);
    let mut json = serde_json::to_value(&cfg).unwrap();
    assert!(json
        .as_object_mut()
        .unwrap()
        .remove("reward_scale")
        .is_some());
    let old: PpoConfig = serde_json::from_value(json).unwrap();
    assert_eq!(old.reward_scale, 1.0);
    let mut bad = cfg;
    bad.reward_scale = f64::NAN;
    assert!(bad
        .validate()
        .unwrap_err()
        .to_string()
        .contains("reward_scale"));
}
