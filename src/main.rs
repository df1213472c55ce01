//! `rhcd`: the command line. Thin on purpose — parsing, wiring, printing;
//! everything else lives in the library.

use anyhow::Context;
use clap::{Parser, Subcommand};
use rhcd::build::BuildError;
use rhcd::config::{Config, ConfigError, raw::Overrides};
use rhcd::control::Strategy;
use rhcd::report::{cost_table, simulation_summary, write_figures};
use rhcd::rt::{self, RtError};
use rhcd::sim::{self, SimOptions};
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// EX_CONFIG from sysexits.h: the configuration is wrong.
const EXIT_CONFIG: u8 = 78;

#[derive(Parser)]
#[command(
    name = "rhcd",
    version,
    about = "Receding-horizon control with non-zero computation time"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate one strategy in virtual time and write its trace.
    Simulate {
        /// The TOML configuration.
        #[arg(long)]
        config: PathBuf,
        /// Override control.strategy: ideal, unmodified, modified or feedback.
        #[arg(long)]
        strategy: Option<String>,
        /// Override simulation.duration, in seconds.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Write the trace (one row per fast-loop tick) as CSV here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run the real-time daemon: plant, fast loop, optimizer and reporter
    /// threads in wall-clock time, until SIGINT/SIGTERM or the duration.
    Run {
        /// The TOML configuration.
        #[arg(long)]
        config: PathBuf,
        /// Stop after this many seconds (default: run until a signal).
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Write the trace (one row per fast-loop tick) as CSV here.
        #[arg(long)]
        record: Option<PathBuf>,
        /// Log format on stderr.
        #[arg(long, value_enum, default_value_t = LogFormat::Pretty)]
        log_format: LogFormat,
    },
    /// Simulate all four strategies, write the paper's Figures 2-5 and print
    /// their closed-loop costs.
    Figures {
        /// The TOML configuration.
        #[arg(long)]
        config: PathBuf,
        /// Directory for the SVG files (created if missing).
        #[arg(long)]
        out_dir: PathBuf,
        /// Override simulation.duration, in seconds.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
    },
}

/// How log events are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum LogFormat {
    /// Human-readable lines.
    Pretty,
    /// One JSON object per line.
    Json,
}

fn init_logging(format: LogFormat) {
    let filter =
        tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into());
    let builder = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(filter);
    match format {
        LogFormat::Pretty => builder.init(),
        LogFormat::Json => builder.json().flatten_event(true).init(),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let format = match &cli.command {
        Command::Run { log_format, .. } => *log_format,
        _ => LogFormat::Pretty,
    };
    init_logging(format);
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(c) = config_error(&e) {
                eprintln!("rhcd: config error: {c}");
                ExitCode::from(EXIT_CONFIG)
            } else {
                eprintln!("rhcd: {e:#}");
                ExitCode::FAILURE
            }
        }
    }
}

/// The configuration error behind `e`, if that is what it is.
fn config_error(e: &anyhow::Error) -> Option<&ConfigError> {
    e.downcast_ref::<ConfigError>()
        .or_else(|| e.downcast_ref::<BuildError>()?.config())
        .or_else(|| e.downcast_ref::<RtError>()?.config())
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate {
            config,
            strategy,
            duration,
            out,
        } => {
            let cfg = Config::load(&config, &Overrides { strategy, duration })?;
            simulate(&cfg, out.as_deref())
        }
        Command::Run {
            config,
            duration,
            record,
            ..
        } => {
            let cfg = Config::load(&config, &Overrides::default())?;
            daemon(&cfg, duration, record)
        }
        Command::Figures {
            config,
            out_dir,
            duration,
        } => {
            let overrides = Overrides {
                strategy: None,
                duration,
            };
            figures(&Config::load(&config, &overrides)?, &out_dir)
        }
    }
}

/// Runs the daemon; the first SIGINT/SIGTERM stops it cleanly, a second one
/// exits at once.
fn daemon(cfg: &Config, duration: Option<f64>, record: Option<PathBuf>) -> anyhow::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        // Registered first, so it sees the flag already set by an earlier signal.
        signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&stop))?;
        signal_hook::flag::register(sig, Arc::clone(&stop))?;
    }
    let opts = rt::RunOptions {
        duration,
        record,
        hook: None,
    };
    rt::run(cfg, &opts, stop)?;
    Ok(())
}

fn simulate(cfg: &Config, out: Option<&Path>) -> anyhow::Result<()> {
    let opts = SimOptions::default();
    let run = sim::run(cfg, &opts)?;
    if let Some(path) = out {
        let file = std::fs::File::create(path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        run.trace
            .write_csv(BufWriter::new(file))
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let unbounded = sim::run_without_bounds(cfg, &opts)?;
    print!("{}", simulation_summary(cfg, &run, unbounded.as_ref()));
    if let Some(cause) = run.fatal_trip() {
        let t = run.stats.cycles.saturating_sub(1) as f64 * cfg.grid.tick_period;
        anyhow::bail!("safety trip at t = {t} s: {cause}: {}", cause.explanation());
    }
    Ok(())
}

fn figures(cfg: &Config, dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut runs = Vec::new();
    for strategy in Strategy::ALL {
        let run = sim::run(&cfg.with_strategy(strategy), &SimOptions::default())?;
        runs.push((strategy, run));
    }
    let plotted: Vec<_> = runs
        .iter()
        .filter(|(s, _)| *s != Strategy::Feedback)
        .map(|(s, r)| (*s, &r.trace))
        .collect();
    for path in write_figures(dir, &plotted)? {
        println!("wrote {}", path.display());
    }
    println!();
    print!("{}", cost_table(&runs));
    Ok(())
}
