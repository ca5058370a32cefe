//! `[model]`: the structural formulation and its mode counts.

use super::Checker;
use crate::formulation::{ComponentModeCounts, Formulation};
use crate::spec::{FormulationSpec, ModelSpec};

/// The formulation of `[model]` (finite-element when absent). The counts are whole numbers in
/// [2, 100000] (core, the two rigid-body modes included) and [0, 100000] (per booster), given only with
/// `component-modes`.
pub(super) fn check_formulation(ck: &mut Checker, m: Option<&ModelSpec>) -> Formulation {
    let Some(m) = m else {
        return Formulation::FiniteElement;
    };
    let default = ComponentModeCounts::DEFAULT;
    match m.formulation.unwrap_or(FormulationSpec::FiniteElement) {
        FormulationSpec::FiniteElement => {
            for (name, value) in [
                ("core_modes", m.core_modes),
                ("booster_modes", m.booster_modes),
            ] {
                if value.is_some() {
                    ck.fail(
                        format!("model.{name}"),
                        "is given only with formulation = \"component-modes\"",
                    );
                }
            }
            Formulation::FiniteElement
        }
        FormulationSpec::ComponentModes => Formulation::ComponentModes(ComponentModeCounts {
            core_modes: count(ck, "model.core_modes", m.core_modes, 2, default.core_modes),
            booster_modes: count(
                ck,
                "model.booster_modes",
                m.booster_modes,
                0,
                default.booster_modes,
            ),
        }),
    }
}

/// A mode count in [lo, MAX], or `default` when absent (also after a problem, which is recorded).
fn count(ck: &mut Checker, path: &str, value: Option<i64>, lo: usize, default: usize) -> usize {
    let max = ComponentModeCounts::MAX;
    match value {
        None => default,
        Some(n) if n >= lo as i64 && n <= max as i64 => n as usize,
        Some(n) => {
            ck.fail(
                path,
                format!("{n} is outside the allowed range [{lo}, {max}]"),
            );
            default
        }
    }
}
