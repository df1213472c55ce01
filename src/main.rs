//! `rhcd`: the command line. Thin on purpose — parsing, wiring, printing;
//! everything else lives in the library.

use anyhow::Context;
use clap::{Parser, Subcommand};
use rhcd::assemble::AssembleError;
use rhcd::config::{Config, ConfigError, raw::Overrides};
use rhcd::control::Strategy;
use rhcd::report::{cost_table, figure_paths, simulation_summary, write_figures};
use rhcd::robot::{self, RobotOptions};
use rhcd::rt::{self, LogFilter, RtError};
use rhcd::sim::{self, SimOptions};
use rhcd::trace::CsvSink;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Log lines queued for stderr before new ones are dropped.
const LOG_QUEUE_LINES: usize = 4096;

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
    /// One cold solve of the config's OCP from its initial state (the plan
    /// the daemon's first interval would get with zero delay).
    Solve {
        /// The TOML configuration.
        #[arg(long)]
        config: PathBuf,
        /// Write the whole plan (t, states, inputs, output point) as CSV here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// How to print the result.
        #[arg(long, value_enum, default_value_t = SolveFormat::Text)]
        format: SolveFormat,
    },
    /// Be the robot: simulate the config's plant (`[plant.robot]` when it is
    /// external) in wall-clock time as the other end of a daemon's link.
    Plant {
        /// The TOML configuration.
        #[arg(long)]
        config: PathBuf,
        /// The daemon's address (default: the config's link.listen).
        #[arg(long)]
        daemon: Option<std::net::SocketAddr>,
        /// Stop after this many seconds (default: run until a signal).
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Write one row per tick (t, state, input applied, input age, stop) as CSV here.
        #[arg(long)]
        record: Option<PathBuf>,
        /// Log format on stderr.
        #[arg(long, value_enum, default_value_t = LogFormat::Pretty)]
        log_format: LogFormat,
    },
    /// Send one command to a running daemon's control socket and print its
    /// reply (exit 0: done, 1: refused, 69: no daemon answers).
    Ctl {
        /// The daemon's `service.control_socket`.
        #[arg(long)]
        socket: PathBuf,
        #[command(subcommand)]
        command: CtlCommand,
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

/// The commands of `rhcd ctl` (docs/protocol.md, "Control socket").
#[derive(Subcommand)]
enum CtlCommand {
    /// Regulate to the point (X, Y) from the next interval boundary on.
    Setpoint {
        /// pₓ, m.
        #[arg(allow_negative_numbers = true)]
        x: f64,
        /// p_y, m.
        #[arg(allow_negative_numbers = true)]
        y: f64,
    },
    /// Visit these points in turn, DWELL seconds each, cycling.
    Waypoints {
        /// Seconds at each point.
        #[arg(long)]
        dwell: f64,
        /// Points as X,Y.
        #[arg(required = true, allow_negative_numbers = true)]
        points: Vec<String>,
    },
    /// Print the current summary (the log's fields) as JSON.
    Stats,
    /// Hold the position the robot has at the next interval boundary.
    Pause,
    /// Back to the reference held before the pause.
    Resume,
    /// Re-read the config file, as SIGHUP does.
    Reload,
    /// Stop the daemon cleanly, as SIGTERM does.
    Stop,
}

impl CtlCommand {
    fn into_command(self) -> anyhow::Result<rhcd::service::Command> {
        use rhcd::service::Command as C;
        Ok(match self {
            CtlCommand::Setpoint { x, y } => C::Setpoint { point: [x, y] },
            CtlCommand::Waypoints { dwell, points } => {
                let parse = |p: &String| -> anyhow::Result<[f64; 2]> {
                    let (x, y) = p
                        .split_once(',')
                        .with_context(|| format!("point {p:?}: expected X,Y"))?;
                    let num = |v: &str| {
                        v.trim()
                            .parse::<f64>()
                            .with_context(|| format!("point {p:?}: {v:?} is not a number"))
                    };
                    Ok([num(x)?, num(y)?])
                };
                C::Waypoints {
                    waypoints: points.iter().map(parse).collect::<anyhow::Result<_>>()?,
                    dwell,
                }
            }
            CtlCommand::Stats => C::Stats,
            CtlCommand::Pause => C::Pause,
            CtlCommand::Resume => C::Resume,
            CtlCommand::Reload => C::Reload,
            CtlCommand::Stop => C::Stop,
        })
    }
}

/// How `solve` prints its result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum SolveFormat {
    /// One `key value` line each.
    Text,
    /// One JSON object.
    Json,
}

/// How log events are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum LogFormat {
    /// Human-readable lines.
    Pretty,
    /// One JSON object per line.
    Json,
}

/// Logs go to stderr through a lossy background writer, so that a slow or
/// stalled reader of stderr never blocks the reporter (nor, through it, the
/// fast loop's records or the shutdown); colour only on a terminal. The
/// guard flushes what is queued when dropped (waiting at most about 1 s);
/// the filter (`RUST_LOG`, else `info`) can be replaced while running.
fn init_logging(format: LogFormat) -> (tracing_appender::non_blocking::WorkerGuard, LogFilter) {
    // 4096 queued lines is minutes of summaries; the default queue (128,000
    // lines) would take about 4 MB up front.
    let (writer, guard) = tracing_appender::non_blocking::NonBlockingBuilder::default()
        .lossy(true)
        .buffered_lines_limit(LOG_QUEUE_LINES)
        .finish(std::io::stderr());
    let filter =
        tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into());
    let builder = tracing_subscriber::fmt()
        .with_writer(writer)
        .with_ansi(format == LogFormat::Pretty && std::io::stderr().is_terminal())
        .with_env_filter(filter);
    fn setter<L, S>(handle: tracing_subscriber::reload::Handle<L, S>) -> LogFilter
    where
        L: From<tracing_subscriber::EnvFilter> + Send + Sync + 'static,
        S: Send + Sync + 'static,
    {
        Arc::new(move |level: &str| {
            let filter = tracing_subscriber::EnvFilter::builder()
                .parse(level)
                .map_err(|e| e.to_string())?;
            handle.reload(filter).map_err(|e| e.to_string())
        })
    }
    let set = match format {
        LogFormat::Pretty => {
            let builder = builder.with_filter_reloading();
            let set = setter(builder.reload_handle());
            builder.init();
            set
        }
        LogFormat::Json => {
            let builder = builder.json().flatten_event(true).with_filter_reloading();
            let set = setter(builder.reload_handle());
            builder.init();
            set
        }
    };
    (guard, set)
}

/// Prints to stdout; a reader that went away (`rhcd figures | head -1`) is
/// not an error of ours: the command ends quietly.
fn print(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(ReaderGone.into()),
        other => Ok(other.context("cannot write to stdout")?),
    }
}

/// Stdout was closed by its reader.
#[derive(Debug, thiserror::Error)]
#[error("stdout closed")]
struct ReaderGone;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let format = match &cli.command {
        Command::Run { log_format, .. } | Command::Plant { log_format, .. } => *log_format,
        _ => LogFormat::Pretty,
    };
    let (guard, log_filter) = init_logging(format);
    let result = run(cli, log_filter);
    // The queued log lines (the final summary) go out before the error line.
    drop(guard);
    // Writes to stderr are best effort: with its reader gone there is no one
    // to tell.
    let mut stderr = std::io::stderr();
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<ReaderGone>() => ExitCode::SUCCESS,
        Err(e) if e.downcast_ref::<CtlError>().is_some() => {
            let _ = writeln!(stderr, "rhcd: {e}");
            match e.downcast_ref::<CtlError>() {
                Some(CtlError::Unanswered(_)) => ExitCode::from(EXIT_UNAVAILABLE),
                _ => ExitCode::FAILURE,
            }
        }
        Err(e) => {
            if let Some(c) = config_error(&e) {
                let _ = writeln!(stderr, "rhcd: config error: {c}");
                ExitCode::from(EXIT_CONFIG)
            } else {
                let _ = writeln!(stderr, "rhcd: {e:#}");
                ExitCode::FAILURE
            }
        }
    }
}

/// The configuration error behind `e`, if that is what it is.
fn config_error(e: &anyhow::Error) -> Option<&ConfigError> {
    e.downcast_ref::<ConfigError>()
        .or_else(|| e.downcast_ref::<AssembleError>()?.config())
        .or_else(|| e.downcast_ref::<RtError>()?.config())
}

fn run(cli: Cli, log_filter: LogFilter) -> anyhow::Result<()> {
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
            let (cfg, file) = Config::load_file(&config, &Overrides::default())?;
            // RUST_LOG, when set, is what the operator asked for at start-up.
            if std::env::var_os("RUST_LOG").is_none() {
                log_filter(&cfg.log_level).map_err(anyhow::Error::msg)?;
            }
            let opts = rt::RunOptions {
                duration,
                record,
                file: Some(file),
                log_filter: Some(log_filter),
                ..Default::default()
            };
            daemon(&cfg, opts)
        }
        Command::Ctl { socket, command } => ctl(&socket, command),
        Command::Solve {
            config,
            out,
            format,
        } => solve(
            &Config::load(&config, &Overrides::default())?,
            out.as_deref(),
            format,
        ),
        Command::Plant {
            config,
            daemon,
            duration,
            record,
            ..
        } => {
            let cfg = Config::load(&config, &Overrides::default())?;
            robot(&cfg, daemon, duration, record)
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

/// The flag the stopping signals set: the first SIGINT, SIGTERM, SIGQUIT,
/// SIGUSR2, SIGALRM (or SIGHUP, unless it reloads) stops cleanly, a second
/// one exits at once; none kills the process mid-row.
fn stop_on_signals(hup_stops: bool) -> anyhow::Result<Arc<AtomicBool>> {
    use signal_hook::consts::{SIGALRM, SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGUSR2};
    let stop = Arc::new(AtomicBool::new(false));
    let hup = hup_stops.then_some(SIGHUP);
    for sig in [SIGINT, SIGTERM, SIGQUIT, SIGUSR2, SIGALRM]
        .into_iter()
        .chain(hup)
    {
        // Registered first, so it sees the flag already set by an earlier signal.
        signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&stop))?;
        signal_hook::flag::register(sig, Arc::clone(&stop))?;
    }
    Ok(stop)
}

/// Runs the robot side until a signal or the duration.
fn robot(
    cfg: &Config,
    daemon: Option<std::net::SocketAddr>,
    duration: Option<f64>,
    record: Option<PathBuf>,
) -> anyhow::Result<()> {
    let duration = rhcd::config::limits::run_duration(duration)?;
    let stop = stop_on_signals(true)?;
    let opts = RobotOptions {
        daemon: daemon.unwrap_or(cfg.link.listen),
        duration,
        record,
    };
    tracing::info!(daemon = %opts.daemon, "robot side starting");
    robot::run(cfg, &opts, &stop)?.emit();
    Ok(())
}

/// Runs the daemon until a signal, a `stop` command or the duration.
fn daemon(cfg: &Config, opts: rt::RunOptions) -> anyhow::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGUSR1};
    let stop = stop_on_signals(false)?;
    // SIGUSR1: log a summary now; SIGHUP: reload the config file.
    signal_hook::flag::register(SIGUSR1, Arc::clone(&opts.summary_now))?;
    signal_hook::flag::register(SIGHUP, Arc::clone(&opts.reload_now))?;
    rt::run(cfg, &opts, stop)?;
    Ok(())
}

/// EX_UNAVAILABLE from sysexits.h: no daemon answered.
const EXIT_UNAVAILABLE: u8 = 69;

/// `rhcd ctl`'s outcome, for its exit code.
#[derive(Debug, thiserror::Error)]
enum CtlError {
    /// The daemon refused the command (its reply is printed).
    #[error("{0}")]
    Refused(String),
    /// No daemon answered.
    #[error(transparent)]
    Unanswered(#[from] rhcd::service::client::Unanswered),
}

/// Sends one command and prints the reply line.
fn ctl(socket: &Path, command: CtlCommand) -> anyhow::Result<()> {
    let cmd = command.into_command()?;
    let (line, reply) = rhcd::service::client::send(socket, &cmd).map_err(CtlError::from)?;
    print(&line)?;
    if reply.ok {
        Ok(())
    } else {
        Err(CtlError::Refused(reply.error.unwrap_or_default()).into())
    }
}

fn simulate(cfg: &Config, out: Option<&Path>) -> anyhow::Result<()> {
    // A config the builder refuses (κ out of range) is refused before any
    // output exists; the output is opened before the work, so that a bad
    // path fails at once.
    rhcd::assemble::design(cfg)?;
    let file = out
        .map(|path| {
            std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))
        })
        .transpose()?;
    let opts = SimOptions::default();
    // The rows stream to the CSV as they are made: constant memory for any
    // duration.
    let run = match (out, file) {
        (Some(path), Some(file)) => {
            let mut csv = CsvSink::new(BufWriter::new(file));
            let run = sim::run_into(cfg, &opts, &mut csv)?;
            csv.finish()
                .with_context(|| format!("cannot write {}", path.display()))?;
            run
        }
        _ => sim::run_into(cfg, &opts, &mut ())?,
    };
    let unbounded = sim::run_without_bounds(cfg, &opts)?;
    print(&simulation_summary(cfg, &run, unbounded.as_ref()))?;
    if let Some(cause) = run.fatal_trip() {
        let t = run.stats.cycles.saturating_sub(1) as f64 * cfg.grid.tick_period;
        anyhow::bail!("safety trip at t = {t} s: {cause}: {}", cause.explanation());
    }
    Ok(())
}

/// `rhcd solve`'s result, as printed (the keys of the JSON object).
#[derive(serde::Serialize)]
struct SolveSummary {
    cost: f64,
    iterations: usize,
    converged: bool,
    kkt_stationarity: f64,
    kkt_defect: f64,
    kkt_complementarity: f64,
    solve_time_us: f64,
    u0: Vec<f64>,
}

fn solve(cfg: &Config, out: Option<&Path>, format: SolveFormat) -> anyhow::Result<()> {
    rhcd::assemble::design(cfg)?;
    // The plan's file is created before the solve, so that a bad path fails at once.
    let file = out
        .map(|path| {
            std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))
        })
        .transpose()?;
    let s = rhcd::solve::run(cfg)?;
    if let (Some(path), Some(file)) = (out, file) {
        let mut w = BufWriter::new(file);
        let write = |w: &mut BufWriter<std::fs::File>| -> std::io::Result<()> {
            writeln!(w, "{}", s.columns.join(","))?;
            for row in &s.rows {
                let cells: Vec<String> = row
                    .iter()
                    .map(|v| {
                        if v.is_finite() {
                            v.to_string()
                        } else {
                            String::new()
                        }
                    })
                    .collect();
                writeln!(w, "{}", cells.join(","))?;
            }
            w.flush()
        };
        write(&mut w).with_context(|| format!("cannot write {}", path.display()))?;
    }
    let summary = SolveSummary {
        cost: s.cost,
        iterations: s.iterations,
        converged: s.converged,
        kkt_stationarity: s.kkt.stationarity,
        kkt_defect: s.kkt.defect,
        kkt_complementarity: s.kkt.complementarity,
        solve_time_us: s.solve_time_us,
        u0: s.u0.clone(),
    };
    let text = match format {
        SolveFormat::Json => serde_json::to_string(&summary)? + "\n",
        SolveFormat::Text => {
            let u0: Vec<String> = summary.u0.iter().map(|v| v.to_string()).collect();
            format!(
                "cost {}\niterations {}\nconverged {}\nkkt_stationarity {:e}\nkkt_defect {:e}\nkkt_complementarity {:e}\nsolve_time_us {:.1}\nu0 {}\n",
                summary.cost,
                summary.iterations,
                summary.converged,
                summary.kkt_stationarity,
                summary.kkt_defect,
                summary.kkt_complementarity,
                summary.solve_time_us,
                u0.join(" ")
            )
        }
    };
    print(&text)
}

fn figures(cfg: &Config, dir: &Path) -> anyhow::Result<()> {
    rhcd::assemble::design(cfg)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    // The figures' files are created before the four runs, so that a
    // directory we cannot write to fails at once.
    for path in figure_paths(dir) {
        std::fs::File::create(&path)
            .with_context(|| format!("cannot create {}", path.display()))?;
    }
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
    let mut text = String::new();
    for path in write_figures(dir, &plotted)? {
        text += &format!("wrote {}\n", path.display());
    }
    print(&format!("{text}\n{}", cost_table(&runs)))
}
