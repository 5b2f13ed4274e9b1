//! Fused GRU over a window of observations, on plain `f32` slices.
//!
//! PyTorch / candle gate order and equations (Cho et al. 2014, as in `torch.nn.GRU`):
//!   r = σ(Wir x + bir + Whr h + bhr)
//!   z = σ(Wiz x + biz + Whz h + bhz)
//!   n = tanh(Win x + bin + r ⊙ (Whn h + bhn))
//!   h' = (1 - z) ⊙ n + z ⊙ h
//! The input projection `gi = x Wih^T + bih` of all steps is one GEMM done by the caller; here
//! each step does one GEMM `h Whh^T` for all three gates, then one fused element-wise pass.
//! The window always starts from h = 0, so step 0 needs no GEMM. Backward is BPTT over the
//! window with one final GEMM for the `Whh` gradient of all steps.

use crate::fast_math::{dispatch_simd, sigmoid, tanh};
use crate::linalg::{matmul, MatRef};

/// Sizes of one fused GRU call: `batch` windows of `steps` steps, `hidden` units.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct GruShape {
    pub batch: usize,
    pub steps: usize,
    pub hidden: usize,
}

/// Recycled large buffers, shared by all threads (tapes are made on worker threads and
/// dropped on the caller's): their stale contents are always overwritten before use, which
/// saves zeroing and fresh page faults on every update.
static POOL: std::sync::Mutex<Vec<Vec<f32>>> = std::sync::Mutex::new(Vec::new());

/// A buffer of `len` values with unspecified (stale but initialised) contents; the caller
/// must write every element before reading it.
pub(crate) fn take_buffer(len: usize) -> Vec<f32> {
    let reused = POOL.lock().ok().and_then(|mut pool| {
        // the smallest buffer that is large enough, else the largest
        let fit = (0..pool.len())
            .filter(|&i| pool[i].capacity() >= len)
            .min_by_key(|&i| pool[i].capacity())
            .or_else(|| (0..pool.len()).max_by_key(|&i| pool[i].capacity()));
        fit.map(|i| pool.swap_remove(i))
    });
    let mut v = reused.unwrap_or_default();
    if v.len() < len {
        v.resize(len, 0.0);
    } else {
        v.truncate(len);
    }
    v
}

/// Gives a buffer back for reuse (at most 64 are kept).
pub(crate) fn recycle(v: Vec<f32>) {
    if v.capacity() >= 4096 {
        if let Ok(mut pool) = POOL.lock() {
            if pool.len() < 64 {
                pool.push(v);
            }
        }
    }
}

/// Activations of one forward kept for BPTT; each step-major `[steps, batch, hidden]`, so a
/// step's rows form one contiguous block (and the states of steps 1.. feed one GEMM).
#[derive(Clone, Debug, Default)]
pub(crate) struct GruTape {
    pub r: Vec<f32>,
    pub z: Vec<f32>,
    pub n: Vec<f32>,
    /// `Whn h + bhn`, the recurrent part of the candidate before the reset gate.
    pub ghn: Vec<f32>,
    /// The state entering each step (zeros at step 0).
    pub h_prev: Vec<f32>,
}

impl GruTape {
    /// Buffers for `len` values each; [`forward`] writes every element.
    fn sized(len: usize) -> Self {
        GruTape {
            r: take_buffer(len),
            z: take_buffer(len),
            n: take_buffer(len),
            ghn: take_buffer(len),
            h_prev: take_buffer(len),
        }
    }
}

impl Drop for GruTape {
    fn drop(&mut self) {
        for v in [
            &mut self.r,
            &mut self.z,
            &mut self.n,
            &mut self.ghn,
            &mut self.h_prev,
        ] {
            recycle(std::mem::take(v));
        }
    }
}

/// Gradients of one backward: `d_gi` `[batch, steps, 3H]`, `d_w_hh` `[3H, H]`, `d_b_hh` `[3H]`.
pub(crate) struct GruGrads {
    pub d_gi: Vec<f32>,
    pub d_w_hh: Vec<f32>,
    pub d_b_hh: Vec<f32>,
}

/// Gates of one row: writes r, z, n, ghn (`Whn h + bhn`) and the new state. Written as
/// zipped slice iterators (no bounds checks) so that every loop vectorises.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn gate_row(
    gi: &[f32],
    gh: &[f32],
    b_hh: &[f32],
    hp: &[f32],
    ho: &mut [f32],
    r_out: &mut [f32],
    z_out: &mut [f32],
    n_out: &mut [f32],
    ghn_out: &mut [f32],
) {
    let h = ho.len();
    let (gi_r, gi_zn) = gi[..3 * h].split_at(h);
    let (gi_z, gi_n) = gi_zn.split_at(h);
    let (gh_r, gh_zn) = gh[..3 * h].split_at(h);
    let (gh_z, gh_n) = gh_zn.split_at(h);
    let (b_r, b_zn) = b_hh[..3 * h].split_at(h);
    let (b_z, b_n) = b_zn.split_at(h);
    for (((r, a), g), b) in r_out[..h].iter_mut().zip(gi_r).zip(gh_r).zip(b_r) {
        *r = sigmoid(a + g + b);
    }
    for (((z, a), g), b) in z_out[..h].iter_mut().zip(gi_z).zip(gh_z).zip(b_z) {
        *z = sigmoid(a + g + b);
    }
    for ((c, g), b) in ghn_out[..h].iter_mut().zip(gh_n).zip(b_n) {
        *c = g + b;
    }
    for (((n, a), r), c) in n_out[..h]
        .iter_mut()
        .zip(gi_n)
        .zip(&r_out[..h])
        .zip(&ghn_out[..h])
    {
        *n = tanh(a + r * c);
    }
    for (((o, n), z), p) in ho
        .iter_mut()
        .zip(&n_out[..h])
        .zip(&z_out[..h])
        .zip(&hp[..h])
    {
        *o = n + z * (p - n);
    }
}

dispatch_simd! {
    /// One step's gates for all rows, without keeping a tape.
    fn gates_forward(
        hidden: usize, gi_step: &[f32], gi_stride: usize, gh: &[f32], b_hh: &[f32],
        h_prev: &[f32], h_out: &mut [f32]
    ) {
        let h3 = 3 * hidden;
        let mut scratch = vec![0.0f32; 4 * hidden];
        let (r, rest) = scratch.split_at_mut(hidden);
        let (z, rest) = rest.split_at_mut(hidden);
        let (n, ghn) = rest.split_at_mut(hidden);
        for (b, ho) in h_out.chunks_exact_mut(hidden).enumerate() {
            gate_row(
                &gi_step[b * gi_stride..b * gi_stride + h3],
                &gh[b * h3..(b + 1) * h3],
                b_hh,
                &h_prev[b * hidden..(b + 1) * hidden],
                ho,
                r,
                z,
                n,
                ghn,
            );
        }
    }
}

dispatch_simd! {
    /// One step's gates for all rows, writing r, z, n, ghn of this step into the tape rows
    /// (`tape_*` start at this step's row of window 0, rows `tape_stride` apart).
    fn gates_forward_taped(
        hidden: usize, gi_step: &[f32], gi_stride: usize, gh: &[f32], b_hh: &[f32],
        h_prev: &[f32], h_out: &mut [f32], tape_stride: usize,
        r_t: &mut [f32], z_t: &mut [f32], n_t: &mut [f32], ghn_t: &mut [f32]
    ) {
        let h3 = 3 * hidden;
        for (b, ho) in h_out.chunks_exact_mut(hidden).enumerate() {
            let o = b * tape_stride;
            gate_row(
                &gi_step[b * gi_stride..b * gi_stride + h3],
                &gh[b * h3..(b + 1) * h3],
                b_hh,
                &h_prev[b * hidden..(b + 1) * hidden],
                ho,
                &mut r_t[o..o + hidden],
                &mut z_t[o..o + hidden],
                &mut n_t[o..o + hidden],
                &mut ghn_t[o..o + hidden],
            );
        }
    }
}

dispatch_simd! {
    /// Backward through one step's gates for all rows. `dh` is the gradient w.r.t. this step's
    /// output; writes the gate pre-activation gradients (`d_gi`, `d_gh` rows of this step) and
    /// the direct part `z ⊙ dh` of the gradient w.r.t. the previous state into `dh_prev`.
    fn gates_backward(
        hidden: usize, tape_stride: usize, grad_stride: usize, gh_stride: usize,
        r_t: &[f32], z_t: &[f32], n_t: &[f32], ghn_t: &[f32], hp_t: &[f32], dh: &[f32],
        d_gi_t: &mut [f32], d_gh_t: &mut [f32], dh_prev: &mut [f32]
    ) {
        let rows = dh.len() / hidden;
        for b in 0..rows {
            let o = b * tape_stride;
            let g = b * grad_stride;
            let gg = b * gh_stride;
            let r = &r_t[o..o + hidden];
            let z = &z_t[o..o + hidden];
            let n = &n_t[o..o + hidden];
            let ghn = &ghn_t[o..o + hidden];
            let hp = &hp_t[o..o + hidden];
            let dhb = &dh[b * hidden..(b + 1) * hidden];
            let dhp = &mut dh_prev[b * hidden..(b + 1) * hidden];
            let (dgi_r, rest) = d_gi_t[g..g + 3 * hidden].split_at_mut(hidden);
            let (dgi_z, dgi_n) = rest.split_at_mut(hidden);
            let (dgh_r, rest) = d_gh_t[gg..gg + 3 * hidden].split_at_mut(hidden);
            let (dgh_z, dgh_n) = rest.split_at_mut(hidden);
            for j in 0..hidden {
                let d = dhb[j];
                let dn = d * (1.0 - z[j]);
                let dz = d * (hp[j] - n[j]);
                let dan = dn * (1.0 - n[j] * n[j]);
                let dr = dan * ghn[j];
                let dar = dr * r[j] * (1.0 - r[j]);
                let daz = dz * z[j] * (1.0 - z[j]);
                dgi_r[j] = dar;
                dgi_z[j] = daz;
                dgi_n[j] = dan;
                dgh_r[j] = dar;
                dgh_z[j] = daz;
                dgh_n[j] = dan * r[j];
                dhp[j] = d * z[j];
            }
        }
    }
}

/// Forward of `shape.batch` windows: `gi` `[B, T, 3H]` (input projections incl. `bih`),
/// `w_hh` `[3H, H]`, `b_hh` `[3H]`; writes the final state `[B, H]` into `h_out`.
/// With `tape`, keeps what the backward needs.
pub(crate) fn forward(
    shape: GruShape,
    gi: &[f32],
    w_hh: &[f32],
    b_hh: &[f32],
    h_out: &mut [f32],
    tape: Option<&mut GruTape>,
) {
    let GruShape {
        batch,
        steps,
        hidden,
    } = shape;
    let h3 = 3 * hidden;
    assert_eq!(gi.len(), batch * steps * h3, "gi size");
    assert_eq!(w_hh.len(), h3 * hidden, "w_hh size");
    assert_eq!(b_hh.len(), h3, "b_hh size");
    assert_eq!(h_out.len(), batch * hidden, "h_out size");
    let block = batch * hidden;
    let mut gh = vec![0.0f32; batch * h3];
    let w_hh_t = MatRef::transposed(w_hh, h3, hidden);
    match tape {
        None => {
            let mut h_prev = vec![0.0f32; block];
            let mut h_next = vec![0.0f32; block];
            for t in 0..steps {
                if t > 0 {
                    matmul(
                        &mut gh,
                        MatRef::row_major(&h_prev, batch, hidden),
                        w_hh_t,
                        false,
                    );
                }
                let out: &mut [f32] = if t + 1 == steps {
                    &mut *h_out
                } else {
                    &mut h_next
                };
                gates_forward(hidden, &gi[t * h3..], steps * h3, &gh, b_hh, &h_prev, out);
                if t + 1 < steps {
                    std::mem::swap(&mut h_prev, &mut h_next);
                }
            }
        }
        Some(tp) => {
            *tp = GruTape::sized(steps * block);
            tp.h_prev[..block].fill(0.0);
            for t in 0..steps {
                // the state entering step t is block t of the tape; step t writes block t + 1
                let (done, rest) = tp.h_prev.split_at_mut((t + 1) * block);
                let h_prev = &done[t * block..];
                if t > 0 {
                    matmul(
                        &mut gh,
                        MatRef::row_major(h_prev, batch, hidden),
                        w_hh_t,
                        false,
                    );
                }
                let out: &mut [f32] = if t + 1 == steps {
                    &mut *h_out
                } else {
                    &mut rest[..block]
                };
                let blk = t * block..(t + 1) * block;
                gates_forward_taped(
                    hidden,
                    &gi[t * h3..],
                    steps * h3,
                    &gh,
                    b_hh,
                    h_prev,
                    out,
                    hidden,
                    &mut tp.r[blk.clone()],
                    &mut tp.z[blk.clone()],
                    &mut tp.n[blk.clone()],
                    &mut tp.ghn[blk],
                );
            }
        }
    }
}

/// BPTT through one taped forward: `d_h` is the gradient w.r.t. the final state `[B, H]`.
pub(crate) fn backward(shape: GruShape, w_hh: &[f32], tape: &GruTape, d_h: &[f32]) -> GruGrads {
    let GruShape {
        batch,
        steps,
        hidden,
    } = shape;
    let h3 = 3 * hidden;
    let block = batch * hidden;
    assert_eq!(d_h.len(), block, "d_h size");
    assert_eq!(tape.r.len(), steps * block, "tape size");
    // d_gi is window-major [B, T, 3H] (it pairs with x); d_gh is step-major [T, B, 3H]
    // (it pairs with the tape). Every row of both, and all of dh_prev, is written before use.
    let mut d_gi = take_buffer(batch * steps * h3);
    let mut d_gh = take_buffer(batch * steps * h3);
    let mut dh = d_h.to_vec();
    let mut dh_prev = take_buffer(block);
    let w_hh_m = MatRef::row_major(w_hh, h3, hidden);
    for t in (0..steps).rev() {
        let blk = t * block;
        let gblk = t * batch * h3;
        gates_backward(
            hidden,
            hidden,
            steps * h3,
            h3,
            &tape.r[blk..],
            &tape.z[blk..],
            &tape.n[blk..],
            &tape.ghn[blk..],
            &tape.h_prev[blk..],
            &dh,
            &mut d_gi[t * h3..],
            &mut d_gh[gblk..],
            &mut dh_prev,
        );
        if t == 0 {
            break;
        }
        matmul(
            &mut dh_prev,
            MatRef::row_major(&d_gh[gblk..gblk + batch * h3], batch, h3),
            w_hh_m,
            true,
        );
        std::mem::swap(&mut dh, &mut dh_prev);
    }
    // dWhh = Σ over rows of steps 1.. of d_gh[row]^T h_prev[row] (step 0 enters with h = 0)
    let mut d_w_hh = vec![0.0f32; h3 * hidden];
    let rows = batch * (steps - 1);
    let d_gh_t = MatRef {
        data: &d_gh[batch * h3..],
        rows: h3,
        cols: rows,
        row_stride: 1,
        col_stride: h3,
    };
    matmul(
        &mut d_w_hh,
        d_gh_t,
        MatRef::row_major(&tape.h_prev[block..], rows, hidden),
        false,
    );
    let mut d_b_hh = vec![0.0f32; h3];
    for row in d_gh.chunks_exact(h3) {
        for (acc, v) in d_b_hh.iter_mut().zip(row) {
            *acc += v;
        }
    }
    recycle(d_gh);
    recycle(dh_prev);
    GruGrads {
        d_gi,
        d_w_hh,
        d_b_hh,
    }
}

/// Splits `batch` rows into at most `parts` contiguous blocks of near-equal size.
pub(crate) fn row_blocks(batch: usize, parts: usize) -> Vec<(usize, usize)> {
    let parts = parts.clamp(1, batch.max(1));
    let base = batch / parts;
    let extra = batch % parts;
    let mut start = 0;
    (0..parts)
        .map(|i| {
            let len = base + usize::from(i < extra);
            let block = (start, start + len);
            start += len;
            block
        })
        .filter(|(a, b)| b > a)
        .collect()
}
