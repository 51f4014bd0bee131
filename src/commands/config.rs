//! `floecrack config`: the fully resolved configuration as TOML, every key with the value a
//! run would use (with no CONFIG and no `--set`, the built-in defaults: the paper's setup).

use super::Failure;
use floecrack::io::config::Config;
use std::path::PathBuf;

/// Arguments of `floecrack config`.
#[derive(clap::Args)]
pub struct ConfigArgs {
    /// A TOML configuration (none: the built-in defaults).
    pub config: Option<PathBuf>,
    /// Override one key, e.g. --set mesh.nx=100 (repeatable; applied last).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
}

/// Validates the configuration and prints it, resolved, as TOML on standard output.
pub fn run(args: ConfigArgs) -> Result<(), Failure> {
    let config = Config::load(args.config.as_deref(), &args.overrides)
        .map_err(|e| Failure::Input(e.to_string()))?;
    print!("{}", config.to_toml());
    Ok(())
}
