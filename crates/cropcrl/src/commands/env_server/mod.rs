//! `cropcrl env-server`: the fertilization environment for other languages, as JSON lines on
//! standard input and output. `python/cropcrl_gym.py` speaks this protocol to give Python
//! (Gymnasium, Stable-Baselines3, CleanRL) the native simulator.

use super::simulate::TaskOptions;
use crate::commands::simulate::BackendKind;
use crate::env_info::{integer_action, number_action, pair_action, wrong_action, InfoReply};
use crate::env_options::{EnvOptions, InfoLevel};
use anyhow::{bail, Context, Result};
use cropcrl_env::{Action, ActionSpace, Env, LastEpisode, VecEnv};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::io::{BufRead, Write};
use vector::VecSession;

mod vector;

pub use crate::env_options::PROTOCOL;

/// The fertilization environment served as JSON lines on standard input and output (the
/// options of `cropcrl env-server`, whose help explains each: [`crate::cli::EnvServerArgs`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnvServerRequest {
    pub task_args: TaskOptions,
    /// With a task file: the name of the task to serve (needed when the file has several).
    pub task_name: Option<String>,
    /// Observation fields, comma-separated: table1 (the paper's ten variables), all, or names
    /// of the daily state (e.g. xlai,vstage,sw).
    pub observation: String,
    /// Divide each observed value by its field's fixed scale (typical values in 0..1).
    pub normalize: bool,
    /// Stack the last K observations, oldest first (zeros before the episode's first day).
    pub history: usize,
    /// The info of each response: summary, or full (adds the simulator's whole daily state,
    /// and the season summary once the episode is over).
    pub info: InfoLevel,
    /// The crop simulator behind the environment.
    pub backend: BackendKind,
    /// The number of envs served stepped together, with list-valued requests and replies
    /// (one env, with single-valued ones, when none).
    pub num_envs: Option<usize>,
}

impl Default for EnvServerRequest {
    /// The defaults (those `cropcrl env-server` shows): the default task served one env at a
    /// time as [`EnvOptions::serving`] serves it.
    fn default() -> Self {
        let task_args = TaskOptions::default();
        let served = EnvOptions::serving(&task_args);
        EnvServerRequest {
            task_args,
            task_name: served.task_name,
            observation: served.observation,
            normalize: served.normalize,
            history: served.history,
            info: served.info,
            backend: served.backend,
            num_envs: None,
        }
    }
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

impl From<&EnvServerRequest> for EnvOptions {
    fn from(args: &EnvServerRequest) -> Self {
        EnvOptions {
            task_name: args.task_name.clone(),
            observation: args.observation.clone(),
            normalize: args.normalize,
            history: args.history,
            info: args.info,
            backend: args.backend,
            ..EnvOptions::serving(&args.task_args)
        }
    }
}

pub fn run(args: EnvServerRequest) -> Result<()> {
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

/// A JSON action in `space`: an index (discrete), kg N/ha or mm (continuous, one amount), or
/// `[kg N/ha, mm]` (the continuous `all` mode). Any other list is refused: a list of actions is
/// `actions`, for --num-envs; the Python adapter unwraps NumPy arrays.
fn parse_action(space: &ActionSpace, value: &Value) -> Result<Action> {
    let shown = excerpt(&value.to_string());
    if space.continuous_dim() == Some(2) {
        return match value.as_array().map(Vec::as_slice) {
            Some([n, mm]) => match n.as_f64().zip(mm.as_f64()) {
                Some((n, mm)) => pair_action(space, [n, mm]),
                None => Err(wrong_action(space, &shown)),
            },
            _ => Err(wrong_action(space, &shown)),
        };
    }
    if value.is_array() {
        bail!(
            "action {shown}: give one number, not a list (\"actions\", a list of one action \
             per env, is for --num-envs)"
        );
    }
    if let Some(k) = value.as_i64() {
        return integer_action(space, k);
    }
    match (space.continuous_dim(), value.as_f64()) {
        (Some(1), Some(x)) => number_action(space, x),
        _ => Err(wrong_action(space, &shown)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cli::EnvServerArgs;
    use clap::Parser;
    use cropcrl_env::{ActionMode, IrrigationLevels};

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: EnvServerArgs,
    }

    fn options_of(argv: &[&str]) -> EnvOptions {
        let cli =
            Cli::try_parse_from(std::iter::once("env-server").chain(argv.iter().copied())).unwrap();
        EnvOptions::from(&EnvServerRequest::from(cli.args))
    }

    #[test]
    fn the_typed_options_default_to_the_command_lines_defaults() {
        let options = EnvOptions::default();
        assert_eq!(options, options_of(&[]));
        assert_eq!((options.history, options.actions), (1, None));
        assert_eq!(options.irrigation_levels, "0:50:10");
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
            "--w4",
            "4",
            "--actions",
            "irrigation",
            "--action-space",
            "continuous",
            "--irrigation-levels",
            "0:30:5",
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
                "max_days": 200, "w1": 1, "w2": 2, "w3": 3, "w4": 4, "actions": "irrigation",
                "action_space": "continuous", "irrigation_levels": "0:30:5",
                "observation": "xlai", "normalize": true, "history": 5, "info": "full",
                "backend": "dssat"}"#,
        )
        .unwrap();
        assert_eq!(options, json);
        let tasks = options_of(&["--task", "T.toml", "--task-name", "a"]);
        assert_eq!(tasks.task, Some("T.toml".into()));
        assert_eq!(tasks.task_name.as_deref(), Some("a"));
    }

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
