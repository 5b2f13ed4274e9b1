//! The fused GRU window as a candle `CustomOp3` (CPU forward and backward).
//!
//! `fused_gru_last(x, w_ih, w_hh, b_ih, b_hh, threads)` returns the last hidden state
//! `[B, H]` of a zero-started GRU over windows `x` `[B, T, D]`. The op's three operands are the
//! windows, the weights packed as `[Wih | Whh]` `[3H, D + H]` and the biases packed as
//! `[bih, bhh]` `[6H]` (two cheap `cat`s in the graph), so the whole GRU, input projection
//! included, is one node: no gradient for the data, no large bias reductions in candle.
//! The forward keeps its tape inside the op instance, so the backward recomputes nothing.

use std::sync::Mutex;

use candle_core::{CpuStorage, CustomOp3, Layout, Shape, Storage, Tensor};
use rayon::prelude::*;

use crate::gru_kernel::{self, row_blocks, GruShape, GruTape};
use crate::linalg::{matmul, MatRef};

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

/// Sizes of one call: windows `[B, T, D]`, hidden `H`.
#[derive(Clone, Copy, Debug)]
struct OpDims {
    batch: usize,
    steps: usize,
    obs_dim: usize,
    hidden: usize,
}

fn check_dims(x: &Layout, w: &Layout, b: &Layout) -> candle_core::Result<OpDims> {
    let (batch, steps, obs_dim) = x.shape().dims3()?;
    let (h3, cols) = w.shape().dims2()?;
    let b_len = b.shape().dims1()?;
    let hidden = h3 / 3;
    if h3 % 3 != 0 || hidden == 0 || cols != obs_dim + hidden || b_len != 2 * h3 {
        candle_core::bail!(
            "fused GRU: x {:?}, w {:?}, b {:?} do not fit (need [B,T,D], [3H,D+H], [6H])",
            x.dims(),
            w.dims(),
            b.dims()
        );
    }
    Ok(OpDims {
        batch,
        steps,
        obs_dim,
        hidden,
    })
}

/// Splits packed `[Wih | Whh]` rows into contiguous `Wih` `[3H, D]` and `Whh` `[3H, H]`.
fn unpack_weights(w: &[f32], d: OpDims) -> (Vec<f32>, Vec<f32>) {
    let cols = d.obs_dim + d.hidden;
    let mut w_ih = Vec::with_capacity(3 * d.hidden * d.obs_dim);
    let mut w_hh = Vec::with_capacity(3 * d.hidden * d.hidden);
    for row in w.chunks_exact(cols) {
        w_ih.extend_from_slice(&row[..d.obs_dim]);
        w_hh.extend_from_slice(&row[d.obs_dim..]);
    }
    (w_ih, w_hh)
}

/// `gi = x Wih^T + bih` for `rows` windows.
pub(crate) fn input_projection(
    x: &[f32],
    rows: usize,
    steps: usize,
    obs_dim: usize,
    w_ih: &[f32],
    b_ih: &[f32],
) -> Vec<f32> {
    let h3 = b_ih.len();
    let mut gi = gru_kernel::take_buffer(rows * steps * h3); // fully written by the GEMM
    matmul(
        &mut gi,
        MatRef::row_major(x, rows * steps, obs_dim),
        MatRef::transposed(w_ih, h3, obs_dim),
        false,
    );
    for row in gi.chunks_exact_mut(h3) {
        row.iter_mut().zip(b_ih).for_each(|(g, b)| *g += b);
    }
    gi
}

/// Column sums of a row-major `[rows, cols]` matrix, added into `acc`.
fn add_column_sums(acc: &mut [f32], m: &[f32]) {
    for row in m.chunks_exact(acc.len()) {
        acc.iter_mut().zip(row).for_each(|(a, v)| *a += v);
    }
}

fn lock_err() -> candle_core::Error {
    candle_core::Error::Msg("fused GRU: tape lock poisoned".into())
}

impl FusedGruWindow {
    fn forward_cpu(&self, x: &[f32], w: &[f32], b: &[f32], d: OpDims) -> (Vec<f32>, Vec<GruTape>) {
        let OpDims {
            batch,
            steps,
            obs_dim,
            hidden,
        } = d;
        let h3 = 3 * hidden;
        let (w_ih, w_hh) = unpack_weights(w, d);
        let (b_ih, b_hh) = b.split_at(h3);
        let row_len = steps * obs_dim;
        let blocks = blocks_for(batch, self.threads);
        let run = |&(a, e): &(usize, usize)| {
            let rows = e - a;
            let gi = input_projection(
                &x[a * row_len..e * row_len],
                rows,
                steps,
                obs_dim,
                &w_ih,
                b_ih,
            );
            let mut h = vec![0.0f32; rows * hidden];
            let mut tape = GruTape::default();
            let sub = GruShape {
                batch: rows,
                steps,
                hidden,
            };
            gru_kernel::forward(sub, &gi, &w_hh, b_hh, &mut h, Some(&mut tape));
            gru_kernel::recycle(gi);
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
        (h_out, tapes)
    }

    /// Gradients w.r.t. the packed weights and biases.
    fn backward_cpu(
        &self,
        x: &[f32],
        w: &[f32],
        d_h: &[f32],
        tapes: &[GruTape],
        d: OpDims,
    ) -> (Vec<f32>, Vec<f32>) {
        let OpDims {
            batch,
            steps,
            obs_dim,
            hidden,
        } = d;
        let h3 = 3 * hidden;
        let (_, w_hh) = unpack_weights(w, d);
        let row_len = steps * obs_dim;
        let blocks = blocks_for(batch, self.threads);
        let run = |(&(a, e), tape): (&(usize, usize), &GruTape)| {
            let rows = e - a;
            let sub = GruShape {
                batch: rows,
                steps,
                hidden,
            };
            let g = gru_kernel::backward(sub, &w_hh, tape, &d_h[a * hidden..e * hidden]);
            // dWih = d_gi^T x over all (window, step) rows of the block
            let mut d_w_ih = vec![0.0f32; h3 * obs_dim];
            let d_gi_t = MatRef {
                data: &g.d_gi,
                rows: h3,
                cols: rows * steps,
                row_stride: 1,
                col_stride: h3,
            };
            matmul(
                &mut d_w_ih,
                d_gi_t,
                MatRef::row_major(&x[a * row_len..e * row_len], rows * steps, obs_dim),
                false,
            );
            let mut d_b_ih = vec![0.0f32; h3];
            add_column_sums(&mut d_b_ih, &g.d_gi);
            gru_kernel::recycle(g.d_gi);
            (d_w_ih, g.d_w_hh, d_b_ih, g.d_b_hh)
        };
        let parts: Vec<_> = if blocks.len() > 1 {
            blocks.par_iter().zip(tapes.par_iter()).map(run).collect()
        } else {
            blocks.iter().zip(tapes.iter()).map(run).collect()
        };
        let cols = obs_dim + hidden;
        let mut d_w = vec![0.0f32; h3 * cols];
        let mut d_b = vec![0.0f32; 2 * h3];
        for (d_w_ih, d_w_hh, d_b_ih, d_b_hh) in parts {
            for j in 0..h3 {
                let row = &mut d_w[j * cols..(j + 1) * cols];
                row[..obs_dim]
                    .iter_mut()
                    .zip(&d_w_ih[j * obs_dim..(j + 1) * obs_dim])
                    .for_each(|(a, v)| *a += v);
                row[obs_dim..]
                    .iter_mut()
                    .zip(&d_w_hh[j * hidden..(j + 1) * hidden])
                    .for_each(|(a, v)| *a += v);
            }
            d_b[..h3].iter_mut().zip(&d_b_ih).for_each(|(a, v)| *a += v);
            d_b[h3..].iter_mut().zip(&d_b_hh).for_each(|(a, v)| *a += v);
        }
        (d_w, d_b)
    }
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
        let d = check_dims(l1, l2, l3)?;
        let (h, tapes) = self.forward_cpu(
            cpu_slice(s1, l1)?,
            cpu_slice(s2, l2)?,
            cpu_slice(s3, l3)?,
            d,
        );
        *self.tapes.lock().map_err(|_| lock_err())? = Some(tapes);
        Ok((CpuStorage::F32(h), Shape::from((d.batch, d.hidden))))
    }

    fn bwd(
        &self,
        x: &Tensor,
        w: &Tensor,
        b: &Tensor,
        _res: &Tensor,
        grad_res: &Tensor,
    ) -> candle_core::Result<(Option<Tensor>, Option<Tensor>, Option<Tensor>)> {
        let (x, w, b) = (x.contiguous()?, w.contiguous()?, b.contiguous()?);
        let d = check_dims(x.layout(), w.layout(), b.layout())?;
        let blocks = blocks_for(d.batch, self.threads);
        let tapes = match self.tapes.lock().map_err(|_| lock_err())?.take() {
            Some(t) if t.len() == blocks.len() => t,
            // backward called twice or without forward: rebuild the tape
            _ => with_slice(&x, |xs| {
                with_slice(&w, |ws| {
                    with_slice(&b, |bs| self.forward_cpu(xs, ws, bs, d).1)
                })
            })???,
        };
        let grad = grad_res.contiguous()?;
        let (d_w, d_b) = with_slice(&grad, |g| {
            with_slice(&x, |xs| {
                with_slice(&w, |ws| self.backward_cpu(xs, ws, g, &tapes, d))
            })
        })???;
        let dev = w.device();
        Ok((
            None, // the windows are data
            Some(Tensor::from_vec(d_w, w.shape(), dev)?),
            Some(Tensor::from_vec(d_b, b.shape(), dev)?),
        ))
    }
}

/// Last hidden state `[B, H]` of a zero-started GRU over windows `x` `[B, T, D]`
/// (PyTorch layout: `w_ih` `[3H, D]`, `w_hh` `[3H, H]`, biases `[3H]`, gates r, z, n).
pub fn fused_gru_last(
    x: &Tensor,
    w_ih: &Tensor,
    w_hh: &Tensor,
    b_ih: &Tensor,
    b_hh: &Tensor,
    threads: usize,
) -> candle_core::Result<Tensor> {
    let w = Tensor::cat(&[w_ih, w_hh], 1)?;
    let b = Tensor::cat(&[b_ih, b_hh], 0)?;
    x.contiguous()?
        .apply_op3(&w, &b, FusedGruWindow::new(threads))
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
        let p: Vec<&Tensor> = params.iter().map(|v| v.as_tensor()).collect();
        let last = fused_gru_last(x, p[0], p[1], p[2], p[3], threads).unwrap();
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
        let z = |shape: &[usize]| Tensor::zeros(shape, candle_core::DType::F32, &dev).unwrap();
        let err = fused_gru_last(
            &z(&[2, 5, 3]),
            &z(&[12, 3]),
            &z(&[12, 5]),
            &z(&[12]),
            &z(&[12]),
            1,
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("do not fit"), "{err}");
    }
}
