//! Contract: `hydroservo-cli` prints, byte for byte, what it printed before the CLI was
//! reshaped into `src/cli/` (issue 17): stdout, stderr and the exit code of every command
//! in `tests/data/cli/cases.txt` (the README's examples, every other subcommand, and a few
//! refusals). The expected outputs were recorded with the binary at commit 399b986; the
//! last nine, from `simulate-command-step-exact` on (steps under both methods, RK4 under a
//! sine, a ramp and the hold variant, runs that diverge, a second-order limit cycle and a
//! tight critical search), with the binary at 5b0fce9, before the engine's runs without a
//! varying command got their own path (issue 42): they show that the path changed no
//! output.
//!
//! A deliberate change of the output is recorded again with
//! `UPDATE_CLI_GOLDEN=1 cargo test -p hydroservo-cli --test cli_golden`; read the diff
//! before committing.

// Native only: it runs the CLI as a process.
#![cfg(not(target_arch = "wasm32"))]
#![allow(clippy::unwrap_used, clippy::expect_used)] // A panic in a test is a failed test.

use std::path::{Path, PathBuf};
use std::process::Command;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cli")
}

/// One recorded command: its name (the files `name.out`, `name.err`), exit code and
/// arguments.
struct Case {
    name: String,
    code: i32,
    args: Vec<String>,
}

fn cases() -> Vec<Case> {
    let text = std::fs::read_to_string(data().join("cases.txt")).expect("cases.txt");
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let mut parts = line.splitn(3, '|');
            let name = parts.next().expect("a name").to_owned();
            let code = parts.next().expect("a code").parse().expect("an exit code");
            let args = parts
                .next()
                .expect("arguments")
                .split_whitespace()
                .map(str::to_owned)
                .collect();
            Case { name, code, args }
        })
        .collect()
}

fn recorded(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_default()
}

#[test]
fn cli_output_is_byte_identical_to_the_recording() {
    let update = std::env::var_os("UPDATE_CLI_GOLDEN").is_some();
    let all = cases();
    assert!(all.len() >= 20, "{} cases", all.len());
    let mut differ = Vec::new();
    for case in &all {
        let out = Command::new(env!("CARGO_BIN_EXE_hydroservo-cli"))
            .args(&case.args)
            .output()
            .expect("the binary runs");
        let stdout = String::from_utf8(out.stdout).expect("UTF-8 stdout");
        let stderr = String::from_utf8(out.stderr).expect("UTF-8 stderr");
        let code = out.status.code().expect("an exit code");
        let (out_path, err_path) = (
            data().join(format!("{}.out", case.name)),
            data().join(format!("{}.err", case.name)),
        );
        if update {
            for (path, text) in [(&out_path, &stdout), (&err_path, &stderr)] {
                if text.is_empty() {
                    std::fs::remove_file(path).ok();
                } else {
                    std::fs::write(path, text).expect("writes");
                }
            }
            continue;
        }
        if stdout != recorded(&out_path) {
            differ.push(format!("{}: stdout differs", case.name));
        }
        if stderr != recorded(&err_path) {
            differ.push(format!("{}: stderr differs: {stderr:?}", case.name));
        }
        if code != case.code {
            differ.push(format!(
                "{}: exit code {code}, recorded {}",
                case.name, case.code
            ));
        }
    }
    assert!(differ.is_empty(), "{}", differ.join("\n"));
}
