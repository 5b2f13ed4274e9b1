//! Prints the agents benchmark lines (`name value unit`); the CLI's `cropcrl bench agents`
//! calls the same library function.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut opts = cropcrl_agents::bench::BenchOptions::default();
    for arg in std::env::args().skip(1) {
        if let Some(v) = arg.strip_prefix("--threads=") {
            opts.threads = v.parse()?;
        } else if let Some(v) = arg.strip_prefix("--updates=") {
            opts.updates = v.parse()?;
        } else if arg == "--act-only" {
            opts.updates = 1;
            opts.fisher_windows = 1;
            opts.include_reference = false;
        } else if arg == "--updates-only" {
            opts.updates_only = true;
        } else if arg == "--no-reference" {
            opts.include_reference = false;
        } else {
            return Err(format!("unknown argument {arg}").into());
        }
    }
    cropcrl_agents::bench::configure_cpu_threads(opts.threads);
    for line in cropcrl_agents::bench::run(&opts)? {
        println!("{line}");
    }
    Ok(())
}
