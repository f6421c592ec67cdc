//! The `cinepilot` binary: parses the command line, runs it, and is the one place where errors
//! become exit statuses (0 success, 2 bad input, 3 no safe shot or plan exists, 1 anything else).

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cinepilot::cli::Args::parse();
    let log_file = cinepilot::cli::log_file(&args);
    if let Err(e) = cinepilot::record::logging::init(log_file.as_deref()) {
        let file = log_file.map_or_else(String::new, |p| format!(" {}", p.display()));
        eprintln!("warning: no log file{file}: {e}");
    }
    let mut stdout = std::io::stdout().lock();
    match cinepilot::cli::run(args, &mut stdout) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_status())
        }
    }
}
