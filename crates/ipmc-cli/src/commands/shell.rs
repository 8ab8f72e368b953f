//! `ipmc completions SHELL` and `ipmc man`: the shell knows the verbs and their options,
//! `man ipmc` documents them, both generated from the same definition as `--help`
//! (clap_complete, clap_mangen).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;

/// Options of `ipmc completions`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  ipmc completions bash > ~/.local/share/bash-completion/completions/ipmc
  ipmc completions zsh > ~/.zfunc/_ipmc         # with `fpath+=~/.zfunc; autoload -U compinit; compinit`
  ipmc completions fish > ~/.config/fish/completions/ipmc.fish")]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// Options of `ipmc man`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  ipmc man > ipmc.1 && man ./ipmc.1
  ipmc man --dir ~/.local/share/man/man1       # ipmc.1 and one page per verb (ipmc-simulate.1, ...)")]
pub struct ManArgs {
    /// Write `ipmc.1` and one page per verb into this folder instead of printing `ipmc.1`.
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
}

/// Prints the completion script of `args.shell` for `cmd`.
pub fn completions(args: CompletionsArgs, mut cmd: clap::Command) -> anyhow::Result<ExitCode> {
    let mut out = Vec::new();
    clap_complete::generate(args.shell, &mut cmd, "ipmc", &mut out);
    write_stdout(&out)?;
    Ok(ExitCode::SUCCESS)
}

/// Prints `ipmc.1`, or writes it and the verbs' pages into `args.dir`.
pub fn man(args: ManArgs, cmd: clap::Command) -> anyhow::Result<ExitCode> {
    match &args.dir {
        None => {
            let mut out = Vec::new();
            clap_mangen::Man::new(cmd)
                .render(&mut out)
                .context("rendering the manual page")?;
            write_stdout(&out)?;
        }
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("creating the folder {}", dir.display()))?;
            clap_mangen::generate_to(cmd, dir)
                .with_context(|| format!("writing the manual pages into {}", dir.display()))?;
            eprintln!("wrote the manual pages into {}", dir.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn write_stdout(bytes: &[u8]) -> anyhow::Result<()> {
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(bytes).and_then(|_| stdout.flush()) {
        // `ipmc man | head` closes the pipe early: not an error.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other.context("writing to standard output"),
    }
}
