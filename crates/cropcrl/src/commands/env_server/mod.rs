//! `cropcrl env-server`: the fertilization environment for other languages, as JSON lines on
//! standard input and output. `python/cropcrl_gym.py` speaks this protocol to give Python
//! (Gymnasium, Stable-Baselines3, CleanRL) the native simulator.

use super::simulate::{build_tasks, env_config, BackendKind, SpaceKind, TaskArgs};
use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use cropcrl_crop::{DailyState, SeasonResult};
use cropcrl_env::dssat::DssatBackend;
use cropcrl_env::{
    Action, ActionSpace, Backend, CropEnv, Env, EnvConfig, History, Info, LastEpisode,
    NativeBackend, Normalize, Task, VecEnv,
};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::io::{BufRead, Write};
use std::sync::Arc;
use vector::VecSession;

mod vector;

/// The protocol name and version of the hello line; a client checks it.
pub const PROTOCOL: &str = "cropcrl-env/1";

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

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum InfoLevel {
    Summary,
    Full,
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

pub fn run(args: EnvServerArgs) -> Result<()> {
    if args.history == 0 {
        bail!("--history must be at least 1");
    }
    let task = served_task(&args)?;
    let space = args.task_args.action.space(SpaceKind::Discrete)?;
    let config = EnvConfig {
        observation: args
            .observation
            .split(',')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect(),
        ..env_config(&args.task_args, space)
    };
    match args.backend {
        BackendKind::Native => serve_on(NativeBackend, task, &config, &args),
        BackendKind::Dssat => serve_on(DssatBackend::locate()?, task, &config, &args),
    }
}

/// The one task of the options (`--task-name` picks one of a task file's).
fn served_task(args: &EnvServerArgs) -> Result<Arc<Task>> {
    let mut tasks = build_tasks(&args.task_args)?;
    let names = || {
        tasks
            .iter()
            .map(|t| t.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    match &args.task_name {
        Some(name) => match tasks.iter().position(|t| &t.name == name) {
            Some(i) => Ok(tasks.swap_remove(i)),
            None => bail!("--task-name {name:?}: the tasks are {}", names()),
        },
        None if tasks.len() == 1 => Ok(tasks.remove(0)),
        None => bail!(
            "the task file has {} tasks ({}); choose one with --task-name",
            tasks.len(),
            names()
        ),
    }
}

fn serve_on<B: Backend + 'static>(
    backend: B,
    task: Arc<Task>,
    config: &EnvConfig,
    args: &EnvServerArgs,
) -> Result<()> {
    let env = CropEnv::new(task.clone(), backend, config)?;
    if args.normalize {
        serve(Normalize::new(env), &task, config, args)
    } else {
        serve(env, &task, config, args)
    }
}

fn serve<E: Env + Clone>(
    env: E,
    task: &Task,
    config: &EnvConfig,
    args: &EnvServerArgs,
) -> Result<()> {
    let env = History::new(env, args.history)?;
    let mut hello = hello(&env, task, config, args.history);
    match args.num_envs {
        None => serve_session(Session::new(env, args.info), &hello),
        Some(n) => {
            hello["num_envs"] = json!(n);
            let vector = VecEnv::new(LastEpisode::new(env), n)?;
            serve_session(VecSession::new(vector, args.info), &hello)
        }
    }
}

/// What answers the requests: one env ([`Session`]) or a vector of them ([`VecSession`]).
trait Handler {
    /// The response line to one request line, and whether the server closes after it.
    fn handle(&mut self, line: &str, hello: &Value) -> Result<(String, bool)> {
        let request: Request = serde_json::from_str(line).with_context(|| {
            format!(
                "{} is not a request (cmd: reset, step, spaces, close)",
                excerpt(line)
            )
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

/// Every line of the input gets exactly one reply line, whatever its bytes: a line that is not
/// UTF-8, or is empty, gets an `{"error"}` reply like any other line that is not a request.
fn serve_session(mut session: impl Handler, hello: &Value) -> Result<()> {
    let mut out = std::io::stdout().lock();
    send(&mut out, &hello.to_string())?;
    let mut input = std::io::stdin().lock();
    let mut bytes = Vec::new();
    for number in 1.. {
        bytes.clear();
        let read = input
            .read_until(b'\n', &mut bytes)
            .context("reading a request from standard input")?;
        if read == 0 {
            break;
        }
        let (response, close) = match reply(&mut session, &bytes, hello) {
            Ok(reply) => reply,
            Err(e) => {
                let error = json!({ "error": bounded(format!("request {number}: {e:#}")) });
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

/// The reply to one input line (its bytes, with or without the line end).
fn reply(session: &mut impl Handler, bytes: &[u8], hello: &Value) -> Result<(String, bool)> {
    let bytes = bytes.strip_suffix(b"\n").unwrap_or(bytes);
    let bytes = bytes.strip_suffix(b"\r").unwrap_or(bytes);
    let line = std::str::from_utf8(bytes).map_err(|e| {
        anyhow::anyhow!(
            "the line is not UTF-8 text (invalid byte at offset {}); send one JSON request per \
             line",
            e.valid_up_to()
        )
    })?;
    if line.trim().is_empty() {
        bail!("empty line: send one JSON request per line (cmd: reset, step, spaces, close)");
    }
    session.handle(line, hello)
}

/// Longest part of a request quoted back in an error.
const QUOTED_CHARS: usize = 100;

/// Longest error message replied: a parser's message may quote the request too (serde names
/// an unknown `cmd` in full).
const ERROR_CHARS: usize = 500;

/// `message` cut to [`ERROR_CHARS`] characters.
fn bounded(message: String) -> String {
    match message.char_indices().nth(ERROR_CHARS) {
        None => message,
        Some((cut, _)) => format!("{}... (cut)", &message[..cut]),
    }
}

/// `text` quoted for an error: at most [`QUOTED_CHARS`] characters of it, and its length when
/// it is cut (a 50 MB line does not come back as a 50 MB reply).
fn excerpt(text: &str) -> String {
    match text.char_indices().nth(QUOTED_CHARS) {
        None => format!("{text:?}"),
        Some((cut, _)) => format!("{:?}... ({} bytes)", &text[..cut], text.len()),
    }
}

fn send(out: &mut impl Write, line: &str) -> Result<()> {
    out.write_all(line.as_bytes())?;
    out.write_all(b"\n")?;
    out.flush().context("writing a response to standard output")
}

/// The first line: what a client needs to declare its spaces.
fn hello(env: &impl Env, task: &Task, config: &EnvConfig, history: usize) -> Value {
    let fields = &env.observation_space().fields;
    // JSON has no infinity: an unbounded side is null.
    let bound = |x: f32| x.is_finite().then_some(x);
    json!({
        "protocol": PROTOCOL,
        "cropcrl": env!("CARGO_PKG_VERSION"),
        "task": task.name,
        "observation": {
            "names": fields.iter().map(|f| f.name.as_str()).collect::<Vec<_>>(),
            "units": fields.iter().map(|f| f.unit).collect::<Vec<_>>(),
            "low": fields.iter().map(|f| bound(f.low)).collect::<Vec<_>>(),
            "high": fields.iter().map(|f| bound(f.high)).collect::<Vec<_>>(),
            "history": history,
        },
        "action": env.action_space(),
        "reward": {
            "w1": config.reward.yield_per_kg,
            "w2": config.reward.n_per_kg,
            "w3": config.reward.leach_per_kg,
            "w4": config.reward.water_per_mm,
        },
        "max_days_after_planting": config.max_days_after_planting,
    })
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
fn info_reply(info: &Info, level: InfoLevel) -> InfoReply<'_> {
    let full = level == InfoLevel::Full;
    InfoReply {
        seed: info.seed,
        steps: info.steps,
        dap: info.dap,
        istage: info.istage,
        status: info.status.as_str(),
        n_today_kg_ha: info.n_today_kg_ha,
        n_applied_kg_ha: info.n_applied_kg_ha,
        leached_today_kg_ha: info.leached_today_kg_ha,
        leached_kg_ha: info.leached_kg_ha,
        yield_kg_ha: info.yield_kg_ha,
        state: full.then_some(&info.state),
        result: full.then_some(info.result.as_ref()),
    }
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

/// The info of a reply: the summary, and with `--info full` the daily state and the season
/// summary (null until the episode is over).
#[derive(Serialize)]
struct InfoReply<'a> {
    seed: u64,
    steps: u32,
    dap: i32,
    istage: u8,
    status: &'static str,
    n_today_kg_ha: f64,
    n_applied_kg_ha: f64,
    leached_today_kg_ha: f64,
    leached_kg_ha: f64,
    yield_kg_ha: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    state: Option<&'a DailyState>,
    #[serde(skip_serializing_if = "Option::is_none")]
    result: Option<Option<&'a SeasonResult>>,
}

/// A JSON action in `space`: an index (discrete), kg N/ha or mm (continuous, one amount), or
/// `[kg N/ha, mm]` (the continuous `all` mode). Any other list is refused: a list of actions is
/// `actions`, for --num-envs; the Python adapter unwraps NumPy arrays.
fn parse_action(space: &ActionSpace, value: &Value) -> Result<Action> {
    let action = json_action(space, value)?;
    space.kg_ha(action)?; // in the space, or why not
    Ok(action)
}

fn json_action(space: &ActionSpace, value: &Value) -> Result<Action> {
    let shown = excerpt(&value.to_string());
    if let ActionSpace::AllContinuous { max_kg_ha, max_mm } = space {
        let pair = match value.as_array().map(Vec::as_slice) {
            Some([n, w]) => n.as_f64().zip(w.as_f64()),
            _ => None,
        };
        return match pair {
            Some((n, w)) => Ok(Action::Joint([n, w])),
            None => bail!(
                "action {shown}: the action space is a Box [kg N/ha 0..={max_kg_ha}, \
                 irrigation mm 0..={max_mm}], give two numbers"
            ),
        };
    }
    if value.is_array() {
        bail!(
            "action {shown}: give one number, not a list (\"actions\", a list of one action \
             per env, is for --num-envs)"
        );
    }
    if let Some(n) = space.discrete_n() {
        return match value.as_u64() {
            Some(k) if k <= u64::from(u32::MAX) => Ok(Action::Discrete(k as u32)),
            _ => bail!(
                "action {shown}: the action space is Discrete({n}), give an integer 0..={}",
                n - 1
            ),
        };
    }
    match value.as_f64() {
        Some(x) => Ok(Action::Continuous(x)),
        None => bail!(
            "action {shown}: the action space is continuous, give {}",
            if space.max_kg_ha() > 0.0 {
                format!("kg N/ha 0..={}", space.max_kg_ha())
            } else {
                format!("irrigation mm 0..={}", space.max_irrigation_mm())
            }
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cropcrl_env::{ActionMode, IrrigationLevels};

    #[test]
    fn json_actions_of_every_mode_with_clear_errors() {
        let levels = IrrigationLevels::default();
        let all = ActionSpace::of(ActionMode::All, false, levels);
        assert_eq!(
            parse_action(&all, &json!(125)).unwrap(),
            Action::Discrete(125)
        );
        let e = parse_action(&all, &json!(126)).unwrap_err().to_string();
        assert!(e.contains("Discrete(126)"), "{e}");
        let boxed = ActionSpace::of(ActionMode::All, true, levels);
        assert_eq!(
            parse_action(&boxed, &json!([40.0, 20])).unwrap(),
            Action::Joint([40.0, 20.0])
        );
        for bad in [
            json!(40.0),
            json!([40.0]),
            json!([1, 2, 3]),
            json!(["a", 2]),
        ] {
            let e = parse_action(&boxed, &bad).unwrap_err().to_string();
            assert!(e.contains("give two numbers"), "{bad}: {e}");
        }
        let e = parse_action(&boxed, &json!([40.0, 60.0]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("0..=50 mm"), "{e}");
        let water = ActionSpace::of(ActionMode::Irrigation, true, levels);
        assert_eq!(
            parse_action(&water, &json!(12.5)).unwrap(),
            Action::Continuous(12.5)
        );
        let e = parse_action(&water, &json!([12.5]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a list"), "{e}");
        let e = parse_action(&water, &json!("x")).unwrap_err().to_string();
        assert!(e.contains("irrigation mm 0..=50"), "{e}");
    }
}
