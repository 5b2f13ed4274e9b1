//! The fused GRU window as a candle `CustomOp3` (CPU forward and backward).
//!
//! `fused_gru_last(gi, w_hh, b_hh)` takes the input projections `gi = x Wih^T + bih`
//! `[B, T, 3H]` (computed by candle, so `Wih`/`bih` get their gradients from candle's matmul)
//! and returns the last hidden state `[B, H]` of a GRU started from zero. The forward keeps its
//! tape inside the op instance, so the backward does not recompute anything.

use std::sync::Mutex;

use candle_core::{CpuStorage, CustomOp3, Layout, Shape, Storage, Tensor};
use rayon::prelude::*;

use crate::gru_kernel::{self, row_blocks, GruShape, GruTape};

/// Windows per block below which one thread does the whole batch.
const MIN_ROWS_PER_THREAD: usize = 32;

/// The op; create one per forward call (it holds that call's tape).
pub struct FusedGruWindow {
    threads: usize,
    tapes: Mutex<Option<Vec<GruTape>>>,
}

impl FusedGruWindow {
    /// An op that splits the batch over `threads` blocks (results depend on this number only,
    /// never on the thread pool).
    pub fn new(threads: usize) -> Self {
        FusedGruWindow {
            threads: threads.max(1),
            tapes: Mutex::new(None),
        }
    }
}

/// Row blocks for a batch: one per thread when each gets enough rows.
pub(crate) fn blocks_for(batch: usize, threads: usize) -> Vec<(usize, usize)> {
    let parts = (batch / MIN_ROWS_PER_THREAD).clamp(1, threads.max(1));
    row_blocks(batch, parts)
}

pub(crate) fn cpu_slice<'a>(s: &'a CpuStorage, l: &Layout) -> candle_core::Result<&'a [f32]> {
    let data = s.as_slice::<f32>()?;
    match l.contiguous_offsets() {
        Some((a, b)) => Ok(&data[a..b]),
        None => candle_core::bail!("fused GRU: operand must be contiguous"),
    }
}

/// Runs `f` on the contiguous f32 data of a CPU tensor.
pub(crate) fn with_slice<R>(t: &Tensor, f: impl FnOnce(&[f32]) -> R) -> candle_core::Result<R> {
    let (storage, layout) = t.storage_and_layout();
    match &*storage {
        Storage::Cpu(cpu) => Ok(f(cpu_slice(cpu, layout)?)),
        _ => candle_core::bail!("fused GRU: CPU tensors only"),
    }
}

fn check_dims(gi: &Layout, w_hh: &Layout, b_hh: &Layout) -> candle_core::Result<GruShape> {
    let (batch, steps, h3) = gi.shape().dims3()?;
    let (w_rows, hidden) = w_hh.shape().dims2()?;
    let b_len = b_hh.shape().dims1()?;
    if h3 != 3 * hidden || w_rows != h3 || b_len != h3 {
        candle_core::bail!(
            "fused GRU: gi {:?}, w_hh {:?}, b_hh {:?} do not fit (need [B,T,3H], [3H,H], [3H])",
            gi.dims(),
            w_hh.dims(),
            b_hh.dims()
        );
    }
    Ok(GruShape {
        batch,
        steps,
        hidden,
    })
}

impl CustomOp3 for FusedGruWindow {
    fn name(&self) -> &'static str {
        "fused-gru-window"
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
        s3: &CpuStorage,
        l3: &Layout,
    ) -> candle_core::Result<(CpuStorage, Shape)> {
        let shape = check_dims(l1, l2, l3)?;
        let (gi, w_hh, b_hh) = (cpu_slice(s1, l1)?, cpu_slice(s2, l2)?, cpu_slice(s3, l3)?);
        let GruShape {
            batch,
            steps,
            hidden,
        } = shape;
        let row_len = steps * 3 * hidden;
        let blocks = blocks_for(batch, self.threads);
        let run = |&(a, b): &(usize, usize)| {
            let sub = GruShape {
                batch: b - a,
                steps,
                hidden,
            };
            let mut h = vec![0.0f32; sub.batch * hidden];
            let mut tape = GruTape::default();
            gru_kernel::forward(
                sub,
                &gi[a * row_len..b * row_len],
                w_hh,
                b_hh,
                &mut h,
                Some(&mut tape),
            );
            (h, tape)
        };
        let parts: Vec<(Vec<f32>, GruTape)> = if blocks.len() > 1 {
            blocks.par_iter().map(run).collect()
        } else {
            blocks.iter().map(run).collect()
        };
        let mut h_out = Vec::with_capacity(batch * hidden);
        let mut tapes = Vec::with_capacity(parts.len());
        for (h, tape) in parts {
            h_out.extend_from_slice(&h);
            tapes.push(tape);
        }
        *self
            .tapes
            .lock()
            .map_err(|_| candle_core::Error::Msg("fused GRU: tape lock poisoned".into()))? =
            Some(tapes);
        Ok((CpuStorage::F32(h_out), Shape::from((batch, hidden))))
    }

    fn bwd(
        &self,
        gi: &Tensor,
        w_hh: &Tensor,
        b_hh: &Tensor,
        _res: &Tensor,
        grad_res: &Tensor,
    ) -> candle_core::Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let gi_c = gi.contiguous()?;
        let w_c = w_hh.contiguous()?;
        let b_c = b_hh.contiguous()?;
        let shape = check_dims(gi_c.layout(), w_c.layout(), b_c.layout())?;
        let GruShape {
            batch,
            steps,
            hidden,
        } = shape;
        let lock_err = || candle_core::Error::Msg("fused GRU: tape lock poisoned".into());
        let tapes = self.tapes.lock().map_err(|_| lock_err())?.take();
        let blocks = blocks_for(batch, self.threads);
        let tapes = match tapes {
            Some(t) if t.len() == blocks.len() => t,
            _ => {
                // backward called twice or without forward: rebuild the tape
                {
                    let (g_st, g_l) = gi_c.storage_and_layout();
                    let (w_st, w_l) = w_c.storage_and_layout();
                    let (b_st, b_l) = b_c.storage_and_layout();
                    let (Storage::Cpu(g), Storage::Cpu(w), Storage::Cpu(b)) =
                        (&*g_st, &*w_st, &*b_st)
                    else {
                        candle_core::bail!("fused GRU: CPU tensors only");
                    };
                    self.cpu_fwd(g, g_l, w, w_l, b, b_l)?;
                }
                self.tapes
                    .lock()
                    .map_err(|_| lock_err())?
                    .take()
                    .unwrap_or_default()
            }
        };
        let grad = grad_res.contiguous()?;
        let grads = with_slice(&grad, |d_h| {
            with_slice(&w_c, |w| {
                let run = |(&(a, b), tape): (&(usize, usize), &GruTape)| {
                    let sub = GruShape {
                        batch: b - a,
                        steps,
                        hidden,
                    };
                    gru_kernel::backward(sub, w, tape, &d_h[a * hidden..b * hidden])
                };
                if blocks.len() > 1 {
                    blocks
                        .par_iter()
                        .zip(tapes.par_iter())
                        .map(run)
                        .collect::<Vec<_>>()
                } else {
                    blocks.iter().zip(tapes.iter()).map(run).collect::<Vec<_>>()
                }
            })
        })??;
        let h3 = 3 * hidden;
        let mut d_gi = Vec::with_capacity(batch * steps * h3);
        let mut d_w = vec![0.0f32; h3 * hidden];
        let mut d_b = vec![0.0f32; h3];
        for g in grads {
            d_gi.extend_from_slice(&g.d_gi);
            d_w.iter_mut().zip(&g.d_w_hh).for_each(|(a, v)| *a += v);
            d_b.iter_mut().zip(&g.d_b_hh).for_each(|(a, v)| *a += v);
        }
        let dev = gi.device();
        Ok((
            Some(Tensor::from_vec(d_gi, (batch, steps, h3), dev)?),
            Some(Tensor::from_vec(d_w, (h3, hidden), dev)?),
            Some(Tensor::from_vec(d_b, h3, dev)?),
        ))
    }
}

/// Last hidden state `[B, H]` of a zero-started GRU given input projections `gi` `[B, T, 3H]`.
pub fn fused_gru_last(
    gi: &Tensor,
    w_hh: &Tensor,
    b_hh: &Tensor,
    threads: usize,
) -> candle_core::Result<Tensor> {
    gi.contiguous()?
        .apply_op3(w_hh, b_hh, FusedGruWindow::new(threads))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gru_kernel::{backward, forward};
    use candle_core::{Device, Var};
    use candle_nn::rnn::{GRUConfig, RNN};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::collections::HashMap;

    fn rand_vec(rng: &mut ChaCha8Rng, n: usize, scale: f32) -> Vec<f32> {
        (0..n).map(|_| rng.random_range(-scale..scale)).collect()
    }

    /// loss = Σ c ⊙ h_T through candle's GRU on x, returning (h, grads of w_ih, w_hh, b_ih, b_hh).
    fn candle_reference(x: &Tensor, params: &[Var; 4], c: &Tensor) -> (Vec<f32>, Vec<Vec<f32>>) {
        let (_, _, d) = x.dims3().unwrap();
        let h = params[1].dims()[1];
        let names = ["weight_ih_l0", "weight_hh_l0", "bias_ih_l0", "bias_hh_l0"];
        let map: HashMap<String, Tensor> = names
            .iter()
            .zip(params.iter())
            .map(|(n, v)| (n.to_string(), v.as_tensor().clone()))
            .collect();
        let vb = candle_nn::VarBuilder::from_tensors(map, candle_core::DType::F32, &Device::Cpu);
        let gru = candle_nn::rnn::gru(d, h, GRUConfig::default(), vb).unwrap();
        let last = gru.seq(x).unwrap().last().unwrap().h().clone();
        let loss = (&last * c).unwrap().sum_all().unwrap();
        let grads = loss.backward().unwrap();
        let g = params
            .iter()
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
        (last.flatten_all().unwrap().to_vec1().unwrap(), g)
    }

    fn fused(
        x: &Tensor,
        params: &[Var; 4],
        c: &Tensor,
        threads: usize,
    ) -> (Vec<f32>, Vec<Vec<f32>>) {
        let (b, t, d) = x.dims3().unwrap();
        let h = params[1].dims()[1];
        let gi = x
            .reshape((b * t, d))
            .unwrap()
            .matmul(&params[0].as_tensor().t().unwrap())
            .unwrap()
            .broadcast_add(params[2].as_tensor())
            .unwrap()
            .reshape((b, t, 3 * h))
            .unwrap();
        let last =
            fused_gru_last(&gi, params[1].as_tensor(), params[3].as_tensor(), threads).unwrap();
        let loss = (&last * c).unwrap().sum_all().unwrap();
        let grads = loss.backward().unwrap();
        let g = params
            .iter()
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
        (last.flatten_all().unwrap().to_vec1().unwrap(), g)
    }

    fn setup(b: usize, t: usize, d: usize, h: usize, seed: u64) -> (Tensor, [Var; 4], Tensor) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let dev = Device::Cpu;
        let x = Tensor::from_vec(rand_vec(&mut rng, b * t * d, 2.0), (b, t, d), &dev).unwrap();
        let mk = |rng: &mut ChaCha8Rng, shape: &[usize]| {
            let n = shape.iter().product();
            Var::from_tensor(&Tensor::from_vec(rand_vec(rng, n, 0.6), shape, &dev).unwrap())
                .unwrap()
        };
        let params = [
            mk(&mut rng, &[3 * h, d]),
            mk(&mut rng, &[3 * h, h]),
            mk(&mut rng, &[3 * h]),
            mk(&mut rng, &[3 * h]),
        ];
        let c = Tensor::from_vec(rand_vec(&mut rng, b * h, 1.0), (b, h), &dev).unwrap();
        (x, params, c)
    }

    fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
        assert_eq!(a.len(), b.len());
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f32::max)
    }

    #[test]
    fn fused_matches_candle_gru_outputs_and_gradients() {
        for (b, t, d, h, threads) in [(3, 5, 4, 6, 1), (70, 5, 18, 16, 2), (130, 3, 2, 8, 3)] {
            let (x, params, c) = setup(b, t, d, h, 7 + b as u64);
            let (h_ref, g_ref) = candle_reference(&x, &params, &c);
            let (h_fused, g_fused) = fused(&x, &params, &c, threads);
            assert!(
                max_abs_diff(&h_ref, &h_fused) < 1e-5,
                "outputs differ (b={b})"
            );
            for (k, (gr, gf)) in g_ref.iter().zip(&g_fused).enumerate() {
                let scale = gr.iter().fold(1.0f32, |m, v| m.max(v.abs()));
                let diff = max_abs_diff(gr, gf);
                assert!(
                    diff < 1e-5 * scale,
                    "gradient {k} differs by {diff} (b={b}, scale {scale})"
                );
            }
        }
    }

    #[test]
    fn kernel_gradients_match_finite_differences() {
        let (b, t, h) = (2, 4, 3);
        let shape = GruShape {
            batch: b,
            steps: t,
            hidden: h,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let gi = rand_vec(&mut rng, b * t * 3 * h, 1.5);
        let w = rand_vec(&mut rng, 3 * h * h, 0.8);
        let bias = rand_vec(&mut rng, 3 * h, 0.5);
        let c = rand_vec(&mut rng, b * h, 1.0);
        let loss = |gi: &[f32], w: &[f32], bias: &[f32]| -> f64 {
            let mut out = vec![0.0; b * h];
            forward(shape, gi, w, bias, &mut out, None);
            out.iter()
                .zip(&c)
                .map(|(o, c)| (*o as f64) * (*c as f64))
                .sum()
        };
        let mut tape = GruTape::default();
        let mut out = vec![0.0; b * h];
        forward(shape, &gi, &w, &bias, &mut out, Some(&mut tape));
        let g = backward(shape, &w, &tape, &c);
        let eps = 1e-2f32;
        let check = |analytic: f32, plus: f64, minus: f64, what: &str| {
            let numeric = (plus - minus) / (2.0 * eps as f64);
            assert!(
                (analytic as f64 - numeric).abs() < 2e-3 * (1.0 + numeric.abs()),
                "{what}: analytic {analytic} vs numeric {numeric}"
            );
        };
        for i in 0..gi.len() {
            let (mut p, mut m) = (gi.clone(), gi.clone());
            p[i] += eps;
            m[i] -= eps;
            check(
                g.d_gi[i],
                loss(&p, &w, &bias),
                loss(&m, &w, &bias),
                &format!("gi[{i}]"),
            );
        }
        for i in 0..w.len() {
            let (mut p, mut m) = (w.clone(), w.clone());
            p[i] += eps;
            m[i] -= eps;
            check(
                g.d_w_hh[i],
                loss(&gi, &p, &bias),
                loss(&gi, &m, &bias),
                &format!("w_hh[{i}]"),
            );
        }
        for i in 0..bias.len() {
            let (mut p, mut m) = (bias.clone(), bias.clone());
            p[i] += eps;
            m[i] -= eps;
            check(
                g.d_b_hh[i],
                loss(&gi, &w, &p),
                loss(&gi, &w, &m),
                &format!("b_hh[{i}]"),
            );
        }
    }

    #[test]
    fn rejects_mismatched_shapes() {
        let dev = Device::Cpu;
        let gi = Tensor::zeros((2, 5, 12), candle_core::DType::F32, &dev).unwrap();
        let w = Tensor::zeros((12, 5), candle_core::DType::F32, &dev).unwrap();
        let b = Tensor::zeros(12, candle_core::DType::F32, &dev).unwrap();
        let err = fused_gru_last(&gi, &w, &b, 1).unwrap_err().to_string();
        assert!(err.contains("do not fit"), "{err}");
    }
}
