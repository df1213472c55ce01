//! `rhcd`: the command line, which lives in the library ([`rhcd::cli`]).

fn main() -> std::process::ExitCode {
    rhcd::cli::main()
}
