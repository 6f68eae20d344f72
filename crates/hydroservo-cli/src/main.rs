//! `hydroservo-cli`: the simulation core from the command line (see the library
//! `hydroservo_cli`).

fn main() -> std::process::ExitCode {
    hydroservo_cli::main()
}
