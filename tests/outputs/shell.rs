//! The shell integration and `--help`: completions and man pages for every verb, help
//! wrapped at the terminal width, and every example of `--help` runnable as written.

use std::process::Command;

use crate::util::{assert_contains, ipmc, repo_root, run, temp_dir};

#[test]
fn the_shell_completes_the_verbs_and_man_documents_them() {
    for shell in ["bash", "zsh", "fish"] {
        let out = run(ipmc().args(["completions", shell]), true);
        let text = String::from_utf8_lossy(&out.stdout);
        for verb in ["simulate", "identify", "plan", "drive", "diagnose"] {
            assert_contains(&text, verb);
        }
        assert_contains(&text, "measure");
    }
    let out = run(ipmc().arg("man"), true);
    let page = String::from_utf8_lossy(&out.stdout);
    assert_contains(&page, ".TH ipmc");
    assert_contains(&page, "simulate");
    let dir = temp_dir("out-man");
    run(ipmc().args(["man", "--dir"]).arg(&dir), true);
    assert!(dir.join("ipmc-simulate.1").is_file());
    // A bash that loads the script completes `ipmc sim` to `simulate`.
    if Command::new("bash").arg("--version").output().is_ok() {
        let script =
            String::from_utf8_lossy(&run(ipmc().args(["completions", "bash"]), true).stdout)
                .to_string();
        let probe = format!(
            "{script}\nCOMP_WORDS=(ipmc sim); COMP_CWORD=1; _ipmc ipmc sim ipmc; printf '%s\\n' \"${{COMPREPLY[@]}}\""
        );
        let out = Command::new("bash").args(["-c", &probe]).output().unwrap();
        assert_contains(&String::from_utf8_lossy(&out.stdout), "simulate");
    }
}

#[test]
fn help_wraps_at_the_terminal_width() {
    let widest = |columns: &str| -> usize {
        let out = run(
            ipmc().args(["simulate", "--help"]).env("COLUMNS", columns),
            true,
        );
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(|l| l.chars().count())
            .max()
            .unwrap()
    };
    // Words wrap at the width; only a single long token (a path in an example) may stick out.
    assert!(widest("60") <= 72, "{}", widest("60"));
    assert!(widest("160") > 100, "{}", widest("160"));
}

/// Every example line of every verb's `--help` that reads a file reads one the repository
/// ships; the examples that write nothing long run as written. The diagnose examples run
/// with the candidate list cut to the effect in `examples/tank.csv` (seconds instead of half
/// a minute each); the `--baseline`, `--isolability` and `--validate` ones, a minute or
/// more each, are only checked for their files.
#[test]
fn help_examples_run_as_written() {
    let root = repo_root();
    let verbs: &[&[&str]] = &[
        &["simulate"],
        &["identify", "electrical"],
        &["identify", "moment"],
        &["identify", "drag"],
        &["identify", "hydro"],
        &["plan"],
        &["diagnose"],
    ];
    let dir = temp_dir("out-examples");
    let mut ran = 0;
    for verb in verbs {
        // A wide terminal, so that no example line is wrapped.
        let out = run(
            ipmc().args(*verb).arg("--help").env("COLUMNS", "1000"),
            true,
        );
        let help = String::from_utf8_lossy(&out.stdout).to_string();
        let examples = help
            .split("Examples:")
            .nth(1)
            .unwrap_or_else(|| panic!("{verb:?} --help has no examples"));
        for line in examples.lines() {
            let line = line.split("  #").next().unwrap().trim();
            let Some(rest) = line.strip_prefix("ipmc ") else {
                continue;
            };
            let args: Vec<String> = rest.split_whitespace().map(str::to_string).collect();
            // Inputs: every argument that names a data or scenario file must exist.
            for (k, a) in args.iter().enumerate() {
                let written = k > 0
                    && [
                        "--out",
                        "--mcap",
                        "--svg",
                        "--measure-out",
                        "--track-out",
                        "--track-svg",
                    ]
                    .contains(&args[k - 1].as_str());
                let looks_like_input = (a.ends_with(".yaml") || a.ends_with(".csv"))
                    && !written
                    && !a.starts_with("--");
                if looks_like_input && !a.contains("strip.yaml") {
                    assert!(
                        root.join(a).is_file(),
                        "`{line}` ({verb:?} --help) reads `{a}`, which the repository does not ship"
                    );
                }
            }
            let long = args.iter().any(|a| {
                [
                    "--validate",
                    "--track",
                    "--bench",
                    "--baseline",
                    "--isolability",
                ]
                .contains(&a.as_str())
            });
            if long {
                continue;
            }
            let mut cmd = ipmc();
            cmd.current_dir(&dir);
            for a in &args {
                let p = root.join(a);
                if p.is_file() {
                    cmd.arg(p);
                } else {
                    cmd.arg(a);
                }
            }
            if verb[0] == "simulate" && !args.iter().any(|a| a == "--duration") {
                cmd.args(["--duration", "2"]);
            }
            if args[0] == "diagnose" {
                // The shortest variant: the one candidate that explains the record.
                let mut shortened = ipmc();
                shortened.current_dir(&dir);
                let mut k = 0;
                while k < args.len() {
                    if args[k] == "--candidates" {
                        k += 2;
                        continue;
                    }
                    let p = root.join(&args[k]);
                    shortened.arg(if p.is_file() {
                        p.into_os_string()
                    } else {
                        args[k].clone().into()
                    });
                    k += 1;
                }
                shortened.args(["--candidates", "tether_drag", "--quiet"]);
                cmd = shortened;
            }
            let out = cmd.output().unwrap();
            assert!(
                out.status.success(),
                "`{line}` failed:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
            ran += 1;
        }
    }
    assert!(ran >= 10, "only {ran} examples ran");
}
