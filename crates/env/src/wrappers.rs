//! Wrappers, as in Gymnasium: each is an [`Env`] around an inner `Env`, so they compose,
//! e.g. `History::new(Normalize::new(env), 5)` (normalised values, stacked).

use crate::action::{Action, ActionSpace};
use crate::env::{Env, Info, InfoSummary, StepCore};
use crate::error::EnvError;
use crate::observation::{FieldSpec, ObservationSpace};

/// Divides every observed value by its field's fixed, documented scale (see
/// [`observation`](crate::observation)), so typical values fall in 0..1.
#[derive(Clone)]
pub struct Normalize<E: Env> {
    inner: E,
    space: ObservationSpace,
    inv_scale: Vec<f32>,
}

impl<E: Env> Normalize<E> {
    pub fn new(inner: E) -> Self {
        let mut space = inner.observation_space().clone();
        let mut inv_scale = Vec::with_capacity(space.dim());
        for f in &mut space.fields {
            let s = f.norm_scale;
            inv_scale.push(1.0 / s);
            f.low /= s;
            f.high /= s;
            f.scale *= s;
        }
        Normalize {
            inner,
            space,
            inv_scale,
        }
    }

    pub fn inner(&self) -> &E {
        &self.inner
    }

    fn scale(&self, obs: &mut [f32]) {
        for (o, k) in obs.iter_mut().zip(&self.inv_scale) {
            *o *= k;
        }
    }
}

impl<E: Env> Env for Normalize<E> {
    fn observation_space(&self) -> &ObservationSpace {
        &self.space
    }
    fn action_space(&self) -> &ActionSpace {
        self.inner.action_space()
    }
    fn reset_into(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), EnvError> {
        self.inner.reset_into(seed, obs)?;
        self.scale(obs);
        Ok(())
    }
    fn step_into(&mut self, action: Action, obs: &mut [f32]) -> Result<StepCore, EnvError> {
        let core = self.inner.step_into(action, obs)?;
        self.scale(obs);
        Ok(core)
    }
    fn info(&self) -> Result<Info, EnvError> {
        self.inner.info()
    }
    fn summary(&self) -> Result<InfoSummary, EnvError> {
        self.inner.summary()
    }
}

/// Number of stacked observations by default (the paper's sequence of five time steps).
pub const DEFAULT_HISTORY: usize = 5;

/// Stacks the last `k` observations, oldest first, as the input sequence of a recurrent
/// policy: shape `[k, d]` flattened. At the start of an episode the missing earlier frames
/// are zeros. Field names of frame `t-j` get the suffix `@t-j`; the current frame keeps the
/// plain names (so `index_of("vstage")` finds the current value).
#[derive(Clone)]
pub struct History<E: Env> {
    inner: E,
    k: usize,
    space: ObservationSpace,
    frames: Vec<f32>,
}

impl<E: Env> History<E> {
    pub fn new(inner: E, k: usize) -> Result<Self, EnvError> {
        if k == 0 {
            return Err(EnvError::Config {
                name: "history".into(),
                message: "k must be at least 1".into(),
            });
        }
        let base = inner.observation_space();
        let mut fields = Vec::with_capacity(base.dim() * k);
        for j in (0..k).rev() {
            for f in &base.fields {
                let name = if j == 0 {
                    f.name.clone()
                } else {
                    format!("{}@t-{j}", f.name)
                };
                fields.push(FieldSpec {
                    name,
                    // zero padding must lie inside the declared bounds
                    low: f.low.min(0.0),
                    high: f.high.max(0.0),
                    ..f.clone()
                });
            }
        }
        let dim = base.dim();
        Ok(History {
            inner,
            k,
            space: ObservationSpace { fields },
            frames: vec![0.0; dim * k],
        })
    }

    /// Frames stacked.
    pub fn k(&self) -> usize {
        self.k
    }

    pub fn inner(&self) -> &E {
        &self.inner
    }

    fn check(&self, obs: &[f32]) -> Result<(), EnvError> {
        if obs.len() != self.frames.len() {
            return Err(EnvError::ObsBuffer {
                got: obs.len(),
                want: self.frames.len(),
            });
        }
        Ok(())
    }
}

impl<E: Env> Env for History<E> {
    fn observation_space(&self) -> &ObservationSpace {
        &self.space
    }
    fn action_space(&self) -> &ActionSpace {
        self.inner.action_space()
    }
    fn reset_into(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), EnvError> {
        self.check(obs)?;
        let d = self.frames.len() / self.k;
        let last = self.frames.len() - d;
        self.frames.fill(0.0);
        self.inner.reset_into(seed, &mut self.frames[last..])?;
        obs.copy_from_slice(&self.frames);
        Ok(())
    }
    fn step_into(&mut self, action: Action, obs: &mut [f32]) -> Result<StepCore, EnvError> {
        self.check(obs)?;
        let d = self.frames.len() / self.k;
        let last = self.frames.len() - d;
        // Step into the caller's tail first, so a failed step leaves the history unchanged.
        let core = self.inner.step_into(action, &mut obs[last..])?;
        self.frames.copy_within(d.., 0);
        self.frames[last..].copy_from_slice(&obs[last..]);
        obs.copy_from_slice(&self.frames);
        Ok(core)
    }
    fn info(&self) -> Result<Info, EnvError> {
        self.inner.info()
    }
    fn summary(&self) -> Result<InfoSummary, EnvError> {
        self.inner.summary()
    }
}

/// Keeps the info of the episode that ended last. A vector env starts the next episode in the
/// same step, so this is where the finished season (yield, N, leaching, status) stays
/// readable: [`LastEpisode::last`] after a step that ended one.
#[derive(Clone)]
pub struct LastEpisode<E: Env> {
    inner: E,
    last: Option<Info>,
}

impl<E: Env> LastEpisode<E> {
    pub fn new(inner: E) -> Self {
        LastEpisode { inner, last: None }
    }

    /// The final info of the last episode that ended (`None` before the first).
    pub fn last(&self) -> Option<&Info> {
        self.last.as_ref()
    }

    pub fn inner(&self) -> &E {
        &self.inner
    }
}

impl<E: Env> Env for LastEpisode<E> {
    fn observation_space(&self) -> &ObservationSpace {
        self.inner.observation_space()
    }
    fn action_space(&self) -> &ActionSpace {
        self.inner.action_space()
    }
    fn reset_into(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), EnvError> {
        self.inner.reset_into(seed, obs)
    }
    fn step_into(&mut self, action: Action, obs: &mut [f32]) -> Result<StepCore, EnvError> {
        let core = self.inner.step_into(action, obs)?;
        if core.done() {
            // once per episode, outside the daily path
            self.last = Some(self.inner.info()?);
        }
        Ok(core)
    }
    fn info(&self) -> Result<Info, EnvError> {
        self.inner.info()
    }
    fn summary(&self) -> Result<InfoSummary, EnvError> {
        self.inner.summary()
    }
}
