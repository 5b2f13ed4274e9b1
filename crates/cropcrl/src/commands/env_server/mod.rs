//! `cropcrl env-server`: the fertilization environment for other languages, as JSON lines on
//! standard input and output. `python/cropcrl_gym.py` speaks this protocol to give Python
//! (Gymnasium, Stable-Baselines3, CleanRL) the native simulator.

use super::simulate::{Actions, BackendKind, TaskArgs};
use crate::env_info::{integer_action, number_action, wrong_action, InfoReply};
use crate::env_options::{EnvOptions, InfoLevel};
use anyhow::{bail, Context, Result};
use clap::Args;
use cropcrl_env::{Action, ActionSpace, Env, LastEpisode, VecEnv};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::io::{BufRead, Write};
use vector::VecSession;

mod vector;

pub use crate::env_options::PROTOCOL;

/// Serve the fertilization environment as JSON lines on standard input and output, for
/// Gymnasium in Python (python/cropcrl_gym.py) or any other language.
///
/// The first line written is the hello: the protocol ("cropcrl-env/1"), the task, the
/// observation (names, units, bounds; an infinite bound is null), the action space and the
/// reward weights. Then every request line gets one response line:
///
///   {"cmd": "reset", "seed": 3}    -> {"obs": [...], "info": {...}}
///   {"cmd": "step", "action": 15}  -> {"obs": [...], "reward": -5.85, "terminated": false,
///                                      "truncated": false, "info": {...}}
///   {"cmd": "spaces"}              -> the hello again
///   {"cmd": "close"}               -> {"closed": true}, and the server exits
///
/// With --num-envs N the server steps N envs together (in parallel) and every field is a list
/// of N, as Gymnasium's vector envs: {"cmd": "step", "actions": [15, 0, ...]} gets "obs",
/// "rewards", "terminated", "truncated", "infos" and "final" (null, or the finished episode's
/// last "obs" and "info" where an env ended: it has already started its next episode, the
/// same-step autoreset). A reset with seed S starts env i on the seed
/// `episode_seed(S, i, 0)` that its info shows.
///
/// A reset without a seed takes the last seed + 1 (0 first). Episodes are those of
/// `cropcrl simulate` with the same options and seed: a season from planting to maturity,
/// the paper's reward (Eq. 2). A request that cannot be served gets {"error": "..."} and
/// changes nothing; the end of the input closes the server. Messages go to standard error.
///
///   cropcrl env-server --weather IUAF8301.WTH --scenario t+2 --history 5
///
///   python3 -c 'import cropcrl_gym; env = cropcrl_gym.CropcrlEnv(scenario="t+2")'
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct EnvServerArgs {
    #[command(flatten)]
    pub task_args: TaskArgs,
    /// With --task: the name of the task to serve (needed when the file has several).
    #[arg(long)]
    pub task_name: Option<String>,
    /// Actions: the paper's Discrete(21) (action k applies 10 k kg N/ha), or continuous
    /// 0..200 kg N/ha.
    #[arg(long, value_enum, default_value_t = Actions::Discrete)]
    pub actions: Actions,
    /// Observation fields, comma-separated: table1 (the paper's ten variables), all, or names
    /// of the daily state (e.g. xlai,vstage,sw).
    #[arg(long, default_value = "table1")]
    pub observation: String,
    /// Divide each observed value by its field's fixed scale (typical values in 0..1).
    #[arg(long)]
    pub normalize: bool,
    /// Stack the last K observations, oldest first (zeros before the episode's first day).
    #[arg(long, default_value_t = 1)]
    pub history: usize,
    /// The info of each response: summary, or full (adds the simulator's whole daily state,
    /// and the season summary once the episode is over).
    #[arg(long, value_enum, default_value_t = InfoLevel::Summary)]
    pub info: InfoLevel,
    /// The crop simulator behind the environment.
    #[arg(long, value_enum, default_value_t = BackendKind::Native)]
    pub backend: BackendKind,
    /// Serve N envs stepped together, with list-valued requests and replies (see above).
    #[arg(long)]
    pub num_envs: Option<usize>,
}

/// One request line.
#[derive(Debug, Deserialize)]
#[serde(tag = "cmd", rename_all = "snake_case", deny_unknown_fields)]
enum Request {
    Reset {
        seed: Option<u64>,
    },
    /// `action` for one env, `actions` (one each) for a vector.
    Step {
        action: Option<Value>,
        actions: Option<Vec<Value>>,
    },
    Spaces,
    Close,
}

impl From<&EnvServerArgs> for EnvOptions {
    fn from(args: &EnvServerArgs) -> Self {
        let t = &args.task_args;
        EnvOptions {
            weather: t.weather.clone(),
            wgen: t.wgen,
            task: t.task_file.clone(),
            task_name: args.task_name.clone(),
            fill_missing: t.fill_missing,
            soil: t.field.soil.clone(),
            profile: t.field.profile.clone(),
            cultivar: t.field.cultivar.clone(),
            genotype_dir: t.field.genotype_dir.clone(),
            start_date: t.start_date,
            plant_date: t.plant_date,
            population: t.population,
            scenario: t.scenario.clone(),
            max_days: t.max_days,
            w1: t.w1,
            w2: t.w2,
            w3: t.w3,
            actions: args.actions,
            observation: args.observation.clone(),
            normalize: args.normalize,
            history: args.history,
            info: args.info,
            backend: args.backend,
        }
    }
}

pub fn run(args: EnvServerArgs) -> Result<()> {
    let built = EnvOptions::from(&args).build()?;
    let mut hello = built.description;
    match args.num_envs {
        None => serve_session(Session::new(built.env, built.info), &hello),
        Some(n) => {
            hello["num_envs"] = json!(n);
            let vector = VecEnv::new(LastEpisode::new(built.env), n)?;
            serve_session(VecSession::new(vector, built.info), &hello)
        }
    }
}

/// What answers the requests: one env ([`Session`]) or a vector of them ([`VecSession`]).
trait Handler {
    /// The response line to one request line, and whether the server closes after it.
    fn handle(&mut self, line: &str, hello: &Value) -> Result<(String, bool)> {
        let request: Request = serde_json::from_str(line).with_context(|| {
            format!("{line:?} is not a request (cmd: reset, step, spaces, close)")
        })?;
        Ok(match request {
            Request::Reset { seed } => (self.reset(seed)?, false),
            Request::Step { action, actions } => (self.step(action, actions)?, false),
            Request::Spaces => (hello.to_string(), false),
            Request::Close => (json!({ "closed": true }).to_string(), true),
        })
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<String>;
    fn step(&mut self, action: Option<Value>, actions: Option<Vec<Value>>) -> Result<String>;
}

fn serve_session(mut session: impl Handler, hello: &Value) -> Result<()> {
    let mut out = std::io::stdout().lock();
    send(&mut out, &hello.to_string())?;
    for (i, line) in std::io::stdin().lock().lines().enumerate() {
        let line = line.context("reading a request from standard input")?;
        if line.trim().is_empty() {
            continue;
        }
        let (response, close) = match session.handle(&line, hello) {
            Ok(reply) => reply,
            Err(e) => {
                let error = json!({ "error": format!("request {}: {e:#}", i + 1) });
                (error.to_string(), false)
            }
        };
        send(&mut out, &response)?;
        if close {
            break;
        }
    }
    Ok(())
}

fn send(out: &mut impl Write, line: &str) -> Result<()> {
    out.write_all(line.as_bytes())?;
    out.write_all(b"\n")?;
    out.flush().context("writing a response to standard output")
}

/// One env between requests.
struct Session<E: Env> {
    env: E,
    next_seed: u64,
    info: InfoLevel,
}

impl<E: Env> Session<E> {
    fn new(env: E, info: InfoLevel) -> Self {
        Session {
            env,
            next_seed: 0,
            info,
        }
    }
}

impl<E: Env> Handler for Session<E> {
    fn reset(&mut self, seed: Option<u64>) -> Result<String> {
        let seed = seed.unwrap_or(self.next_seed);
        let (obs, info) = self.env.reset(seed)?;
        self.next_seed = seed.wrapping_add(1);
        let reply = ResetReply {
            obs: &obs,
            info: info_reply(&info, self.info),
        };
        Ok(serde_json::to_string(&reply)?)
    }

    fn step(&mut self, action: Option<Value>, actions: Option<Vec<Value>>) -> Result<String> {
        let Some(action) = action.filter(|_| actions.is_none()) else {
            bail!("give \"action\" (\"actions\" is for --num-envs)");
        };
        let action = parse_action(self.env.action_space(), &action)?;
        let step = self.env.step(action)?;
        let reply = StepReply {
            obs: &step.obs,
            reward: step.reward,
            terminated: step.terminated,
            truncated: step.truncated,
            info: info_reply(&step.info, self.info),
        };
        Ok(serde_json::to_string(&reply)?)
    }
}

/// The reply's info of `info`: the summary, and with `--info full` the daily state and the
/// season summary.
fn info_reply(info: &cropcrl_env::Info, level: InfoLevel) -> InfoReply<'_> {
    InfoReply::new(info, level)
}

// Replies are written from these types, not `serde_json::Value`: the observation stays f32
// (shortest f32 digits, as NumPy float32 reads them back exactly) and no tree is built.

#[derive(Serialize)]
struct ResetReply<'a> {
    obs: &'a [f32],
    info: InfoReply<'a>,
}

#[derive(Serialize)]
struct StepReply<'a> {
    obs: &'a [f32],
    reward: f64,
    terminated: bool,
    truncated: bool,
    info: InfoReply<'a>,
}

/// A JSON action in `space`: an index (discrete) or kg N/ha (continuous); a one-element list
/// (a NumPy array's `tolist()`) is taken as its element.
fn parse_action(space: &ActionSpace, value: &Value) -> Result<Action> {
    let value = match value.as_array().map(Vec::as_slice) {
        Some([one]) => one,
        _ => value,
    };
    if let Some(k) = value.as_i64() {
        return integer_action(space, k);
    }
    match (space, value.as_f64()) {
        (ActionSpace::Continuous { .. }, Some(kg)) => number_action(space, kg),
        _ => Err(wrong_action(space, &value.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: EnvServerArgs,
    }

    fn options_of(argv: &[&str]) -> EnvOptions {
        let cli =
            Cli::try_parse_from(std::iter::once("env-server").chain(argv.iter().copied())).unwrap();
        EnvOptions::from(&cli.args)
    }

    #[test]
    fn the_typed_options_default_to_the_command_lines_defaults() {
        let options = EnvOptions::default();
        assert_eq!(options, options_of(&[]));
        assert_eq!((options.history, options.actions), (1, Actions::Discrete));
        assert_eq!((options.w1, options.w2, options.w3), (0.07087, 0.39, 1.95));
        assert_eq!(options.observation, "table1");
    }

    #[test]
    fn every_command_line_option_reaches_the_typed_options() {
        let options = options_of(&[
            "--weather",
            "W.WTH",
            "--fill-missing",
            "--soil",
            "S.SOL",
            "--profile",
            "P",
            "--cultivar",
            "C",
            "--genotype-dir",
            "G",
            "--start-date",
            "1999-04-20",
            "--plant-date",
            "1999-05-20",
            "--population",
            "8",
            "--scenario",
            "t+2",
            "--max-days",
            "200",
            "--w1",
            "1",
            "--w2",
            "2",
            "--w3",
            "3",
            "--actions",
            "continuous",
            "--observation",
            "xlai",
            "--normalize",
            "--history",
            "5",
            "--info",
            "full",
            "--backend",
            "dssat",
        ]);
        let json = EnvOptions::from_json(
            r#"{"weather": "W.WTH", "fill_missing": true, "soil": "S.SOL", "profile": "P",
                "cultivar": "C", "genotype_dir": "G", "start_date": "1999-04-20",
                "plant_date": "1999-05-20", "population": 8, "scenario": "t+2",
                "max_days": 200, "w1": 1, "w2": 2, "w3": 3, "actions": "continuous",
                "observation": "xlai", "normalize": true, "history": 5, "info": "full",
                "backend": "dssat"}"#,
        )
        .unwrap();
        assert_eq!(options, json);
        let tasks = options_of(&["--task", "T.toml", "--task-name", "a"]);
        assert_eq!(tasks.task, Some("T.toml".into()));
        assert_eq!(tasks.task_name.as_deref(), Some("a"));
    }
}
