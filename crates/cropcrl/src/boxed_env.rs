//! An env whose concrete type (backend, wrappers) is chosen at run time from options, and that
//! still clones, as [`VecEnv`](cropcrl_env::VecEnv) needs: the env-server and the Python
//! package hold this one type whatever the options.

use cropcrl_env::{
    Action, ActionSpace, Env, EnvError, Info, InfoSummary, ObservationSpace, StepCore,
};

/// An env that clones into a box of its own kind (and can be read from several threads, as
/// a vector env's infos are).
trait CloneEnv: Env + Sync {
    fn clone_box(&self) -> Box<dyn CloneEnv>;
}

impl<E: Env + Clone + Sync + 'static> CloneEnv for E {
    fn clone_box(&self) -> Box<dyn CloneEnv> {
        Box::new(self.clone())
    }
}

/// Any clonable env, behind one pointer.
pub struct BoxedEnv(Box<dyn CloneEnv>);

impl BoxedEnv {
    pub fn new(env: impl Env + Clone + Sync + 'static) -> Self {
        BoxedEnv(Box::new(env))
    }
}

impl Clone for BoxedEnv {
    fn clone(&self) -> Self {
        BoxedEnv(self.0.clone_box())
    }
}

impl Env for BoxedEnv {
    fn observation_space(&self) -> &ObservationSpace {
        self.0.observation_space()
    }
    fn action_space(&self) -> &ActionSpace {
        self.0.action_space()
    }
    fn reset_into(&mut self, seed: u64, obs: &mut [f32]) -> Result<(), EnvError> {
        self.0.reset_into(seed, obs)
    }
    fn step_into(&mut self, action: Action, obs: &mut [f32]) -> Result<StepCore, EnvError> {
        self.0.step_into(action, obs)
    }
    fn info(&self) -> Result<Info, EnvError> {
        self.0.info()
    }
    fn summary(&self) -> Result<InfoSummary, EnvError> {
        self.0.summary()
    }
}
