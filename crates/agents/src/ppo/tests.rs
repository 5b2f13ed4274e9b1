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
        dueling: false,
        branches: Vec::new(),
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

#[test]
fn lr_anneal_falls_linearly_and_then_stays() {
    let a = LrAnneal::over(100, 200);
    assert_eq!(a.factor(0), 1.0);
    assert_eq!(a.factor(100), 1.0);
    assert!((a.factor(200) - 0.5).abs() < 1e-12);
    assert_eq!(a.factor(300), 0.0);
    assert_eq!(a.factor(10_000), 0.0);
    let floor = LrAnneal {
        final_fraction: 0.1,
        ..a
    };
    assert!((floor.factor(200) - 0.55).abs() < 1e-12);
    assert!((floor.factor(900) - 0.1).abs() < 1e-12);
}

#[test]
fn an_annealed_rate_of_zero_freezes_the_networks() {
    let mut cfg = small_cfg(3, 2, 5);
    cfg.lr_anneal = Some(LrAnneal::over(0, 20));
    let mut agent = PpoAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(MemoryCue::new(4), 2, 5);
    let w0 = agent.actor().params().flat_values().unwrap();
    agent.train_episodes(&mut env, 20, |_| {}).unwrap();
    let w1 = agent.actor().params().flat_values().unwrap();
    assert!(w0 != w1, "the first 20 episodes train");
    assert_eq!(agent.current_lr(), 0.0);
    agent.train_episodes(&mut env, 40, |_| {}).unwrap();
    let w2 = agent.actor().params().flat_values().unwrap();
    assert!(w1 == w2, "past to_episode the rate is 0");
    // a new task of a sequence restarts the decay from the full rate
    agent.restart_lr_anneal(100).unwrap();
    assert_eq!(agent.current_lr(), 3e-3);
    let from = agent.counters().episodes;
    assert_eq!(
        agent.config().lr_anneal,
        Some(LrAnneal::over(from, 100)),
        "decay over the next 100 episodes"
    );
    let mut constant = PpoAgent::new(small_cfg(3, 2, 5), &Device::Cpu).unwrap();
    constant.restart_lr_anneal(100).unwrap();
    assert_eq!(constant.config().lr_anneal, None);
}

#[test]
fn target_kl_stops_the_epochs_early() {
    let updates = |target_kl: Option<f64>| {
        let mut cfg = small_cfg(3, 2, 5);
        cfg.adam = AdamConfig::with_lr(3e-2);
        cfg.n_epochs = 10;
        cfg.batch_size = 16;
        cfg.target_kl = target_kl;
        let mut agent = PpoAgent::new(cfg, &Device::Cpu).unwrap();
        let mut env = VecOf::new(MemoryCue::new(4), 2, 5);
        agent.train_episodes(&mut env, 30, |_| {}).unwrap();
        (agent.counters().updates, agent.counters().rollouts)
    };
    let (free, rollouts) = updates(None);
    assert_eq!(free, rollouts * 10 * 8, "10 epochs of 128/16 mini-batches");
    let (limited, _) = updates(Some(1e-4));
    assert!(limited < free / 2, "{limited} of {free} steps");
    let bad = PpoConfig {
        target_kl: Some(-1.0),
        ..small_cfg(3, 2, 5)
    };
    assert!(bad
        .validate()
        .unwrap_err()
        .to_string()
        .contains("target_kl"));
}

#[test]
fn resume_is_exact_with_an_annealed_rate() {
    let train = |save_between: bool| {
        let mut cfg = small_cfg(3, 2, 5);
        cfg.lr_anneal = Some(LrAnneal::over(0, 80));
        cfg.target_kl = Some(0.02);
        let mut agent = PpoAgent::new(cfg, &Device::Cpu).unwrap();
        let mut env = VecOf::new(MemoryCue::new(4), 2, 5);
        agent.train_episodes(&mut env, 40, |_| {}).unwrap();
        if save_between {
            let dir = tempfile::tempdir().unwrap();
            agent.save(dir.path()).unwrap();
            agent = PpoAgent::load(dir.path(), &Device::Cpu).unwrap();
        }
        agent.train_episodes(&mut env, 40, |_| {}).unwrap();
        agent.actor().params().flat_values().unwrap()
    };
    assert!(train(false) == train(true), "resumed weights differ");
}

#[test]
fn initial_action_prior_sets_the_untrained_policy_and_is_validated() {
    let mut cfg = small_cfg(3, 5, 2);
    cfg.initial_default_prob = Some(0.9);
    cfg.initial_default_action = 4;
    let mut agent = PpoAgent::new(cfg.clone(), &Device::Cpu).unwrap();
    let n = 2000;
    let windows: Vec<f32> = (0..n * 6)
        .map(|i| ((i as f32) * 0.37).sin() * 2.0)
        .collect();
    let (actions, _) = agent.sample(&windows, n).unwrap();
    let share = actions.iter().filter(|&&a| a == 4).count() as f64 / n as f64;
    assert!((share - 0.9).abs() < 0.03, "{share}");
    // Without the prior the same seed's policy is near uniform.
    let mut plain = PpoAgent::new(small_cfg(3, 5, 2), &Device::Cpu).unwrap();
    let (actions, _) = plain.sample(&windows, n).unwrap();
    let share = actions.iter().filter(|&&a| a == 4).count() as f64 / n as f64;
    assert!(share < 0.5, "{share}");
    let mut bad = cfg;
    bad.initial_default_action = 5;
    let err = bad.validate().unwrap_err().to_string();
    assert!(err.contains("initial_default_prob"), "{err}");
}
