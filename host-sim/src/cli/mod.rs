//! The subcommands of `twinrotor-sim` beyond `run`, one module each. Every subcommand has a
//! clap `Args` struct and an `execute(&Args) -> Result<(), CliError>` whose error is printed as
//! one line by `main`: the CLI edge, where the library's typed errors become text.

use std::io::Write;

pub mod board;
pub mod board_check;
pub mod board_link;
pub mod board_params;
pub mod design;
pub mod encoder;
pub mod export;
pub mod fis_eval;
pub mod hil;
pub mod identify;
pub mod live;
pub mod outputs;
pub mod pil;
pub mod reproduce;
pub mod robust;
pub mod shared;
pub mod sim_board;
pub mod tune;

/// The error of a subcommand: any library error, or a message of the command line itself;
/// `main` prints its text as one `error:` line.
pub type CliError = Box<dyn std::error::Error + Send + Sync>;

/// Write `args` (and a newline if `newline`) to standard output. A closed pipe (`… | head`) ends
/// the program quietly with status 0, as a Unix filter would; any other write error ends it with
/// one `error:` line and status 1. Use it through [`out!`](crate::out) and
/// [`outln!`](crate::outln), never `print!` (which panics on a closed pipe).
pub fn write_stdout(args: std::fmt::Arguments<'_>, newline: bool) {
    let mut out = std::io::stdout().lock();
    let written = out
        .write_fmt(args)
        .and_then(|()| {
            if newline {
                out.write_all(b"\n")
            } else {
                Ok(())
            }
        })
        .and_then(|()| out.flush());
    match written {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => {
            eprintln!("error: writing to standard output failed: {e}");
            std::process::exit(1);
        }
    }
}

/// `print!` to standard output that ends quietly on a closed pipe (see [`write_stdout`]).
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!($($arg)*), false)
    };
}

/// `println!` to standard output that ends quietly on a closed pipe (see [`write_stdout`]).
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::cli::write_stdout(format_args!($($arg)*), true)
    };
}
