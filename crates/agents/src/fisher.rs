//! Diagonal empirical Fisher information of a window network (for EWC, Kirkpatrick et al.
//! 2017): F_i = mean over samples of (∂ objective / ∂θ_i)², computed per sample.

use candle_core::Tensor;

use crate::error::{AgentError, Result};
use crate::network::WindowNet;

/// Per-parameter diagonal Fisher, in the order of `net.params()`.
///
/// `objective` maps the network output `[k, outputs]` of a chunk of `k` windows to a scalar
/// whose gradient is squared; with `chunk = 1` the estimate is the textbook per-sample one,
/// larger chunks square the gradient of the chunk mean (cheaper, biased low).
pub fn diagonal_fisher(
    net: &dyn WindowNet,
    windows: &[f32],
    n: usize,
    chunk: usize,
    mut objective: impl FnMut(&Tensor) -> candle_core::Result<Tensor>,
) -> Result<Vec<Vec<f32>>> {
    let cfg = net.config();
    let w = cfg.window_size();
    if windows.len() != n * w {
        return Err(AgentError::shape("fisher windows", n * w, windows.len()));
    }
    if chunk == 0 || n == 0 {
        return Err(AgentError::config(
            "fisher",
            "need at least one window and chunk >= 1",
        ));
    }
    let device = net
        .params()
        .vars()
        .next()
        .map(|v| v.device().clone())
        .unwrap_or(candle_core::Device::Cpu);
    let mut fisher: Vec<Vec<f32>> = net
        .params()
        .vars()
        .map(|v| vec![0.0; v.elem_count()])
        .collect();
    let mut chunks = 0usize;
    for start in (0..n).step_by(chunk) {
        let k = chunk.min(n - start);
        let x = Tensor::from_slice(
            &windows[start * w..(start + k) * w],
            (k, cfg.window_len, cfg.obs_dim),
            &device,
        )?;
        let out = net.forward(&x)?;
        let grads = objective(&out)?.backward()?;
        for (acc, var) in fisher.iter_mut().zip(net.params().vars()) {
            if let Some(g) = grads.get(var.as_tensor()) {
                let g = g.flatten_all()?.to_vec1::<f32>()?;
                acc.iter_mut().zip(&g).for_each(|(a, v)| *a += v * v);
            }
        }
        chunks += 1;
    }
    let inv = 1.0 / chunks as f32;
    fisher
        .iter_mut()
        .flat_map(|f| f.iter_mut())
        .for_each(|v| *v *= inv);
    Ok(fisher)
}

/// The usual DQN/EWC objective: log-softmax of the outputs at their argmax, summed.
pub fn log_prob_of_greedy(out: &Tensor) -> candle_core::Result<Tensor> {
    let logp = candle_nn::ops::log_softmax(out, candle_core::D::Minus1)?;
    logp.max(candle_core::D::Minus1)?.sum_all()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::{GruMlp, NetConfig};
    use candle_core::Device;

    #[test]
    fn fisher_of_linear_head_bias_is_mean_squared_output_gradient() {
        // objective = sum of outputs: d/d(head bias_j) = 1 for every sample -> Fisher 1
        let cfg = NetConfig {
            obs_dim: 2,
            window_len: 3,
            gru_hidden: 4,
            mlp_hidden: vec![3],
            outputs: 2,
            dueling: false,
            branches: Vec::new(),
        };
        let net = GruMlp::new(cfg, 0, &Device::Cpu).unwrap();
        let windows: Vec<f32> = (0..5 * 6).map(|i| i as f32 * 0.1).collect();
        let f = diagonal_fisher(&net, &windows, 5, 1, |o| o.sum_all()).unwrap();
        assert_eq!(f.len(), net.params().len());
        assert!(f.last().unwrap().iter().all(|&v| (v - 1.0).abs() < 1e-6));
        assert!(f.iter().flatten().all(|&v| v >= 0.0));
        let g = diagonal_fisher(&net, &windows, 5, 1, log_prob_of_greedy).unwrap();
        assert!(g.iter().flatten().any(|&v| v > 0.0));
        assert!(diagonal_fisher(&net, &windows[1..], 5, 1, log_prob_of_greedy).is_err());
    }
}
