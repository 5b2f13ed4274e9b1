//! Window networks: a GRU over the observation window followed by an MLP head
//! (paper Sect. 2.2/3: GRU with 64 hidden units -> Linear(64) + ReLU -> Linear(21)).

use std::collections::HashMap;

use candle_core::{Device, Module, Tensor};
use candle_nn::rnn::{GRUConfig, RNN};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{AgentError, Result};
use crate::gru_kernel::{self, GruShape};
use crate::gru_op::{blocks_for, fused_gru_last, input_projection};
use crate::linalg::{matmul, MatRef};
use crate::params::ParamSet;

/// What every network of this crate offers: a differentiable forward on a batch of windows,
/// a fast forward without graph (acting, targets), and its parameters by name.
/// EWC, target copies and checkpoints only use this trait.
pub trait WindowNet: Send + Sync {
    fn config(&self) -> &NetConfig;
    /// `[B, T, obs_dim]` -> `[B, outputs]`, recorded for backprop.
    fn forward(&self, windows: &Tensor) -> Result<Tensor>;
    /// The same function on a flat `[B * T * obs_dim]` slice, no graph; returns `[B * outputs]`.
    fn forward_values(&self, windows: &[f32], batch: usize) -> Result<Vec<f32>>;
    fn params(&self) -> &ParamSet;
}

/// How the GRU part is computed; both give the same function (tested to 1e-5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GruBackend {
    /// The fused CPU kernel (one GEMM per step, fused gates, BPTT), the default on CPU.
    #[default]
    Fused,
    /// candle's own `candle_nn::rnn::GRU`: the reference, and the path for other devices.
    Candle,
}

/// Sizes of a GRU + MLP window network.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NetConfig {
    /// Features per observation.
    pub obs_dim: usize,
    /// Observations per window (the paper uses 5).
    pub window_len: usize,
    /// GRU hidden units (paper: 64).
    pub gru_hidden: usize,
    /// Widths of the ReLU hidden layers after the GRU (paper: [64]).
    pub mlp_hidden: Vec<usize>,
    /// Outputs: Q-values or logits per action (paper: 21), or 1 for a critic.
    pub outputs: usize,
    /// Dueling head (Wang et al. 2016, "Dueling network architectures"): the last layer gives
    /// a state value V and one advantage A(a) per output, and the network returns
    /// `Q(a) = V + A(a) - mean(A)`. The same function class; it separates the small
    /// differences between actions from the large common value. Off in the paper.
    #[serde(default)]
    pub dueling: bool,
    /// Action-branching head (Tavakoli et al. 2018, "Action branching architectures for deep
    /// RL"), for an action that combines independent choices (`a = i0 * f1 + i1` for branches
    /// `[f0, f1]`): the last layer gives a state value V and one advantage per choice of each
    /// branch, and `Q(a) = V + sum_b (A_b(i_b) - mean(A_b))`. Additive across branches (no
    /// interaction term), it needs `f0 + f1 + 1` outputs instead of `f0 * f1`, so each
    /// choice's value is learned from every action that makes it. Empty: off.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub branches: Vec<usize>,
}

impl NetConfig {
    /// The paper's network for `obs_dim` features and `outputs` outputs.
    pub fn paper(obs_dim: usize, outputs: usize) -> Self {
        NetConfig {
            obs_dim,
            window_len: 5,
            gru_hidden: 64,
            mlp_hidden: vec![64],
            outputs,
            dueling: false,
            branches: Vec::new(),
        }
    }

    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("obs_dim", self.obs_dim),
            ("window_len", self.window_len),
            ("gru_hidden", self.gru_hidden),
            ("outputs", self.outputs),
        ] {
            if v == 0 {
                return Err(AgentError::config(field, "must be at least 1"));
            }
        }
        if self.mlp_hidden.contains(&0) {
            return Err(AgentError::config(
                "mlp_hidden",
                "layer widths must be at least 1",
            ));
        }
        self.validate_branches()
    }

    fn validate_branches(&self) -> Result<()> {
        let b = &self.branches;
        if b.is_empty() {
            return Ok(());
        }
        let product = b.iter().try_fold(1usize, |p, &x| p.checked_mul(x));
        if b.len() < 2 || b.contains(&0) || product != Some(self.outputs) {
            return Err(AgentError::config(
                "branches",
                format!(
                    "{b:?}: two or more positive branches that multiply to the {} outputs",
                    self.outputs
                ),
            ));
        }
        if self.dueling {
            return Err(AgentError::config(
                "branches",
                "a branching head has its own value unit: not with dueling",
            ));
        }
        Ok(())
    }

    /// Scalars in one window.
    pub fn window_size(&self) -> usize {
        self.window_len * self.obs_dim
    }

    /// Width of the last linear layer: the outputs, plus the value unit of a dueling head; a
    /// branching head's value and advantages.
    pub fn head_width(&self) -> usize {
        if self.branches.is_empty() {
            self.outputs + usize::from(self.dueling)
        } else {
            1 + self.branches.iter().sum::<usize>()
        }
    }

    /// Whether the last layer is aggregated into Q-values (dueling or branching), so it gives
    /// no logits.
    pub fn aggregated_head(&self) -> bool {
        self.dueling || !self.branches.is_empty()
    }
}

/// The branching aggregation of one row: `[V, A_0(0..f0), A_1(0..f1), ...]` -> `Q(a) = V +
/// sum_b (A_b(i_b) - mean(A_b))`, `a` in mixed radix over the branches (first most significant).
fn branching_row(head: &[f32], branches: &[usize], q: &mut [f32]) {
    q.fill(head[0]);
    let mut start = 1;
    // stride of branch b: the product of the branches after it
    let mut stride = q.len();
    for &size in branches {
        let adv = &head[start..start + size];
        let mean = adv.iter().sum::<f32>() / size as f32;
        stride /= size;
        for (a, q) in q.iter_mut().enumerate() {
            *q += adv[(a / stride) % size] - mean;
        }
        start += size;
    }
}

/// The dueling aggregation of one row: `[V, A(0..k)]` -> `Q(a) = V + A(a) - mean(A)`.
fn dueling_row(head: &[f32], q: &mut [f32]) {
    let (value, adv) = (head[0], &head[1..]);
    let mean = adv.iter().sum::<f32>() / adv.len() as f32;
    for (q, a) in q.iter_mut().zip(adv) {
        *q = value + (a - mean);
    }
}

/// [`branching_row`] on a batch `[B, 1 + sum f]` -> `[B, prod f]`: the centred advantages of
/// each branch broadcast over the axes of the others, then flattened (first most significant).
fn branching_q(head: &Tensor, branches: &[usize]) -> Result<Tensor> {
    let rows = head.dim(0)?;
    let mut q = head.narrow(1, 0, 1)?; // V: [B, 1]
    let mut start = 1;
    for &size in branches {
        let adv = head.narrow(1, start, size)?;
        let centred = adv.broadcast_sub(&adv.mean_keepdim(1)?)?;
        // [B, prefix, 1] + [B, 1, size] -> [B, prefix * size]
        let prefix = q.dim(1)?;
        q = q
            .reshape((rows, prefix, 1))?
            .broadcast_add(&centred.reshape((rows, 1, size))?)?
            .reshape((rows, prefix * size))?;
        start += size;
    }
    Ok(q)
}

/// Output biases under which each decision of a head picks its part of `action` (mixed
/// radix over `branches`, first most significant; no branches: one decision over `outputs`)
/// with `prob` and its other choices equally: softmax(b)_i = e^b / (e^b + f - 1) = prob. A
/// branching head's first unit (V) is 0.
fn prior_bias(outputs: usize, branches: &[usize], action: usize, prob: f64) -> Vec<f32> {
    let sizes = if branches.is_empty() {
        &[outputs][..]
    } else {
        branches
    };
    let mut bias = vec![0f32; usize::from(!branches.is_empty())];
    let mut stride = outputs;
    for &f in sizes {
        stride /= f;
        let mut block = vec![0f32; f];
        block[(action / stride) % f] = (prob * (f - 1) as f64 / (1.0 - prob)).ln() as f32;
        bias.extend(block);
    }
    bias
}

/// GRU over the window, last hidden state -> [Linear + ReLU]* -> Linear.
pub struct GruMlp {
    cfg: NetConfig,
    params: ParamSet,
    backend: GruBackend,
    threads: usize,
    device: Device,
}

const W_IH: &str = "gru.weight_ih_l0";
const W_HH: &str = "gru.weight_hh_l0";
const B_IH: &str = "gru.bias_ih_l0";
const B_HH: &str = "gru.bias_hh_l0";

fn layer_name(i: usize, what: &str) -> String {
    format!("mlp.{i}.{what}")
}

impl GruMlp {
    /// A network with PyTorch's default initialisation (uniform in ±1/sqrt(fan_in) for GRU
    /// and Linear layers) drawn from `seed`.
    pub fn new(cfg: NetConfig, seed: u64, device: &Device) -> Result<Self> {
        cfg.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut params = ParamSet::new();
        let (d, h) = (cfg.obs_dim, cfg.gru_hidden);
        let bound = 1.0 / (h as f32).sqrt();
        params.push_uniform(W_IH, &[3 * h, d], bound, &mut rng, device)?;
        params.push_uniform(W_HH, &[3 * h, h], bound, &mut rng, device)?;
        params.push_uniform(B_IH, &[3 * h], bound, &mut rng, device)?;
        params.push_uniform(B_HH, &[3 * h], bound, &mut rng, device)?;
        let mut fan_in = h;
        let widths: Vec<usize> = cfg
            .mlp_hidden
            .iter()
            .copied()
            .chain([cfg.head_width()])
            .collect();
        for (i, &w) in widths.iter().enumerate() {
            let bound = 1.0 / (fan_in as f32).sqrt();
            params.push_uniform(
                &layer_name(i, "weight"),
                &[w, fan_in],
                bound,
                &mut rng,
                device,
            )?;
            params.push_uniform(&layer_name(i, "bias"), &[w], bound, &mut rng, device)?;
            fan_in = w;
        }
        Ok(GruMlp {
            cfg,
            params,
            backend: GruBackend::Fused,
            threads: 1,
            device: device.clone(),
        })
    }

    /// Gives a categorical head an action prior: the output layer's weights are multiplied by
    /// `weight_scale` (so the logits hardly depend on the input) and its biases set so that
    /// their softmax is `prob` for `action` and `(1 - prob) / (outputs - 1)` for each other.
    ///
    /// With a branching head the outputs are logits of a product of one categorical per
    /// branch (the V unit and the centring shift every logit alike, and softmax(a_i + b_j) =
    /// softmax(a)_i softmax(b)_j): each branch then picks its part of `action` with `prob`.
    pub fn set_softmax_prior(&self, action: usize, prob: f64, weight_scale: f64) -> Result<()> {
        let k = self.cfg.outputs;
        if self.cfg.dueling {
            return Err(AgentError::config(
                "softmax prior",
                "a dueling head gives Q-values, not logits",
            ));
        }
        let smallest = self.cfg.branches.iter().copied().min().unwrap_or(k);
        if smallest < 2 || action >= k || !(prob > 0.0 && prob < 1.0) {
            return Err(AgentError::config(
                "softmax prior",
                format!("needs 2+ outputs (per branch), an action below {k} and a probability in (0, 1), got action {action}, p {prob}"),
            ));
        }
        let last = self.cfg.mlp_hidden.len();
        let weight = self.params.expect(&layer_name(last, "weight"))?;
        weight.set(&(weight.as_tensor() * weight_scale)?)?;
        let bias = prior_bias(k, &self.cfg.branches, action, prob);
        let n = bias.len();
        let b = self.params.expect(&layer_name(last, "bias"))?;
        b.set(&Tensor::from_vec(bias, n, &self.device)?)?;
        Ok(())
    }

    /// Chooses how the GRU is computed (the fused kernel needs the CPU).
    pub fn with_backend(mut self, backend: GruBackend) -> Self {
        self.backend = backend;
        self
    }

    /// Number of row blocks the fused kernels split a batch into (results depend on it).
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.threads = threads.max(1);
        self
    }

    pub fn backend(&self) -> GruBackend {
        self.backend
    }

    pub fn threads(&self) -> usize {
        self.threads
    }

    /// An independent copy with the same values (e.g. a target network).
    pub fn try_clone(&self) -> Result<GruMlp> {
        Ok(GruMlp {
            cfg: self.cfg.clone(),
            params: self.params.deep_clone()?,
            backend: self.backend,
            threads: self.threads,
            device: self.device.clone(),
        })
    }

    fn gru_last(&self, windows: &Tensor) -> Result<Tensor> {
        let (_, _, d) = windows.dims3()?;
        let h = self.cfg.gru_hidden;
        let p = &self.params;
        let use_fused = self.backend == GruBackend::Fused && self.device.is_cpu();
        if use_fused {
            let t = |n: &str| Ok::<_, AgentError>(p.expect(n)?.as_tensor());
            Ok(fused_gru_last(
                windows,
                t(W_IH)?,
                t(W_HH)?,
                t(B_IH)?,
                t(B_HH)?,
                self.threads,
            )?)
        } else {
            let map: HashMap<String, Tensor> = [W_IH, W_HH, B_IH, B_HH]
                .iter()
                .map(|n| {
                    Ok((
                        n.trim_start_matches("gru.").to_string(),
                        p.expect(n)?.as_tensor().clone(),
                    ))
                })
                .collect::<Result<_>>()?;
            let vb =
                candle_nn::VarBuilder::from_tensors(map, candle_core::DType::F32, &self.device);
            let gru = candle_nn::rnn::gru(d, h, GRUConfig::default(), vb)?;
            let states = gru.seq(windows)?;
            let last = states
                .last()
                .ok_or_else(|| AgentError::config("window_len", "empty window"))?;
            Ok(last.h().clone())
        }
    }

    /// Fast forward of `rows` windows on raw parameter slices (no graph, one thread).
    fn forward_block(&self, slices: &[&[f32]], x: &[f32], rows: usize, out: &mut [f32]) {
        let (t, d, h) = (self.cfg.window_len, self.cfg.obs_dim, self.cfg.gru_hidden);
        let (w_ih, w_hh, b_ih, b_hh) = (slices[0], slices[1], slices[2], slices[3]);
        let gi = input_projection(x, rows, t, d, w_ih, b_ih);
        let mut act = vec![0.0f32; rows * h];
        gru_kernel::forward(
            GruShape {
                batch: rows,
                steps: t,
                hidden: h,
            },
            &gi,
            w_hh,
            b_hh,
            &mut act,
            None,
        );
        gru_kernel::recycle(gi);
        let mut fan_in = h;
        let n_layers = self.cfg.mlp_hidden.len() + 1;
        for i in 0..n_layers {
            let (w, b) = (slices[4 + 2 * i], slices[5 + 2 * i]);
            let width = b.len();
            let last = i + 1 == n_layers;
            let mut next = vec![0.0f32; rows * width];
            matmul(
                &mut next,
                MatRef::row_major(&act, rows, fan_in),
                MatRef::transposed(w, width, fan_in),
                false,
            );
            for row in next.chunks_exact_mut(width) {
                for (v, bias) in row.iter_mut().zip(b) {
                    *v += bias;
                    if !last {
                        *v = v.max(0.0);
                    }
                }
            }
            act = next;
            fan_in = width;
        }
        if self.cfg.dueling {
            let (head, k) = (self.cfg.head_width(), self.cfg.outputs);
            for (row, q) in act.chunks_exact(head).zip(out.chunks_exact_mut(k)) {
                dueling_row(row, q);
            }
        } else if !self.cfg.branches.is_empty() {
            let (head, k) = (self.cfg.head_width(), self.cfg.outputs);
            for (row, q) in act.chunks_exact(head).zip(out.chunks_exact_mut(k)) {
                branching_row(row, &self.cfg.branches, q);
            }
        } else {
            out.copy_from_slice(&act);
        }
    }
}

impl WindowNet for GruMlp {
    fn config(&self) -> &NetConfig {
        &self.cfg
    }

    fn forward(&self, windows: &Tensor) -> Result<Tensor> {
        let mut x = self.gru_last(windows)?;
        let n_layers = self.cfg.mlp_hidden.len() + 1;
        for i in 0..n_layers {
            let w = self
                .params
                .expect(&layer_name(i, "weight"))?
                .as_tensor()
                .clone();
            let b = self
                .params
                .expect(&layer_name(i, "bias"))?
                .as_tensor()
                .clone();
            x = candle_nn::Linear::new(w, Some(b)).forward(&x)?;
            if i + 1 < n_layers {
                x = x.relu()?;
            }
        }
        if self.cfg.dueling {
            let k = self.cfg.outputs;
            let value = x.narrow(1, 0, 1)?;
            let adv = x.narrow(1, 1, k)?;
            let centred = adv.broadcast_sub(&adv.mean_keepdim(1)?)?;
            x = centred.broadcast_add(&value)?;
        } else if !self.cfg.branches.is_empty() {
            x = branching_q(&x, &self.cfg.branches)?;
        }
        Ok(x)
    }

    fn forward_values(&self, windows: &[f32], batch: usize) -> Result<Vec<f32>> {
        let win = self.cfg.window_size();
        if windows.len() != batch * win {
            return Err(AgentError::shape(
                "forward_values windows",
                batch * win,
                windows.len(),
            ));
        }
        let outs = self.cfg.outputs;
        let mut out = vec![0.0f32; batch * outs];
        if batch == 0 {
            return Ok(out);
        }
        if !self.device.is_cpu() {
            let x = Tensor::from_slice(
                windows,
                (batch, self.cfg.window_len, self.cfg.obs_dim),
                &self.device,
            )?;
            return Ok(self.forward(&x)?.flatten_all()?.to_vec1()?);
        }
        let blocks = blocks_for(batch, self.threads);
        self.params.with_slices(|slices| {
            if blocks.len() == 1 {
                self.forward_block(slices, windows, batch, &mut out);
                return;
            }
            let mut pieces: Vec<(usize, &mut [f32])> = Vec::new();
            let mut rest = out.as_mut_slice();
            for &(a, b) in &blocks {
                let (head, tail) = rest.split_at_mut((b - a) * outs);
                pieces.push((a, head));
                rest = tail;
            }
            pieces
                .into_par_iter()
                .zip(blocks.par_iter())
                .for_each(|((a, dst), &(_, b))| {
                    self.forward_block(slices, &windows[a * win..b * win], b - a, dst);
                });
        })?;
        Ok(out)
    }

    fn params(&self) -> &ParamSet {
        &self.params
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> NetConfig {
        NetConfig {
            obs_dim: 4,
            window_len: 5,
            gru_hidden: 8,
            mlp_hidden: vec![6, 5],
            outputs: 3,
            dueling: false,
            branches: Vec::new(),
        }
    }

    fn windows(n: usize, c: &NetConfig) -> Vec<f32> {
        (0..n * c.window_size())
            .map(|i| ((i as f32) * 0.77).sin() * 1.5)
            .collect()
    }

    fn grads_of(net: &GruMlp, x: &Tensor) -> (Vec<f32>, Vec<Vec<f32>>) {
        let out = net.forward(x).unwrap();
        let weights = Tensor::arange(0f32, out.elem_count() as f32, out.device())
            .unwrap()
            .reshape(out.shape())
            .unwrap()
            .sin()
            .unwrap();
        let grads = (&out * weights)
            .unwrap()
            .sum_all()
            .unwrap()
            .backward()
            .unwrap();
        let g = net
            .params()
            .vars()
            .map(|v| {
                grads
                    .get(v.as_tensor())
                    .unwrap()
                    .flatten_all()
                    .unwrap()
                    .to_vec1()
                    .unwrap()
            })
            .collect();
        (out.flatten_all().unwrap().to_vec1().unwrap(), g)
    }

    #[test]
    fn fused_and_candle_backends_agree_on_outputs_and_all_gradients() {
        let c = cfg();
        let fused = GruMlp::new(c.clone(), 3, &Device::Cpu)
            .unwrap()
            .with_threads(2);
        let reference = fused.try_clone().unwrap().with_backend(GruBackend::Candle);
        let n = 70;
        let x =
            Tensor::from_vec(windows(n, &c), (n, c.window_len, c.obs_dim), &Device::Cpu).unwrap();
        let (o1, g1) = grads_of(&fused, &x);
        let (o2, g2) = grads_of(&reference, &x);
        for (a, b) in o1.iter().zip(&o2) {
            assert!((a - b).abs() < 1e-5);
        }
        for ((name, _), (a, b)) in fused.params().iter().zip(g1.iter().zip(&g2)) {
            let scale = b.iter().fold(1.0f32, |m, v| m.max(v.abs()));
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() < 1e-5 * scale, "{name}: {x} vs {y}");
            }
        }
    }

    #[test]
    fn fast_forward_equals_graph_forward_for_any_block_count() {
        let c = cfg();
        let net = GruMlp::new(c.clone(), 4, &Device::Cpu).unwrap();
        let n = 100;
        let w = windows(n, &c);
        let x = Tensor::from_slice(&w, (n, c.window_len, c.obs_dim), &Device::Cpu).unwrap();
        let graph: Vec<f32> = net
            .forward(&x)
            .unwrap()
            .flatten_all()
            .unwrap()
            .to_vec1()
            .unwrap();
        let one = net.forward_values(&w, n).unwrap();
        let three = net
            .try_clone()
            .unwrap()
            .with_threads(3)
            .forward_values(&w, n)
            .unwrap();
        for ((a, b), t) in graph.iter().zip(&one).zip(&three) {
            assert!((a - b).abs() < 1e-5 && (b - t).abs() < 1e-6);
        }
        let err = net.forward_values(&w[1..], n).unwrap_err().to_string();
        assert!(err.contains("forward_values windows"), "{err}");
    }

    #[test]
    fn paper_network_has_pytorch_names_and_sizes() {
        let net = GruMlp::new(NetConfig::paper(18, 21), 0, &Device::Cpu).unwrap();
        assert_eq!(
            net.params().names(),
            vec![
                "gru.weight_ih_l0",
                "gru.weight_hh_l0",
                "gru.bias_ih_l0",
                "gru.bias_hh_l0",
                "mlp.0.weight",
                "mlp.0.bias",
                "mlp.1.weight",
                "mlp.1.bias"
            ]
        );
        // 3*64*(18+64+2) + 64*64+64 + 21*64+21
        assert_eq!(net.params().num_scalars(), 3 * 64 * 84 + 4160 + 1365);
    }

    #[test]
    fn safetensors_round_trip_and_shape_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("net.safetensors");
        let a = GruMlp::new(cfg(), 1, &Device::Cpu).unwrap();
        a.params().save_safetensors(&path).unwrap();
        let b = GruMlp::new(cfg(), 2, &Device::Cpu).unwrap();
        assert_ne!(
            a.params().flat_values().unwrap(),
            b.params().flat_values().unwrap()
        );
        b.params().load_safetensors(&path).unwrap();
        assert_eq!(
            a.params().flat_values().unwrap(),
            b.params().flat_values().unwrap()
        );
        let mut other = cfg();
        other.gru_hidden = 9;
        let c = GruMlp::new(other, 1, &Device::Cpu).unwrap();
        let err = c.params().load_safetensors(&path).unwrap_err().to_string();
        assert!(
            err.contains("gru.weight_ih_l0") && err.contains("net.safetensors"),
            "{err}"
        );
    }

    #[test]
    fn softmax_prior_sets_the_initial_policy_for_any_input() {
        let c = NetConfig::paper(18, 21);
        let net = GruMlp::new(c.clone(), 5, &Device::Cpu).unwrap();
        let n = 50;
        let w = windows(n, &c);
        let before = net.forward_values(&w, n).unwrap();
        let p0 = |logits: &[f32]| {
            let m = logits.iter().cloned().fold(f32::MIN, f32::max);
            let z: f32 = logits.iter().map(|l| (l - m).exp()).sum();
            (logits[0] - m).exp() / z
        };
        // PyTorch's initialisation is near uniform (1/21) and input-dependent.
        assert!(before.chunks(21).all(|l| p0(l) < 0.2));
        net.set_softmax_prior(0, 0.99, 0.01).unwrap();
        let after = net.forward_values(&w, n).unwrap();
        for l in after.chunks(21) {
            assert!((p0(l) - 0.99).abs() < 2e-3, "{}", p0(l));
        }
        let err = net
            .set_softmax_prior(21, 0.5, 0.01)
            .unwrap_err()
            .to_string();
        assert!(err.contains("action below 21"), "{err}");
        assert!(net.set_softmax_prior(0, 1.0, 0.01).is_err());
    }

    #[test]
    fn dueling_head_is_value_plus_centred_advantages_on_both_paths() {
        // A dueling net of k outputs has the parameters of a plain net of k + 1 outputs drawn
        // from the same seed; its Q-values are that net's [V, A] rows aggregated.
        let plain_cfg = NetConfig {
            outputs: 4,
            ..cfg()
        };
        let duel_cfg = NetConfig {
            outputs: 3,
            dueling: true,
            branches: Vec::new(),
            ..cfg()
        };
        let plain = GruMlp::new(plain_cfg, 9, &Device::Cpu).unwrap();
        let duel = GruMlp::new(duel_cfg.clone(), 9, &Device::Cpu).unwrap();
        let n = 40;
        let w = windows(n, &duel_cfg);
        let heads = plain.forward_values(&w, n).unwrap();
        let fast = duel
            .try_clone()
            .unwrap()
            .with_threads(3)
            .forward_values(&w, n)
            .unwrap();
        let x = Tensor::from_slice(&w, (n, duel_cfg.window_len, duel_cfg.obs_dim), &Device::Cpu)
            .unwrap();
        let (graph, grads) = grads_of(&duel, &x);
        assert_eq!(fast.len(), n * 3);
        for ((head, q_fast), q_graph) in heads.chunks(4).zip(fast.chunks(3)).zip(graph.chunks(3)) {
            let mean_adv = (head[1] + head[2] + head[3]) / 3.0;
            for a in 0..3 {
                let q = head[0] + head[1 + a] - mean_adv;
                assert!((q_fast[a] - q).abs() < 1e-5, "fast {} vs {q}", q_fast[a]);
                assert!((q_graph[a] - q).abs() < 1e-5, "graph {} vs {q}", q_graph[a]);
            }
            // the mean Q over actions is the value
            let mean_q = q_fast.iter().sum::<f32>() / 3.0;
            assert!((mean_q - head[0]).abs() < 1e-5);
        }
        // the value unit's bias gets a gradient through every action's Q
        let bias = grads.last().unwrap();
        assert_eq!(bias.len(), 4);
        assert!(bias[0].abs() > 1e-6);
        // a dueling head has no logits to bias
        assert!(duel.set_softmax_prior(0, 0.5, 0.1).is_err());
    }

    #[test]
    fn branching_head_adds_centred_branch_advantages_on_both_paths() {
        // Branches [3, 2] (6 actions): the parameters of a plain net of 1 + 3 + 2 outputs drawn
        // from the same seed; Q(a = i0 * 2 + i1) = V + (A0(i0) - mean A0) + (A1(i1) - mean A1).
        let plain_cfg = NetConfig {
            outputs: 6,
            ..cfg()
        };
        let branch_cfg = NetConfig {
            outputs: 6,
            branches: vec![3, 2],
            ..cfg()
        };
        assert_eq!(branch_cfg.head_width(), 6);
        let plain = GruMlp::new(plain_cfg, 4, &Device::Cpu).unwrap();
        let branched = GruMlp::new(branch_cfg.clone(), 4, &Device::Cpu).unwrap();
        let n = 30;
        let w = windows(n, &branch_cfg);
        let heads = plain.forward_values(&w, n).unwrap();
        let fast = branched.forward_values(&w, n).unwrap();
        let x = Tensor::from_slice(
            &w,
            (n, branch_cfg.window_len, branch_cfg.obs_dim),
            &Device::Cpu,
        )
        .unwrap();
        let (graph, _) = grads_of(&branched, &x);
        for ((head, q_fast), q_graph) in heads.chunks(6).zip(fast.chunks(6)).zip(graph.chunks(6)) {
            let mean0 = (head[1] + head[2] + head[3]) / 3.0;
            let mean1 = (head[4] + head[5]) / 2.0;
            for i0 in 0..3 {
                for i1 in 0..2 {
                    let q = head[0] + head[1 + i0] - mean0 + head[4 + i1] - mean1;
                    let a = i0 * 2 + i1;
                    assert!((q_fast[a] - q).abs() < 1e-5, "fast {} vs {q}", q_fast[a]);
                    assert!((q_graph[a] - q).abs() < 1e-5, "graph {} vs {q}", q_graph[a]);
                }
            }
        }
        // as logits, a branching head is a product of one categorical per branch: the prior
        // of action 3 (i0 = 1, i1 = 1) gives each branch's part 0.6
        branched.set_softmax_prior(3, 0.6, 0.0).unwrap();
        let logits = branched.forward_values(&w, n).unwrap();
        let (p0, p1) = ([0.2, 0.6, 0.2], [0.4, 0.6]);
        for row in logits.chunks(6) {
            let z: f32 = row.iter().map(|l| l.exp()).sum();
            for (a, l) in row.iter().enumerate() {
                let p = p0[a / 2] * p1[a % 2];
                assert!(
                    (l.exp() / z - p).abs() < 1e-5,
                    "action {a}: {} vs {p}",
                    l.exp() / z
                );
            }
        }
        assert!(branched.set_softmax_prior(6, 0.6, 0.0).is_err());
        // branches must multiply to the outputs, and are not dueling
        for bad in [
            NetConfig {
                branches: vec![4, 2],
                ..branch_cfg.clone()
            },
            NetConfig {
                branches: vec![6],
                ..branch_cfg.clone()
            },
            NetConfig {
                dueling: true,
                ..branch_cfg.clone()
            },
        ] {
            let e = bad.validate().unwrap_err().to_string();
            assert!(e.contains("branches"), "{e}");
        }
    }
}
