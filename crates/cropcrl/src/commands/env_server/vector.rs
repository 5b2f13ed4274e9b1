//! `cropcrl env-server --num-envs N`: N envs stepped together by a [`VecEnv`], every request
//! and reply field a list of N, with same-step autoreset.

use super::{info_reply, parse_action, Handler, InfoLevel, InfoReply};
use anyhow::{bail, Context, Result};
use cropcrl_env::{Env, Info, LastEpisode, VecEnv};
use serde::Serialize;
use serde_json::Value;

/// N envs between requests.
pub(super) struct VecSession<E: Env + Clone> {
    vector: VecEnv<LastEpisode<E>>,
    next_seed: u64,
    info: InfoLevel,
}

impl<E: Env + Clone> VecSession<E> {
    pub(super) fn new(vector: VecEnv<LastEpisode<E>>, info: InfoLevel) -> Self {
        VecSession {
            vector,
            next_seed: 0,
            info,
        }
    }

    fn infos(&self) -> Result<Vec<Info>> {
        (0..self.vector.num_envs())
            .map(|i| Ok(self.vector.env(i).info()?))
            .collect()
    }

    fn rows<'a>(&self, flat: &'a [f32]) -> Vec<&'a [f32]> {
        flat.chunks(self.vector.obs_dim()).collect()
    }
}

impl<E: Env + Clone> Handler for VecSession<E> {
    fn reset(&mut self, seed: Option<u64>) -> Result<String> {
        let seed = seed.unwrap_or(self.next_seed);
        let obs = self.vector.reset(seed)?.to_vec();
        self.next_seed = seed.wrapping_add(1);
        let infos = self.infos()?;
        let reply = VecResetReply {
            obs: self.rows(&obs),
            infos: infos.iter().map(|i| info_reply(i, self.info)).collect(),
        };
        Ok(serde_json::to_string(&reply)?)
    }

    fn step(&mut self, action: Option<Value>, actions: Option<Vec<Value>>) -> Result<String> {
        let n = self.vector.num_envs();
        let Some(actions) = actions.filter(|_| action.is_none()) else {
            bail!("give \"actions\" (not \"action\"), one for each of the {n} envs");
        };
        if actions.len() != n {
            bail!("{} actions for {n} envs", actions.len());
        }
        let space = *self.vector.action_space();
        let parsed = actions
            .iter()
            .enumerate()
            .map(|(i, a)| parse_action(&space, a).with_context(|| format!("env {i}")))
            .collect::<Result<Vec<_>>>()?;
        // (copied out: the envs' infos are read after the step's borrow of the vector)
        let step = self.vector.step(&parsed)?;
        let (rewards, terminated, truncated) = (
            step.rewards.to_vec(),
            step.terminated.to_vec(),
            step.truncated.to_vec(),
        );
        let (obs, final_obs) = (step.obs.to_vec(), step.final_obs.to_vec());
        let infos = self.infos()?;
        let final_rows = self.rows(&final_obs);
        let finals = (0..n)
            .map(|i| {
                let ended = terminated[i] || truncated[i];
                let last = self.vector.env(i).last().filter(|_| ended)?;
                Some(FinalReply {
                    obs: final_rows[i],
                    info: info_reply(last, self.info),
                })
            })
            .collect();
        let reply = VecStepReply {
            obs: self.rows(&obs),
            rewards: &rewards,
            terminated: &terminated,
            truncated: &truncated,
            infos: infos.iter().map(|i| info_reply(i, self.info)).collect(),
            r#final: finals,
        };
        Ok(serde_json::to_string(&reply)?)
    }
}

// Vector replies, written from types as the single env's.

#[derive(Serialize)]
struct VecResetReply<'a> {
    obs: Vec<&'a [f32]>,
    infos: Vec<InfoReply<'a>>,
}

#[derive(Serialize)]
struct VecStepReply<'a> {
    obs: Vec<&'a [f32]>,
    rewards: &'a [f64],
    terminated: &'a [bool],
    truncated: &'a [bool],
    infos: Vec<InfoReply<'a>>,
    r#final: Vec<Option<FinalReply<'a>>>,
}

/// The last observation and info of an episode that ended in a vector step.
#[derive(Serialize)]
struct FinalReply<'a> {
    obs: &'a [f32],
    info: InfoReply<'a>,
}
