//! `hydroservo-cli`: the simulation core from the command line (see [`hydroservo::cli`]).

fn main() -> std::process::ExitCode {
    hydroservo::cli::main()
}
