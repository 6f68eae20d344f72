//! `hydroservo-cli`: the simulation core from the command line (see `hydroservo::cli`).
//! It is a native program: built for the web it does nothing.

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    hydroservo::cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {}
