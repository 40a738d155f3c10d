//! The `tetherdem` binary: the command line of [`tetherdem_cli`].

fn main() -> std::process::ExitCode {
    tetherdem_cli::main()
}
