use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory written by `simulate`.
    dir: PathBuf,
    /// Where the figures go.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let written = interactive_inference::plot::plot_dir(&a.dir, &a.out)?;
    for f in written {
        outln!("{}", f.display())?;
    }
    Ok(ExitCode::SUCCESS)
}
