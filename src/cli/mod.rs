//! `rhcd`'s command line: the arguments, which library call each command
//! makes, and what the process prints and exits with. It lives in the
//! library, not the binary, so that a program that builds on rhcd can offer
//! the same commands by calling [`main`].
//!
//! This is the process's edge, and the one module that uses `anyhow`: the
//! library's typed errors meet here, get a line on stderr and an exit code
//! (0 done, 1 failed or refused, 2 the arguments are wrong (clap's
//! message), 69 no daemon answers `ctl`, 78 the configuration is wrong; a
//! reader of stdout that went away is not a failure).
//!
//! `--config` is always a path; a command without it runs a shipped
//! config (the `source` module), so that `rhcd figures --out-dir /tmp/f` works
//! from any directory.

mod ctl;
mod log_limit;
mod logging;
mod models;
mod new_model;
mod offline;
mod realtime;
mod source;

use crate::assemble::{AssembleError, Builtin, Models};
use crate::config::{ConfigError, raw::Overrides, shipped::UnknownName};
use crate::control::Strategy;
use crate::rt::{self, LogFilter, RtError};
use anyhow::Context;
use clap::Parser;
use ctl::{CtlError, EXIT_UNAVAILABLE};
use logging::LogFormat;
use offline::SolveFormat;
use source::{ConfigCommand, Source, default};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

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

#[derive(clap::Subcommand)]
enum Command {
    /// Simulate one strategy in virtual time and write its trace.
    Simulate {
        /// The TOML configuration file [default: the shipped "paper"].
        #[arg(long)]
        config: Option<PathBuf>,
        /// Override control.strategy.
        #[arg(long, value_enum)]
        strategy: Option<Strategy>,
        /// Override simulation.duration, in seconds.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Write the trace (one row per fast-loop tick) as CSV here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run the real-time daemon: plant, fast loop, optimizer and reporter
    /// threads in wall-clock time, until SIGINT/SIGTERM or the duration.
    #[command(
        mut_arg("config", |a| a.help(
            "The TOML configuration file [default: the shipped \"soak\" schedule, which has no file to reload]"
        )),
        mut_arg("record", |a| a.help(
            "Write the trace (one row per fast-loop tick, the columns of `simulate --out`) as CSV here"
        ))
    )]
    Run {
        #[command(flatten)]
        common: LoopArgs,
    },
    /// One cold solve of the config's OCP from its initial state (the plan
    /// the daemon's first interval would get with zero delay).
    Solve {
        /// The TOML configuration file [default: the shipped
        /// "unicycle-constrained", whose bounds are active].
        #[arg(long)]
        config: Option<PathBuf>,
        /// Write the whole plan (t, states, inputs, output point) as CSV here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// How to print the result.
        #[arg(long, value_enum, default_value_t = SolveFormat::Text)]
        format: SolveFormat,
    },
    /// Be the robot: simulate the config's plant (`[plant.robot]` when it is
    /// external) in wall-clock time as the other end of a daemon's link.
    #[command(
        mut_arg("config", |a| a.help(
            "The TOML configuration file [default: the shipped \"external\", the robot of a daemon run on it]"
        )),
        mut_arg("record", |a| a.help(
            "Write one row per tick (t, state, input applied, input age, stop) as CSV here"
        ))
    )]
    Plant {
        #[command(flatten)]
        common: LoopArgs,
        /// The daemon's address (default: the config's link.listen).
        #[arg(long)]
        daemon: Option<std::net::SocketAddr>,
    },
    /// Send one command to a running daemon's control socket and print its
    /// reply (exit 0: done, 1: refused, 69: no daemon answers).
    Ctl {
        /// The daemon's `service.control_socket`.
        #[arg(long)]
        socket: PathBuf,
        #[command(subcommand)]
        command: crate::service::Command,
    },
    /// Simulate all four strategies, write the paper's Figures 2-5 and print
    /// their closed-loop costs.
    Figures {
        /// The TOML configuration file [default: the shipped "paper"].
        #[arg(long)]
        config: Option<PathBuf>,
        /// Directory for the SVG files (created if missing).
        #[arg(long)]
        out_dir: PathBuf,
        /// Override simulation.duration, in seconds.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
    },
    /// Draw a recorded run (`simulate --out`, `run --record`, `plant
    /// --record`): the regulated point's path with its set points, and every
    /// column against time; with `--config`, in the model's units, with the
    /// config's bounds and set points.
    Plot {
        /// The record (CSV).
        record: PathBuf,
        /// The TOML configuration file the record was made with: the title
        /// is its name, each panel shows its model's unit, its input and
        /// state bounds and the set point regulated to [default: none, the
        /// record's own column names].
        #[arg(long)]
        config: Option<PathBuf>,
        /// The picture, .png or .svg (default: the record's name with .svg).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The configs built into rhcd, one per file of the repository's
    /// config/: list them, or print one to start a file from.
    Config {
        #[command(subcommand)]
        command: ConfigCommand,
    },
    /// Every model `model.kind` can name: its states, inputs, outputs, set
    /// point and parameters, with units.
    Models,
    /// Start something of your own.
    New {
        #[command(subcommand)]
        what: New,
    },
}

/// What `rhcd new` writes.
#[derive(clap::Subcommand)]
enum New {
    /// A crate NAME/ of your own model (a car to edit), its config NAME.toml
    /// and a release profile that rebuilds in seconds; run it with `cargo
    /// run --release -- simulate --config NAME.toml`.
    Model {
        /// The crate's name (as `cargo new` takes it), also its directory.
        name: String,
        /// The directory to write NAME/ in.
        #[arg(long, default_value = ".")]
        dir: PathBuf,
    },
}

/// What the two wall-clock loops (`run`, `plant`) take alike.
#[derive(clap::Args)]
struct LoopArgs {
    /// The TOML configuration file.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Stop after this many seconds (default: run until a signal).
    #[arg(long, allow_negative_numbers = true)]
    duration: Option<f64>,
    /// Write one row per tick as CSV here.
    #[arg(long)]
    record: Option<PathBuf>,
    /// Log format on stderr.
    #[arg(long, value_enum, default_value_t = LogFormat::Pretty)]
    log_format: LogFormat,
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

/// `rhcd`'s entry: parses the process's arguments (exiting 2 with clap's
/// message on bad ones), runs the command, prints its error if any and
/// returns the exit code.
pub fn main() -> ExitCode {
    main_with(Builtin)
}

/// [`main`] for a program that brings models of its own: `models` is
/// `Builtin.with::<MyModel, NX, NU, NY>()` (more `.with` for more), and
/// every command runs `model.kind = "<its kind>"`.
pub fn main_with(models: impl Models) -> ExitCode {
    models.register();
    let cli = Cli::parse();
    let format = match &cli.command {
        Command::Run { common } | Command::Plant { common, .. } => common.log_format,
        _ => LogFormat::Pretty,
    };
    let (guard, log_filter) = logging::init(format);
    let result = run(cli, log_filter, &models);
    // The queued log lines (the final summary) go out before the error line.
    drop(guard);
    exit(result)
}

/// The exit code of `result`, its error (if any) written to stderr. Writes
/// to stderr are best effort: with its reader gone there is no one to tell.
fn exit(result: anyhow::Result<()>) -> ExitCode {
    let mut stderr = std::io::stderr();
    let Err(e) = result else {
        return ExitCode::SUCCESS;
    };
    if e.is::<ReaderGone>() {
        ExitCode::SUCCESS
    } else if let Some(ctl) = e.downcast_ref::<CtlError>() {
        let _ = writeln!(stderr, "rhcd: {e}");
        match ctl {
            CtlError::Unanswered(_) => ExitCode::from(EXIT_UNAVAILABLE),
            CtlError::Refused(_) => ExitCode::FAILURE,
        }
    } else if let Some(c) = config_error(&e) {
        let _ = writeln!(stderr, "rhcd: config error: {c}");
        ExitCode::from(EXIT_CONFIG)
    } else if let Some(name) = e.downcast_ref::<UnknownName>() {
        let _ = writeln!(stderr, "rhcd: config error: {name}");
        ExitCode::from(EXIT_CONFIG)
    } else {
        let _ = writeln!(stderr, "rhcd: {e:#}");
        ExitCode::FAILURE
    }
}

/// The configuration error behind `e`, if that is what it is.
fn config_error(e: &anyhow::Error) -> Option<&ConfigError> {
    e.downcast_ref::<ConfigError>()
        .or_else(|| e.downcast_ref::<AssembleError>()?.config())
        .or_else(|| e.downcast_ref::<crate::solve::SolveFailed>()?.config())
        .or_else(|| e.downcast_ref::<RtError>()?.config())
}

/// Loads the config (the file `--config` names, or the command's shipped
/// default) and hands it to the command.
fn run(cli: Cli, log_filter: LogFilter, models: &impl Models) -> anyhow::Result<()> {
    let plain = Overrides::default();
    match cli.command {
        Command::Simulate {
            config,
            strategy,
            duration,
            out,
        } => {
            let cfg =
                Source::new(config, default::SIMULATE).load(&Overrides { strategy, duration })?;
            offline::simulate(models, &cfg, out.as_deref())
        }
        Command::Run { common } => {
            let source = Source::new(common.config, default::RUN);
            let (cfg, file) = source.load_file(&plain)?;
            // RUST_LOG, when set, is what the operator asked for at start-up.
            if std::env::var_os("RUST_LOG").is_none() {
                log_filter(&cfg.log_level).map_err(anyhow::Error::msg)?;
            }
            let opts = rt::RunOptions {
                duration: common.duration,
                record: common.record,
                file,
                log_filter: Some(log_filter),
                ..Default::default()
            };
            realtime::daemon(models, &cfg, opts, &source)
        }
        Command::Ctl { socket, command } => ctl::ctl(&socket, &command),
        Command::Solve {
            config,
            out,
            format,
        } => {
            let cfg = Source::new(config, default::SOLVE).load(&plain)?;
            offline::solve(models, &cfg, out.as_deref(), format)
        }
        Command::Plant { common, daemon } => {
            let source = Source::new(common.config, default::PLANT);
            let cfg = source.load(&plain)?;
            realtime::robot(
                models,
                &cfg,
                &source,
                daemon,
                common.duration,
                common.record,
            )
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
            let cfg = Source::new(config, default::FIGURES).load(&overrides)?;
            offline::figures(models, &cfg, &out_dir)
        }
        Command::Plot {
            record,
            config,
            out,
        } => {
            let out = out.unwrap_or_else(|| record.with_extension("svg"));
            let loaded = match config {
                Some(path) => {
                    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned());
                    let cfg = Source::File(path).load(&plain)?;
                    Some((name.unwrap_or_default(), cfg))
                }
                None => None,
            };
            let config = loaded
                .as_ref()
                .map(|(name, config)| crate::report::PlotConfig { name, config });
            crate::report::plot_record(&record, &out, config)?;
            print(&format!("wrote {}\n", out.display()))
        }
        Command::Config { command } => source::config(&command),
        Command::Models => print(&models::list()),
        Command::New {
            what: New::Model { name, dir },
        } => {
            let dest = new_model::write(&dir, &name, &new_model::RhcdSource::of_this_build())?;
            print(&new_model::next_steps(&dest, &name))
        }
    }
}

#[cfg(test)]
mod tests;
