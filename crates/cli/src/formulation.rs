//! `--formulation`, `--core-modes`, `--booster-modes`: the structural formulation's overrides.

use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use clusterflex::model::{ComponentModeCounts, Formulation, Vehicle};

/// The structural formulation (overrides the file's `[model]`).
#[derive(Args, Clone)]
pub(crate) struct FormulationArgs {
    /// finite-element (the global model's modes) or component-modes (the paper's core and booster modes,
    /// eqs. 1–21, 27–31; needs chord kinematics).
    #[arg(long, value_enum)]
    formulation: Option<FormulationArg>,
    /// Core modes kept with component modes, N, the two rigid-body modes included [2, 100000].
    #[arg(long)]
    core_modes: Option<usize>,
    /// Clamped modes kept per booster with component modes, M [0, 100000].
    #[arg(long)]
    booster_modes: Option<usize>,
}

#[derive(Clone, Copy, ValueEnum)]
enum FormulationArg {
    FiniteElement,
    ComponentModes,
}

impl FormulationArgs {
    /// Set `vehicle.formulation` from the flags; the counts default to the file's, then to N = 64, M = 32.
    pub(crate) fn apply(&self, vehicle: &mut Vehicle) -> Result<()> {
        let file_counts = match vehicle.formulation {
            Formulation::ComponentModes(c) => Some(c),
            Formulation::FiniteElement => None,
        };
        let component = match self.formulation {
            Some(FormulationArg::ComponentModes) => true,
            Some(FormulationArg::FiniteElement) => false,
            None => file_counts.is_some(),
        };
        if !component {
            if self.core_modes.is_some() || self.booster_modes.is_some() {
                bail!("--core-modes and --booster-modes are given only with --formulation component-modes");
            }
            vehicle.formulation = Formulation::FiniteElement;
            return Ok(());
        }
        let counts = file_counts.unwrap_or(ComponentModeCounts::DEFAULT);
        let max = ComponentModeCounts::MAX;
        let core_modes = self.core_modes.unwrap_or(counts.core_modes);
        let booster_modes = self.booster_modes.unwrap_or(counts.booster_modes);
        if !(2..=max).contains(&core_modes) {
            bail!("--core-modes {core_modes} is outside the allowed range [2, {max}]");
        }
        if booster_modes > max {
            bail!("--booster-modes {booster_modes} is outside the allowed range [0, {max}]");
        }
        vehicle.formulation = Formulation::ComponentModes(ComponentModeCounts {
            core_modes,
            booster_modes,
        });
        Ok(())
    }
}
