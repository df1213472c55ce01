//! `rhcd`: the command line. Thin on purpose — parsing, wiring, printing;
//! everything else lives in the library.

use anyhow::Context;
use clap::{Parser, Subcommand};
use rhcd::config::{Config, ConfigError, raw::Overrides};
use rhcd::control::Strategy;
use rhcd::report::write_figures;
use rhcd::rt;
use rhcd::setup::run_simulation;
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
        #[arg(long)]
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
        #[arg(long)]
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
        #[arg(long)]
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
            if let Some(c) = e.downcast_ref::<ConfigError>() {
                eprintln!("rhcd: config error: {c}");
                ExitCode::from(EXIT_CONFIG)
            } else {
                eprintln!("rhcd: {e:#}");
                ExitCode::FAILURE
            }
        }
    }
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
            if cfg.control.strategy == Strategy::Ideal {
                return Err(ConfigError::Invalid {
                    key: "control.strategy".into(),
                    value: "\"ideal\"".into(),
                    reason: "ideal needs zero computation time and cannot run in real time; use unmodified, modified or feedback".into(),
                }
                .into());
            }
            daemon(&cfg, duration, record)
        }
        Command::Figures {
            config,
            out_dir,
            duration,
        } => {
            let cfg = Config::load(
                &config,
                &Overrides {
                    strategy: None,
                    duration,
                },
            )?;
            figures(&cfg, &out_dir)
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
    if let Some(d) = duration
        && !(d.is_finite() && d > 0.0)
    {
        return Err(ConfigError::Invalid {
            key: "--duration".into(),
            value: d.to_string(),
            reason: "must be a positive number of seconds".into(),
        }
        .into());
    }
    tracing::info!(strategy = %cfg.control.strategy, "rhcd starting");
    let opts = rt::RunOptions {
        duration,
        record,
        hook: None,
    };
    rt::run(cfg, &opts, stop)?;
    Ok(())
}

fn simulate(cfg: &Config, out: Option<&Path>) -> anyhow::Result<()> {
    let strategy = cfg.control.strategy;
    let run = run_simulation(cfg, strategy, false)?;
    if let Some(path) = out {
        let file = std::fs::File::create(path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        run.trace
            .write_csv(BufWriter::new(file))
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let s = &run.stats;
    let final_state: Vec<String> = run
        .final_state
        .iter()
        .map(|(n, v)| format!("{n}={v:.6}"))
        .collect();
    println!("strategy: {strategy}");
    println!(
        "duration: {} s ({} ticks)",
        cfg.simulation.duration, s.cycles
    );
    println!("closed-loop cost: {:.6}", run.cost);
    if cfg.bounds.is_some() {
        // The same run without U, for comparison.
        let mut free = cfg.clone();
        free.bounds = None;
        let unconstrained = run_simulation(&free, strategy, false)?;
        println!(
            "closed-loop cost without input bounds: {:.6}",
            unconstrained.cost
        );
    }
    println!("final state: {}", final_state.join(" "));
    println!(
        "deadline misses: {}  late adoptions: {}  fallbacks: {}  solver failures: {}",
        s.deadline_misses,
        s.late_adoptions,
        s.fallbacks,
        s.solver_failures + run.optimizer_failures
    );
    let bh = run.max_disturbance * cfg.control.sampling_period;
    println!(
        "max |dx0|: {:.6}  (b*h)^2: {:.6}",
        s.pred_error_max,
        bh * bh
    );
    Ok(())
}

fn figures(cfg: &Config, dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut runs = Vec::new();
    for strategy in Strategy::ALL {
        runs.push((strategy, run_simulation(cfg, strategy, false)?));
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
    println!("| strategy   | closed-loop cost | max |x2|, last 5 s | max |x4|, last 5 s |");
    println!("|------------|------------------|--------------------|--------------------|");
    for (strategy, run) in &runs {
        let tail = |c: &str| tail_amplitude(&run.trace, c, 5.0);
        println!(
            "| {:<10} | {:>16.4} | {:>18.4} | {:>18.4} |",
            strategy.name(),
            run.cost,
            tail("x2"),
            tail("x4")
        );
    }
    Ok(())
}

/// max |column| over the last `seconds` of the trace.
fn tail_amplitude(trace: &rhcd::sim::Trace, column: &str, seconds: f64) -> f64 {
    let t = trace.column("t").unwrap_or_default();
    let v = trace.column(column).unwrap_or_default();
    let end = t.last().copied().unwrap_or(0.0);
    t.iter()
        .zip(v)
        .filter(|(t, _)| **t >= end - seconds)
        .fold(0.0, |m, (_, v)| m.max(v.abs()))
}
