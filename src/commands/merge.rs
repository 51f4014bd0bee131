//! `floecrack merge`: combine the shard folders of one ensemble.

use super::Failure;
use floecrack::study::ensemble::store;
use std::path::PathBuf;

/// Arguments of `floecrack merge`.
#[derive(clap::Args)]
pub struct MergeArgs {
    /// The folders to combine (typically the shards of one ensemble).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The folder to write: it then holds what one unsharded run would have written.
    #[arg(long)]
    pub out: PathBuf,
}

/// Merges shard folders.
pub fn run(args: MergeArgs) -> Result<(), Failure> {
    let outcome = store::merge(&args.dirs, &args.out)?;
    println!(
        "merged {} folders: {} floes (seed {}), {} broken; results in {}",
        args.dirs.len(),
        outcome.samples,
        outcome.manifest.seed,
        outcome.fractured,
        args.out.join("results.csv").display()
    );
    Ok(())
}
