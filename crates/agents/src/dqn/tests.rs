use super::*;
use crate::episode::evaluate;
use crate::toy::{ConstantReward, Identity, MemoryCue, VecOf};

fn small_cfg(obs_dim: usize, actions: usize, window_len: usize) -> DqnConfig {
    let mut cfg = DqnConfig::paper_exact(obs_dim, actions);
    cfg.net = NetConfig {
        obs_dim,
        window_len,
        gru_hidden: 16,
        mlp_hidden: vec![16],
        outputs: actions,
        dueling: false,
        branches: Vec::new(),
    };
    cfg.adam = AdamConfig::with_lr(3e-3);
    cfg.batch_size = 32;
    cfg.buffer_size = 5_000;
    cfg.learning_starts = 200;
    cfg.train_freq = 1;
    cfg.target_update_interval = 100;
    cfg.eps_decay_steps = 2_000;
    cfg.threads = 1;
    cfg.seed = 5;
    cfg
}

/// Each entry of the analytic gradient `g` of `value` at `q` matches the central difference
/// with step `h` within `tol`.
fn assert_gradient_is_central_difference(
    q: &[f32],
    g: &[f32],
    value: impl Fn(&[f32]) -> f64,
    h: f32,
    tol: f64,
) {
    assert_eq!(q.len(), g.len());
    for j in 0..q.len() {
        let (mut up, mut down) = (q.to_vec(), q.to_vec());
        up[j] += h;
        down[j] -= h;
        let numeric = (value(&up) - value(&down)) / (2.0 * h as f64);
        assert!(
            (g[j] as f64 - numeric).abs() < tol,
            "{j}: {} vs {numeric}",
            g[j]
        );
    }
}

#[test]
fn targets_bootstrap_unless_terminated_and_double_uses_online_argmax() {
    // two rows, 2 actions; row 0 terminated
    let q_t = [1.0, 3.0, 5.0, 2.0];
    let y = td_targets(&[1.0, 1.0], &[1.0, 0.0], &q_t, None, 2, 0.5);
    assert_eq!(y, vec![1.0, 1.0 + 0.5 * 5.0]);
    let q_o = [0.0, 0.0, 0.0, 9.0]; // online prefers action 1 in row 1
    let y2 = td_targets(&[1.0, 1.0], &[0.0, 0.0], &q_t, Some(&q_o), 2, 0.5);
    assert_eq!(y2, vec![1.0 + 0.5 * 1.0, 1.0 + 0.5 * 2.0]);
}

#[test]
fn huber_gradient_is_clipped_and_mse_is_linear() {
    let (l, g) = td_loss_and_grad(&[0.5, 3.0], &[0.0, 0.0], TdLoss::Huber);
    assert!((l - (0.125 + 2.5) / 2.0).abs() < 1e-9);
    assert_eq!(g, vec![0.25, 0.5]);
    let (l, g) = td_loss_and_grad(&[0.5, 3.0], &[0.0, 0.0], TdLoss::Mse);
    assert!((l - (0.25 + 9.0) / 2.0).abs() < 1e-9);
    assert_eq!(g, vec![0.5, 3.0]);
}

#[test]
fn learns_identity_bandit() {
    let mut cfg = small_cfg(3, 3, 1);
    cfg.gamma = 0.0;
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(Identity::new(3, 10), 2, 1);
    agent.train_episodes(&mut env, 200, |_| {}).unwrap();
    let returns = evaluate(&mut env, 20, 99, |w, n| agent.greedy(w, n)).unwrap();
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    assert!(mean >= 9.5, "greedy return {mean} of 10 after training");
}

#[test]
fn dueling_agent_learns_identity_bandit_and_its_constant_values() {
    let mut cfg = small_cfg(3, 3, 1);
    cfg.gamma = 0.0;
    cfg.net.dueling = true;
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(Identity::new(3, 10), 2, 1);
    agent.train_episodes(&mut env, 200, |_| {}).unwrap();
    let returns = evaluate(&mut env, 20, 99, |w, n| agent.greedy(w, n)).unwrap();
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    assert!(
        mean >= 9.5,
        "dueling greedy return {mean} of 10 after training"
    );
    // constant reward 1, gamma 0.5: every Q is 2, so V carries it and the advantages vanish
    let mut cfg = small_cfg(1, 2, 1);
    cfg.gamma = 0.5;
    cfg.loss = TdLoss::Mse;
    cfg.net.dueling = true;
    for v in constant_reward_values(cfg) {
        assert!((v - 2.0).abs() < 0.05, "dueling Q = {v}, expected 2");
    }
}

fn memory_task_return(window_len: usize) -> f64 {
    let mut cfg = small_cfg(3, 2, window_len);
    cfg.gamma = 0.9;
    cfg.eps_decay_steps = 3_000;
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(MemoryCue::new(4), 1, window_len);
    agent.train_episodes(&mut env, 1_500, |_| {}).unwrap();
    let returns = evaluate(&mut env, 200, 1234, |w, n| agent.greedy(w, n)).unwrap();
    returns.iter().sum::<f64>() / returns.len() as f64
}

#[test]
fn gru_agent_solves_delayed_memory_task_and_memoryless_cannot() {
    let with_memory = memory_task_return(5);
    let memoryless = memory_task_return(1);
    assert!(
        with_memory >= 0.9,
        "GRU over a 5-step window: mean return {with_memory}"
    );
    assert!(
        memoryless.abs() <= 0.3,
        "one-step window: mean return {memoryless}"
    );
}

#[test]
fn truncation_bootstraps_to_the_infinite_horizon_value() {
    let mut cfg = small_cfg(1, 2, 1);
    cfg.gamma = 0.5;
    cfg.loss = TdLoss::Mse;
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(ConstantReward::new(5), 1, 1);
    agent.train_episodes(&mut env, 600, |_| {}).unwrap();
    let q = agent.q_values(&[1.0], 1).unwrap();
    // 1 / (1 - 0.5) = 2; treating the time limit as terminal would give 5/3
    for v in q {
        assert!((v - 2.0).abs() < 0.1, "Q = {v}, expected 2");
    }
}

fn short_run(seed: u64, segments: usize) -> (Vec<f32>, Vec<f64>) {
    let mut cfg = small_cfg(3, 2, 5);
    cfg.seed = seed;
    cfg.threads = 2;
    cfg.batch_size = 80;
    cfg.learning_starts = 50;
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(MemoryCue::new(4), 1, 5);
    let mut curve = Vec::new();
    for _ in 0..segments {
        agent
            .train_episodes(&mut env, 40, |r| curve.push(r.total_reward))
            .unwrap();
    }
    (agent.online().params().flat_values().unwrap(), curve)
}

#[test]
fn same_seed_gives_identical_training_curve_and_weights() {
    let (w1, c1) = short_run(3, 2);
    let (w2, c2) = short_run(3, 2);
    assert_eq!(c1, c2);
    assert_eq!(w1, w2);
    let (w3, _) = short_run(4, 2);
    assert_ne!(w1, w3, "a different seed must give a different run");
}

#[test]
fn resume_from_checkpoint_continues_exactly() {
    let (w_straight, curve_straight) = short_run(8, 2);
    let mut cfg = small_cfg(3, 2, 5);
    cfg.seed = 8;
    cfg.threads = 2;
    cfg.batch_size = 80;
    cfg.learning_starts = 50;
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(MemoryCue::new(4), 1, 5);
    let mut curve = Vec::new();
    agent
        .train_episodes(&mut env, 40, |r| curve.push(r.total_reward))
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    agent.save(dir.path()).unwrap();
    drop(agent);
    let mut resumed = DqnAgent::load(dir.path(), &Device::Cpu).unwrap();
    resumed
        .train_episodes(&mut env, 40, |r| curve.push(r.total_reward))
        .unwrap();
    assert_eq!(curve, curve_straight);
    assert_eq!(resumed.online().params().flat_values().unwrap(), w_straight);
    assert_eq!(resumed.counters().episodes, 80);
}

#[test]
fn polyak_target_update_mixes_weights() {
    let mut cfg = small_cfg(3, 2, 5);
    cfg.tau = 0.25;
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let before = agent.target().params().flat_values().unwrap();
    // perturb the online net by one update on a fake batch
    let w = agent.config().net.window_size();
    let batch = ReplayBatch {
        windows: vec![0.5; 4 * w],
        next_windows: vec![0.1; 4 * w],
        actions: vec![0, 1, 0, 1],
        rewards: vec![1.0; 4],
        terminated: vec![0.0; 4],
        conservative: Vec::new(),
        distill: None,
    };
    agent.update_on(&batch).unwrap();
    let online = agent.online().params().flat_values().unwrap();
    agent.update_target().unwrap();
    let after = agent.target().params().flat_values().unwrap();
    for ((a, b), o) in after.iter().zip(&before).zip(&online) {
        assert!((a - (0.75 * b + 0.25 * o)).abs() < 1e-6);
    }
}

#[test]
fn rejects_bad_config_and_mismatched_env() {
    let mut cfg = small_cfg(3, 2, 5);
    cfg.gamma = 1.5;
    let err = DqnAgent::new(cfg, &Device::Cpu).err().unwrap().to_string();
    assert!(err.contains("gamma"), "{err}");
    let mut agent = DqnAgent::new(small_cfg(3, 2, 5), &Device::Cpu).unwrap();
    let mut env = VecOf::new(Identity::new(4, 3), 1, 5);
    let err = agent
        .train_episodes(&mut env, 1, |_| {})
        .unwrap_err()
        .to_string();
    assert!(err.contains("obs_dim 4"), "{err}");
}

#[test]
fn non_finite_rewards_stop_training_with_a_clear_error() {
    let mut agent = DqnAgent::new(small_cfg(3, 2, 5), &Device::Cpu).unwrap();
    let w = agent.config().net.window_size();
    let batch = ReplayBatch {
        windows: vec![0.5; 2 * w],
        next_windows: vec![0.1; 2 * w],
        actions: vec![0, 1],
        rewards: vec![f32::NAN, 1.0],
        terminated: vec![0.0; 2],
        conservative: Vec::new(),
        distill: None,
    };
    let err = agent.update_on(&batch).unwrap_err().to_string();
    assert!(err.contains("non-finite TD loss"), "{err}");
}

#[test]
fn fused_and_candle_backends_give_the_same_update() {
    let mut cfg = DqnConfig::paper(4, 3);
    cfg.net = NetConfig {
        obs_dim: 4,
        window_len: 5,
        gru_hidden: 8,
        mlp_hidden: vec![8],
        outputs: 3,
        dueling: false,
        branches: Vec::new(),
    };
    cfg.double_dqn = true;
    let fused = DqnAgent::new(cfg.clone(), &Device::Cpu).unwrap();
    cfg.backend = GruBackend::Candle;
    let reference = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let w = fused.config().net.window_size();
    let n = 48;
    let batch = ReplayBatch {
        windows: (0..n * w)
            .map(|i| ((i * 13) % 17) as f32 / 8.0 - 1.0)
            .collect(),
        next_windows: (0..n * w)
            .map(|i| ((i * 7) % 19) as f32 / 9.0 - 1.0)
            .collect(),
        actions: (0..n).map(|i| (i % 3) as u32).collect(),
        rewards: (0..n).map(|i| (i % 5) as f32 - 2.0).collect(),
        terminated: (0..n).map(|i| if i % 7 == 0 { 1.0 } else { 0.0 }).collect(),
        conservative: Vec::new(),
        distill: None,
    };
    let mut agents = [fused, reference];
    let losses: Vec<f64> = agents
        .iter_mut()
        .map(|a| a.update_on(&batch).unwrap())
        .collect();
    assert!((losses[0] - losses[1]).abs() < 1e-5, "{losses:?}");
    let p0 = agents[0].online().params().flat_values().unwrap();
    let p1 = agents[1].online().params().flat_values().unwrap();
    // Adam's first step moves each weight by about lr = 1e-5, so 1e-6 separates real
    // disagreement from rounding
    let worst = p0
        .iter()
        .zip(&p1)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max);
    assert!(worst < 1e-6, "weights differ by {worst}");
}

fn constant_reward_values(cfg: DqnConfig) -> Vec<f32> {
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(ConstantReward::new(5), 1, 1);
    agent.train_episodes(&mut env, 600, |_| {}).unwrap();
    agent.q_values(&[1.0], 1).unwrap()
}

#[test]
fn reward_scale_scales_the_learned_values() {
    let mut cfg = small_cfg(1, 2, 1);
    cfg.gamma = 0.5;
    cfg.loss = TdLoss::Mse;
    cfg.reward_scale = 0.1;
    // 0.1 * 1 / (1 - 0.5); the argmax of scaled values is the argmax of the unscaled ones
    for v in constant_reward_values(cfg) {
        assert!((v - 0.2).abs() < 0.01, "Q = {v}, expected 0.2");
    }
}

#[test]
fn n_step_targets_learn_the_same_values_through_truncation() {
    let mut cfg = small_cfg(1, 2, 1);
    cfg.gamma = 0.5;
    cfg.loss = TdLoss::Mse;
    cfg.n_step = 3;
    // Q = 1 + 0.5 + 0.25 + 0.125 Q  =>  Q = 2, as with one-step targets
    for v in constant_reward_values(cfg) {
        assert!((v - 2.0).abs() < 0.1, "Q = {v}, expected 2");
    }
}

#[test]
fn n_step_agent_stores_discounted_sums() {
    let mut cfg = small_cfg(1, 2, 1);
    cfg.gamma = 0.5;
    cfg.n_step = 2;
    cfg.learning_starts = 1_000_000;
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(ConstantReward::new(5), 1, 1);
    agent.train_episodes(&mut env, 1, |_| {}).unwrap();
    // 5 steps, truncated: the decisions of steps 0..=3 have a full 2-step return
    let b = agent.replay().latest(10);
    assert_eq!(b.rewards, vec![1.5; 4]);
    assert_eq!(b.terminated, vec![0.0; 4]);
    assert_eq!(agent.counters().transitions, 5);
}

#[test]
fn exploration_prior_picks_the_default_action_at_its_rate() {
    let mut cfg = small_cfg(1, 21, 1);
    cfg.eps_start = 1.0;
    cfg.eps_end = 1.0;
    cfg.explore_default_prob = 0.8;
    cfg.explore_default_action = 0;
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let n = 20_000;
    let actions = agent.act(&vec![0.5; n], n).unwrap();
    let zero = actions.iter().filter(|&&a| a == 0).count() as f64 / n as f64;
    let top = actions.iter().filter(|&&a| a == 20).count() as f64 / n as f64;
    // 0.8 + 0.2 / 21 and 0.2 / 21
    assert!((zero - 0.8095).abs() < 0.01, "share of action 0: {zero}");
    assert!((top - 0.0095).abs() < 0.004, "share of action 20: {top}");
}

#[test]
fn factored_exploration_tries_each_choice_as_often_as_alone() {
    // 21 N levels x 6 water levels: each factor is "nothing" (index 0) with 0.9 + 0.1 / size
    let mut cfg = small_cfg(1, 126, 1);
    cfg.eps_start = 1.0;
    cfg.eps_end = 1.0;
    cfg.explore_default_prob = 0.9;
    cfg.explore_factors = vec![21, 6];
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let n = 40_000;
    let actions = agent.act(&vec![0.5; n], n).unwrap();
    let share =
        |f: &dyn Fn(usize) -> bool| actions.iter().filter(|&&a| f(a)).count() as f64 / n as f64;
    let no_n = share(&|a| a / 6 == 0);
    let no_water = share(&|a| a % 6 == 0);
    let water_only = share(&|a| a / 6 == 0 && a % 6 != 0);
    assert!((no_n - (0.9 + 0.1 / 21.0)).abs() < 0.01, "no N: {no_n}");
    assert!(
        (no_water - (0.9 + 0.1 / 6.0)).abs() < 0.01,
        "no water: {no_water}"
    );
    // independent: water without N as often as the product; the flat prior gives 0.1 * 5/126
    let expected = (0.9 + 0.1 / 21.0) * (0.1 * 5.0 / 6.0);
    assert!(
        (water_only - expected).abs() < 0.01,
        "water only: {water_only}"
    );
    assert!(actions.iter().all(|&a| a < 126));
    let mut bad = small_cfg(1, 126, 1);
    bad.explore_factors = vec![21, 5];
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("explore_factors") && e.contains("126"), "{e}");
    bad.explore_factors = vec![21, 6];
    bad.explore_default_action = 3;
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("explore_default_action"), "{e}");
}

#[test]
fn configs_written_before_the_learning_options_still_load() {
    let cfg = small_cfg(2, 3, 2);
    let mut json = serde_json::to_value(&cfg).unwrap();
    let map = json.as_object_mut().unwrap();
    for key in [
        "reward_scale",
        "explore_default_prob",
        "explore_default_action",
        "n_step",
    ] {
        assert!(map.remove(key).is_some(), "{key}");
    }
    let old: DqnConfig = serde_json::from_value(json).unwrap();
    assert_eq!(old.reward_scale, 1.0);
    assert_eq!(old.explore_default_prob, 0.0);
    assert_eq!(old.n_step, 1);
    let mut bad = small_cfg(2, 3, 2);
    bad.explore_default_action = 3;
    assert!(bad
        .validate()
        .unwrap_err()
        .to_string()
        .contains("explore_default_action"));
    bad.explore_default_action = 0;
    bad.reward_scale = 0.0;
    assert!(bad
        .validate()
        .unwrap_err()
        .to_string()
        .contains("reward_scale"));
}

#[test]
fn conservative_term_has_the_logsumexp_gradient_on_weighted_rows_only() {
    // 3 rows of 4 actions; row 1 carries no weight
    let q: Vec<f32> = vec![0.3, -1.2, 2.0, 0.5, 1.0, 1.0, 1.0, 1.0, -0.4, 0.9, 0.1, 3.1];
    let batch = ReplayBatch {
        windows: vec![0.0; 3],
        next_windows: vec![0.0; 3],
        actions: vec![2, 0, 1],
        rewards: vec![0.0; 3],
        terminated: vec![0.0; 3],
        conservative: vec![0.5, 0.0, 2.0],
        distill: None,
    };
    let value = |q: &[f32]| {
        let mut g = vec![0.0; 12];
        conservative_term(q, &batch, 4, &mut g).unwrap()
    };
    let mut g = vec![0.0; 12];
    let v = conservative_term(&q, &batch, 4, &mut g).unwrap();
    // row 0: logsumexp - Q(a=2), weight 0.5; row 2 weight 2; mean over the 3 rows
    let lse = |r: &[f32]| r.iter().map(|x| (*x as f64).exp()).sum::<f64>().ln();
    let want = (0.5 * (lse(&q[0..4]) - 2.0) + 2.0 * (lse(&q[8..12]) - 0.9)) / 3.0;
    assert!((v - want).abs() < 1e-5, "{v} vs {want}");
    // the gradient matches central differences, and is zero on the unweighted row
    assert_gradient_is_central_difference(&q, &g, value, 1e-2, 1e-3);
    assert!(g[4..8].iter().all(|&x| x == 0.0));
    // softmax minus one-hot: each weighted row's gradient sums to zero
    assert!(g[0..4].iter().sum::<f32>().abs() < 1e-6);
    // weights must match the batch
    let mut bad = batch.clone();
    bad.conservative.pop();
    let e = conservative_term(&q, &bad, 4, &mut g)
        .unwrap_err()
        .to_string();
    assert!(e.contains("2 weights for a batch of 3"), "{e}");
}

#[test]
fn conservative_updates_push_down_the_actions_the_data_never_took() {
    // one state, always action 0 with reward 1 (terminal): the untaken actions' Q are
    // constrained by nothing but the conservative term
    let cfg = small_cfg(3, 4, 2);
    let w = cfg.net.window_size();
    let gap = |alpha: f32| {
        let mut agent = DqnAgent::new(cfg.clone(), &Device::Cpu).unwrap();
        let batch = ReplayBatch {
            windows: vec![0.5; 8 * w],
            next_windows: vec![0.5; 8 * w],
            actions: vec![0; 8],
            rewards: vec![1.0; 8],
            terminated: vec![1.0; 8],
            conservative: if alpha > 0.0 {
                vec![alpha; 8]
            } else {
                Vec::new()
            },
            distill: None,
        };
        for _ in 0..300 {
            agent.update_on(&batch).unwrap();
        }
        let q = agent.q_values(&vec![0.5; w], 1).unwrap();
        q[0] - q[1..].iter().copied().fold(f32::NEG_INFINITY, f32::max)
    };
    let (plain, conservative) = (gap(0.0), gap(1.0));
    assert!(
        conservative > plain + 0.5,
        "gap of the taken action over the best other: {conservative} vs plain {plain}"
    );
}

#[test]
fn distillation_term_is_the_mean_squared_gap_to_the_teacher_with_its_gradient() {
    // 2 rows of 3 actions
    let q: Vec<f32> = vec![0.5, -1.0, 2.0, 0.0, 0.3, 0.3];
    let d = DistillBatch {
        windows: vec![0.0; 2],
        teacher_q: vec![0.0, -1.0, 1.0, 0.5, 0.3, 0.0],
        weight: 2.0,
        loss: DistillLoss::Mse,
    };
    let value = |q: &[f32]| distillation_term(q, &d, 3, &mut [0.0; 6]).unwrap();
    let mut g = vec![0.0; 6];
    let v = distillation_term(&q, &d, 3, &mut g).unwrap();
    let want = 2.0 * (0.25 + 0.0 + 1.0 + 0.25 + 0.0 + 0.09) / 6.0;
    assert!((v - want).abs() < 1e-6, "{v} vs {want}");
    assert_gradient_is_central_difference(&q, &g, value, 1e-2, 1e-4);
    let e = distillation_term(&q[..3], &d, 3, &mut [0.0; 3])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("6 teacher Q-values for 3 network outputs"),
        "{e}"
    );
}

#[test]
fn distillation_holds_the_teacher_policy_on_old_states_while_td_moves_on() {
    // TD learns that action 0 pays 1 in the new state; on an old state the teacher preferred
    // action 2. Without the term the old state's Q follow the new state's; with it they stay
    // the teacher's.
    let cfg = small_cfg(3, 4, 2);
    let w = cfg.net.window_size();
    let old = vec![-0.5f32; w];
    let teacher = [0.0f32, 0.0, 0.8, 0.0];
    let after = |weight: f32| {
        let mut agent = DqnAgent::new(cfg.clone(), &Device::Cpu).unwrap();
        let batch = ReplayBatch {
            windows: vec![0.5; 8 * w],
            next_windows: vec![0.5; 8 * w],
            actions: vec![0; 8],
            rewards: vec![1.0; 8],
            terminated: vec![1.0; 8],
            conservative: Vec::new(),
            distill: Some(DistillBatch {
                windows: old.repeat(4),
                teacher_q: teacher.repeat(4),
                weight,
                loss: DistillLoss::Mse,
            }),
        };
        for _ in 0..400 {
            agent.update_on(&batch).unwrap();
        }
        agent.q_values(&old, 1).unwrap()
    };
    let gap = |q: &[f32]| -> f32 { q.iter().zip(teacher).map(|(a, b)| (a - b).abs()).sum() };
    let (held, free) = (after(1.0), after(0.0));
    assert_eq!(argmax_rows(&held, 4), vec![2], "{held:?}");
    assert!(gap(&held) < 0.2, "{held:?}");
    assert!(
        gap(&free) > gap(&held) + 0.3,
        "free {free:?} vs held {held:?}"
    );
    // rows that do not fit the network are refused
    let mut agent = DqnAgent::new(cfg.clone(), &Device::Cpu).unwrap();
    let bad = ReplayBatch {
        windows: vec![0.5; w],
        next_windows: vec![0.5; w],
        actions: vec![0],
        rewards: vec![1.0],
        terminated: vec![1.0],
        conservative: Vec::new(),
        distill: Some(DistillBatch {
            windows: old.clone(),
            teacher_q: vec![0.0; 3],
            weight: 1.0,
            loss: DistillLoss::Mse,
        }),
    };
    let e = agent.update_on(&bad).unwrap_err().to_string();
    assert!(e.contains("do not make rows"), "{e}");
}

#[test]
fn kl_distillation_matches_the_ranking_not_the_level_of_the_teacher_values() {
    let tau = 0.5f32;
    let q: Vec<f32> = vec![0.5, -1.0, 2.0, 0.0, 0.3, 0.3];
    let teacher: Vec<f32> = vec![0.0, -1.0, 1.0, 0.5, 0.3, 0.0];
    let d = DistillBatch {
        windows: vec![0.0; 2],
        teacher_q: teacher.clone(),
        weight: 2.0,
        loss: DistillLoss::Kl { temperature: tau },
    };
    let value = |q: &[f32]| distillation_term(q, &d, 3, &mut [0.0; 6]).unwrap();
    let mut g = vec![0.0; 6];
    let v = distillation_term(&q, &d, 3, &mut g).unwrap();
    // by hand: weight * tau * mean over rows of sum p_t (ln p_t - ln p_q)
    let sm = |r: &[f32]| -> Vec<f64> {
        let e: Vec<f64> = r.iter().map(|&x| ((x / tau) as f64).exp()).collect();
        let s: f64 = e.iter().sum();
        e.iter().map(|x| x / s).collect()
    };
    let mut want = 0.0;
    for i in 0..2 {
        let (pt, pq) = (sm(&teacher[i * 3..i * 3 + 3]), sm(&q[i * 3..i * 3 + 3]));
        want += (0..3).map(|a| pt[a] * (pt[a] / pq[a]).ln()).sum::<f64>();
    }
    let want = 2.0 * tau as f64 * want / 2.0;
    assert!((v - want).abs() < 1e-5, "{v} vs {want}");
    assert_gradient_is_central_difference(&q, &g, value, 1e-3, 1e-3);
    // the same values shifted by a constant cost nothing
    let shifted: Vec<f32> = teacher.iter().map(|t| t - 3.0).collect();
    assert!(value(&shifted).abs() < 1e-9);
    let bad = DistillBatch {
        loss: DistillLoss::Kl { temperature: 0.0 },
        ..d.clone()
    };
    let e = distillation_term(&q, &bad, 3, &mut [0.0; 6])
        .unwrap_err()
        .to_string();
    assert!(e.contains("temperature"), "{e}");
}

#[test]
fn restarted_exploration_decays_again_from_eps_start_and_survives_a_checkpoint() {
    let cfg = small_cfg(3, 3, 1);
    let (start, end, decay) = (cfg.eps_start, cfg.eps_end, cfg.eps_decay_steps);
    let mut agent = DqnAgent::new(cfg, &Device::Cpu).unwrap();
    let mut env = VecOf::new(Identity::new(3, 10), 1, 1);
    agent.train_episodes(&mut env, 300, |_| {}).unwrap();
    assert!(agent.counters().transitions >= decay);
    assert!((agent.epsilon() - end).abs() < 1e-9);
    agent.restart_exploration();
    assert_eq!(agent.epsilon(), start);
    // half the decay later epsilon is half-way down
    agent.train_episodes(&mut env, decay / 20, |_| {}).unwrap();
    let half = start + 0.5 * (end - start);
    assert!((agent.epsilon() - half).abs() < 1e-9, "{}", agent.epsilon());
    let dir = tempfile::tempdir().unwrap();
    agent.save(dir.path()).unwrap();
    let back = DqnAgent::load(dir.path(), &Device::Cpu).unwrap();
    assert_eq!(back.epsilon(), agent.epsilon());
}
