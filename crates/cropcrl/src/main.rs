//! `cropcrl`: continual reinforcement learning for maize nitrogen management.
//!
//! Each subcommand lives in the library's `commands/<name>.rs`; this file only parses and
//! dispatches.

use clap::{Parser, Subcommand};
use cropcrl::commands;
use std::process::ExitCode;

/// cropcrl: a fast maize/soil simulator (after DSSAT CERES-Maize), stochastic weather, and
/// continual reinforcement learning of nitrogen fertilization policies.
///
/// Everything runs on embedded defaults (Ames, Iowa; Clarion loam ISUV950008; cultivar
/// IB1052 "DK 611"; WGEN parameters fitted to Ames 1980-1999). Give real DSSAT files with
/// the options of each command.
#[derive(Parser)]
#[command(name = "cropcrl", version, about, long_about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
// parsed once per process: the size of its largest variant does not matter
#[allow(clippy::large_enum_variant)]
enum Command {
    // Subcommands with an Args struct take their help (short and long) from its doc comment;
    // a doc comment on the variant would replace the long help with one line.
    Demo(cropcrl::cli::DemoArgs),
    /// Daily weather: summarise, fit WGEN, generate seasons, apply climate scenarios.
    #[command(subcommand)]
    Weather(cropcrl::cli::WeatherCommand),
    Season(cropcrl::cli::SeasonArgs),
    /// Run a fertilization policy for N episodes of the RL environment (reward, yield, N, leaching).
    Simulate(cropcrl::cli::SimulateArgs),
    Validate(cropcrl::cli::ValidateArgs),
    Train(cropcrl::cli::TrainArgs),
    Evaluate(cropcrl::cli::EvaluateArgs),
    EnvServer(cropcrl::cli::EnvServerArgs),
    Crl(cropcrl::cli::CrlArgs),
    Run(cropcrl::cli::RunArgs),
    Report(cropcrl::cli::ReportArgs),
    /// Throughput benchmarks (agents, simulator), printed as `name value unit` lines.
    #[command(subcommand)]
    Bench(cropcrl::cli::BenchCommand),
}

fn main() -> ExitCode {
    quiet_broken_pipe();
    if let Err(message) = check_cpu() {
        eprintln!("error: {message}");
        return ExitCode::FAILURE;
    }
    let cli = Cli::parse();
    on_interrupt(interrupt_hint(&cli.command));
    let result = match cli.command {
        Command::Demo(args) => commands::demo::run(args.into()),
        Command::Weather(cmd) => commands::weather::run(cmd.into()),
        Command::Season(args) => commands::season::run(args.into()),
        Command::Validate(args) => commands::validate::run(args.into()),
        Command::Simulate(args) => commands::simulate::run(args.into()),
        Command::Train(args) => commands::train::run(args.into()),
        Command::Evaluate(args) => commands::evaluate::run(args.into()),
        Command::EnvServer(args) => commands::env_server::run(args.into()),
        Command::Crl(args) => commands::crl::run(args.into()),
        Command::Run(args) => commands::run::run(args.into()),
        Command::Report(args) => commands::report::run(args.into()),
        Command::Bench(cmd) => commands::bench::run(cmd.into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// A build for x86-64-v3 (`.cargo/config.toml`) on a CPU without AVX2/FMA would die of an
/// illegal instruction somewhere; this says why, first thing (docs/benchmarks.md, "CPU"). CPUID is read
/// directly: `is_x86_feature_detected!` is constant true in such a build.
#[inline(never)]
fn check_cpu() -> Result<(), &'static str> {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    {
        use std::arch::x86_64::{__cpuid, __cpuid_count};
        let ecx1 = __cpuid(1).ecx;
        let (fma, osxsave, avx) = (ecx1 >> 12 & 1, ecx1 >> 27 & 1, ecx1 >> 28 & 1);
        let avx2 = __cpuid(0).eax >= 7 && __cpuid_count(7, 0).ebx >> 5 & 1 == 1;
        if !(avx2 && fma == 1 && osxsave == 1 && avx == 1) {
            return Err(
                "this cropcrl was built for x86-64-v3 CPUs (AVX2, FMA) and this CPU \
                        lacks them; rebuild it for baseline x86-64: \
                        RUSTFLAGS=\"-C target-cpu=x86-64\" cargo build --release",
            );
        }
    }
    Ok(())
}

/// What an interrupted command leaves and how to go on.
fn interrupt_hint(command: &Command) -> &'static str {
    match command {
        Command::Train(_) => {
            "the run folder keeps every finished segment; `cropcrl train --resume --out DIR` continues it"
        }
        Command::Run(_) => "finished units are kept; the same `cropcrl run` command resumes",
        Command::Crl(_) => "finished tasks are kept; the same `cropcrl crl` command with --resume continues",
        _ => "no output was left half-written (results are written atomically)",
    }
}

/// Ctrl-C (SIGINT) says what was kept and how to go on, then exits with 130 as a shell
/// reports SIGINT.
/// A closed stdout (`cropcrl bench season | head -1`) ends the process as it ends other
/// command-line tools, by SIGPIPE, instead of a panic in `println!` (Rust ignores SIGPIPE).
fn quiet_broken_pipe() {
    #[cfg(unix)]
    // SAFETY: restoring a signal's default action at the start of main, before any thread.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn on_interrupt(hint: &'static str) {
    // Without a handler (e.g. one already set by an embedding program) SIGINT stays fatal.
    let _ = ctrlc::set_handler(move || {
        eprintln!("\ninterrupted: {hint}");
        std::process::exit(130);
    });
}
